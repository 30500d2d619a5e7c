//! The macro's whole job (`expand::expand`: parse, check, differentiate, emit) on a chain of
//! 4096 points, each defined from the previous one, on a 1 MiB thread: proc macros may run on
//! a thread with less stack than rustc's main thread, and nothing in the pipeline may recurse
//! with the depth of the model, whatever the order of the definitions. (Compiling such an expansion with full debuginfo is another
//! matter: LLVM's debuginfo writer recurses once per nested `let` scope, see
//! docs/benchmarks.md, "Scaling".)

use proc_macro2::{Literal, TokenStream};
use quote::quote;

/// The `curl` model of `tools/family`: link k of n turned by `k c / n`, reaching (0.5, 0.5).
fn curl(n: usize) -> String {
    let mut s = format!(
        "mechanism curl_{n}\nparam tx = 0.5\nparam ty = 0.5\ncoord c = 1\ncoord s = 1\npoint P0 = origin\n"
    );
    for k in 1..=n {
        s.push_str(&format!("point P{k} = P{} + polar(s/{n}, {k}*c/{n})\n", k - 1));
    }
    s.push_str(&format!("loop reach: P{n} == (tx, ty)\n"));
    s
}

#[test]
fn a_chain_4096_deep_expands_on_a_small_stack() {
    let src = curl(4096);
    let out = std::thread::Builder::new()
        .stack_size(1 << 20)
        .spawn(move || {
            let lit = Literal::string(&src);
            let input: TokenStream = quote!(source = #lit);
            dragline_codegen::expand::expand(input).to_string()
        })
        .unwrap()
        .join()
        .expect("no stack overflow");
    assert!(!out.contains("compile_error"), "{}", &out[..out.len().min(500)]);
    assert!(out.contains("Curl4096"));
}

#[test]
fn a_chain_used_before_it_is_defined_expands_too() {
    // the same chain in reverse file order: definitions are built in dependency order
    let mut lines: Vec<String> = curl(1000).lines().map(str::to_string).collect();
    lines[5..1006].reverse();
    let src = lines.join("\n");
    let out = std::thread::Builder::new()
        .stack_size(1 << 20)
        .spawn(move || {
            let lit = Literal::string(&src);
            dragline_codegen::expand::expand(quote!(source = #lit)).to_string()
        })
        .unwrap()
        .join()
        .expect("no stack overflow");
    assert!(!out.contains("compile_error") && out.contains("Curl1000"), "{}", &out[..out.len().min(500)]);
}

/// A Rust keyword as a parameter name expands to Rust that parses, with a raw field.
#[test]
fn a_keyword_parameter_expands_to_a_raw_identifier() {
    let src = "mechanism kw\nparam type = 2\ncoord x = 1\nconstraint c: x = type\n";
    let lit = Literal::string(src);
    let out = dragline_codegen::expand::expand(quote!(source = #lit));
    let text = out.to_string();
    assert!(!text.contains("compile_error"), "{}", &text[..text.len().min(500)]);
    let file: syn::File = syn::parse2(out).unwrap_or_else(|e| panic!("expansion does not parse: {e}"));
    assert!(!file.items.is_empty());
    assert!(text.contains("r#type"), "no raw identifier");
}
