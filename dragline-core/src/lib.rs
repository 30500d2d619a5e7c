//! dragline runtime: the [`Mechanism`] trait that generated kinematics implement, and the
//! solvers that run on any implementation.
#![warn(missing_docs)]

pub mod linalg;
mod mechanism;
pub mod verify;

pub use mechanism::{BoundInfo, Dims, Mechanism, __private};
