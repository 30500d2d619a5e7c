//! Baumgarte-stabilized integration of the constrained motion (the paper's section 4.1).
//!
//! # The equations
//!
//! Differentiating G(q(t), t) = 0 twice along a motion gives the velocity and acceleration
//! constraints (the paper's Eqs. (10), (11)):
//!
//! ```text
//! G'  = J qd + G_t                                    = 0
//! G'' = J qdd + (d(J qd)/dq) qd + 2 J_t qd + G_tt      = J qdd - gamma = 0
//! ```
//!
//! Integrating J qdd = gamma alone lets G and G' drift: nothing pulls them back. Baumgarte's
//! stabilization (Eq. (12)) replaces G'' = 0 by the damped error dynamics
//!
//! ```text
//! G'' + alpha G' + beta G = 0   <=>   J qdd = gamma - alpha (J qd + G_t) - beta G,
//! ```
//!
//! integrated as a first-order system in the state y = (q, qd). For a square, regular J this is
//! an ODE, and along its exact solution every constraint value obeys the linear equation above
//! exactly, whatever the mechanism's nonlinearity: a start that violates the constraints decays
//! onto them. With alpha^2 = 4 beta (the paper's rule, Eq. (13), critical damping) the decay is
//! G(t) = (G_0 + (G_0' + alpha G_0 / 2) t) exp(-alpha t / 2), the fastest without oscillation.
//!
//! # Integrators
//!
//! - [`Method::Rk4`]: classic fixed-step Runge-Kutta 4, one step per output interval `dt`.
//! - [`Method::DormandPrince`]: the embedded Dormand-Prince 5(4) pair (FSAL) with local
//!   extrapolation, error norm sqrt(mean((err_i / (atol + rtol max(|y_i|, |y_new_i|)))^2)),
//!   step factor `safety * err^(-1/5)` clamped to `[fac_min, fac_max]` (no growth right after
//!   a rejection). Steps are clipped so that every output time is hit exactly; the proposal is
//!   kept across a clipped step. A step below `h_min` is an error.
//!
//! Both report on the uniform grid t_k = t0 + k dt, k = 0 ..= floor((t_end - t0) / dt): the
//! state, max|G| and the velocity-level drift max|J qd + G_t|.
//!
//! # Warnings (returned, never printed)
//!
//! - negative alpha or beta (the error dynamics grow);
//! - alpha^2 != 4 beta (not critically damped, Eq. (13));
//! - for RK4, a step that is large for the error dynamics: with rho the largest |lambda| of
//!   lambda^2 + alpha lambda + beta = 0, a warning when rho dt > 0.25. For the critically
//!   damped choice rho = alpha / 2, so this is alpha dt > 0.5. RK4's stability interval on the
//!   negative real axis ends near rho dt = 2.785, so the rule keeps a tenfold margin, and at
//!   rho dt = 0.25 RK4 reproduces the per-step decay exp(-rho dt) to about 1e-5 relative.
//!   (The adaptive method chooses its own steps, so it gets no such warning.)
//!
//! Every buffer is allocated once per run; the steps themselves do not allocate (with the small
//! dense backend; see [`crate::solver`]). Large patterned models evaluate J's pattern values
//! and factor them with faer's sparse LU ([`BaumgarteOptions::backend`]).

use std::fmt;

use crate::linalg::{by_size, size};
use crate::lsq::{solve_lsq, LsqError, LsqOptions};
use crate::newton::{Newton, NewtonOptions};
use crate::solver::{BackendChoice, LinearSolver};
use crate::sparse::PatternError;
use crate::Mechanism;

/// Largest rho * dt (see the module docs) for which RK4 gets no step warning.
pub const RK4_RHO_DT_LIMIT: f64 = 0.25;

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

