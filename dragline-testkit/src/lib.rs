//! Test helpers shared by the workspace's integration tests (not published).
//!
//! - [`hand`]: hand-written one-input planar mechanisms (four-bars, slider-cranks) with
//!   hand-derived G, J, G_t, G_tt, J_t and gamma, and their closed-form motions;
//! - [`diag_models`]: hand-written mechanisms for the diagnostics, least-squares Newton and
//!   Baumgarte tests, and a finite-difference checker;
//! - [`dyn_models`]: hand-written dynamic models (pendulums, a free four-bar, a slider-crank,
//!   section 7's digging and released bucket) on a planar-body helper, and [`dyn_check`], the
//!   finite-difference checks of M, h, Q and the ropes for any `Dynamics` model;
//! - [`ladder`]: a ladder of four-bars, as a hand-written sparse mechanism and as `.loop` text;
//! - [`counting_alloc`]: a global allocator that counts one thread's heap allocations.
//!
//! Every hand derivative here is proved against central finite differences by the tests that
//! use it, so the other tests compare the solvers with an independently checked truth.

pub mod counting_alloc;
pub mod diag_models;
pub mod dyn_check;
pub mod dyn_models;
pub mod hand;
pub mod ladder;
