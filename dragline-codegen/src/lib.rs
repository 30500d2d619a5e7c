//! dragline-codegen: the Rust back end of the `.loop` language. [`emit`] turns a model compiled
//! by `dragline-lang` into the tokens of a generated type; [`expand`] is the `mechanism!` macro's
//! whole implementation.
#![warn(missing_docs)]

pub mod emit;
pub mod expand;