/// Something questionable about the settings (the run goes on).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Warning {
    /// alpha or beta is negative: constraint errors grow instead of decaying.
    NegativeGain {
        /// alpha.
        alpha: f64,
        /// beta.
        beta: f64,
    },
    /// alpha^2 != 4 beta: not the critically damped choice of the paper's Eq. (13).
    NotCriticallyDamped {
        /// alpha.
        alpha: f64,
        /// beta.
        beta: f64,
    },
    /// The RK4 step is large for the error dynamics: rho * dt exceeds the limit.
    StepTooLarge {
        /// rho * dt, rho the largest |root| of lambda^2 + alpha lambda + beta.
        rho_dt: f64,
        /// The limit ([`RK4_RHO_DT_LIMIT`]).
        limit: f64,
    },
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Warning::NegativeGain { alpha, beta } => write!(
                f,
                "negative Baumgarte gain (alpha = {alpha}, beta = {beta}): \
                 constraint errors grow instead of decaying"
            ),
            Warning::NotCriticallyDamped { alpha, beta } => write!(
                f,
                "alpha^2 = {} != 4 beta = {}: not critically damped (paper Eq. (13))",
                alpha * alpha,
                4.0 * beta
            ),
            Warning::StepTooLarge { rho_dt, limit } => write!(
                f,
                "RK4 step large for the Baumgarte dynamics: rho * dt = {rho_dt:.3} > {limit} \
                 (for critical damping: alpha * dt > {})",
                2.0 * limit
            ),
        }
    }
}

/// The largest |lambda| of lambda^2 + alpha lambda + beta = 0 (the error dynamics' fastest rate).
pub fn error_dynamics_rate(alpha: f64, beta: f64) -> f64 {
    let disc = alpha * alpha - 4.0 * beta;
    if disc >= 0.0 {
        let s = disc.sqrt();
        ((-alpha + s) / 2.0).abs().max(((-alpha - s) / 2.0).abs())
    } else {
        beta.sqrt()
    }
}

/// The warnings [`integrate`] would return for these gains, step and method.
pub fn check_gains(alpha: f64, beta: f64, dt: f64, method: &Method) -> Vec<Warning> {
    let mut w = Vec::new();
    if alpha < 0.0 || beta < 0.0 {
        w.push(Warning::NegativeGain { alpha, beta });
    }
    if (alpha * alpha - 4.0 * beta).abs() > 1e-9 * (alpha * alpha + 4.0 * beta.abs()) {
        w.push(Warning::NotCriticallyDamped { alpha, beta });
    }
    if matches!(method, Method::Rk4) {
        let rho_dt = error_dynamics_rate(alpha, beta) * dt;
        if rho_dt > RK4_RHO_DT_LIMIT {
            w.push(Warning::StepTooLarge { rho_dt, limit: RK4_RHO_DT_LIMIT });
        }
    }
    w
}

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

/// Integrator work counters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps (adaptive method only).
    pub rejected: usize,
    /// Evaluations of the right-hand side (each one LU solve).
    pub evaluations: usize,
}

/// The result of [`integrate`]: one record per grid point.
#[derive(Clone, Debug, PartialEq)]
pub struct BaumgarteRun {
    /// Number of coordinates.
    pub n: usize,
    /// Grid times t0 + k dt.
    pub t: Vec<f64>,
    /// Coordinates, n per grid point (use [`BaumgarteRun::q`]).
    pub q_flat: Vec<f64>,
    /// Velocities, n per grid point (use [`BaumgarteRun::qd`]).
    pub qd_flat: Vec<f64>,
    /// max|G_i| at each grid point.
    pub max_g: Vec<f64>,
    /// max|(J qd + G_t)_i| at each grid point: the velocity-level drift.
    pub max_gdot: Vec<f64>,
    /// Warnings about the settings.
    pub warnings: Vec<Warning>,
    /// Work done.
    pub stats: Stats,
}

impl BaumgarteRun {
    /// Number of grid points.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True if there are no grid points.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// q at grid point k.
    pub fn q(&self, k: usize) -> &[f64] {
        &self.q_flat[k * self.n..(k + 1) * self.n]
    }

