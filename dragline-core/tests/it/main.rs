//! dragline-core's integration tests: the solvers on hand-written mechanisms
//! (`dragline_testkit`), gathered into one binary.

/// Counts the heap allocations of the thread that asks (`counting_alloc::count`); the other
/// tests' threads are not counted, so they cannot disturb the allocation tests.
#[global_allocator]
static GLOBAL: dragline_testkit::counting_alloc::Counting = dragline_testkit::counting_alloc::Counting;

mod api_conventions;
mod baumgarte_fourbar;
mod diag_lsq;
mod diag_models_fd;
mod diag_redundancy;
mod dyn_checks;
mod dyn_classic;
mod dyn_dragline;
mod dyn_pendulum;
mod dyn_reference;
mod solve_models;
mod solve_newton;
mod sparse_large;
mod track_alloc;
mod track_bounds;
mod track_closed_form;
mod track_singular;
mod track_substeps;
