//! Feedforward displacement tracking (the paper's section 4.2) with singularity location.
//!
//! On a uniform grid `t_k = t0 + k dt` each step goes from the last solved point
//! `(q, qd, qdd)` at `t_k-1` to `t_k`:
//!
//! 1. predictor `q_pred = q + qd h + qdd h^2 / 2 + j h^3 / 6` (`h = t_k - t_k-1`), with the
//!    jerk `j` the backward difference of qdd over the previous step (left out at the first
//!    step and when re-solving inside a bisection): at dt = 1 ms on the dragline model it
//!    leaves 0.015 Newton iterations per step, against 0.38 with the second-order predictor;
//! 2. corrector: [`Newton`] from `q_pred` (and, should that fail, once more from `q`);
//! 3. velocity `J qd = -G_t` and acceleration `J qdd = gamma` with the factorization of J
//!    Newton leaves at its solution ([`Kinematics`]);
//! 4. the step must continue the motion: every coordinate's displacement agrees with the
//!    trapezoid rule on the velocities at both ends to half the motion's scale (see
//!    `continues`). A step that fails this or the corrector is taken again in substeps
//!    (halved on failure, doubled on success), so a fast but smooth motion between grid points
//!    (leaving a dead centre) is followed; one that cannot be (Newton landing on another
//!    assembly branch, a discontinuous input) fails with [`SolveError::Jump`];
//! 5. bounds checked at `t_k`; where one left its limits or holds again since `t_k-1`, the
//!    crossing is located between the grid points, and the first violation of each bound and
//!    every interval of violation are recorded ([`crate::bounds`]).
//!
//! Each point stores q, qd, qdd, `max|G|`, Newton iterations and a condition estimate of J
//! (Hager's 1-norm estimate from the LU, or, with [`TrackOptions::exact_cond`], the 2-norm
//! condition number from an SVD, which allocates).
//!
//! The linear solver is chosen by [`TrackOptions::backend`] (by default from the size and
//! [`Mechanism::jacobian_pattern`]: faer's sparse LU for large patterned models). Above
//! [`crate::solver::SVD_MAX_N`] unknowns, singularity location uses the LU's 1-norm condition
//! estimate and its smallest pivot's column instead of an SVD.
//!
//! # Singularities
//! A step *fails* when Newton fails, J is singular at the solution, the condition estimate
//! exceeds [`TrackOptions::cond_limit`], or the solution jumps, also in substeps down to
//! [`TrackOptions::locate_tol`]: the solution branch folds away (a limit point such as
//! a dead centre) or J loses rank. Tracking then bisects `[t_k-1, t_k]`, re-solving from the
//! last good point (predictor from it, Newton corrector), down to [`TrackOptions::locate_tol`],
//! and stops with [`TrackError::Singular`] at the last time where a solution with a regular J
//! exists, reporting J's condition number there. To tell a singularity from a solution merely
//! lost by the corrector (a jump, a predictor overshoot), the condition number at the located
//! time is compared with the one a thousand tolerances earlier: toward a singularity it grows
//! (like `1/sqrt(t* - t)` at a fold, `1/|t* - t|` at a crossing), otherwise the error is
//! [`TrackError::Lost`]. (When the located time is the last grid point itself, a singularity
//! exactly on the grid, the earlier point is solved from the grid point before. When it is
//! the start, with no earlier point, the start is solved again with a 100 times tighter
//! tolerance instead: at a singular start, a double root, J's condition number grows about
//! tenfold, and the error is [`SingularityKind::SingularStart`].)
//!
//! Accuracy of the located time: the bracket shrinks to `locate_tol`, but near a fold Newton
//! also "converges" slightly past it, where `min_q |G|` is still below `tol_residual`; the
//! located time is thus good to about `max(locate_tol, tol_residual / |dG/dt|)`.
//!
//! Even when Newton converges, `det J = sign(P) prod u_kk` changing sign between two points
//! means the branch passed through a singular configuration (a bifurcation, where Newton
//! may carry on along either branch). Tracking then bisects on the sign of `det J` and stops
//! with [`TrackError::Singular`] of kind [`SingularityKind::DetSignChange`].
//!
//! # Allocation
//! [`Tracker::new`] allocates every buffer; [`Tracker::step`] and the stepping loop of
//! [`Tracker::run`] into a [`Trajectory`] with enough capacity allocate nothing on the success
//! path. Errors (off the hot path) allocate their messages.

