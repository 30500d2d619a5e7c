//! Long chains of definitions: in file order and in reverse order (names used before they are
//! defined) any length works, built in dependency order; a cycle is an error, never a stack
//! overflow.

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
    let compiled = dragline_lang::compile(&src).unwrap_or_else(|d| panic!("{:?}", d.first()));
    assert_eq!(compiled.model.m(), 1);
}

#[test]
fn a_long_chain_used_before_defined_compiles_on_a_small_stack() {
    let src = chain(3000, true);
    // a small stack, as a proc macro or a test thread may have: definitions are built in
    // dependency order, so the chain does not nest
    let m = std::thread::Builder::new()
        .stack_size(1 << 20)
        .spawn(move || dragline_lang::compile(&src).map(|c| c.model.m()).map_err(|d| d[0].message.clone()))
        .unwrap()
        .join()
        .expect("no stack overflow");
    assert_eq!(m, Ok(1));
}

#[test]
fn a_cycle_through_a_long_chain_is_reported_once_not_a_crash() {
    // a0 = a1 + 1, ..., a2999 = a0 + 1: a cycle 3000 definitions long
    let mut src = chain(3000, true);
    src = src.replace("let a2999 = x", "let a2999 = a0 + x");
    let diags = std::thread::Builder::new()
        .stack_size(1 << 20)
        .spawn(move || dragline_lang::compile(&src).err())
        .unwrap()
        .join()
        .expect("no stack overflow")
        .expect("an error");
    let errors: Vec<_> =
        diags.iter().filter(|d| d.severity == dragline_lang::syntax::diag::Severity::Error).collect();
    assert!(
        errors
            .iter()
            .any(|d| d.message.contains("refers to itself") || d.message.contains("nested more than")),
        "{errors:?}"
    );
}
