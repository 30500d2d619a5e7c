//! The language and the symbolic engine: parser and symbolic property tests, check limits,
//! growth measurements. One binary.

mod check_limits;
mod frames;
mod parser_props;
mod symbolic_growth;
mod symbolic_props;
mod wide_rows;