    /// qd at grid point k.
    pub fn qd(&self, k: usize) -> &[f64] {
        &self.qd_flat[k * self.n..(k + 1) * self.n]
    }

    /// Wraps coordinate `i` of every grid point into `[lo, hi)` for each `(i, lo, hi)` of `wrap`
    /// (angles: e.g. [`crate::full_turn_wraps`]). The integration itself runs on the unwrapped
    /// state, where a crank's angle grows continuously; this only changes how q is reported,
    /// as tracking reports it.
    pub fn wrap_coordinates(&mut self, wrap: &[(usize, f64, f64)]) {
        if self.n == 0 || wrap.is_empty() {
            return;
        }
        for q in self.q_flat.chunks_exact_mut(self.n) {
            crate::newton::wrap_coordinates(q, wrap);
        }
    }

    /// The largest max|G| over the run (position drift).
    pub fn max_drift(&self) -> f64 {
        self.max_g.iter().copied().fold(0.0, f64::max)
    }

    /// The largest max|J qd + G_t| over the run (velocity drift).
    pub fn max_velocity_drift(&self) -> f64 {
        self.max_gdot.iter().copied().fold(0.0, f64::max)
    }
}

/// The stabilized right-hand side y' = f(t, y), y = (q, qd), with its buffers.
struct Rhs<'a, M: ?Sized, U> {
    mech: &'a M,
    inputs: U,
    n: usize,
    alpha: f64,
    beta: f64,
    singular_tol: f64,
    u: Vec<[f64; 3]>,
    g: Vec<f64>,
    /// J in the solver's layout (dense row-major, or the pattern's values).
    jac: Vec<f64>,
    gt: Vec<f64>,
    b: Vec<f64>,
    scratch: Vec<f64>,
    lu: LinearSolver,
    evaluations: usize,
}

impl<'a, M: Mechanism + ?Sized, U: FnMut(f64, &mut [[f64; 3]])> Rhs<'a, M, U> {
    /// Buffers for `mech` (square: checked by the caller) with the gains of `opts`.
    fn new(mech: &'a M, inputs: U, opts: &BaumgarteOptions) -> Result<Self, BaumgarteError> {
        let dims = mech.dims();
        let n = dims.n;
        let lu = LinearSolver::for_mechanism(mech, opts.backend)?;
        Ok(Rhs {
            mech,
            inputs,
            n,
            alpha: opts.alpha,
            beta: opts.beta,
            singular_tol: opts.singular_tol,
            u: vec![[0.0; 3]; dims.supplied],
            g: vec![0.0; n],
            jac: vec![0.0; lu.values_len()],
            gt: vec![0.0; n],
            b: vec![0.0; n],
            scratch: vec![0.0; n],
            lu,
            evaluations: 0,
        })
    }

    /// `out = J x` for J in the solver's layout.
    fn jacobian_times(&self, x: &[f64], out: &mut [f64]) {
        let n = self.n;
        match self.lu.pattern() {
            None => {
                for (i, o) in out.iter_mut().enumerate() {
                    *o = (0..n).map(|j| self.jac[i * n + j] * x[j]).sum();
                }
            }
            Some(p) => {
                out.fill(0.0);
                for (&(i, j), v) in p.iter().zip(&self.jac) {
                    out[i as usize] += v * x[j as usize];
                }
            }
        }
    }

