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
//! Every square solve goes through a [`LinearSolver`], one opaque handle (factor, solve in
//! place, condition estimates, a dense view of J) over three crate-private backends: the small
//! hand-written LU for small systems (allocation-free), faer's dense LU for large dense ones
//! and faer's sparse LU for large models that report a Jacobian pattern ([`solver`]).
//!
//! A mechanism implements [`Mechanism`] (dimensions, G, J and the time and acceleration
//! terms; everything else has a default) and [`Describe`] (names, bounds, ranges, guesses;
//! all defaults). `x^2 = t`, solved at t = 2:
//!
//! ```
//! use dragline_core::{Describe, Dims, Mechanism, Newton, NewtonOptions};
//!
//! struct Root;
//! impl Describe for Root {}
//! impl Mechanism for Root {
//!     fn dims(&self) -> Dims { Dims { n: 1, m: 1, ..Dims::default() } }
//!     fn residual(&self, q: &[f64], t: f64, _: &[[f64; 3]], g: &mut [f64]) { g[0] = q[0] * q[0] - t }
//!     fn jacobian(&self, q: &[f64], _: f64, _: &[[f64; 3]], j: &mut [f64]) { j[0] = 2.0 * q[0] }
//!     fn g_t(&self, _: &[f64], _: f64, _: &[[f64; 3]], out: &mut [f64]) { out[0] = -1.0 }
//!     fn g_tt(&self, _: &[f64], _: f64, _: &[[f64; 3]], out: &mut [f64]) { out[0] = 0.0 }
//!     fn j_t(&self, _: &[f64], _: f64, _: &[[f64; 3]], out: &mut [f64]) { out[0] = 0.0 }
//!     fn gamma(&self, _: &[f64], qd: &[f64], _: f64, _: &[[f64; 3]], out: &mut [f64]) {
//!         out[0] = -2.0 * qd[0] * qd[0]
//!     }
//! }
//!
//! let mut q = [1.0];
//! Newton::new(&Root).unwrap().solve(&Root, &mut q, 2.0, &[], &NewtonOptions::default()).unwrap();
//! assert!((q[0] - 2f64.sqrt()).abs() < 1e-10);
//! assert_eq!(Root.coord_name(0), "q0");
//! ```
#![warn(missing_docs)]

pub mod baumgarte;
pub mod bounds;
#[cfg(feature = "large")]
mod dense;
pub mod diagnostics;
mod domain;
pub mod dynamics;
pub mod error;
pub mod kinematics;
pub(crate) mod linalg;
pub mod lsq;
mod mechanism;
pub mod newton;
pub mod solver;
mod sparse;
pub mod spline;
pub mod track;
pub mod trajectory;
pub mod trig;
pub mod verify;

/// The two mechanism traits, for `use dragline_core::prelude::*` (their methods need them in
/// scope on concrete types).
pub mod prelude {
    pub use crate::{Describe, Mechanism};
}

pub use baumgarte::{BaumgarteError, BaumgarteOptions, BaumgarteRun};
pub use bounds::{BoundInterval, BoundMonitor, BoundSide, BoundViolation};
pub use diagnostics::{diagnose, diagnose_solved, DiagError, DiagOptions, Diagnosis};
pub use domain::DomainError;
pub use dynamics::{DynDims, Dynamics};
pub use error::{Argument, SampleError, SingularityKind, SolveError, TrackError, ValueKind};
pub use kinematics::{Kinematics, KinematicsReport};
pub use linalg::SingularPivot;
pub use lsq::{solve_lsq, LsqError, LsqOptions, LsqReport};
pub use mechanism::{__private, BoundInfo, Describe, Dims, Mechanism, PointSolver};
pub use newton::{full_turn_wraps, FloorWarning, Newton, NewtonOptions, NewtonReport};
pub use solver::{choose_backend, Backend, BackendChoice, LinearSolver};
pub use sparse::PatternError;
pub use spline::{CubicSpline, SplineError, SplineInputs};
pub use track::{track, InputSource, NoInputs, StepReport, TrackOptions, TrackOutcome, Tracker};
pub use trajectory::{StepRecord, TimeGrid, Trajectory};
