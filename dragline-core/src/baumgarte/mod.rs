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

mod dopri;
mod error;
mod gains;
mod options;
mod rhs;
mod rk4;
mod run;

pub use error::BaumgarteError;
pub use gains::{check_gains, error_dynamics_rate, Warning, RK4_RHO_DT_LIMIT};
pub use options::{BaumgarteOptions, DopriOptions, Method, Start};
pub use rhs::acceleration;
pub use run::{BaumgarteRun, Stats};

use crate::lsq::solve_lsq;
use crate::newton::{Newton, NewtonOptions};
use crate::Mechanism;
use rhs::Rhs;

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
    let n = rhs::square(mech)?;
    if !(opts.dt > 0.0 && opts.dt.is_finite() && opts.t0.is_finite() && opts.t_end.is_finite())
        || opts.t_end < opts.t0
    {
        return Err(BaumgarteError::Grid { t0: opts.t0, t_end: opts.t_end, dt: opts.dt });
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
    let steps = ((opts.t_end - opts.t0) / opts.dt * (1.0 + 1e-12)).floor() as usize;

    let mut rhs = Rhs::new(mech, inputs, opts)?;

    // the initial state
    let mut y = vec![0.0; 2 * n];
    match start {
        Start::AsGiven { q0, qd0 } => {
            assert_eq!(q0.len(), n, "baumgarte::integrate: q0 has the wrong length");
            assert_eq!(qd0.len(), n, "baumgarte::integrate: qd0 has the wrong length");
            y[..n].copy_from_slice(q0);
            y[n..].copy_from_slice(qd0);
        }
        Start::Consistent | Start::ConsistentFrom { .. } => {
            let t0 = opts.t0;
            let (q, qd) = y.split_at_mut(n);
            match start {
                Start::ConsistentFrom { guess } => {
                    assert_eq!(guess.len(), n, "baumgarte::integrate: the guess has the wrong length");
                    q.copy_from_slice(guess)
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
            if let Err(e) = rhs.lu.factor(&rhs.jac, opts.singular_tol) {
                return Err(rhs.singular(t0, e.col));
            }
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
        Method::Rk4 => rk4::rk4(&mut rhs, &mut y, opts, steps, &mut run)?,
        Method::DormandPrince(d) => {
            rhs.record(opts.t0, &y, &mut run)?;
            dopri::dopri(&mut rhs, &mut y, opts, &d, steps, &mut run)?
        }
    }
    run.stats.evaluations = rhs.evaluations;
    Ok(run)
}