    /// ydot = (qd, qdd) with J qdd = gamma - alpha (J qd + G_t) - beta G.
    fn eval(&mut self, t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), BaumgarteError> {
        let n = self.n;
        let (q, qd) = y.split_at(n);
        (self.inputs)(t, &mut self.u);
        // J comes in the solver's layout: dense, or a patterned model's nonzeros
        let (g, jac, gt, b) = (&mut self.g, &mut self.jac, &mut self.gt, &mut self.b);
        self.mech.acceleration_terms(q, qd, t, &self.u, g, jac, gt, b);
        let (alpha, beta) = (self.alpha, self.beta);
        let finite = if self.lu.pattern().is_none() {
            by_size!(n, stabilize(n, alpha, beta, &self.jac, qd, &self.gt, &self.g, &mut self.b))
        } else {
            let mut jqd = std::mem::take(&mut self.scratch);
            self.jacobian_times(qd, &mut jqd);
            for (((b, jqd), gt), g) in self.b.iter_mut().zip(&jqd).zip(&self.gt).zip(&self.g) {
                *b -= alpha * (jqd + gt) + beta * g;
            }
            self.scratch = jqd;
            self.b.iter().all(|x| x.is_finite())
        };
        self.evaluations += 1;
        if !finite {
            return Err(BaumgarteError::NonFinite { t });
        }
        self.lu
            .factor_solve_in_place(&self.jac, self.singular_tol, &mut self.b, &mut self.scratch)
            .map_err(|e| BaumgarteError::Singular { t, col: e.col, pivot: e.pivot })?;
        by_size!(n, copy_halves(n, ydot, qd, &self.b));
        Ok(())
    }

    /// Appends the grid record for state y at time t.
    fn record(&mut self, t: f64, y: &[f64], run: &mut BaumgarteRun) -> Result<(), BaumgarteError> {
        let q = &y[..self.n];
        (self.inputs)(t, &mut self.u);
        self.mech.residual_jacobian_values(q, t, &self.u, &mut self.g, &mut self.jac);
        self.mech.g_t(q, t, &self.u, &mut self.gt);
        self.record_evaluated(t, y, run)
    }

    /// Appends the grid record for state y at time t from G, J and G_t already evaluated there
    /// (by [`Rhs::eval`] at the same t and y: an RK4 step's first stage).
    fn record_evaluated(&mut self, t: f64, y: &[f64], run: &mut BaumgarteRun) -> Result<(), BaumgarteError> {
        let n = self.n;
        let (q, qd) = y.split_at(n);
        if y.iter().any(|x| !x.is_finite()) {
            return Err(BaumgarteError::NonFinite { t });
        }
        let max_g = self.g.iter().fold(0.0, |a: f64, x| a.max(x.abs()));
        let max_gdot = if self.lu.pattern().is_none() {
            by_size!(n, max_velocity_error(n, &self.jac, qd, &self.gt))
        } else {
            let mut jqd = std::mem::take(&mut self.scratch);
            self.jacobian_times(qd, &mut jqd);
            let m = jqd.iter().zip(&self.gt).fold(0.0, |a: f64, (x, g)| a.max((x + g).abs()));
            self.scratch = jqd;
            m
        };
        run.t.push(t);
        run.q_flat.extend_from_slice(q);
        run.qd_flat.extend_from_slice(qd);
        run.max_g.push(max_g);
        run.max_gdot.push(max_gdot);
        Ok(())
    }
}

// Rhs's dense vector work at a compile-time size for n <= 6 (see `linalg::by_size`).

/// `b -= alpha (J qd + G_t) + beta G` for a dense row-major J; returns whether every `b_i` is
/// finite (a NaN or infinity in G, J, G_t or gamma shows there).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn stabilize<const N: usize>(
    n: usize,
    alpha: f64,
    beta: f64,
    jac: &[f64],
    qd: &[f64],
    gt: &[f64],
    g: &[f64],
    b: &mut [f64],
) -> bool {
    let n = size::<N>(n);
    let (jac, qd, gt, g, b) = (&jac[..n * n], &qd[..n], &gt[..n], &g[..n], &mut b[..n]);
    let mut finite = true;
    for i in 0..n {
        let jqd: f64 = (0..n).map(|j| jac[i * n + j] * qd[j]).sum();
        b[i] -= alpha * (jqd + gt[i]) + beta * g[i];
        finite &= b[i].is_finite();
    }
    finite
}

