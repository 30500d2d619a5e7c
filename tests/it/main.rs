//! The facade's integration tests, gathered into one binary (each test binary links the
//! whole workspace, so one binary instead of one per file keeps the build short). Each module
//! was a test file of its own; shared helpers are in `dragline_testkit` and `dragline_support`.

/// Counts the heap allocations of the thread that asks (`counting_alloc::count`); the other
/// tests' threads are not counted, so they cannot disturb the allocation tests.
#[global_allocator]
static GLOBAL: dragline_testkit::counting_alloc::Counting = dragline_testkit::counting_alloc::Counting;

mod bench_references;
mod closed_form;
mod coord_ranges;
mod domain_errors;
mod dragline_classic;
mod dragline_digging;
mod dragline_eq3;
mod dragline_generated;
mod dragline_ik;
mod dragline_singularity;
mod dragline_support;
mod dragline_swing;
mod dynamics_model;
mod equilibrium;
mod expand_clippy;
mod frames_generated;
mod generated;
mod large_model;
mod large_model_backends;
mod model_threads;
mod paper_model;
mod runtime_model_sparse;
mod scaling_family;
mod shipped_models;
mod solver_props;
mod track_alloc_generated;
