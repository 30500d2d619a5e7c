//! One expansion of a `.loop` file, for profilers (callgrind) and output diffs:
//! `cargo run --release -p dragline-codegen --example expand_profile FILE [OUT]`.
//! Prints the phase times (front end, derivatives, emission); writes the tokens to OUT.

use dragline_codegen::emit::{emit, EmitOptions};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let src = std::fs::read_to_string(&args[0]).expect("a readable .loop file");
    let t0 = Instant::now();
    let (file, diags) = dragline_lang::syntax::parser::parse(&src);
    assert!(!dragline_lang::syntax::diag::has_errors(&diags));
    let (model, _) = dragline_lang::semantics::check::check(&file, &src);
    let mut model = model.expect("the model checks");
    let t1 = Instant::now();
    let derived = dragline_lang::symbolic::derive::derive(&mut model);
    let t2 = Instant::now();
    let tokens = emit(&model, &derived, &EmitOptions::default());
    let t3 = Instant::now();
    let text = tokens.to_string();
    let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
    println!(
        "front {:.1} ms, derivatives {:.1} ms, emission {:.1} ms, {} chars",
        ms(t0, t1),
        ms(t1, t2),
        ms(t2, t3),
        text.len()
    );
    if let Some(out) = args.get(1) {
        std::fs::write(out, text).expect("a writable output");
    }
}