/// `max |J qd + G_t|` for a dense row-major J.
#[inline(always)]
fn max_velocity_error<const N: usize>(n: usize, jac: &[f64], qd: &[f64], gt: &[f64]) -> f64 {
    let n = size::<N>(n);
    let (jac, qd, gt) = (&jac[..n * n], &qd[..n], &gt[..n]);
    let mut m = 0.0f64;
    for i in 0..n {
        let jqd: f64 = (0..n).map(|j| jac[i * n + j] * qd[j]).sum();
        m = m.max((jqd + gt[i]).abs());
    }
    m
}

/// `ydot = (qd, qdd)`.
#[inline(always)]
fn copy_halves<const N: usize>(n: usize, ydot: &mut [f64], qd: &[f64], qdd: &[f64]) {
    let n = size::<N>(n);
    let (a, b) = ydot[..2 * n].split_at_mut(n);
    a.copy_from_slice(&qd[..n]);
    b.copy_from_slice(&qdd[..n]);
}

/// `out = y + a k` over the state (length 2 n).
#[inline(always)]
fn stage_point<const N: usize>(n: usize, out: &mut [f64], y: &[f64], a: f64, k: &[f64]) {
    let len = 2 * size::<N>(n);
    for ((o, y), k) in out[..len].iter_mut().zip(&y[..len]).zip(&k[..len]) {
        *o = y + a * k;
    }
}

/// RK4's update `y += h / 6 (k1 + 2 (k2 + k3) + k4)` over the state (length 2 n).
#[inline(always)]
fn rk4_update<const N: usize>(n: usize, y: &mut [f64], h: f64, k: [&[f64]; 4]) {
    let len = 2 * size::<N>(n);
    let [k1, k2, k3, k4] = k.map(|k| &k[..len]);
    for (i, y) in y[..len].iter_mut().enumerate() {
        *y += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
    }
}

/// The stabilized acceleration at one state: `qdd` from
/// `J qdd = gamma - alpha (J qd + G_t) - beta G`, the gains and singular threshold from `opts`.
/// Allocates its buffers: for tables and checks, not for stepping (that is [`integrate`]).
pub fn acceleration<M: Mechanism + ?Sized>(
    mech: &M,
    q: &[f64],
    qd: &[f64],
    t: f64,
    u: &[[f64; 3]],
    opts: &BaumgarteOptions,
    qdd: &mut [f64],
) -> Result<(), BaumgarteError> {
    let n = mech.dims().n;
    let mut rhs = Rhs::new(mech, |_: f64, slot: &mut [[f64; 3]]| slot.copy_from_slice(u), opts)?;
    let (mut y, mut ydot) = (q.to_vec(), vec![0.0; 2 * n]);
    y.extend_from_slice(qd);
    rhs.eval(t, &y, &mut ydot)?;
    qdd.copy_from_slice(&ydot[n..]);
    Ok(())
}

