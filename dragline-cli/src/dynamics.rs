//! `dragline dynamics FILE --t-end T --dt DT [...]`: inverse dynamics along a tracked run, and
//! `dragline simulate FILE --t-end T --dt DT [...]`: forward dynamics of a model with free
//! degrees of freedom. Both write the kinematic columns plus, for every rope,
//! `<rope>_tension` and `<rope>_power`; for every other driven input `<input>_force` and
//! `<input>_power`; `<row>_force` for every other constraint row; `<load>_power` for every
//! force and torque; `kinetic_energy` and `potential_energy`.

use crate::events::{self, Event};
use crate::integrate::MethodArg;
use crate::run::{self, GridArgs, ModelArgs, OutputArgs};
use crate::table::{Row, Table};
use crate::{args, track, Failure};
use dragline::baumgarte::Method;
use dragline::dynamics::{
    inverse_dynamics, simulate, DynamicsRun, InverseOptions, SimStart, SimulateOptions,
};
use dragline::trajectory::Knot;
use dragline::{Describe, Dynamics, InputSource, Mechanism, Model, SplineInputs, TimeGrid, TrackOptions};
use serde_json::json;
use std::fmt::Write as _;

/// Arguments of `dynamics`.
#[derive(clap::Args, Debug)]
pub struct DynamicsArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub grid: GridArgs,
    #[command(flatten)]
    pub output: OutputArgs,
    /// Print a JSON summary on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `simulate`.
#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub grid: GridArgs,
    #[command(flatten)]
    pub output: OutputArgs,
    /// Baumgarte damping alpha (G'' + alpha G' + beta G = 0).
    #[arg(long, allow_hyphen_values = true, default_value = "10")]
    pub alpha: String,
    /// Baumgarte stiffness beta.
    #[arg(long, allow_hyphen_values = true, default_value = "25")]
    pub beta: String,
    /// Integrator.
    #[arg(long, value_enum, default_value = "dopri")]
    pub method: MethodArg,
    /// Relative tolerance of `dopri`.
    #[arg(long, default_value = "1e-10")]
    pub rtol: String,
    /// Absolute tolerance of `dopri`.
    #[arg(long, default_value = "1e-10")]
    pub atol: String,
    /// Start velocities, comma-separated (default: zero; projected onto the constraints unless
    /// `--as-given`).
    #[arg(long, allow_hyphen_values = true)]
    pub qd0: Option<String>,
    /// Start from q0 and qd0 as given, without making them consistent.
    #[arg(long = "as-given")]
    pub as_given: bool,
    /// Print a JSON summary on stdout.
    #[arg(long)]
    pub json: bool,
}

/// A model that has bodies (exit 2 otherwise).
pub fn require_dynamic(model: &Model, sub: &str) -> Result<(), Failure> {
    if model.is_dynamic() {
        return Ok(());
    }
    Err(Failure::usage(format!(
        "{}: `{sub}` needs a dynamic model (a `body`, with its forces and ropes; see docs/loop-language.md, \"Dynamics\")",
        model.file()
    )))
}

/// Appends the dynamic columns of `run` to `table`.
pub fn add_columns(model: &Model, run: &DynamicsRun, table: &mut Table) {
    let dd = model.dynamic_dims();
    let m = model.dims().m;
    let col = |f: &dyn Fn(usize) -> f64| -> Vec<f64> { (0..run.len()).map(f).collect() };
    for r in 0..dd.ropes {
        let name = model.rope(r).name;
        table.add_column(&format!("{name}_tension"), col(&|k| run.tensions(k)[r]));
        table.add_column(&format!("{name}_power"), col(&|k| run.rope_powers(k)[r]));
    }
    for (j, &i) in run.drives.iter().enumerate() {
        let name = model.input_name(i);
        table.add_column(&format!("{name}_force"), col(&|k| run.drive_forces(k)[j]));
        table.add_column(&format!("{name}_power"), col(&|k| run.drive_powers(k)[j]));
    }
    // the other rows' forces: not a rope's row, not a drive's
    let rope_rows: Vec<usize> = (0..dd.ropes).map(|r| model.rope(r).row).collect();
    let drive_rows: Vec<usize> =
        (0..model.dims().inputs).filter_map(|i| model.drive_row(i).map(|d| d.row)).collect();
    for i in (0..m).filter(|i| !rope_rows.contains(i) && !drive_rows.contains(i)) {
        table.add_column(&format!("{}_force", model.constraint_name(i)), col(&|k| run.mu(k)[i]));
    }
    for f in 0..dd.forces {
        table.add_column(&format!("{}_power", model.force_name(f)), col(&|k| run.force_powers(k)[f]));
    }
    table.add_column("kinetic_energy", run.kinetic_energy.clone());
    table.add_column("potential_energy", run.potential_energy.clone());
}

