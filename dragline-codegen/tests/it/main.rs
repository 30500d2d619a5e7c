//! The language and the symbolic engine: parser and symbolic property tests, check limits,
//! growth measurements, the emitter snapshot. One binary.

mod check_limits;
mod deep_expansion;
mod emit_snapshot;
mod frames;
mod parser_props;
mod symbolic_growth;
mod symbolic_props;
mod wide_rows;
