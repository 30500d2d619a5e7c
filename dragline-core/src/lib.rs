//! dragline runtime: the [`Mechanism`] trait that generated kinematics implement, and the
//! solvers that run on any implementation.
#![warn(missing_docs)]

pub mod baumgarte;
pub mod diagnostics;
// The lint fires on linalg.rs as committed in the skeleton (the core-solve branch owns that
// file); drop this once it is fixed there.
#[allow(clippy::needless_range_loop)]
pub mod linalg;
pub mod lsq;
mod mechanism;
pub mod verify;

pub use mechanism::{__private, BoundInfo, Dims, Mechanism};

pub use baumgarte::{BaumgarteError, BaumgarteOptions, BaumgarteRun};
pub use diagnostics::{diagnose, diagnose_solved, DiagError, DiagOptions, Diagnosis};
pub use lsq::{solve_lsq, LsqError, LsqOptions, LsqReport};
