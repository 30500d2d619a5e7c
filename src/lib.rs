//! dragline: closed-loop rope mechanism kinematics.
pub use dragline_core as core;
pub use dragline_core::*;
