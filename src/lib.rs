//! dragline: closed-loop rope mechanism kinematics.
//!
//! Describe a mechanism in a `.loop` file; [`mechanism!`] turns it into a Rust type at compile
//! time with the constraint equations G(q, t) = 0 and every derivative the kinematic solvers
//! need (J = dG/dq, G_t, G_tt, J_t and the acceleration right-hand side
//! gamma = -(J qd)_q qd - 2 J_t qd - G_tt), as straight-line code. The solvers of
//! [`dragline_core`] run on it, or on a [`Model`] loaded from a file at run time.
#![warn(missing_docs)]

pub use dragline_core as core;
pub use dragline_core::*;
pub use dragline_macros::mechanism;

#[cfg(feature = "runtime-model")]
mod runtime_model;
#[cfg(feature = "runtime-model")]
pub use runtime_model::{DomainFailure, LoadError, Model, PATTERN_THRESHOLD};

/// The public types a Python binding or a server shares between threads are `Send + Sync`
/// (compile-time check: a `RefCell` or `Rc` inside one fails the build here).
const _: () = {
    const fn send_sync<T: Send + Sync>() {}
    send_sync::<Newton>();
    send_sync::<Kinematics>();
    send_sync::<Tracker>();
    send_sync::<LinearSolver>();
    send_sync::<Trajectory>();
    send_sync::<TrackOptions>();
    send_sync::<TrackOutcome>();
    send_sync::<TrackError>();
    send_sync::<SolveError>();
    send_sync::<BaumgarteOptions>();
    send_sync::<BaumgarteRun>();
    send_sync::<BaumgarteError>();
    send_sync::<CubicSpline>();
    send_sync::<SplineInputs>();
    #[cfg(feature = "runtime-model")]
    send_sync::<Model>();
    #[cfg(feature = "runtime-model")]
    send_sync::<LoadError>();
    #[cfg(feature = "runtime-model")]
    send_sync::<DomainFailure>();
};
