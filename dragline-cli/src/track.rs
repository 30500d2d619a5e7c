//! `dragline track FILE --t-end T --dt DT [...]`: feedforward tracking (Newton at every grid
//! time from a second-order predictor), with velocities, accelerations, bounds and
//! singularities reported on stderr.

use crate::events::{self, Event};
use crate::run::{self, GridArgs, ModelArgs, OutputArgs};
use crate::table::{Row, Table};
use crate::{args, Failure};
use dragline::{
    track, InputSource, Mechanism, Model, Newton, SplineInputs, TimeGrid, TrackOptions, TrackOutcome,
    Trajectory,
};
use serde_json::json;
use std::fmt::Write as _;

/// Arguments of `track`.
#[derive(clap::Args, Debug)]
pub struct TrackArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub grid: GridArgs,
    #[command(flatten)]
    pub output: OutputArgs,
    /// Stop at the first bound violation (default: report it and go on).
    #[arg(long = "stop-on-bound")]
    pub stop_on_bound: bool,
    /// Compute the exact 2-norm condition number at every step (slower).
    #[arg(long = "exact-cond")]
    pub exact_cond: bool,
    /// Print a JSON summary on stdout.
    #[arg(long)]
    pub json: bool,
}

/// A tracked run as the CLI reports it: the outcome, the table of its CSV and JSON files, the
/// messages, and the events.
pub struct TrackRun {
    /// What the tracker returned (the trajectory, why it stopped, the bounds).
    pub outcome: TrackOutcome,
    /// The columns of `--csv` (with `iterations`).
    pub table: Table,
    /// The first violation of each bound, as text.
    pub violations: Vec<String>,
    /// Coordinates that left a partial declared range.
    pub range_warnings: Vec<String>,
    /// Bounds, ranges and what stopped the run, in order of time.
    pub events: Vec<Event>,
    /// Why the run stopped early, as text (`None`: it reached `t_end`).
    pub stopped: Option<String>,
    /// The grid's start time.
    pub t0: f64,
    /// The last time reached (`t0` without any point).
    pub last_t: f64,
}

impl TrackRun {
    /// The JSON fields written beside the columns (`--json-out`).
    pub fn extra(&self, model: &Model) -> serde_json::Map<String, serde_json::Value> {
        let mut extra = serde_json::Map::new();
        extra.insert("file".into(), json!(model.file()));
        extra.insert("complete".into(), json!(self.stopped.is_none()));
        extra.insert("stopped".into(), json!(self.stopped));
        extra.insert("bound_violations".into(), json!(self.violations));
        extra.insert("range_warnings".into(), json!(self.range_warnings));
        extra.insert("events".into(), events::to_json(model, &self.events));
        extra
    }

    /// The `--json` summary.
    pub fn summary(&self, model: &Model) -> serde_json::Value {
        let traj = &self.outcome.trajectory;
        json!({
            "file": model.file(), "points": traj.len(), "t_end": self.last_t,
            "complete": self.stopped.is_none(), "stopped": self.stopped,
            "max_residual": traj.max_residual(), "bound_violations": self.violations,
            "range_warnings": self.range_warnings, "events": events::to_json(model, &self.events),
        })
    }
}

/// The tracker's options for a model: its full-turn wraps, and the two flags of `track`.
pub fn options(model: &Model, stop_on_bound: bool, exact_cond: bool) -> TrackOptions {
    TrackOptions::default()
        .with_stop_on_bound(stop_on_bound)
        .with_exact_cond(exact_cond)
        .with_newton(run::newton_options(model))
}

/// Tracks `model` over `grid` from `q0` and builds what `track` reports; prints nothing. The
/// inputs must cover the grid ([`run::check_coverage`]).
pub fn compute(
    model: &Model,
    inputs: &mut SplineInputs,
    grid: &TimeGrid,
    q0: &[f64],
    opts: &TrackOptions,
) -> TrackRun {
    let outcome = track(model, grid, q0, inputs, opts);
    let traj = &outcome.trajectory;
    let mut table = Table::for_model(model);
    let mut u = vec![[0.0; 3]; model.dims().supplied];
    for i in 0..traj.len() {
        inputs.inputs_at(traj.time(i), &mut u);
        let row = Row {
            t: traj.time(i),
            q: traj.q(i),
            qd: traj.qd(i),
            qdd: traj.qdd(i),
            residual: traj.residual(i),
            cond: traj.cond(i),
        };
        table.push(model, &row, &u);
    }
    let iterations: Vec<f64> = (0..traj.len()).map(|i| traj.iterations(i) as f64).collect();
    table.add_column("iterations", iterations);
    let violations = outcome.bound_violations.iter().map(|v| v.to_string()).collect();
    let range_warnings = run::range_warnings(model, (0..traj.len()).map(|i| (traj.time(i), traj.q(i))));
    let last_t = if traj.is_empty() { grid.t0 } else { traj.time(traj.len() - 1) };
    let events = run_events(model, &outcome, inputs, opts.locate_tol, grid.t0);
    let stopped = outcome.error.as_ref().map(|e| e.to_string());
    TrackRun { outcome, table, violations, range_warnings, events, stopped, t0: grid.t0, last_t }
}

