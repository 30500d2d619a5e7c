//! Long chains of definitions: in file order any length works; built inside each other (names
//! used before they are defined) the depth is bounded with an error, never a stack overflow.

/// `a0 .. a{n-1}`, each one more than the next (`reversed`: defined after its use) or the
/// previous; the end of the chain is the coordinate.
fn chain(n: usize, reversed: bool) -> String {
    let mut src = String::from("mechanism m\ncoord x = 0\n");
    for k in 0..n {
        let line = match (reversed, k) {
            (true, k) if k + 1 == n => format!("let a{k} = x\n"),
            (true, k) => format!("let a{k} = a{} + 1\n", k + 1),
            (false, 0) => "let a0 = x\n".to_string(),
            (false, k) => format!("let a{k} = a{} + 1\n", k - 1),
        };
        src.push_str(&line);
    }
    let top = if reversed { 0 } else { n - 1 };
    src.push_str(&format!("constraint c: a{top} = 1\n"));
    src
}

#[test]
fn a_long_chain_in_file_order_compiles() {
    let src = chain(3000, false);
    let compiled = dragline_codegen::compile(&src).unwrap_or_else(|d| panic!("{:?}", d.first()));
    assert_eq!(compiled.model.m(), 1);
}

#[test]
fn a_long_chain_used_before_defined_is_an_error_not_a_crash() {
    let src = chain(3000, true);
    // a small stack, as a proc macro or a test thread may have
    let result = std::thread::Builder::new()
        .stack_size(4 << 20)
        .spawn(move || {
            let diags = dragline_codegen::compile(&src).err()?;
            diags
                .into_iter()
                .find(|d| d.severity == dragline_codegen::diag::Severity::Error)
                .map(|d| d.message)
        })
        .unwrap()
        .join()
        .expect("no stack overflow");
    let message = result.expect("an error");
    assert!(message.contains("nested more than 256 deep"), "{message}");
}
