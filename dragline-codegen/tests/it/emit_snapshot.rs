//! The Rust the emitter generates for `models/fourbar.loop`, formatted, as an insta snapshot:
//! any change to the generated code shows up as a reviewable diff in
//! `tests/snapshots/emit_snapshot__fourbar.snap`.

use dragline_codegen::emit::{emit, EmitOptions};

#[test]
fn fourbar() {
    let src = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/../models/fourbar.loop"));
    let c = dragline_lang::compile(src).unwrap_or_else(|d| {
        panic!("{}", dragline_lang::syntax::diag::render_all(&d, "models/fourbar.loop", src))
    });
    let tokens = emit(&c.model, &c.derived, &EmitOptions::default());
    let file: syn::File = syn::parse2(tokens).expect("the generated tokens parse as a Rust file");
    insta::assert_snapshot!("fourbar", prettyplease::unparse(&file));
}
