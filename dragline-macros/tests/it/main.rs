//! The macro's integration tests: model errors are compile errors at their line and column
//! (`compile_fail`, trybuild). One binary.

mod compile_fail;
