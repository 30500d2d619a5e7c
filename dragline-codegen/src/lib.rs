//! dragline-codegen: the `.loop` language and the symbolic engine behind dragline.
//!
//! Pipeline: [`lexer`] -> [`parser`] (syntax tree, [`ast`]) -> [`check`] (names resolved,
//! expressions built in the hash-consed [`graph`]) -> [`model`] (G and every derivative as graph
//! roots, via [`diff`]) -> back ends: [`emit`] (Rust tokens for the proc macro) and [`tape`]
//! (a run-time evaluator for files loaded by the CLI).
#![warn(missing_docs)]

pub mod ast;
pub mod diag;
pub mod diff;
pub mod graph;
pub mod lexer;
pub mod order;
pub mod parser;
pub mod print;
pub mod span;
pub mod subst;
pub mod tape;
