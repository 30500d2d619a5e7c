//! The Rust emitter: the expansion snapshot and deep expansions. One binary.

mod deep_expansion;
mod emit_snapshot;