/// Integrates the Baumgarte-stabilized motion of `mech` (see the [module docs](self)).
///
/// `inputs(t, u)` fills the supplied inputs at time t (`u` has `dims().supplied` entries, each
/// `[value, first derivative, second derivative]`); pass `|_, _| {}` when there are none.
pub fn integrate<M, U>(
    mech: &M,
    inputs: U,
    start: &Start,
    opts: &BaumgarteOptions,
) -> Result<BaumgarteRun, BaumgarteError>
where
    M: Mechanism + ?Sized,
    U: FnMut(f64, &mut [[f64; 3]]),
{
    let dims = mech.dims();
    let n = dims.n;
    if dims.m != n {
        return Err(BaumgarteError::NotSquare { m: dims.m, n });
    }
    if !(opts.dt > 0.0 && opts.dt.is_finite()) {
        return Err(BaumgarteError::InvalidOptions("dt must be positive and finite"));
    }
    if !(opts.t0.is_finite() && opts.t_end.is_finite() && opts.t_end >= opts.t0) {
        return Err(BaumgarteError::InvalidOptions("t0 and t_end must be finite with t_end >= t0"));
    }
    if !(opts.alpha.is_finite() && opts.beta.is_finite()) {
        return Err(BaumgarteError::InvalidOptions("alpha and beta must be finite"));
    }
    if let Method::DormandPrince(d) = &opts.method {
        if !(d.rtol >= 0.0 && d.atol >= 0.0 && d.rtol + d.atol > 0.0) {
            return Err(BaumgarteError::InvalidOptions("rtol and atol must be non-negative, not both zero"));
        }
        if !(d.safety > 0.0 && d.fac_min > 0.0 && d.fac_min <= 1.0 && d.fac_max >= 1.0) {
            return Err(BaumgarteError::InvalidOptions("need safety > 0 and 0 < fac_min <= 1 <= fac_max"));
        }
    }
    let steps = ((opts.t_end - opts.t0) / opts.dt * (1.0 + 1e-12)).floor() as usize;

    let mut rhs = Rhs::new(mech, inputs, opts)?;

    // the initial state
    let mut y = vec![0.0; 2 * n];
    match start {
        Start::AsGiven { q0, qd0 } => {
            if q0.len() != n {
                return Err(BaumgarteError::Dimension { what: "q0", expected: n, got: q0.len() });
            }
            if qd0.len() != n {
                return Err(BaumgarteError::Dimension { what: "qd0", expected: n, got: qd0.len() });
            }
            y[..n].copy_from_slice(q0);
            y[n..].copy_from_slice(qd0);
        }
        Start::Consistent | Start::ConsistentFrom { .. } => {
            let t0 = opts.t0;
            let (q, qd) = y.split_at_mut(n);
            match start {
                Start::ConsistentFrom { guess } if guess.len() == n => q.copy_from_slice(guess),
                Start::ConsistentFrom { guess } => {
                    return Err(BaumgarteError::Dimension { what: "guess", expected: n, got: guess.len() })
                }
                _ => mech.initial_guess(q),
            }
            (rhs.inputs)(t0, &mut rhs.u);
            // Newton reaches further from a poor guess; the least-squares Newton handles what it
            // cannot (rank-deficient sets)
            let guess = q.to_vec();
            let newton_ok = Newton::with_backend(mech, opts.backend)
                .and_then(|mut nw| nw.solve(mech, q, t0, &rhs.u, &NewtonOptions::default()))
                .is_ok();
            if !newton_ok {
                q.copy_from_slice(&guess);
                solve_lsq(mech, q, t0, &rhs.u, &opts.start_lsq)?;
            }
            mech.jacobian_values(q, t0, &rhs.u, &mut rhs.jac);
            mech.g_t(q, t0, &rhs.u, &mut rhs.gt);
            rhs.lu.factor(&rhs.jac, opts.singular_tol).map_err(|e| BaumgarteError::Singular {
                t: t0,
                col: e.col,
                pivot: e.pivot,
            })?;
            for (v, g) in qd.iter_mut().zip(&rhs.gt) {
                *v = -g;
            }
            rhs.lu.solve_in_place(qd, &mut rhs.scratch);
        }
    }

    let mut run = BaumgarteRun {
        n,
        t: Vec::with_capacity(steps + 1),
        q_flat: Vec::with_capacity((steps + 1) * n),
        qd_flat: Vec::with_capacity((steps + 1) * n),
        max_g: Vec::with_capacity(steps + 1),
        max_gdot: Vec::with_capacity(steps + 1),
        warnings: check_gains(opts.alpha, opts.beta, opts.dt, &opts.method),
        stats: Stats::default(),
    };
    match opts.method {
        Method::Rk4 => rk4(&mut rhs, &mut y, opts, steps, &mut run)?,
        Method::DormandPrince(d) => {
            rhs.record(opts.t0, &y, &mut run)?;
            dopri(&mut rhs, &mut y, opts, &d, steps, &mut run)?
        }
    }
    run.stats.evaluations = rhs.evaluations;
    Ok(run)
}

