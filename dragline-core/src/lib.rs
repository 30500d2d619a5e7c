//! dragline runtime: the [`Mechanism`] trait that generated kinematics implement, and the
//! solvers that run on any implementation.
#![warn(missing_docs)]

pub mod linalg;
mod mechanism;

pub use mechanism::{BoundInfo, Dims, Mechanism};
