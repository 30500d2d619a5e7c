//! Settings of [`simulate`](super::simulate) and [`inverse_dynamics`](super::inverse_dynamics).

use crate::baumgarte::Method;
use crate::lsq::LsqOptions;
use crate::newton::NewtonOptions;

/// Where a forward simulation starts (the slices are borrowed for the call).
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum SimStart<'a> {
    /// From these values made consistent: q by the minimum-norm least-squares Newton from
    /// `q0` (a consistent `q0` stays as it is), then `qd0` projected onto the velocity
    /// constraints (the smallest change that gives `J qd + G_t = 0`).
    Consistent {
        /// Starting coordinates (length n).
        q0: &'a [f64],
        /// Starting velocities (length n).
        qd0: &'a [f64],
    },
    /// From these values as given, even if they violate the constraints (Baumgarte's terms
    /// pull the motion back onto them).
    AsGiven {
        /// Starting coordinates (length n).
        q0: &'a [f64],
        /// Starting velocities (length n).
        qd0: &'a [f64],
    },
}

/// Settings of [`simulate`](super::simulate), built from the defaults with the `with_*`
/// methods:
///
/// ```
/// use dragline_core::baumgarte::{DopriOptions, Method};
/// use dragline_core::dynamics::SimulateOptions;
///
/// let opts = SimulateOptions::default()
///     .with_method(Method::DormandPrince(DopriOptions::default().with_tolerances(1e-10, 1e-10)));
/// assert_eq!((opts.alpha, opts.beta), (10.0, 25.0));
/// ```
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct SimulateOptions {
    /// Velocity feedback gain alpha of G'' + alpha G' + beta G = 0 (default 10).
    pub alpha: f64,
    /// Position feedback gain beta (default 25; with alpha, critically damped).
    pub beta: f64,
    /// The integrator (default Dormand-Prince with rtol = atol = 1e-10).
    pub method: Method,
    /// A pivot below `singular_tol * ||A||_inf` makes the augmented matrix singular
    /// (default 1e-12).
    pub singular_tol: f64,
    /// Options of the consistent start's position solve.
    pub start_lsq: LsqOptions,
    /// Time tolerance of the located reaction-bound crossings (default 1e-10 s).
    pub bound_tol: f64,
}

impl Default for SimulateOptions {
    fn default() -> Self {
        let dopri = crate::baumgarte::DopriOptions::default().with_tolerances(1e-10, 1e-10);
        SimulateOptions {
            alpha: 10.0,
            beta: 25.0,
            method: Method::DormandPrince(dopri),
            singular_tol: 1e-12,
            start_lsq: LsqOptions::default(),
            bound_tol: 1e-10,
        }
    }
}

impl SimulateOptions {
    /// These options with the gains alpha and beta.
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

    /// These options with the singular pivot threshold of the augmented matrix.
    pub fn with_singular_tol(mut self, singular_tol: f64) -> Self {
        self.singular_tol = singular_tol;
        self
    }

    /// These options with the consistent start's least-squares options.
    pub fn with_start_lsq(mut self, start_lsq: LsqOptions) -> Self {
        self.start_lsq = start_lsq;
        self
    }

    /// These options with the time tolerance of located reaction-bound crossings.
    pub fn with_bound_tol(mut self, bound_tol: f64) -> Self {
        self.bound_tol = bound_tol;
        self
    }
}

/// Settings of [`inverse_dynamics`](super::inverse_dynamics), built from the defaults with the
/// `with_*` methods.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct InverseOptions {
    /// A pivot below `singular_tol * ||D||_inf` sends a square point to least squares
    /// (default 1e-12).
    pub singular_tol: f64,
    /// Singular values at or below `rcond * sigma_max` are truncated in the least-squares
    /// points (default 1e-10).
    pub rcond: f64,
    /// Newton's options for the configurations solved while locating reaction-bound crossings.
    pub newton: NewtonOptions,
    /// Time tolerance of the located reaction-bound crossings (default 1e-10 s).
    pub bound_tol: f64,
}

impl Default for InverseOptions {
    fn default() -> Self {
        InverseOptions {
            singular_tol: 1e-12,
            rcond: 1e-10,
            newton: NewtonOptions::default(),
            bound_tol: 1e-10,
        }
    }
}

impl InverseOptions {
    /// These options with the singular pivot threshold of square points.
    pub fn with_singular_tol(mut self, singular_tol: f64) -> Self {
        self.singular_tol = singular_tol;
        self
    }

    /// These options with the truncation threshold of the least-squares points.
    pub fn with_rcond(mut self, rcond: f64) -> Self {
        self.rcond = rcond;
        self
    }

    /// These options with Newton's options for located crossings.
    pub fn with_newton(mut self, newton: NewtonOptions) -> Self {
        self.newton = newton;
        self
    }

    /// These options with the time tolerance of located reaction-bound crossings.
    pub fn with_bound_tol(mut self, bound_tol: f64) -> Self {
        self.bound_tol = bound_tol;
        self
    }
}
