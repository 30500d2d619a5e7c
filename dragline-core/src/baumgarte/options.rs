//! Settings of [`integrate`](super::integrate): gains, integrator, linear solver, and where the
//! integration starts. The time grid is an argument of its own ([`crate::TimeGrid`]), as in
//! tracking.

use crate::lsq::LsqOptions;
use crate::newton::NewtonOptions;
use crate::solver::BackendChoice;

/// Settings of the adaptive Dormand-Prince 5(4) integrator ([`Method::DormandPrince`]).
///
/// Built from the defaults with the `with_*` methods:
///
/// ```
/// use dragline_core::baumgarte::{DopriOptions, Method};
///
/// let method = Method::DormandPrince(DopriOptions::default().with_tolerances(1e-10, 1e-12));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct DopriOptions {
    /// Relative tolerance of the local error (default 1e-8).
    pub rtol: f64,
    /// Absolute tolerance of the local error (default 1e-10).
    pub atol: f64,
    /// First trial step (default `None`: the grid's step `dt`).
    pub h_init: Option<f64>,
    /// Smallest step allowed; a step control that asks for less is an error (default 1e-12).
    pub h_min: f64,
    /// Largest step allowed (default infinite).
    pub h_max: f64,
    /// Safety factor of the step-size control (default 0.9).
    pub safety: f64,
    /// Smallest step factor per step (default 0.2).
    pub fac_min: f64,
    /// Largest step factor per step (default 5).
    pub fac_max: f64,
    /// Cap on the number of steps, accepted and rejected (default 10^7).
    pub max_steps: usize,
}

impl Default for DopriOptions {
    fn default() -> Self {
        DopriOptions {
            rtol: 1e-8,
            atol: 1e-10,
            h_init: None,
            h_min: 1e-12,
            h_max: f64::INFINITY,
            safety: 0.9,
            fac_min: 0.2,
            fac_max: 5.0,
            max_steps: 10_000_000,
        }
    }
}

impl DopriOptions {
    /// These options with the relative and absolute tolerances of the local error.
    pub fn with_tolerances(mut self, rtol: f64, atol: f64) -> Self {
        self.rtol = rtol;
        self.atol = atol;
        self
    }

    /// These options with the first trial step `h_init` (instead of the grid's step).
    pub fn with_h_init(mut self, h_init: f64) -> Self {
        self.h_init = Some(h_init);
        self
    }

    /// These options with the smallest and largest step allowed.
    pub fn with_step_limits(mut self, h_min: f64, h_max: f64) -> Self {
        self.h_min = h_min;
        self.h_max = h_max;
        self
    }

    /// These options with the step-size control's safety factor and the smallest and largest
    /// step factor per step.
    pub fn with_step_control(mut self, safety: f64, fac_min: f64, fac_max: f64) -> Self {
        self.safety = safety;
        self.fac_min = fac_min;
        self.fac_max = fac_max;
        self
    }

    /// These options with a cap on the number of steps (accepted and rejected).
    pub fn with_max_steps(mut self, max_steps: usize) -> Self {
        self.max_steps = max_steps;
        self
    }
}

/// The time integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Method {
    /// Fixed-step classic Runge-Kutta 4, step = the grid's step.
    Rk4,
    /// Adaptive Dormand-Prince 5(4) with error control, reporting on the grid.
    DormandPrince(DopriOptions),
}

/// Where the integration starts (the slices are borrowed for the call).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start<'a> {
    /// Solve G(q, t0) = 0 from the mechanism's initial guess (Newton with
    /// [`BaumgarteOptions::newton`], and the least-squares Newton [`crate::solve_lsq`] with
    /// [`BaumgarteOptions::start_lsq`] where that fails), then the velocity from J qd = -G_t.
    Consistent,
    /// As [`Start::Consistent`], from this guess instead of the mechanism's.
    ConsistentFrom {
        /// The guess for q (length n).
        guess: &'a [f64],
    },
    /// Start from these values as given, even if they violate the constraints (the paper
    /// starts from its Table 2 angles with zero velocity).
    AsGiven {
        /// Starting coordinates (length n).
        q0: &'a [f64],
        /// Starting velocities (length n).
        qd0: &'a [f64],
    },
}