use crate::bounds::{BoundInterval, BoundMonitor, BoundViolation};
use crate::error::{SingularityKind, SolveError, TrackError};
use crate::kinematics::Kinematics;
use crate::linalg::{by_size, singular_summary, size, SingularSummary};
use crate::newton::{nearest_turn, Newton, NewtonOptions, NewtonReport, TrackPoint};
use crate::solver::{BackendChoice, SVD_MAX_N};
use crate::trajectory::{Knot, StepRecord, TimeGrid, Trajectory};
use crate::Mechanism;

/// Values of the supplied inputs over time (field-recorded rope lengths, a controller, ...).
pub trait InputSource {
    /// Writes `u(t)`: `[value, first derivative, second derivative]` per supplied input.
    /// `u` has one entry per supplied input (empty for models without any). Called often,
    /// also between grid points and at repeated times: it should not allocate.
    fn inputs_at(&mut self, t: f64, u: &mut [[f64; 3]]);
}

/// The input source of models without supplied inputs.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoInputs;

impl InputSource for NoInputs {
    fn inputs_at(&mut self, _t: f64, _u: &mut [[f64; 3]]) {}
}

impl<F: FnMut(f64, &mut [[f64; 3]])> InputSource for F {
    fn inputs_at(&mut self, t: f64, u: &mut [[f64; 3]]) {
        self(t, u)
    }
}

/// Options of [`Tracker`] and [`track`].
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

/// What one accepted step produced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepReport {
    /// The step's time.
    pub t: f64,
    /// `max |G|` at the solution.
    pub residual: f64,
    /// Newton iterations.
    pub iterations: usize,
    /// Condition estimate of J (see [`TrackOptions::exact_cond`]).
    pub cond: f64,
    /// Bounds found violated for the first time in this step.
    pub new_violations: usize,
}

/// A tracking run's result: the trajectory up to the end or to the failure.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackOutcome {
    /// Every accepted grid point.
    pub trajectory: Trajectory,
    /// Why the run stopped early, if it did.
    pub error: Option<TrackError>,
    /// The first violation of each violated bound, in order of detection.
    pub bound_violations: Vec<BoundViolation>,
    /// Every interval a bound spent past one of its limits, in order of detection (see
    /// [`BoundInterval`]); one still open at the end of the run (or where it stopped) has no
    /// `t_end`. Each bound's first interval starts at its first violation.
    pub bound_intervals: Vec<BoundInterval>,
}

impl TrackOutcome {
    /// The run reached the end of the grid.
    pub fn is_complete(&self) -> bool {
        self.error.is_none()
    }

    /// The trajectory, or the error that stopped the run (dropping the partial trajectory).
    pub fn into_result(self) -> Result<Trajectory, TrackError> {
        match self.error {
            None => Ok(self.trajectory),
            Some(e) => Err(e),
        }
    }
}

/// A solved point.
#[derive(Clone, Debug)]
struct State {
    t: f64,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    det_sign: f64,
    residual: f64,
    iterations: usize,
    cond: f64,
}

impl State {
    fn new(n: usize) -> Self {
        State {
            t: 0.0,
            q: vec![0.0; n],
            qd: vec![0.0; n],
            qdd: vec![0.0; n],
            det_sign: 1.0,
            residual: 0.0,
            iterations: 0,
            cond: 1.0,
        }
    }

    fn copy_from(&mut self, o: &State) {
        self.t = o.t;
        self.q.copy_from_slice(&o.q);
        self.qd.copy_from_slice(&o.qd);
        self.qdd.copy_from_slice(&o.qdd);
        self.det_sign = o.det_sign;
        self.residual = o.residual;
        self.iterations = o.iterations;
        self.cond = o.cond;
    }

    fn knot(&self) -> Knot<'_> {
        Knot { t: self.t, q: &self.q, qd: &self.qd }
    }
}

/// Predictor, Newton corrector and kinematics: one solved point from a neighbouring one.
#[derive(Clone, Debug)]
struct Corrector {
    newton: Newton,
    kin: Kinematics,
    u: Vec<[f64; 3]>,
    opts: TrackOptions,
}

