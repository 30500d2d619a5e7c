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
//! - [`Method::Rk4`]: classic fixed-step Runge-Kutta 4, one step per grid interval `dt`.
//! - [`Method::DormandPrince`]: the embedded Dormand-Prince 5(4) pair (FSAL) with local
//!   extrapolation, error norm sqrt(mean((err_i / (atol + rtol max(|y_i|, |y_new_i|)))^2)),
//!   step factor `safety * err^(-1/5)` clamped to `[fac_min, fac_max]` (no growth right after
//!   a rejection). Steps are clipped so that every output time is hit exactly; the proposal is
//!   kept across a clipped step. A step below `h_min` is an error.
//!
//! Both report on the points of the [`TimeGrid`] (as tracking does: t_k = t0 + k dt, the last
//! within 1e-9 dt of t_end counting as t_end): the state, max|G| and the velocity-level drift
//! max|J qd + G_t|. By default every grid point is recorded; [`BaumgarteOptions::record`]
//! records every k-th point and the last, or the final state only ([`Record`]).
//!
//! Every buffer is allocated once per run, the records' storage too: [`integrate_into`] reuses
//! it from a previous run. The steps themselves do not allocate (with the small dense backend;
//! see [`crate::solver`]). Large patterned models evaluate J's pattern values
//! and factor them with faer's sparse LU ([`BaumgarteOptions::backend`]).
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
//! # Errors
//!
//! [`BaumgarteError`]: what the solvers share (a non-square model, a singular J, non-finite
//! values) is a [`crate::SolveError`] in [`BaumgarteError::Solve`], with the time and the
//! coordinate or constraint by name; the rest is the integration's own (the consistent
//! start's position solve, invalid settings, the adaptive step control giving up). A slice of
//! the wrong length is a [`crate::SolveError::Length`], as in tracking.

mod dopri;
mod error;
mod gains;
mod options;
mod rhs;
mod rk4;
mod run;
mod start;
mod system;

pub(crate) use dopri::dopri;
pub(crate) use rk4::rk4;
pub(crate) use system::{StepStop, System};

pub use error::BaumgarteError;
pub use gains::{check_gains, error_dynamics_rate, Warning, RK4_RHO_DT_LIMIT};
pub use options::{BaumgarteOptions, DopriOptions, Method, Record, Start};
pub use rhs::acceleration;
pub use run::{BaumgarteRun, Stats};

use crate::track::InputSource;
use crate::trajectory::TimeGrid;
use crate::Mechanism;
use rhs::{Recording, Rhs};

/// Integrates the Baumgarte-stabilized motion of `mech` over `grid` from `start` (see the
/// [module docs](self)), with the gains, integrator and solver settings of `opts`.
///
/// `inputs` gives the supplied inputs over time (as in [`crate::track()`]; [`crate::NoInputs`]
/// when there are none).
///
/// # Errors
///
/// - [`BaumgarteError::Grid`], [`BaumgarteError::Gains`], [`BaumgarteError::Tolerances`],
///   [`BaumgarteError::StepControl`], [`BaumgarteError::Record`]: invalid settings, before any
///   work;
/// - [`BaumgarteError::Solve`]: [`SolveError::NotSquare`](crate::SolveError::NotSquare) or
///   [`SolveError::Pattern`](crate::SolveError::Pattern) for a mechanism Baumgarte's form
///   cannot take; [`SolveError::Singular`](crate::SolveError::Singular) for a singular J at the
///   consistent start or at a step or stage time, and
///   [`SolveError::NonFinite`](crate::SolveError::NonFinite) for NaN or infinity in the state,
///   the inputs or the mechanism's values, each with its time;
/// - [`BaumgarteError::Start`]: no consistent start (Newton and the least-squares Newton
///   both failed);
/// - [`BaumgarteError::StepTooSmall`], [`BaumgarteError::TooManySteps`]: the adaptive step
///   control gave up;
/// - [`BaumgarteError::Solve`] with [`SolveError::Length`](crate::SolveError::Length): a slice
///   of `start` without one entry per coordinate.
pub fn integrate<M, I>(
    mech: &M,
    grid: &TimeGrid,
    start: Start<'_>,
    inputs: &mut I,
    opts: &BaumgarteOptions,
) -> Result<BaumgarteRun, BaumgarteError>
where
    M: Mechanism + ?Sized,
    I: InputSource + ?Sized,
{
    let mut run = BaumgarteRun::default();
    integrate_into(mech, grid, start, inputs, opts, &mut run)?;
    Ok(run)
}

/// As [`integrate`], into `run`, whose buffers are reused (its previous records are cleared
/// first): repeated runs allocate no storage once `run` has held as many records. On error
/// `run` holds the records made before it.
///
/// # Errors
///
/// Those of [`integrate`].
///
/// # Panics
///
/// If a slice of `start` does not have one entry per coordinate.
pub fn integrate_into<M, I>(
    mech: &M,
    grid: &TimeGrid,
    start: Start<'_>,
    inputs: &mut I,
    opts: &BaumgarteOptions,
    run: &mut BaumgarteRun,
) -> Result<(), BaumgarteError>
where
    M: Mechanism + ?Sized,
    I: InputSource + ?Sized,
{
    let n = rhs::square(mech)?;
    if grid.validate().is_err() {
        return Err(BaumgarteError::Grid { t0: grid.t0, t_end: grid.t_end, dt: grid.dt });
    }
    if !(opts.alpha.is_finite() && opts.beta.is_finite()) {
        return Err(BaumgarteError::Gains { alpha: opts.alpha, beta: opts.beta });
    }
    if let Method::DormandPrince(d) = &opts.method {
        if !(d.rtol >= 0.0 && d.atol >= 0.0 && d.rtol + d.atol > 0.0) {
            return Err(BaumgarteError::Tolerances { rtol: d.rtol, atol: d.atol });
        }
        if !(d.safety > 0.0 && d.fac_min > 0.0 && d.fac_min <= 1.0 && d.fac_max >= 1.0) {
            let (safety, fac_min, fac_max) = (d.safety, d.fac_min, d.fac_max);
            return Err(BaumgarteError::StepControl { safety, fac_min, fac_max });
        }
    }
    if let Record::Every(0) = opts.record {
        return Err(BaumgarteError::Record { every: 0 });
    }
    let points = grid.len();

    let mut rhs = Rhs::new(mech, inputs, opts)?;
    let mut y = vec![0.0; 2 * n];
    run.reset(n, opts.record.count(points));
    start::initial_state(&mut rhs, start, grid.t0, opts, &mut y)?;

    run.warnings = check_gains(opts.alpha, opts.beta, grid.dt, &opts.method);
    let record = opts.record;
    let mut sys = Recording { rhs: &mut rhs, run, record, points, next: 0 };
    let result = match &opts.method {
        Method::Rk4 => rk4(&mut sys, &mut y, grid),
        Method::DormandPrince(d) => sys.record(grid.t0, &y).and_then(|()| dopri(&mut sys, &mut y, grid, d)),
    };
    run.stats.evaluations = rhs.evaluations;
    result
}
