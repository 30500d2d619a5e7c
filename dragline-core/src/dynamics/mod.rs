//! Dynamics: masses, forces and ropes on a constrained mechanism.
//!
//! A [`Dynamics`] model writes its mass matrix M, velocity-product terms h, applied forces Q
//! and energies, and names its ropes, drives, reported forces and reaction bounds. The
//! equations, the sign conventions and the reported quantities are in `docs/dynamics.md`:
//!
//! ```text
//! M qdd + h = Q + D^T mu,   J qdd = gamma   (D: J with each rope's row replaced by dl/dq)
//! ```
//!
//! - a rope's tension is `T = -mu_row`, its power `-T dl/dt`;
//! - a constraint row's force is `mu_row`;
//! - an input's drive force is `-du mu_row`, its power that force times the input's rate.
//!
//! Two solvers, both recording a [`DynamicsRun`]:
//! - [`inverse_dynamics`] along a tracked [`crate::Trajectory`] (the inputs and constraints
//!   determine the motion): `D^T mu = M qdd + h - Q` at each point, by LU when D is square and
//!   regular, else by minimum-norm least squares with the rank and force residual reported;
//! - [`simulate`], forward dynamics of models with free degrees of freedom: one LU of
//!   `[M -D^T; J 0]` per evaluation, with Baumgarte's terms `G'' + alpha G' + beta G = 0` in
//!   the constraint rows, integrated by the steppers of [`crate::baumgarte`] (RK4,
//!   Dormand-Prince), from a consistent start or as given.
//!
//! Reaction bounds (a rope cannot push, the bank cannot pull) are reported as intervals
//! ([`crate::BoundInterval`]), both ends located by bisection on reactions computed at the
//! trial times: the forward run integrates to them from the grid point before, the inverse run
//! solves the configuration there. Per step, neither run allocates (the least-squares points
//! of an inverse run do).

mod augmented;
mod error;
mod forward;
mod inverse;
mod model;
mod options;
mod point;
mod reactions;
mod run;

pub use error::DynamicsError;
pub use forward::simulate;
pub use inverse::inverse_dynamics;
pub use model::{DriveRow, DynDims, Dynamics, Reaction, ReactionBoundInfo, RopeInfo};
pub use options::{InverseOptions, SimStart, SimulateOptions};
pub use reactions::reaction_column;
pub use run::{DynamicsRun, LeastSquares};
