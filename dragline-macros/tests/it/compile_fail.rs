//! Model errors at compile time: each `tests/compile_fail/*.rs` invokes the macro on a broken
//! model, and its `.stderr` pins the message with its line and column.

#[test]
fn model_errors_are_compile_errors_with_positions() {
    // trybuild compiles from a copy under target/; point the macro back at this crate.
    std::env::set_var("CARGO_MANIFEST_DIR_OVERRIDE", env!("CARGO_MANIFEST_DIR"));
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/compile_fail/*.rs");
}
