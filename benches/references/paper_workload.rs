//! The hand-written reference for the paper workload of the performance comparison
//! (`benches/paper_workload.rs`): what an engineer writes for this one model without dragline,
//! in the peers' convention.
//!
//! - G, J, G_t and the acceleration terms gamma of the paper's printed Eqs. (1)-(3) in closed
//!   form ([`PaperByHand`], drivers q7 = 75 - 1.32 t, q8 = 75 + 2.54 t);
//! - plain Newton: full steps `J dq = -G` with nalgebra's fixed-size LU, from the previous point,
//!   until `max |G_i| <= 1e-12` or a step with `max |dq_i| < 1e-14`, at most 50 steps;
//! - tracking: Newton from the previous grid point, then qd from `J qd = -G_t` with the LU of J
//!   at the last iterate; q and qd stored at every grid point;
//! - Baumgarte: classic RK4 of `J qdd = gamma - alpha (J qd + G_t) - beta G` (dragline's
//!   convention) with alpha = 2, beta = 0.25, q and qd stored at every grid point.
//!
//! The workload starts from [`Q0`] at t = 0, a root of the printed equations to the 8 digits
//! given, on a branch that does not fold in [0, 10] s.

use super::solvers::{HandModel, PaperByHand};
use dragline::baumgarte::{BaumgarteRun, Method};
use dragline::{BaumgarteOptions, NewtonOptions, TrackOptions, Trajectory};
use nalgebra::{Const, Matrix3, Vector3, LU};

/// The workload's start at t = 0 (rad).
pub const Q0: [f64; 3] = [-3.07361839, -0.68363142, 0.18910048];
/// The Newton benchmark's start is [`Q0`] plus this.
pub const NEWTON_OFFSET: [f64; 3] = [0.05, -0.05, 0.05];
/// Converged when `max |G_i|` is at most this.
pub const TOL_RESIDUAL: f64 = 1e-12;
/// Converged after a step with `max |dq_i|` below this.
pub const TOL_STEP: f64 = 1e-14;
/// Newton steps at most.
pub const MAX_ITER: usize = 50;
/// Baumgarte's gains (dragline's convention, see above).
pub const ALPHA: f64 = 2.0;
/// See [`ALPHA`].
pub const BETA: f64 = 0.25;

/// nalgebra's fixed-size LU of a 3 x 3 matrix.
type Lu3 = LU<f64, Const<3>, Const<3>>;

/// G and J at (q, t), J row-major: the G+J benchmark's kernel.
#[inline(never)]
pub fn residual_jacobian(q: &[f64; 3], t: f64) -> ([f64; 3], [[f64; 3]; 3]) {
    PaperByHand::gj(q, t)
}

/// G and J at (q, t).
#[inline(always)]
fn gj(q: &Vector3<f64>, t: f64) -> (Vector3<f64>, Matrix3<f64>) {
    let (g, j) = PaperByHand::gj(&(*q).into(), t);
    (Vector3::from(g), Matrix3::from_fn(|r, c| j[r][c]))
}

/// Plain Newton from `q` at `t`; with `factor_root`, also factors J at a point that meets the
/// residual test (a tracker needs it for qd). Returns the steps taken and the last LU.
#[inline(always)]
fn newton_core(q: &mut Vector3<f64>, t: f64, factor_root: bool) -> Option<(usize, Option<Lu3>)> {
    let mut last = None;
    for steps in 0..=MAX_ITER {
        let (g, j) = gj(q, t);
        if g.amax() <= TOL_RESIDUAL {
            return Some((steps, if factor_root { Some(j.lu()) } else { last }));
        }
        if steps == MAX_ITER {
            return None;
        }
        let lu = j.lu();
        let dq = lu.solve(&g)?;
        *q -= dq;
        if !dq.iter().all(|d| d.is_finite()) {
            return None;
        }
        last = Some(lu);
        if dq.amax() < TOL_STEP {
            return Some((steps + 1, last));
        }
    }
    None
}

/// Plain Newton from `q` at `t` (see the module docs): the steps taken, `None` when J is
/// singular, a step is not finite or the limit is reached.
#[inline(never)]
pub fn newton(q: &mut [f64; 3], t: f64) -> Option<usize> {
    let mut x = Vector3::from(*q);
    let (steps, _) = newton_core(&mut x, t, false)?;
    *q = x.into();
    Some(steps)
}

/// The stored motion: q and qd at every grid point.
#[derive(Clone, Debug, Default)]
pub struct Motion {
    /// q per grid point.
    pub q: Vec<[f64; 3]>,
    /// qd per grid point.
    pub qd: Vec<[f64; 3]>,
}

impl Motion {
    /// Room for `points` grid points.
    pub fn with_capacity(points: usize) -> Motion {
        Motion { q: Vec::with_capacity(points), qd: Vec::with_capacity(points) }
    }
}

/// Tracks t_k = t0 + k dt, k = 0..=steps, from the guess `q0` into `out` (cleared first):
/// Newton from the previous point, qd from `J qd = -G_t`. Returns the Newton steps taken in all,
/// `None` when a point fails.
#[inline(never)]
pub fn track(q0: [f64; 3], t0: f64, dt: f64, steps: usize, out: &mut Motion) -> Option<usize> {
    out.q.clear();
    out.qd.clear();
    let mut q = Vector3::from(q0);
    let mut total = 0;
    for k in 0..=steps {
        let t = t0 + k as f64 * dt;
        let (iterations, lu) = newton_core(&mut q, t, true)?;
        let g_t = Vector3::from(PaperByHand::g_t(&q.into(), t));
        let qd = lu?.solve(&-g_t)?;
        out.q.push(q.into());
        out.qd.push(qd.into());
        total += iterations;
    }
    Some(total)
}