/// Settings of [`integrate`](super::integrate) and [`acceleration`](super::acceleration).
///
/// Built from the defaults with the `with_*` methods:
///
/// ```
/// use dragline_core::baumgarte::Method;
/// use dragline_core::BaumgarteOptions;
///
/// let opts = BaumgarteOptions::default().with_gains(1.0, 0.25).with_method(Method::Rk4);
/// assert_eq!((opts.alpha, opts.beta), (1.0, 0.25));
/// ```
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct BaumgarteOptions {
    /// Velocity feedback gain alpha of G'' + alpha G' + beta G = 0 (default 10).
    pub alpha: f64,
    /// Position feedback gain beta (default 25).
    pub beta: f64,
    /// The integrator (default [`Method::Rk4`]).
    pub method: Method,
    /// Newton's options for the position solve of [`Start::Consistent`] and
    /// [`Start::ConsistentFrom`] (tolerances, iterations, wrapped angles, its singular pivot
    /// threshold; default [`NewtonOptions::default`]).
    pub newton: NewtonOptions,
    /// Options of the least-squares position solve that a consistent start falls back to
    /// where Newton fails.
    pub start_lsq: LsqOptions,
    /// While integrating (and for the consistent start's velocity), a pivot below
    /// `singular_tol * ||J||_inf` makes J singular (default 1e-12).
    pub singular_tol: f64,
    /// The linear solver of J (default [`BackendChoice::Auto`]).
    pub backend: BackendChoice,
    /// Which grid points the run records (default [`Record::Every`]`(1)`: all of them).
    pub record: Record,
}

/// Which grid points [`integrate`](super::integrate) records into the
/// [`BaumgarteRun`](super::BaumgarteRun) ([`BaumgarteOptions::record`]). The integration itself
/// is the same whatever is recorded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Record {
    /// Grid points 0, k, 2k, ... and the last one (k >= 1; `Every(1)` records every point).
    Every(usize),
    /// The last grid point only: the final state.
    Last,
}

impl Default for Record {
    fn default() -> Self {
        Record::Every(1)
    }
}

impl Record {
    /// Whether grid point `k` of `points` is recorded.
    #[inline]
    pub(super) fn wants(self, k: usize, points: usize) -> bool {
        match self {
            // (the default: no division per point)
            Record::Every(1) => true,
            Record::Every(every) => k % every == 0 || k + 1 == points,
            Record::Last => k + 1 == points,
        }
    }

    /// How many of `points` grid points are recorded.
    pub(super) fn count(self, points: usize) -> usize {
        match self {
            Record::Every(every) if points > 0 => {
                (points - 1) / every + 1 + usize::from((points - 1) % every != 0)
            }
            Record::Every(_) => 0,
            Record::Last => points.min(1),
        }
    }
}

impl Default for BaumgarteOptions {
    fn default() -> Self {
        BaumgarteOptions {
            alpha: 10.0,
            beta: 25.0,
            method: Method::Rk4,
            newton: NewtonOptions::default(),
            start_lsq: LsqOptions::default(),
            singular_tol: 1e-12,
            backend: BackendChoice::Auto,
            record: Record::default(),
        }
    }
}

impl BaumgarteOptions {
    /// These options with the gains alpha and beta of G'' + alpha G' + beta G = 0.
    pub fn with_gains(mut self, alpha: f64, beta: f64) -> Self {
        self.alpha = alpha;
        self.beta = beta;
        self
    }

    /// These options with the integrator `method`.
    pub fn with_method(mut self, method: Method) -> Self {
        self.method = method;
        self
    }

    /// These options with Newton's options for the consistent start's position solve.
    pub fn with_newton(mut self, newton: NewtonOptions) -> Self {
        self.newton = newton;
        self
    }

    /// These options with the options of the consistent start's least-squares fallback.
    pub fn with_start_lsq(mut self, start_lsq: LsqOptions) -> Self {
        self.start_lsq = start_lsq;
        self
    }

    /// These options with the singular pivot threshold of J while integrating.
    pub fn with_singular_tol(mut self, singular_tol: f64) -> Self {
        self.singular_tol = singular_tol;
        self
    }

    /// These options with the linear solver of J.
    pub fn with_backend(mut self, backend: BackendChoice) -> Self {
        self.backend = backend;
        self
    }

    /// These options with the grid points to record.
    pub fn with_record(mut self, record: Record) -> Self {
        self.record = record;
        self
    }
}