/// The reaction-bound intervals of `run` as events.
fn reaction_events(run: &DynamicsRun, decimals: usize) -> Vec<Event> {
    run.intervals
        .iter()
        .map(|b| {
            let q = run.t.iter().position(|&t| t >= b.t_start).map(|k| run.q(k).to_vec());
            events::bound(b, q, decimals, false)
        })
        .collect()
}

/// An inverse-dynamics run as the CLI reports it.
pub struct InverseRun {
    /// The tracked run it is computed along.
    pub track: track::TrackRun,
    /// The multipliers, tensions, powers and energies.
    pub run: DynamicsRun,
    /// The track columns and the dynamic ones.
    pub table: Table,
    /// The track's events and the reaction-bound intervals, in order of time.
    pub events: Vec<Event>,
}

impl InverseRun {
    /// The JSON fields written beside the columns (`--json-out`).
    pub fn extra(&self, model: &Model) -> serde_json::Map<String, serde_json::Value> {
        let mut extra = self.track.extra(model);
        extra.insert("events".into(), events::to_json(model, &self.events));
        extra.insert("least_squares_points".into(), json!(self.run.least_squares.points));
        extra
    }

    /// The `--json` summary.
    pub fn summary(&self, model: &Model) -> serde_json::Value {
        let run = &self.run;
        json!({"file": model.file(), "points": run.len(), "complete": self.track.stopped.is_none(),
            "stopped": self.track.stopped, "max_residual": run.max_drift(),
            "least_squares_points": run.least_squares.points, "events": events::to_json(model, &self.events)})
    }
}

/// Tracks `model` over `grid` from `q0`, then solves its inverse dynamics along the run;
/// prints nothing.
///
/// # Errors
///
/// The inverse-dynamics solve failed (exit 1).
pub fn compute_inverse(
    model: &Model,
    inputs: &mut SplineInputs,
    grid: &TimeGrid,
    q0: &[f64],
    opts: &TrackOptions,
) -> Result<InverseRun, Failure> {
    let tracked = track::compute(model, inputs, grid, q0, opts);
    let run = inverse_dynamics(model, &tracked.outcome.trajectory, inputs, &InverseOptions::default())
        .map_err(|e| Failure::stopped(format!("{}: inverse dynamics failed: {e}", model.file())))?;
    let mut table = Table { columns: tracked.table.columns.clone() };
    add_columns(model, &run, &mut table);
    let mut list = tracked.events.clone();
    list.extend(reaction_events(&run, events::time_decimals(opts.locate_tol)));
    events::sort(&mut list);
    Ok(InverseRun { track: tracked, run, table, events: list })
}

