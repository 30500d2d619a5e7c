//! The run-time evaluator: graph roots compiled to a flat tape.
pub mod tape;

pub use tape::{DomainError, Env, Tape};
