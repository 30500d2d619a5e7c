//! Why [`integrate`](super::integrate) failed.

use crate::error::SolveError;
use crate::lsq::LsqError;

/// Why [`integrate`](super::integrate) or [`acceleration`](super::acceleration) failed.
///
/// What the solvers share (a non-square model, an unusable Jacobian pattern, a singular J or
/// non-finite values at a step or stage time) is a [`SolveError`], with the time, the
/// condition number and the coordinate or constraint by name; the other variants are what only
/// the integration has.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BaumgarteError {
    /// A solve failed: [`SolveError::NotSquare`] (Baumgarte's form needs a square Jacobian),
    /// [`SolveError::Pattern`], [`SolveError::Singular`] (J singular at a step or stage time,
    /// or at the consistent start) or [`SolveError::NonFinite`] (NaN or infinity in the state,
    /// the inputs or the mechanism's values).
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// The consistent start's position solve failed (Newton, then the least-squares Newton).
    #[error("consistent start: {0}")]
    Start(#[from] LsqError),
    /// The time grid is empty or its step is not positive and finite.
    #[error("invalid time grid: t0 = {t0} s, t_end = {t_end} s, dt = {dt} s")]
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
    /// [`Record::Every`](super::Record::Every) needs a positive stride.
    #[error("record every k-th grid point needs k >= 1, not {every}")]
    Record {
        /// The stride given.
        every: usize,
    },
    /// The Dormand-Prince step control needs `safety > 0` and `0 < fac_min <= 1 <= fac_max`.
    #[error(
        "the step control needs safety > 0 and 0 < fac_min <= 1 <= fac_max: safety = {safety}, \
         fac_min = {fac_min}, fac_max = {fac_max}"
    )]
    StepControl {
        /// Safety factor.
        safety: f64,
        /// Smallest step factor.
        fac_min: f64,
        /// Largest step factor.
        fac_max: f64,
    },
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

impl BaumgarteError {
    /// The time the error refers to, if any (see [`SolveError::time`]).
    pub fn time(&self) -> Option<f64> {
        match self {
            BaumgarteError::Solve(e) => e.time(),
            BaumgarteError::StepTooSmall { t, .. } | BaumgarteError::TooManySteps { t, .. } => Some(*t),
            BaumgarteError::Start(_)
            | BaumgarteError::Grid { .. }
            | BaumgarteError::Gains { .. }
            | BaumgarteError::Tolerances { .. }
            | BaumgarteError::Record { .. }
            | BaumgarteError::StepControl { .. } => None,
        }
    }
}