impl Corrector {
    /// Solves the point at `t` into `out`, predicting from `base` (and from `before`, the point
    /// accepted before it, when given: see [`predict`]).
    #[allow(clippy::too_many_arguments)]
    fn attempt<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
        &mut self,
        mech: &M,
        inputs: &mut I,
        base: &State,
        before: Option<&State>,
        out: &mut State,
        t: f64,
    ) -> Result<(), SolveError> {
        let h = t - base.t;
        predict(base, before, h, &mut out.q);
        inputs.inputs_at(t, &mut self.u);
        let newton_opts = &self.opts.newton;
        let (cond_limit, (qd, qdd)) = (self.opts.cond_limit, (&mut out.qd, &mut out.qdd));
        // fused evaluations, the last of which gives the kinematics too; the full solve for the
        // rest (line searches, errors)
        let point = self.newton.track_point(mech, &mut out.q, t, &self.u, newton_opts, cond_limit, qd, qdd);
        let report = match point {
            TrackPoint::Solved(report) => report,
            TrackPoint::Declined { iterations } => {
                let report = self.solve(mech, base, out, t)?;
                NewtonReport { iterations: report.iterations + iterations, ..report }
            }
        };
        let lu = self.newton.solver();
        out.t = t;
        out.det_sign = lu.determinant_sign();
        out.residual = report.residual;
        out.iterations = report.iterations;
        out.cond = if self.opts.exact_cond {
            let n = out.q.len();
            match lu.pattern() {
                None => singular_summary(self.newton.jacobian(), n, n).cond,
                Some(_) => singular_summary(&lu.dense_matrix(self.newton.jacobian()), n, n).cond,
            }
        } else {
            report.cond_estimate
        };
        if h != 0.0 && !continues(base, out) {
            if let Some(jump) = jump_error(mech, base, out, &self.opts.newton.wrap) {
                return Err(jump);
            }
        }
        Ok(())
    }

    /// Newton from the predicted `out.q` (from `base.q` if that fails), then the velocity and
    /// acceleration there.
    fn solve<M: Mechanism + ?Sized>(
        &mut self,
        mech: &M,
        base: &State,
        out: &mut State,
        t: f64,
    ) -> Result<NewtonReport, SolveError> {
        let newton_opts = &self.opts.newton;
        let mut report = match self.newton.solve(mech, &mut out.q, t, &self.u, newton_opts) {
            Ok(r) => r,
            Err(first) if t != base.t => {
                out.q.copy_from_slice(&base.q);
                self.newton.solve(mech, &mut out.q, t, &self.u, newton_opts).map_err(|_| first)?
            }
            Err(first) => return Err(first),
        };
        if !newton_opts.condition {
            // every point's condition is tested against cond_limit, asked for or not
            report.cond_estimate = self.newton.condition_estimate().unwrap_or(f64::INFINITY);
        }
        let Some(lu) = self.newton.lu() else {
            return Err(self.newton.singular_error(mech, t, None, None));
        };
        if report.cond_estimate.is_nan() || report.cond_estimate > self.opts.cond_limit {
            return Err(self.newton.singular_error(mech, t, None, Some(report.cond_estimate)));
        }
        self.kin.velocity_acceleration_with(lu, mech, &out.q, t, &self.u, &mut out.qd, &mut out.qdd)?;
        Ok(report)
    }
}

/// The predictor: the Taylor polynomial of q about `base` to second order from its exact qd
/// and qdd, plus the third-order term with the jerk estimated by the backward difference of
/// qdd from `before` when that point is given (and the step to it is not much longer than
/// `h`, where the difference would extrapolate too far). The third-order term takes the
/// predictor error from O(h^3) to O(h^4): at dt = 1 ms the predicted point mostly satisfies
/// the tolerances already, and Newton's polishing step is left out.
fn predict(base: &State, before: Option<&State>, h: f64, q: &mut [f64]) {
    let jerk_from = before.filter(|b| {
        let back = base.t - b.t;
        back > 0.0 && back <= 4.0 * h.abs()
    });
    let (h2, h3) = (0.5 * h * h, h * h * h / 6.0);
    let (q0, qd, qdd) = (&base.q[..q.len()], &base.qd[..q.len()], &base.qdd[..q.len()]);
    let taylor = q.iter_mut().zip(q0).zip(qd).zip(qdd);
    match jerk_from {
        Some(b) => {
            let h3_back = h3 / (base.t - b.t);
            for ((((x, &x0), &v), &a), &a_before) in taylor.zip(&b.qdd) {
                *x = x0 + h * v + h2 * a + h3_back * (a - a_before);
            }
        }
        None => {
            for (((x, &x0), &v), &a) in taylor {
                *x = x0 + h * v + h2 * a;
            }
        }
    }
}

/// Displacements below `JUMP_FLOOR (1 + |q_i|)` never count as a jump (Newton's solution
/// noise, a coordinate at rest).
const JUMP_FLOOR: f64 = 1e-6;

/// Substep attempts within one grid step before the step counts as failed.
const MAX_SUBSTEP_ATTEMPTS: usize = 400;