/// Classic RK4, one step per grid interval.
fn rk4<M: Mechanism + ?Sized, U: FnMut(f64, &mut [[f64; 3]])>(
    rhs: &mut Rhs<'_, M, U>,
    y: &mut [f64],
    opts: &BaumgarteOptions,
    steps: usize,
    run: &mut BaumgarteRun,
) -> Result<(), BaumgarteError> {
    let len = y.len();
    let n = rhs.n;
    let mut k1 = vec![0.0; len];
    let mut k2 = vec![0.0; len];
    let mut k3 = vec![0.0; len];
    let mut k4 = vec![0.0; len];
    let mut tmp = vec![0.0; len];
    let grid = |k: usize| opts.t0 + k as f64 * opts.dt;
    // Each grid point is recorded from the first stage of the step leaving it, which evaluates
    // G, J and G_t at exactly that state: one evaluation per step saved. The last point has no
    // step leaving it and is evaluated for its record alone.
    for k in 1..=steps {
        let (t, t1) = (grid(k - 1), grid(k));
        let h = t1 - t;
        rhs.eval(t, y, &mut k1)?;
        rhs.record_evaluated(t, y, run)?;
        by_size!(n, stage_point(n, &mut tmp, y, 0.5 * h, &k1));
        rhs.eval(t + 0.5 * h, &tmp, &mut k2)?;
        by_size!(n, stage_point(n, &mut tmp, y, 0.5 * h, &k2));
        rhs.eval(t + 0.5 * h, &tmp, &mut k3)?;
        by_size!(n, stage_point(n, &mut tmp, y, h, &k3));
        rhs.eval(t1, &tmp, &mut k4)?;
        by_size!(n, rk4_update(n, y, h, [&k1, &k2, &k3, &k4]));
        run.stats.steps += 1;
    }
    rhs.record(grid(steps), y, run)
}

// Dormand-Prince 5(4) tableau.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
// fifth-order weights (= the last stage's row: FSAL)
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// fifth minus fourth order weights: the error estimate
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

