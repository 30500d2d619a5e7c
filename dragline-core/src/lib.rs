//! dragline runtime: the [`Mechanism`] trait that generated kinematics implement, and the
//! solvers that run on any implementation.
#![warn(missing_docs)]

pub mod bounds;
pub mod error;
pub mod kinematics;
pub mod linalg;
mod mechanism;
pub mod newton;
pub mod track;
pub mod trajectory;

pub use bounds::{BoundMonitor, BoundSide, BoundViolation};
pub use error::{SampleError, SingularityKind, SolveError, TrackError};
pub use kinematics::{Kinematics, KinematicsReport};
pub use mechanism::{BoundInfo, Dims, Mechanism};
pub use newton::{Newton, NewtonOptions, NewtonReport};
pub use track::{track, InputSource, NoInputs, StepReport, TrackOptions, TrackOutcome, Tracker};
pub use trajectory::{StepRecord, TimeGrid, Trajectory};
