//! Syntax: source text to a syntax tree, with spans and diagnostics.
pub mod ast;
pub mod diag;
pub(crate) mod lexer;
pub mod parser;
pub mod span;