/// Whether the solved point `b` continues the motion from the solved point `a`: for every
/// coordinate, the displacement `d` agrees with the trapezoid rule `e = h (qd_a + qd_b) / 2` to
/// half the motion's scale, `|d - e| <= max(|d|, h max(|qd_a|, |qd_b|)) / 2` (or within
/// [`JUMP_FLOOR`]). A smooth motion passes at any step up to about 2 radians of phase per
/// step (for q = sin(w t): `1 - x / tan x` with `x = w h / 2`), and so does a power-law start
/// from rest, `q = t^k`, at every step size (`1/2 - 1/k`); Newton landing on another branch
/// (`d` far from `e`) or a velocity spike between the points does not. Wrapped angles are
/// compared the shorter way round by [`jump_error`], which confirms a failure here.
#[inline]
fn continues(a: &State, b: &State) -> bool {
    by_size!(a.q.len(), continues_sized(a, b))
}

/// [`continues`] at a compile-time size (`N = 0`: the run-time one), with plain comparisons
/// for the maxima (`f64::max`'s NaN handling costs a branch each; a NaN fails the test anyway).
#[inline(always)]
fn continues_sized<const N: usize>(a: &State, b: &State) -> bool {
    let n = size::<N>(a.q.len());
    let (h, (qa, qda, qb, qdb)) = (b.t - a.t, (&a.q[..n], &a.qd[..n], &b.q[..n], &b.qd[..n]));
    let mut ok = true;
    for i in 0..n {
        let (mismatch, allowed) = trapezoid_test(qb[i] - qa[i], qda[i], qdb[i], qb[i], h);
        ok &= mismatch <= allowed;
    }
    ok
}

/// One coordinate's test of [`continues`] over a step of length `h`: how far its displacement
/// `d` is from the trapezoid rule on the end velocities `qd_a`, `qd_b`, and how far it may be
/// (`q_b` is its value at the end, for the floor).
#[inline(always)]
fn trapezoid_test(d: f64, qd_a: f64, qd_b: f64, q_b: f64, h: f64) -> (f64, f64) {
    let mismatch = (d - 0.5 * h * (qd_a + qd_b)).abs();
    let (va, vb, moved) = (qd_a.abs(), qd_b.abs(), d.abs());
    let swept = h.abs() * if va > vb { va } else { vb };
    let scale = if moved > swept { moved } else { swept };
    (mismatch, 0.5 * scale + JUMP_FLOOR * (1.0 + q_b.abs()))
}

/// The [`SolveError::Jump`] for a step that [`continues`] rejected, naming the coordinate
/// that disagrees most; `None` when the step only crossed the wrap of an angle (taken the
/// shorter way round, its displacement continues the motion).
#[cold]
#[inline(never)]
fn jump_error<M: Mechanism + ?Sized>(
    mech: &M,
    a: &State,
    b: &State,
    wrap: &[(usize, f64, f64)],
) -> Option<SolveError> {
    let h = b.t - a.t;
    let mut worst: Option<(f64, usize, f64)> = None;
    for i in 0..a.q.len() {
        let q_b = match wrap.iter().find(|w| w.0 == i) {
            Some(&(_, lo, hi)) => nearest_turn(b.q[i], a.q[i], hi - lo),
            None => b.q[i],
        };
        let d = q_b - a.q[i];
        let (mismatch, allowed) = trapezoid_test(d, a.qd[i], b.qd[i], b.q[i], h);
        // a NaN disagrees most
        let excess = if mismatch.is_nan() { f64::INFINITY } else { mismatch - allowed };
        if excess > 0.0 && worst.is_none_or(|w| excess > w.0) {
            worst = Some((excess, i, d));
        }
    }
    worst.map(|(_, col, moved)| SolveError::Jump {
        t_from: a.t,
        t: b.t,
        col,
        coord: mech.coord_name(col).to_string(),
        moved,
        expected: 0.5 * h * (a.qd[col] + b.qd[col]),
    })
}

/// Step-wise feedforward tracker: all buffers for one mechanism, allocated once.
#[derive(Clone, Debug)]
pub struct Tracker {
    corrector: Corrector,
    bounds: BoundMonitor,
    /// The last accepted point.
    cur: State,
    /// The accepted point before it.
    prev: State,
    /// A point being solved.
    trial: State,
    /// The regular end of a bisection bracket.
    lo: State,
    started: bool,
}

