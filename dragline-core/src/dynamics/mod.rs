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

mod model;

pub use model::{DriveRow, DynDims, Dynamics, Reaction, ReactionBoundInfo, RopeInfo};
