//! Settings of [`integrate`](super::integrate): gains, integrator, start.

use crate::lsq::LsqOptions;
use crate::solver::BackendChoice;

/// Settings of the adaptive Dormand-Prince 5(4) integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DopriOptions {
    /// Relative tolerance of the local error.
    pub rtol: f64,
    /// Absolute tolerance of the local error.
    pub atol: f64,
    /// First trial step (default: the output interval `dt`).
    pub h_init: Option<f64>,
    /// Smallest step allowed; a step control that asks for less is an error.
    pub h_min: f64,
    /// Largest step allowed.
    pub h_max: f64,
    /// Safety factor of the step-size control.
    pub safety: f64,
    /// Smallest step factor per step.
    pub fac_min: f64,
    /// Largest step factor per step.
    pub fac_max: f64,
    /// Cap on the number of steps (accepted and rejected).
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

/// The time integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// Fixed-step classic Runge-Kutta 4, step = the output interval.
    Rk4,
    /// Adaptive Dormand-Prince 5(4) with error control.
    DormandPrince(DopriOptions),
}

/// Where the integration starts.
#[derive(Clone, Debug, PartialEq)]
pub enum Start {
    /// Solve G(q, t0) = 0 from the mechanism's initial guess (Newton with a line search, and the
    /// least-squares Newton [`solve_lsq`] where that fails), then the velocity from J qd = -G_t.
    Consistent,
    /// As [`Start::Consistent`], from this guess instead of the mechanism's.
    ConsistentFrom {
        /// The guess for q (length n).
        guess: Vec<f64>,
    },
    /// Start from these values as given, even if they violate the constraints (the paper
    /// starts from its Table 2 angles with zero velocity).
    AsGiven {
        /// Starting coordinates (length n).
        q0: Vec<f64>,
        /// Starting velocities (length n).
        qd0: Vec<f64>,
    },
}

/// Settings of [`integrate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaumgarteOptions {
    /// Velocity feedback gain alpha of G'' + alpha G' + beta G = 0.
    pub alpha: f64,
    /// Position feedback gain beta.
    pub beta: f64,
    /// Start time.
    pub t0: f64,
    /// End time (the last grid point is the last t0 + k dt not beyond it).
    pub t_end: f64,
    /// Output interval (and RK4's step).
    pub dt: f64,
    /// The integrator.
    pub method: Method,
    /// Options of the position solve for [`Start::Consistent`].
    pub start_lsq: LsqOptions,
    /// A pivot below `singular_tol * ||J||_inf` makes J singular.
    pub singular_tol: f64,
    /// The linear solver of J (default [`BackendChoice::Auto`]).
    pub backend: BackendChoice,
}

impl Default for BaumgarteOptions {
    fn default() -> Self {
        BaumgarteOptions {
            alpha: 10.0,
            beta: 25.0,
            t0: 0.0,
            t_end: 1.0,
            dt: 1e-3,
            method: Method::Rk4,
            start_lsq: LsqOptions::default(),
            singular_tol: 1e-12,
            backend: BackendChoice::Auto,
        }
    }
}
