//! Why a dynamics run failed.

use crate::error::SolveError;
use crate::lsq::LsqError;

/// Why [`simulate`](super::simulate) or [`inverse_dynamics`](super::inverse_dynamics) failed:
/// each variant with a time names it, and names the cause.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DynamicsError {
    /// The augmented matrix [M -D^T; J 0] (forward) has no usable pivot for `unknown` (an
    /// acceleration `q5''` or a multiplier `mu(face)`): a massless coordinate the constraints
    /// do not hold, or dependent constraints.
    #[error("singular augmented matrix at t = {t:.4} s: no pivot for {unknown}")]
    Singular {
        /// Time of the evaluation.
        t: f64,
        /// The unknown without a pivot.
        unknown: String,
    },
    /// NaN or infinity in the state, the inputs or one of the model's values.
    #[error("non-finite {what} at t = {t:.4} s (entry {index}: {name})")]
    NonFinite {
        /// Time of the evaluation.
        t: f64,
        /// Which quantity: `"q"`, `"qd"`, `"input"`, `"residual"`, `"Jacobian"`, `"G_t"`,
        /// `"gamma"`, `"mass matrix"`, `"velocity terms"`, `"applied forces"`,
        /// `"rope gradient"`, `"multipliers"`, ...
        what: &'static str,
        /// Index of the first offending entry (row-major for matrices).
        index: usize,
        /// Its name: the coordinate, the constraint row, or `row/column`.
        name: String,
    },
    /// A kinematic solve failed (a non-square model for inverse dynamics, an unusable
    /// pattern).
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// The consistent start's position solve failed.
    #[error("consistent start: {0}")]
    Start(#[from] LsqError),
    /// A slice has the wrong length.
    #[error("{what} has {got} entries, the model needs {expected}")]
    Length {
        /// The argument.
        what: &'static str,
        /// The length the model needs.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// The model reports a sparse Jacobian pattern: the dynamics solvers take dense models.
    #[error("the dynamics solvers need a dense Jacobian (the model reports a sparse pattern)")]
    Pattern,
    /// The time grid is empty or its step is not positive and finite.
    #[error("invalid time grid: t0 = {t0}, t_end = {t_end}, dt = {dt}")]
    Grid {
        /// Start time.
        t0: f64,
        /// End time.
        t_end: f64,
        /// Step.
        dt: f64,
    },
    /// alpha or beta is not finite.
    #[error("the Baumgarte gains must be finite: alpha = {alpha}, beta = {beta}")]
    Gains {
        /// alpha.
        alpha: f64,
        /// beta.
        beta: f64,
    },
    /// The Dormand-Prince tolerances are negative, NaN or both zero.
    #[error("rtol and atol must be non-negative, not both zero: rtol = {rtol:e}, atol = {atol:e}")]
    Tolerances {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
    /// The Dormand-Prince step control needs `safety > 0` and `0 < fac_min <= 1 <= fac_max`.
    #[error("the step control needs safety > 0 and 0 < fac_min <= 1 <= fac_max")]
    StepControl,
    /// The adaptive step control asked for a step below `h_min`.
    #[error("step size {h:.3e} s below the minimum at t = {t:.4} s")]
    StepTooSmall {
        /// The time reached.
        t: f64,
        /// The step asked for.
        h: f64,
    },
    /// The step cap was reached.
    #[error("{steps} steps taken by t = {t:.4} s: step cap reached")]
    TooManySteps {
        /// The time reached.
        t: f64,
        /// Steps taken (accepted and rejected).
        steps: usize,
    },
}

impl DynamicsError {
    /// The time the error refers to, if any.
    pub fn time(&self) -> Option<f64> {
        match self {
            DynamicsError::Singular { t, .. }
            | DynamicsError::NonFinite { t, .. }
            | DynamicsError::StepTooSmall { t, .. }
            | DynamicsError::TooManySteps { t, .. } => Some(*t),
            DynamicsError::Solve(e) => e.time(),
            _ => None,
        }
    }
}