impl Tracker {
    /// A tracker for `mech` (fails with [`SolveError::NotSquare`] unless m = n).
    pub fn new<M: Mechanism + ?Sized>(mech: &M, opts: &TrackOptions) -> Result<Self, SolveError> {
        let d = mech.dims();
        Ok(Tracker {
            corrector: Corrector {
                newton: Newton::with_backend(mech, opts.backend)?,
                kin: Kinematics::with_backend(mech, opts.backend)?
                    .with_singular_tol(opts.newton.singular_tol),
                u: vec![[0.0; 3]; d.supplied],
                opts: opts.clone(),
            },
            bounds: BoundMonitor::new(mech),
            cur: State::new(d.n),
            prev: State::new(d.n),
            trial: State::new(d.n),
            lo: State::new(d.n),
            started: false,
        })
    }

    /// The options in use.
    pub fn options(&self) -> &TrackOptions {
        &self.corrector.opts
    }

    /// Time of the last accepted point.
    pub fn t(&self) -> f64 {
        self.cur.t
    }

    /// Coordinates at the last accepted point.
    pub fn q(&self) -> &[f64] {
        &self.cur.q
    }

    /// Velocities at the last accepted point.
    pub fn qd(&self) -> &[f64] {
        &self.cur.qd
    }

    /// Accelerations at the last accepted point.
    pub fn qdd(&self) -> &[f64] {
        &self.cur.qdd
    }

