//! `dragline::mechanism!`: a thin shim over `dragline_codegen::expand`.
//!
//! ```ignore
//! dragline::mechanism!("models/fourbar.loop");            // path relative to CARGO_MANIFEST_DIR
//! dragline::mechanism!(source = r#"mechanism m ..."#);     // inline source
//! ```
//! Model errors become `compile_error!`s reading `FILE:LINE:COL: error: message`.

use proc_macro::TokenStream;

/// Generates a mechanism type from a `.loop` file (see the crate docs).
#[proc_macro]
pub fn mechanism(input: TokenStream) -> TokenStream {
    dragline_codegen::expand::expand(input.into()).into()
}
