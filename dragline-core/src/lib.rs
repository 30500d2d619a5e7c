//! dragline runtime: the [`Mechanism`] trait that generated kinematics implement, and the
//! solvers that run on any implementation.
//!
//! Notation (the paper's, Eqs. (8), (10)-(12)): constraints `G(q, t) = 0` (m equations in n
//! unknowns), `J = dG/dq`, `G_t`, `G_tt`, `J_t = dJ/dt`. Velocity: `J qd = -G_t` ([`Kinematics`]).
//! Acceleration: `J qdd = gamma` with `gamma = -(J qd)_q qd - 2 J_t qd - G_tt`. Position:
//! Newton-Raphson with a line search ([`Newton`]), or least-squares minimum-norm Gauss-Newton for
//! non-square and rank-deficient systems ([`solve_lsq`]). Feedforward tracking along a time grid
//! ([`track()`], the paper's section 4.2) and Baumgarte-stabilized integration
//! `G'' + alpha G' + beta G = 0` ([`baumgarte`], section 4.1). Configuration diagnostics: rank,
//! dependent constraints, undetermined coordinates ([`diagnose`]).
//!
//! Every square solve goes through a [`LinearSolver`]: the small hand-written LU for small
//! systems (allocation-free), faer's dense LU for large dense ones and faer's sparse LU for
//! large models that report a Jacobian pattern ([`solver`]).
#![warn(missing_docs)]

pub mod baumgarte;
pub mod bounds;
pub mod dense;
pub mod diagnostics;
mod domain;
pub mod error;
pub mod kinematics;
pub mod linalg;
pub mod lsq;
mod mechanism;
pub mod newton;
pub mod solver;
pub mod sparse;
pub mod spline;
pub mod track;
pub mod trajectory;
pub mod trig;
pub mod verify;

pub use baumgarte::{BaumgarteError, BaumgarteOptions, BaumgarteRun};
pub use bounds::{BoundInterval, BoundMonitor, BoundSide, BoundViolation};
pub use diagnostics::{diagnose, diagnose_solved, DiagError, DiagOptions, Diagnosis};
pub use domain::DomainError;
pub use error::{SampleError, SingularityKind, SolveError, TrackError};
pub use kinematics::{Kinematics, KinematicsReport};
pub use lsq::{solve_lsq, LsqError, LsqOptions, LsqReport};
pub use mechanism::{__private, BoundInfo, Dims, Mechanism, PointSolver};
pub use newton::{full_turn_wraps, Newton, NewtonOptions, NewtonReport};
pub use solver::{choose_backend, Backend, BackendChoice, LinearSolver};
pub use sparse::{scatter_dense, PatternError};
pub use spline::{CubicSpline, SplineError, SplineInputs};
pub use track::{track, InputSource, NoInputs, StepReport, TrackOptions, TrackOutcome, Tracker};
pub use trajectory::{StepRecord, TimeGrid, Trajectory};