    /// The last accepted point, ready for [`Trajectory::push`].
    pub fn record(&self) -> StepRecord<'_> {
        StepRecord {
            t: self.cur.t,
            q: &self.cur.q,
            qd: &self.cur.qd,
            qdd: &self.cur.qdd,
            residual: self.cur.residual,
            iterations: self.cur.iterations,
            cond: self.cur.cond,
        }
    }

    /// Bound violations found since the last [`Tracker::start`].
    pub fn violations(&self) -> &[BoundViolation] {
        self.bounds.violations()
    }

    /// Intervals of bound violation found since the last [`Tracker::start`] (see
    /// [`BoundMonitor::intervals`]).
    pub fn bound_intervals(&self) -> &[BoundInterval] {
        self.bounds.intervals()
    }

    /// Solves the first point at `t0` from the guess `q0` (Newton, then velocities and
    /// accelerations) and checks bounds there. Resets the bound reports.
    pub fn start<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
        &mut self,
        mech: &M,
        t0: f64,
        q0: &[f64],
        inputs: &mut I,
    ) -> Result<StepReport, TrackError> {
        assert_eq!(q0.len(), self.cur.q.len(), "Tracker::start: q0 has the wrong length");
        self.started = false;
        self.bounds.reset();
        self.check_inputs(mech, t0, inputs)?;
        self.lo.t = t0;
        self.lo.q.copy_from_slice(q0);
        self.lo.qd.fill(0.0);
        self.lo.qdd.fill(0.0);
        self.corrector.attempt(mech, inputs, &self.lo, None, &mut self.cur, t0).map_err(TrackError::Solve)?;
        self.prev.copy_from(&self.cur);
        self.started = true;
        let new_violations = if self.corrector.opts.check_bounds {
            self.bounds.check_start(mech, inputs, &mut self.corrector.u, self.cur.knot())
        } else {
            0
        };
        Ok(self.report(new_violations))
    }

    /// Advances from the last accepted point to time `t` (normally one grid step later).
    /// On a singularity the tracker stays at its last accepted point.
    pub fn step<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
        &mut self,
        mech: &M,
        t: f64,
        inputs: &mut I,
    ) -> Result<StepReport, TrackError> {
        if !self.started {
            return Err(TrackError::NotStarted);
        }
        self.check_inputs(mech, t, inputs)?;
        let before = (self.prev.t < self.cur.t).then_some(&self.prev);
        let attempt = self.corrector.attempt(mech, inputs, &self.cur, before, &mut self.trial, t);
        if let Err(cause) = attempt.or_else(|first| self.substeps(mech, inputs, t, first)) {
            let kind = SingularityKind::BranchLost { t_fail: t, cause: Box::new(cause) };
            let err = self.locate(mech, inputs, t, kind);
            self.check_bounds_to_located(mech, inputs);
            return Err(err);
        }
        if self.corrector.opts.monitor_det && self.trial.det_sign != self.cur.det_sign {
            let kind = SingularityKind::DetSignChange { t_after: t };
            let err = self.locate(mech, inputs, t, kind);
            self.check_bounds_to_located(mech, inputs);
            return Err(err);
        }
        std::mem::swap(&mut self.prev, &mut self.cur);
        std::mem::swap(&mut self.cur, &mut self.trial);
        let new_violations = if self.corrector.opts.check_bounds {
            let (corrector, bounds) = (&mut self.corrector, &mut self.bounds);
            check_bounds_step(corrector, bounds, mech, inputs, &self.prev, &self.cur, &mut self.trial)
        } else {
            0
        };
        Ok(self.report(new_violations))
    }

    /// When the step from `cur` to `t` failed with `first`: the same interval in substeps
    /// (halved on each failure, doubled after each success, from half the step), the result
    /// in `trial`. A fast motion between two grid points (near a dead centre, where the
    /// velocity grows like `1/sqrt(t* - t)`) is then followed instead of jumped over. Fails with
    /// the last substep's error when a substep below `locate_tol` or more than
    /// [`MAX_SUBSTEP_ATTEMPTS`] would be needed.
    #[cold]
    #[inline(never)]
    fn substeps<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
        &mut self,
        mech: &M,
        inputs: &mut I,
        t: f64,
        first: SolveError,
    ) -> Result<(), SolveError> {
        let h_min = self.corrector.opts.locate_tol;
        let (mut h, mut last, mut iterations) = (0.5 * (t - self.cur.t), first, 0);
        self.lo.copy_from(&self.cur);
        for _ in 0..MAX_SUBSTEP_ATTEMPTS {
            if h < h_min {
                break;
            }
            // the last substep ends on t exactly
            let t_sub = if t - self.lo.t <= h + 0.5 * h_min { t } else { self.lo.t + h };
            match self.corrector.attempt(mech, inputs, &self.lo, None, &mut self.trial, t_sub) {
                Ok(()) if t_sub == t => {
                    // the point reports the Newton iterations of all its substeps
                    self.trial.iterations += iterations;
                    return Ok(());
                }
                Ok(()) => {
                    iterations += self.trial.iterations;
                    std::mem::swap(&mut self.lo, &mut self.trial);
                    h *= 2.0;
                }
                Err(e) => {
                    last = e;
                    h *= 0.5;
                }
            }
        }
        Err(last)
    }

    /// After a step failed and [`Tracker::locate`] found the last regular point `lo` past
    /// `cur`: the bounds between the two, so a limit crossed just before a singularity is
    /// reported with it. (`cur` stays the last accepted point.)
    fn check_bounds_to_located<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
        &mut self,
        mech: &M,
        inputs: &mut I,
    ) {
        if self.corrector.opts.check_bounds && self.lo.t > self.cur.t {
            let (corrector, bounds) = (&mut self.corrector, &mut self.bounds);
            check_bounds_step(corrector, bounds, mech, inputs, &self.cur, &self.lo, &mut self.trial);
        }
    }

    /// Tracks `grid` from the guess `q0`, writing into `trajectory` (cleared first; with
    /// capacity for the grid, the stepping loop allocates nothing).
    pub fn run<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
        &mut self,
        mech: &M,
        grid: &TimeGrid,
        q0: &[f64],
        inputs: &mut I,
        mut trajectory: Trajectory,
    ) -> TrackOutcome {
        assert_eq!(trajectory.n(), self.cur.q.len(), "Tracker::run: trajectory size");
        trajectory.clear();
        trajectory.set_wrap(&self.corrector.opts.newton.wrap);
        let error = match grid.validate() {
            Err(e) => Some(e),
            Ok(()) => {
                trajectory.reserve_total(grid.len());
                self.run_grid(mech, grid, q0, inputs, &mut trajectory).err()
            }
        };
        TrackOutcome {
            trajectory,
            error,
            bound_violations: self.bounds.violations().to_vec(),
            bound_intervals: self.bounds.intervals().to_vec(),
        }
    }

    fn run_grid<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
        &mut self,
        mech: &M,
        grid: &TimeGrid,
        q0: &[f64],
        inputs: &mut I,
        trajectory: &mut Trajectory,
    ) -> Result<(), TrackError> {
        let report = self.start(mech, grid.t0, q0, inputs)?;
        trajectory.push(&self.record());
        self.check_stop(&report)?;
        for i in 1..grid.len() {
            let report = self.step(mech, grid.time(i), inputs)?;
            trajectory.push(&self.record());
            self.check_stop(&report)?;
        }
        Ok(())
    }

    fn check_stop(&self, report: &StepReport) -> Result<(), TrackError> {
        if self.corrector.opts.stop_on_bound && report.new_violations > 0 {
            let all = self.bounds.violations();
            return Err(TrackError::Bound(all[all.len() - report.new_violations].clone()));
        }
        Ok(())
    }

    fn report(&self, new_violations: usize) -> StepReport {
        StepReport {
            t: self.cur.t,
            residual: self.cur.residual,
            iterations: self.cur.iterations,
            cond: self.cur.cond,
            new_violations,
        }
    }

    fn check_inputs<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
        &mut self,
        mech: &M,
        t: f64,
        inputs: &mut I,
    ) -> Result<(), TrackError> {
        let u = &mut self.corrector.u;
        inputs.inputs_at(t, u);
        if let Some(k) = u.iter().position(|v| v.iter().any(|x| !x.is_finite())) {
            return Err(TrackError::Solve(SolveError::NonFinite {
                t,
                what: "input",
                index: k,
                name: mech.input_name(mech.supplied_input(k)).to_string(),
            }));
        }
        Ok(())
    }

    /// Bisects `[cur.t, t_bad]` for the last regular time: for a lost branch, the last time
    /// with a regular solution; for a sign change, the last with the sign of `cur`.
    fn locate<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
        &mut self,
        mech: &M,
        inputs: &mut I,
        t_bad: f64,
        kind: SingularityKind,
    ) -> TrackError {
        let sign = self.cur.det_sign;
        let same_sign_needed = matches!(kind, SingularityKind::DetSignChange { .. });
        let tol = self.corrector.opts.locate_tol;
        self.lo.copy_from(&self.cur);
        let mut hi = t_bad;
        let mut guard = 0;
        while hi - self.lo.t > tol && guard < 200 {
            guard += 1;
            let mid = 0.5 * (self.lo.t + hi);
            let ok = self.corrector.attempt(mech, inputs, &self.lo, None, &mut self.trial, mid).is_ok()
                && (!same_sign_needed || self.trial.det_sign == sign);
            if ok {
                std::mem::swap(&mut self.lo, &mut self.trial);
            } else {
                hi = mid;
            }
        }
        let at_lo = summary_at(mech, inputs, &mut self.corrector, &self.lo);
        // Is it a singularity? Then sigma_min(J) -> 0 toward the located time, like
        // sqrt(t* - t) at a fold or |t* - t| at a crossing, so the condition number a
        // thousand tolerances earlier is far smaller. A lost solution with a regular J
        // (a jump, a predictor overshoot) shows no such growth.
        // The probe is solved from the last accepted point before it: `cur`, or `prev` when
        // the located time is `cur` itself (a singularity exactly on a grid point, where
        // Newton still converges and only the next step fails).
        let probe = self.lo.t - 1000.0 * tol;
        let probe_base = if probe > self.cur.t {
            Some(&self.cur)
        } else {
            // (prev.t < probe <= cur.t: also false at the start, where prev is cur)
            (self.prev.t < probe).then_some(&self.prev)
        };
        let at_probe = match probe_base {
            Some(base)
                if self.corrector.attempt(mech, inputs, base, None, &mut self.trial, probe).is_ok() =>
            {
                summary_at(mech, inputs, &mut self.corrector, &self.trial)
            }
            _ => summary_at(mech, inputs, &mut self.corrector, &self.cur),
        };
        // a singular J (or one past the condition limit) at the failed point is evidence too
        let failed_singular = matches!(
            &kind,
            SingularityKind::BranchLost { cause, .. } if matches!(**cause, SolveError::Singular { .. })
        );
        let singular = failed_singular || at_lo.cond.is_nan() || at_lo.cond > 10.0 * at_probe.cond;
        if !singular && self.prev.t == self.cur.t && probe <= self.cur.t {
            // (almost) no step from the start, and no earlier point to compare with
            if let Some(e) = self.singular_start(mech, inputs, &at_lo, t_bad, hi) {
                return e;
            }
        }
        if !singular {
            let cause = match kind {
                SingularityKind::BranchLost { cause, .. } => Some(cause),
                SingularityKind::DetSignChange { .. } | SingularityKind::SingularStart { .. } => None,
            };
            return TrackError::Lost { t: self.lo.t, t_fail: t_bad, cond: at_lo.cond, cause };
        }
        let n = self.lo.q.len();
        TrackError::Singular {
            t: self.lo.t,
            cond: at_lo.cond,
            col: at_lo.weakest_column,
            coord: if n > 0 { mech.coord_name(at_lo.weakest_column).to_string() } else { String::new() },
            bracket: (self.lo.t, hi),
            q: self.lo.q.clone(),
            kind,
        }
    }

    /// When no step from the start succeeded: whether the start is a singular configuration,
    /// tested by solving it again with a 100 times tighter tolerance. At a double root (a dead
    /// centre) Newton stops at a distance of order sqrt(tol) from the singular point, so J's
    /// condition number there grows about tenfold; at a regular root it does not change.
    #[cold]
    fn singular_start<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
        &mut self,
        mech: &M,
        inputs: &mut I,
        at_start: &SingularSummary,
        t_fail: f64,
        hi: f64,
    ) -> Option<TrackError> {
        let mut opts = self.corrector.opts.newton.clone();
        opts.tol_residual *= 0.01;
        self.trial.copy_from(&self.cur);
        inputs.inputs_at(self.cur.t, &mut self.corrector.u);
        let (newton, u) = (&mut self.corrector.newton, &self.corrector.u);
        newton.solve(mech, &mut self.trial.q, self.cur.t, u, &opts).ok()?;
        let tight = summary_at(mech, inputs, &mut self.corrector, &self.trial);
        let grows = tight.cond.is_nan() || tight.cond > 3.0 * at_start.cond;
        grows.then(|| TrackError::Singular {
            t: self.cur.t,
            cond: tight.cond,
            col: tight.weakest_column,
            coord: mech.coord_name(tight.weakest_column).to_string(),
            bracket: (self.cur.t, hi),
            q: self.trial.q.clone(),
            kind: SingularityKind::SingularStart { cond: at_start.cond, cond_tight: tight.cond, t_fail },
        })
    }
}