/// Runs `dynamics`.
pub fn run_dynamics(a: &DynamicsArgs) -> Result<(), Failure> {
    let (model, mut inputs) = run::load_any(&a.model)?;
    require_dynamic(&model, "dynamics")?;
    run::require_square(&model)?;
    let (t0, t_end, dt) = a.grid.parse()?;
    run::check_coverage(&model, &inputs, t0, t_end)?;
    let q0 = run::start_guess(&model, run::parse_q0(&model, &a.model)?, "--q0")?;
    let opts = track::options(&model, false, false);
    let result = compute_inverse(&model, &mut inputs, &TimeGrid::new(t0, t_end, dt), &q0, &opts)?;
    for v in &result.track.violations {
        eprintln!("{}: {v}", model.file());
    }
    for w in &result.track.range_warnings {
        eprintln!("{}: {w}", model.file());
    }
    let decimals = events::time_decimals(opts.locate_tol);
    for e in reaction_events(&result.run, decimals) {
        eprintln!("{}: {}", model.file(), e.message);
    }
    run::write_outputs(&model, &result.table, &a.output, result.extra(&model), "inverse dynamics")?;
    let run = &result.run;
    let mut out = String::new();
    if a.json {
        let v = result.summary(&model);
        let _ = writeln!(out, "{}", serde_json::to_string_pretty(&v).unwrap_or_default());
    } else {
        let _ = writeln!(
            out,
            "{}: inverse dynamics at {} points, t = {} .. {:.4} s",
            model.file(),
            run.len(),
            args::show(t0),
            result.track.last_t
        );
    }
    args::print(&out)?;
    match &result.track.stopped {
        Some(why) => Err(Failure::stopped(format!(
            "{}: run stopped early at t = {:.4} s (output holds the {} points up to there): {why}",
            model.file(),
            result.track.last_t,
            run.len()
        ))),
        None => Ok(()),
    }
}

/// The options of `simulate` from its arguments.
fn simulate_options(a: &SimulateArgs) -> Result<SimulateOptions, Failure> {
    let alpha = args::number(&a.alpha, "--alpha")?;
    let beta = args::number(&a.beta, "--beta")?;
    let tolerances = match a.method {
        MethodArg::Rk4 => None,
        MethodArg::Dopri => Some((args::number(&a.rtol, "--rtol")?, args::number(&a.atol, "--atol")?)),
    };
    Ok(simulate_options_of(alpha, beta, tolerances))
}

/// The options of `simulate`: the gains, and RK4 (`None`) or Dormand-Prince with `(rtol, atol)`.
pub fn simulate_options_of(alpha: f64, beta: f64, tolerances: Option<(f64, f64)>) -> SimulateOptions {
    let method = match tolerances {
        None => Method::Rk4,
        Some((rtol, atol)) => Method::DormandPrince(run::dopri_options().with_tolerances(rtol, atol)),
    };
    SimulateOptions::default().with_gains(alpha, beta).with_method(method)
}

/// `simulate` integrates free degrees of freedom: fewer constraint rows than coordinates
/// (exit 2 otherwise).
pub fn require_free(model: &Model) -> Result<(), Failure> {
    let d = model.dims();
    if d.m >= d.n {
        return Err(Failure::usage(format!(
            "{}: `simulate` integrates free degrees of freedom, and the {} constraint rows leave none of the {} coordinates free (use `dynamics`)",
            model.file(),
            d.m,
            d.n
        )));
    }
    Ok(())
}

/// A forward-dynamics run as the CLI reports it.
pub struct ForwardRun {
    /// The integrated run.
    pub run: DynamicsRun,
    /// The kinematic columns (`residual` = max|G|, `velocity_residual`) and the dynamic ones.
    pub table: Table,
    /// Bound intervals (kinematic and reaction) and range excursions, in order of time.
    pub events: Vec<Event>,
}

impl ForwardRun {
    /// The JSON fields written beside the columns (`--json-out`).
    pub fn extra(&self, model: &Model, opts: &SimulateOptions) -> serde_json::Map<String, serde_json::Value> {
        let mut extra = serde_json::Map::new();
        extra.insert("file".into(), json!(model.file()));
        extra.insert("alpha".into(), json!(opts.alpha));
        extra.insert("beta".into(), json!(opts.beta));
        extra.insert("events".into(), events::to_json(model, &self.events));
        extra
    }

    /// The largest change of the total energy from its start.
    pub fn energy_drift(&self) -> f64 {
        let run = &self.run;
        let energy: Vec<f64> = (0..run.len()).map(|k| run.energy(k)).collect();
        energy.iter().fold(0.0f64, |m, e| m.max((e - energy[0]).abs()))
    }