/// Adaptive Dormand-Prince 5(4), steps clipped to hit every grid point.
fn dopri<M: Mechanism + ?Sized, U: FnMut(f64, &mut [[f64; 3]])>(
    rhs: &mut Rhs<'_, M, U>,
    y: &mut [f64],
    opts: &BaumgarteOptions,
    d: &DopriOptions,
    steps: usize,
    run: &mut BaumgarteRun,
) -> Result<(), BaumgarteError> {
    let len = y.len();
    let mut ks = [(); 7].map(|_| vec![0.0; len]);
    let [k1, k2, k3, k4, k5, k6, k7] = &mut ks;
    let mut tmp = vec![0.0; len];
    let mut y_new = vec![0.0; len];
    let grid = |k: usize| opts.t0 + k as f64 * opts.dt;
    let mut t = opts.t0;
    let mut h_prop = d.h_init.unwrap_or(opts.dt).min(d.h_max);
    let mut tries = 0usize;
    let mut just_rejected = false;
    rhs.eval(t, y, k1)?;
    for kk in 1..=steps {
        let t_next = grid(kk);
        loop {
            if tries >= d.max_steps {
                return Err(BaumgarteError::TooManySteps { t, steps: tries });
            }
            let remaining = t_next - t;
            let clipped = h_prop >= remaining - 1e-10 * opts.dt;
            let h = if clipped { remaining } else { h_prop };
            tries += 1;
            combo(&mut tmp, y, h, &[(A21, k1)]);
            rhs.eval(t + C2 * h, &tmp, k2)?;
            combo(&mut tmp, y, h, &[(A31, k1), (A32, k2)]);
            rhs.eval(t + C3 * h, &tmp, k3)?;
            combo(&mut tmp, y, h, &[(A41, k1), (A42, k2), (A43, k3)]);
            rhs.eval(t + C4 * h, &tmp, k4)?;
            combo(&mut tmp, y, h, &[(A51, k1), (A52, k2), (A53, k3), (A54, k4)]);
            rhs.eval(t + C5 * h, &tmp, k5)?;
            combo(&mut tmp, y, h, &[(A61, k1), (A62, k2), (A63, k3), (A64, k4), (A65, k5)]);
            rhs.eval(t + h, &tmp, k6)?;
            combo(&mut y_new, y, h, &[(B1, k1), (B3, k3), (B4, k4), (B5, k5), (B6, k6)]);
            rhs.eval(t + h, &y_new, k7)?;
            let mut err = 0.0;
            for i in 0..len {
                let e = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
                let sc = d.atol + d.rtol * y[i].abs().max(y_new[i].abs());
                err += (e / sc) * (e / sc);
            }
            let err = (err / len.max(1) as f64).sqrt();
            if !err.is_finite() {
                return Err(BaumgarteError::NonFinite { t: t + h });
            }
            if err <= 1.0 {
                let fac_max = if just_rejected { 1.0 } else { d.fac_max };
                let fac =
                    if err == 0.0 { fac_max } else { (d.safety * err.powf(-0.2)).clamp(d.fac_min, fac_max) };
                let h_next = h * fac;
                h_prop = if clipped && h < h_prop {
                    // a step shortened to reach the grid says little about the step size,
                    // unless its error shows the proposal itself is too long
                    let admissible = if err == 0.0 { f64::INFINITY } else { h * d.safety * err.powf(-0.2) };
                    h_prop.max(h_next).min(admissible)
                } else {
                    h_next
                }
                .min(d.h_max);
                t = if clipped { t_next } else { t + h };
                y.copy_from_slice(&y_new);
                k1.copy_from_slice(k7);
                run.stats.steps += 1;
                just_rejected = false;
                if clipped {
                    break;
                }
            } else {
                let fac = (d.safety * err.powf(-0.2)).clamp(d.fac_min, 1.0);
                h_prop = h * fac;
                run.stats.rejected += 1;
                just_rejected = true;
                if h_prop < d.h_min {
                    return Err(BaumgarteError::StepTooSmall { t, h: h_prop });
                }
            }
        }
        rhs.record(t, y, run)?;
    }
    Ok(())
}

/// out = y + h * sum_j a_j k_j.
fn combo(out: &mut [f64], y: &[f64], h: f64, terms: &[(f64, &Vec<f64>)]) {
    for (i, o) in out.iter_mut().enumerate() {
        let s: f64 = terms.iter().map(|(a, k)| a * k[i]).sum();
        *o = y[i] + h * s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dormand_prince_tableau_is_consistent() {
        let rows: [(f64, &[f64]); 5] = [
            (C2, &[A21]),
            (C3, &[A31, A32]),
            (C4, &[A41, A42, A43]),
            (C5, &[A51, A52, A53, A54]),
            (1.0, &[A61, A62, A63, A64, A65]),
        ];
        for (c, a) in rows {
            assert!((a.iter().sum::<f64>() - c).abs() < 1e-14, "row of c = {c}");
        }
        assert!((B1 + B3 + B4 + B5 + B6 - 1.0).abs() < 1e-14);
        assert!((E1 + E3 + E4 + E5 + E6 + E7).abs() < 1e-15);
        // fifth order: sum b_i c_i^4 = 1/5
        let c = [0.0, C2, C3, C4, C5, 1.0];
        let b = [B1, 0.0, B3, B4, B5, B6];
        let s: f64 = b.iter().zip(c).map(|(b, c)| b * c.powi(4)).sum();
        assert!((s - 0.2).abs() < 1e-14);
    }

    #[test]
    fn critical_gains_give_the_double_root() {
        assert_eq!(error_dynamics_rate(6.0, 9.0), 3.0);
        assert_eq!(error_dynamics_rate(0.0, 4.0), 2.0);
        assert!(check_gains(6.0, 9.0, 1e-3, &Method::Rk4).is_empty());
    }
}