/// The bounds along the step from the solved point `a` to the solved point `b`
/// ([`BoundMonitor::check_step`]), each crossing (a bound leaving its limits or holding again)
/// located again on points solved from `a` into `scratch` ([`relocate_crossings`]). Returns
/// how many violations are new.
#[inline]
fn check_bounds_step<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
    corrector: &mut Corrector,
    bounds: &mut BoundMonitor,
    mech: &M,
    inputs: &mut I,
    a: &State,
    b: &State,
    scratch: &mut State,
) -> usize {
    let (wrap, tol) = (&corrector.opts.newton.wrap, corrector.opts.locate_tol);
    let new = bounds.check_step(mech, inputs, &mut corrector.u, a.knot(), b.knot(), wrap, tol);
    if bounds.crossed() {
        relocate_crossings(corrector, bounds, mech, inputs, a, b.t, scratch);
    }
    new
}

/// [`BoundMonitor::relocate_on_solutions`] for the crossings of the last check, between the
/// solved point `a` and time `t_b`. (Out of line: a crossing is rare, a step is not.)
#[cold]
#[inline(never)]
fn relocate_crossings<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
    corrector: &mut Corrector,
    bounds: &mut BoundMonitor,
    mech: &M,
    inputs: &mut I,
    a: &State,
    t_b: f64,
    scratch: &mut State,
) {
    let tol = corrector.opts.locate_tol;
    bounds.relocate_on_solutions(a.t, t_b, tol, |t, out| {
        let solved = corrector.attempt(mech, inputs, a, None, scratch, t).is_ok();
        if solved {
            mech.bound_values(&scratch.q, t, &corrector.u, out);
        }
        solved
    });
}