    /// The `--json` summary.
    pub fn summary(&self, model: &Model) -> serde_json::Value {
        let run = &self.run;
        json!({"file": model.file(), "points": run.len(), "max_residual": run.max_drift(),
            "energy_drift": self.energy_drift(), "steps": run.stats.steps, "events": events::to_json(model, &self.events)})
    }
}

/// Simulates `model` over `grid` from `start`; prints nothing.
///
/// # Errors
///
/// The simulation failed (exit 1, with its time and cause).
pub fn compute_forward(
    model: &Model,
    inputs: &mut SplineInputs,
    grid: &TimeGrid,
    start: SimStart<'_>,
    opts: &SimulateOptions,
) -> Result<ForwardRun, Failure> {
    let run = simulate(model, grid, start, inputs, opts)
        .map_err(|e| Failure::stopped(format!("{}: simulation failed: {e}", model.file())))?;
    let wraps = dragline::full_turn_wraps(model);
    let tol = TrackOptions::default().locate_tol;
    let decimals = events::time_decimals(tol);
    let knots: Vec<Knot<'_>> =
        (0..run.len()).map(|k| Knot { t: run.t[k], q: run.q(k), qd: run.qd(k) }).collect();
    let mut list: Vec<Event> = events::bounds_along(model, inputs, &knots, &wraps, tol)
        .into_iter()
        .map(|(b, q)| events::bound(&b, Some(q), decimals, false))
        .collect();
    list.extend(events::ranges(model, (0..run.len()).map(|k| (run.t[k], run.q(k))), decimals, false));
    list.extend(reaction_events(&run, decimals));
    events::sort(&mut list);
    let mut table = Table::for_model(model);
    let mut u = vec![[0.0; 3]; model.dims().supplied];
    for k in 0..run.len() {
        inputs.inputs_at(run.t[k], &mut u);
        let row = Row {
            t: run.t[k],
            q: run.q(k),
            qd: run.qd(k),
            qdd: run.qdd(k),
            residual: run.max_g[k],
            cond: f64::NAN,
        };
        table.push(model, &row, &u);
    }
    table.add_column("velocity_residual", run.max_gdot.clone());
    add_columns(model, &run, &mut table);
    Ok(ForwardRun { run, table, events: list })
}

/// Runs `simulate`.
pub fn run_simulate(a: &SimulateArgs) -> Result<(), Failure> {
    let (model, mut inputs) = run::load_any(&a.model)?;
    require_dynamic(&model, "simulate")?;
    require_free(&model)?;
    let d = model.dims();
    let (t0, t_end, dt) = a.grid.parse()?;
    run::check_coverage(&model, &inputs, t0, t_end)?;
    let q0 = run::start_guess(&model, run::parse_q0(&model, &a.model)?, "--q0")?;
    let qd0 = match &a.qd0 {
        Some(s) => args::list(s, d.n, "--qd0", &args::coord_names(&model))?,
        None => vec![0.0; d.n],
    };
    let start = if a.as_given {
        SimStart::AsGiven { q0: &q0, qd0: &qd0 }
    } else {
        SimStart::Consistent { q0: &q0, qd0: &qd0 }
    };
    let opts = simulate_options(a)?;
    let result = compute_forward(&model, &mut inputs, &TimeGrid::new(t0, t_end, dt), start, &opts)?;
    for e in &result.events {
        eprintln!("{}: {}", model.file(), e.message);
    }
    run::write_outputs(&model, &result.table, &a.output, result.extra(&model, &opts), "forward dynamics")?;
    let run = &result.run;
    let drift = result.energy_drift();
    let mut out = String::new();
    if a.json {
        let v = result.summary(&model);
        let _ = writeln!(out, "{}", serde_json::to_string_pretty(&v).unwrap_or_default());
    } else {
        let _ = writeln!(
            out,
            "{}: simulated {} points to t = {t_end} s; max|G| = {:.3e}, energy drift {:.3e} J",
            model.file(),
            run.len(),
            run.max_drift(),
            drift
        );
    }
    args::print(&out)
}