/// The consistent start at `t0`: Newton from `guess`, qd from `J qd = -G_t` there.
pub fn consistent_start(guess: [f64; 3], t0: f64) -> Option<([f64; 3], [f64; 3])> {
    let mut q = Vector3::from(guess);
    let (_, lu) = newton_core(&mut q, t0, true)?;
    let qd = lu?.solve(&-Vector3::from(PaperByHand::g_t(&q.into(), t0)))?;
    Some((q.into(), qd.into()))
}

/// Baumgarte's acceleration `J qdd = gamma - alpha (J qd + G_t) - beta G` at (q, qd, t).
#[inline(always)]
fn acceleration(q: &Vector3<f64>, qd: &Vector3<f64>, t: f64) -> Option<Vector3<f64>> {
    let (qa, qda) = ((*q).into(), (*qd).into());
    let (g, j) = gj(q, t);
    let g_t = Vector3::from(PaperByHand::g_t(&qa, t));
    let gamma = Vector3::from(PaperByHand::gamma(&qa, &qda, t));
    let rhs = gamma - ALPHA * (j * qd + g_t) - BETA * g;
    j.lu().solve(&rhs)
}

/// Classic RK4 of Baumgarte's equations from (q0, qd0) at t0, `steps` steps of `dt`, q and qd
/// stored at every grid point into `out` (cleared first). `None` when J becomes singular.
#[inline(never)]
pub fn baumgarte_rk4(
    q0: [f64; 3],
    qd0: [f64; 3],
    t0: f64,
    dt: f64,
    steps: usize,
    out: &mut Motion,
) -> Option<()> {
    out.q.clear();
    out.qd.clear();
    let (mut q, mut qd) = (Vector3::from(q0), Vector3::from(qd0));
    out.q.push(q.into());
    out.qd.push(qd.into());
    let h = 0.5 * dt;
    for k in 0..steps {
        let t = t0 + k as f64 * dt;
        let a1 = acceleration(&q, &qd, t)?;
        let (q2, qd2) = (q + h * qd, qd + h * a1);
        let a2 = acceleration(&q2, &qd2, t + h)?;
        let (q3, qd3) = (q + h * qd2, qd + h * a2);
        let a3 = acceleration(&q3, &qd3, t + h)?;
        let (q4, qd4) = (q + dt * qd3, qd + dt * a3);
        let a4 = acceleration(&q4, &qd4, t + dt)?;
        q += dt / 6.0 * (qd + 2.0 * (qd2 + qd3) + qd4);
        qd += dt / 6.0 * (a1 + 2.0 * (a2 + a3) + a4);
        out.q.push(q.into());
        out.qd.push(qd.into());
    }
    Some(())
}

/// dragline's Newton options for the workload: `max |G_i| <= 1e-12`, step guard 1e-14
/// (dragline's step test is relative: `|dq_i| <= 1e-14 (1 + |q_i|)`).
pub fn dragline_newton() -> NewtonOptions {
    NewtonOptions::default().with_tol_residual(TOL_RESIDUAL).with_tol_step(TOL_STEP)
}

/// dragline's tracking options for the workload: [`dragline_newton`], everything else the
/// defaults (the usual stored columns, bounds, condition estimate, determinant monitor).
pub fn dragline_track() -> TrackOptions {
    TrackOptions::default().with_newton(dragline_newton())
}

/// dragline's Baumgarte options for the workload: RK4 with [`ALPHA`] and [`BETA`].
pub fn dragline_baumgarte() -> BaumgarteOptions {
    BaumgarteOptions::default().with_gains(ALPHA, BETA).with_method(Method::Rk4)
}

/// The largest differences `(q, qd)` between dragline's trajectory and the reference's motion
/// over all grid points (infinite when they have different lengths).
pub fn track_difference(trajectory: &Trajectory, motion: &Motion) -> (f64, f64) {
    if trajectory.len() != motion.q.len() {
        return (f64::INFINITY, f64::INFINITY);
    }
    let mut worst = (0.0f64, 0.0f64);
    for (k, (q, qd)) in motion.q.iter().zip(&motion.qd).enumerate() {
        worst.0 = worst.0.max(max_difference(trajectory.q(k), q));
        worst.1 = worst.1.max(max_difference(trajectory.qd(k), qd));
    }
    worst
}

/// The largest differences `(q, qd)` between dragline's Baumgarte run and the reference's.
pub fn baumgarte_difference(run: &BaumgarteRun, motion: &Motion) -> (f64, f64) {
    if run.len() != motion.q.len() {
        return (f64::INFINITY, f64::INFINITY);
    }
    let mut worst = (0.0f64, 0.0f64);
    for (k, (q, qd)) in motion.q.iter().zip(&motion.qd).enumerate() {
        worst.0 = worst.0.max(max_difference(run.q(k), q));
        worst.1 = worst.1.max(max_difference(run.qd(k), qd));
    }
    worst
}

/// `max |a_i - b_i|` (NaN counts as infinite).
pub fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| if (x - y).is_nan() { f64::INFINITY } else { (x - y).abs() })
        .fold(0.0, f64::max)
}