/// SVD summary of J at a solved point (allocates; error path only). Above [`SVD_MAX_N`]
/// unknowns, from the LU instead: the 1-norm condition estimate (infinite when J is singular)
/// and, as the weakest column, that of the smallest pivot (or of the failed one); the singular
/// values are then NaN.
fn summary_at<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
    mech: &M,
    inputs: &mut I,
    corrector: &mut Corrector,
    s: &State,
) -> SingularSummary {
    let n = s.q.len();
    let u = &mut corrector.u;
    inputs.inputs_at(s.t, u);
    if n <= SVD_MAX_N {
        let mut j = vec![0.0; n * n];
        mech.jacobian(&s.q, s.t, u, &mut j);
        return singular_summary(&j, n, n);
    }
    let (cond, weakest_column) = match corrector.kin.factor(mech, &s.q, s.t, u) {
        Ok(r) => (r.cond_estimate, corrector.kin.lu().min_pivot().1),
        Err(SolveError::Singular { col, .. }) => (f64::INFINITY, col),
        Err(_) => (f64::NAN, 0),
    };
    SingularSummary { cond, sigma_max: f64::NAN, sigma_min: f64::NAN, weakest_column }
}

/// Tracks `grid` for `mech` from the guess `q0` with fresh buffers: see [`Tracker::run`].
pub fn track<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
    mech: &M,
    grid: &TimeGrid,
    q0: &[f64],
    inputs: &mut I,
    opts: &TrackOptions,
) -> TrackOutcome {
    let trajectory = Trajectory::with_capacity(mech.dims(), grid.len());
    match Tracker::new(mech, opts) {
        Ok(mut tracker) => tracker.run(mech, grid, q0, inputs, trajectory),
        Err(e) => {
            let (bound_violations, bound_intervals) = (Vec::new(), Vec::new());
            TrackOutcome { trajectory, error: Some(TrackError::Solve(e)), bound_violations, bound_intervals }
        }
    }
}
