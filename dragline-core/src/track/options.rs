//! The tracker's options.

use crate::newton::NewtonOptions;
use crate::solver::BackendChoice;

/// Options of [`Tracker`](super::Tracker) and [`track`](super::track()), built from the
/// defaults with the `with_*` methods:
///
/// ```
/// use dragline_core::{NewtonOptions, TrackOptions};
///
/// let opts = TrackOptions::default()
///     .with_newton(NewtonOptions::default().with_tol_residual(1e-12))
///     .with_stop_on_bound(true);
/// assert!(opts.stop_on_bound && opts.newton.tol_residual == 1e-12);
/// ```
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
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

impl TrackOptions {
    /// These options with the corrector's options `newton`.
    pub fn with_newton(mut self, newton: NewtonOptions) -> Self {
        self.newton = newton;
        self
    }

    /// These options with the condition limit `cond_limit`.
    pub fn with_cond_limit(mut self, cond_limit: f64) -> Self {
        self.cond_limit = cond_limit;
        self
    }

    /// These options with the exact (SVD) condition number on or off.
    pub fn with_exact_cond(mut self, exact_cond: bool) -> Self {
        self.exact_cond = exact_cond;
        self
    }

    /// These options with the location tolerance `locate_tol` (seconds).
    pub fn with_locate_tol(mut self, locate_tol: f64) -> Self {
        self.locate_tol = locate_tol;
        self
    }

    /// These options with the `det J` sign monitor on or off.
    pub fn with_monitor_det(mut self, monitor_det: bool) -> Self {
        self.monitor_det = monitor_det;
        self
    }

    /// These options with the bound checks on or off.
    pub fn with_check_bounds(mut self, check_bounds: bool) -> Self {
        self.check_bounds = check_bounds;
        self
    }

    /// These options with the stop at the first bound violation on or off.
    pub fn with_stop_on_bound(mut self, stop_on_bound: bool) -> Self {
        self.stop_on_bound = stop_on_bound;
        self
    }

    /// These options with the linear solver of J.
    pub fn with_backend(mut self, backend: BackendChoice) -> Self {
        self.backend = backend;
        self
    }
}
