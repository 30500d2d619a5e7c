//! Why [`integrate`](super::integrate) failed.

use crate::lsq::LsqError;
use crate::sparse::PatternError;

/// Why [`integrate`] failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BaumgarteError {
    /// Baumgarte's form needs a square Jacobian.
    #[error("Baumgarte integration needs a square Jacobian, this one is {m} x {n}")]
    NotSquare {
        /// Rows.
        m: usize,
        /// Columns.
        n: usize,
    },
    /// The mechanism's Jacobian pattern does not fit its dimensions.
    #[error("unusable Jacobian pattern: {0}")]
    Pattern(#[from] PatternError),
    /// A slice had the wrong length.
    #[error("`{what}` has length {got}, the mechanism needs {expected}")]
    Dimension {
        /// Which one (`q0`, `qd0`).
        what: &'static str,
        /// The length required.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// The settings make no sense (non-positive dt, t_end before t0, ...).
    #[error("invalid options: {0}")]
    InvalidOptions(&'static str),
    /// The consistent start's position solve failed.
    #[error("consistent start: {0}")]
    Start(#[from] LsqError),
    /// J was singular (at a step or stage time).
    #[error("singular Jacobian at t = {t} (column {col}, pivot {pivot:e})")]
    Singular {
        /// The time.
        t: f64,
        /// Column where elimination failed.
        col: usize,
        /// The best pivot available.
        pivot: f64,
    },
    /// NaN or infinity in the state or the mechanism's values.
    #[error("non-finite values at t = {t}")]
    NonFinite {
        /// The time.
        t: f64,
    },
    /// The adaptive step control asked for a step below `h_min`.
    #[error("step size {h:e} below the minimum at t = {t}")]
    StepTooSmall {
        /// The time reached.
        t: f64,
        /// The step asked for.
        h: f64,
    },
    /// The step cap was reached.
    #[error("{steps} steps taken by t = {t}: step cap reached")]
    TooManySteps {
        /// The time reached.
        t: f64,
        /// Steps taken.
        steps: usize,
    },
}
