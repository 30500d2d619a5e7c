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

mod bounds;
mod continuation;
mod corrector;
mod inputs;
mod locate;
mod options;

pub use inputs::{InputSource, NoInputs};
pub use options::TrackOptions;

use crate::bounds::{BoundInterval, BoundMonitor, BoundViolation};
use crate::error::{Argument, SingularityKind, SolveError, TrackError, ValueKind};
use crate::kinematics::Kinematics;
use crate::newton::{FloorWarning, Newton};
use crate::trajectory::{StepRecord, TimeGrid, Trajectory};
use crate::{Dims, Mechanism};
use bounds::check_bounds_step;
use corrector::{Corrector, State};

/// What one accepted step produced.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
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
#[non_exhaustive]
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
    ///
    /// # Errors
    /// The [`TrackError`] that stopped the run, if one did.
    pub fn into_result(self) -> Result<Trajectory, TrackError> {
        match self.error {
            None => Ok(self.trajectory),
            Some(e) => Err(e),
        }
    }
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
    /// The dimensions of the mechanism the tracker was built for.
    dims: Dims,
    /// The tolerance is below G's rounding level at the start ([`Tracker::floor_warning`]).
    floor_warning: Option<FloorWarning>,
}

impl Tracker {
    /// A tracker for `mech`.
    ///
    /// # Errors
    /// [`SolveError::NotSquare`] unless m = n; [`SolveError::Pattern`] for a Jacobian pattern
    /// that does not fit the dimensions.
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
            dims: d,
            floor_warning: None,
        })
    }

    /// Whether [`NewtonOptions::tol_residual`](crate::NewtonOptions::tol_residual) is below the
    /// rounding level of G at the point the last [`Tracker::start`] solved
    /// ([`Newton::floor_warning`]): points then converge at the rounding floor.
    pub fn floor_warning(&self) -> Option<FloorWarning> {
        self.floor_warning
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
    ///
    /// # Errors
    /// [`TrackError::Solve`] with [`SolveError::OtherMechanism`] when `mech` is not of the
    /// dimensions the tracker was built for, [`SolveError::Length`] when `q0` does not fit
    /// them, [`SolveError::NonFinite`] for non-finite supplied inputs, or the corrector's
    /// error (no consistent configuration near `q0`, a singular J there).
    pub fn start<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
        &mut self,
        mech: &M,
        t0: f64,
        q0: &[f64],
        inputs: &mut I,
    ) -> Result<StepReport, TrackError> {
        self.started = false;
        SolveError::check_mechanism(self.dims, mech).map_err(TrackError::Solve)?;
        Argument::Q.check(self.dims.n, q0.len()).map_err(TrackError::Solve)?;
        self.bounds.reset();
        self.check_inputs(mech, t0, inputs)?;
        self.lo.t = t0;
        self.lo.q.copy_from_slice(q0);
        self.lo.qd.fill(0.0);
        self.lo.qdd.fill(0.0);
        self.floor_warning = None;
        self.corrector.attempt(mech, inputs, &self.lo, None, &mut self.cur, t0).map_err(TrackError::Solve)?;
        let c = &mut self.corrector;
        self.floor_warning = c.newton.floor_warning(mech, &self.cur.q, t0, &c.u, &c.opts.newton);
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
    ///
    /// # Errors
    /// [`TrackError::NotStarted`] before a successful [`Tracker::start`];
    /// [`TrackError::Solve`] with [`SolveError::OtherMechanism`] for a mechanism of other
    /// dimensions, or [`SolveError::NonFinite`] for non-finite supplied inputs;
    /// [`TrackError::Singular`] or [`TrackError::Lost`] where the solution cannot be followed
    /// to `t` (located as the module docs describe).
    pub fn step<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
        &mut self,
        mech: &M,
        t: f64,
        inputs: &mut I,
    ) -> Result<StepReport, TrackError> {
        if !self.started {
            return Err(TrackError::NotStarted);
        }
        SolveError::check_mechanism(self.dims, mech).map_err(TrackError::Solve)?;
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

    /// Tracks `grid` from the guess `q0`, writing into `trajectory` (cleared first; with
    /// capacity for the grid, the stepping loop allocates nothing). Every failure is the
    /// outcome's [`TrackOutcome::error`]: an invalid grid ([`TrackError::Grid`]), a
    /// `trajectory` not sized for the mechanism ([`SolveError::Length`] of
    /// [`Argument::Trajectory`]), and those of [`Tracker::start`] and [`Tracker::step`].
    pub fn run<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
        &mut self,
        mech: &M,
        grid: &TimeGrid,
        q0: &[f64],
        inputs: &mut I,
        mut trajectory: Trajectory,
    ) -> TrackOutcome {
        trajectory.clear();
        trajectory.set_wrap(&self.corrector.opts.newton.wrap);
        let sized = Argument::Trajectory.check(self.dims.n, trajectory.n()).map_err(TrackError::Solve);
        let error = match sized.and_then(|()| grid.validate()) {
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
                what: ValueKind::Input,
                index: k,
                name: mech.input_name(mech.supplied_input(k)).to_string(),
            }));
        }
        Ok(())
    }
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