/// The events of a tracked run, in order of time: every bound interval (with the configuration
/// where it starts), every interval outside a coordinate range, and what stopped the run. Times
/// in messages carry [`events::time_decimals`] of `locate_tol`; `t0` is the grid's start.
pub fn run_events(
    model: &Model,
    outcome: &TrackOutcome,
    inputs: &mut SplineInputs,
    locate_tol: f64,
    t0: f64,
) -> Vec<Event> {
    let traj = &outcome.trajectory;
    let last_t = if traj.is_empty() { t0 } else { traj.time(traj.len() - 1) };
    let decimals = events::time_decimals(locate_tol);
    let mut list: Vec<Event> = outcome
        .bound_intervals
        .iter()
        .map(|b| events::bound(b, configuration_at(model, traj, inputs, b.t_start), decimals, false))
        .collect();
    list.extend(events::ranges(model, (0..traj.len()).map(|i| (traj.time(i), traj.q(i))), decimals, false));
    if let Some(e) = &outcome.error {
        list.push(events::stopped(e, last_t, decimals, |t| configuration_at(model, traj, inputs, t)));
    }
    events::sort(&mut list);
    list
}

/// Runs `track`.
pub fn run(a: &TrackArgs) -> Result<(), Failure> {
    let (model, mut inputs) = run::load(&a.model)?;
    let (t0, t_end, dt) = a.grid.parse()?;
    run::check_coverage(&model, &inputs, t0, t_end)?;
    let q0 = run::start_guess(&model, run::parse_q0(&model, &a.model)?, "--q0")?;
    let opts = options(&model, a.stop_on_bound, a.exact_cond);
    let result = compute(&model, &mut inputs, &TimeGrid::new(t0, t_end, dt), &q0, &opts);
    for v in &result.violations {
        eprintln!("{}: {v}", model.file());
    }
    for w in &result.range_warnings {
        eprintln!("{}: {w}", model.file());
    }
    run::write_outputs(&model, &result.table, &a.output, result.extra(&model), "tracked coordinates")?;

    let (outcome, traj, last_t) = (&result.outcome, &result.outcome.trajectory, result.last_t);
    let mut out = String::new();
    if a.json {
        let summary = result.summary(&model);
        let _ = writeln!(out, "{}", serde_json::to_string_pretty(&summary).unwrap_or_default());
    } else {
        let _ = writeln!(
            out,
            "{}: tracked {} points, t = {} .. {last_t:.4} s, max|G| = {:.3e}",
            model.file(),
            traj.len(),
            args::show(t0),
            traj.max_residual()
        );
    }
    args::print(&out)?;
    match (&outcome.error, a.stop_on_bound && !outcome.bound_violations.is_empty()) {
        (Some(dragline::TrackError::Bound(v)), _) => {
            Err(Failure { code: 4, message: format!("{}: run stopped at a bound: {v}", model.file()) })
        }
        (Some(e), _) => {
            // a non-finite value has a place in the file: look for it just past the last good point
            let non_finite = |s: &dragline::SolveError| matches!(s, dragline::SolveError::NonFinite { .. });
            let from_non_finite = match e {
                dragline::TrackError::Solve(s) => non_finite(s),
                dragline::TrackError::Lost { cause: Some(s), .. } => non_finite(s),
                _ => false,
            };
            let cause = (from_non_finite && !traj.is_empty())
                .then(|| {
                    let (q, qd) = (traj.q(traj.len() - 1), traj.qd(traj.len() - 1));
                    let mut u = vec![[0.0; 3]; model.dims().supplied];
                    [last_t + dt, last_t].into_iter().find_map(|t| {
                        inputs.inputs_at(t, &mut u);
                        model.check_domain(q, qd, t, &u)
                    })
                })
                .flatten()
                .map(|f| format!("\n{f}"))
                .unwrap_or_default();
            Err(Failure::stopped(format!(
                "{}: run stopped early at t = {last_t:.4} s (output holds the {} points up to there): {e}{cause}",
                model.file(),
                traj.len()
            )))
        }
        (None, _) => Ok(()),
    }
}

/// The configuration at time `t` of a tracked run, for an event there: the stored point at a
/// grid time; between them, Newton at `t` from the Hermite interpolant (past the last point,
/// from that point), which gives the solution there to Newton's tolerance even where the
/// interpolant is poor (near a singularity); the interpolant itself if Newton fails. `None`
/// without any point, or past the last one when Newton fails.
fn configuration_at(model: &Model, traj: &Trajectory, inputs: &mut SplineInputs, t: f64) -> Option<Vec<f64>> {
    let last = traj.len().checked_sub(1)?;
    if let Some(i) = traj.times().iter().position(|&x| x == t) {
        return Some(traj.q(i).to_vec());
    }
    let n = traj.n();
    let (mut guess, mut qd) = (vec![0.0; n], vec![0.0; n]);
    let sampled = traj.sample(t, &mut guess, &mut qd).is_ok();
    if !sampled {
        guess.copy_from_slice(traj.q(last));
    }
    let mut u = vec![[0.0; 3]; model.dims().supplied];
    inputs.inputs_at(t, &mut u);
    let mut q = guess.clone();
    let solved = Newton::new(model)
        .is_ok_and(|mut newton| newton.solve(model, &mut q, t, &u, &run::newton_options(model)).is_ok());
    match (solved, sampled) {
        (true, _) => Some(q),
        (false, true) => Some(guess),
        (false, false) => None,
    }
}
