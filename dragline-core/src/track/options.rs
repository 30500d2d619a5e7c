//! The tracker's options.

use crate::newton::NewtonOptions;
use crate::solver::BackendChoice;

/// Options of [`Tracker`](super::Tracker) and [`track`](super::track()).
#[derive(Clone, Debug, PartialEq)]
pub struct TrackOptions {
    /// The corrector's options (tolerances, wrapped angles, singular pivot threshold).
    pub newton: NewtonOptions,
    /// A solution whose condition estimate exceeds this counts as singular (default 1e12).
    pub cond_limit: f64,
    /// Store the exact 2-norm condition number (SVD, allocates) instead of the cheap
    /// 1-norm estimate (default false).
    pub exact_cond: bool,
    /// Tolerance on located singularity and bound-crossing times (default 1e-9 s).
    pub locate_tol: f64,
    /// Stop when `det J` changes sign between steps (default true).
    pub monitor_det: bool,
    /// Check bounds at every step (default true).
    pub check_bounds: bool,
    /// Stop at the step that first violates a bound (default false: report and go on).
    pub stop_on_bound: bool,
    /// The linear solver of J (default [`BackendChoice::Auto`]).
    pub backend: BackendChoice,
}

impl Default for TrackOptions {
    fn default() -> Self {
        TrackOptions {
            newton: NewtonOptions::default(),
            cond_limit: 1e12,
            exact_cond: false,
            locate_tol: 1e-9,
            monitor_det: true,
            check_bounds: true,
            stop_on_bound: false,
            backend: BackendChoice::Auto,
        }
    }
}
