//! `dragline integrate FILE --alpha A --beta B --t-end T --dt DT [--method rk4|dopri]
//! [--as-given] [...]`: Baumgarte-stabilized integration, G'' + alpha G' + beta G = 0.

use crate::events;
use crate::run::{self, GridArgs, ModelArgs, OutputArgs};
use crate::table::{Row, Table};
use crate::{args, Failure};
use dragline::baumgarte::{self, integrate, BaumgarteRun, Method, Start};
use dragline::trajectory::Knot;
use dragline::{BaumgarteOptions, InputSource, Mechanism, Model, SplineInputs, TimeGrid, TrackOptions};
use serde_json::json;
use std::fmt::Write as _;

/// Integration methods.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum MethodArg {
    /// Classic fixed-step Runge-Kutta 4 at the output step.
    Rk4,
    /// Adaptive Dormand-Prince 5(4) with error control.
    Dopri,
}

/// Arguments of `integrate`.
#[derive(clap::Args, Debug)]
pub struct IntegrateArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub grid: GridArgs,
    #[command(flatten)]
    pub output: OutputArgs,
    /// Baumgarte damping alpha.
    #[arg(long, allow_hyphen_values = true)]
    pub alpha: String,
    /// Baumgarte stiffness beta.
    #[arg(long, allow_hyphen_values = true)]
    pub beta: String,
    /// Integrator.
    #[arg(long, value_enum, default_value = "rk4")]
    pub method: MethodArg,
    /// Start from the given q0 (default: the file's guesses) and qd0 (default: zero) without
    /// making them consistent, as the paper does from its Table 2.
    #[arg(long = "as-given")]
    pub as_given: bool,
    /// Start velocities for `--as-given`, comma-separated.
    #[arg(long, allow_hyphen_values = true)]
    pub qd0: Option<String>,
    /// Print a JSON summary on stdout.
    #[arg(long)]
    pub json: bool,
}

/// An integrated run as the CLI reports it: the integrator's run, the table of its CSV and JSON
/// files, the messages, and the events.
pub struct IntegrateRun {
    /// What the integrator returned (coordinates wrapped into full-turn ranges).
    pub run: BaumgarteRun,
    /// The columns of `--csv` (with `velocity_residual`).
    pub table: Table,
    /// The integrator's warnings about the gains and the step, as text.
    pub warnings: Vec<String>,
    /// Coordinates that left a partial declared range.
    pub range_warnings: Vec<String>,
    /// Bounds and ranges, in order of time.
    pub events: Vec<events::Event>,
}

impl IntegrateRun {
    /// The JSON fields written beside the columns (`--json-out`).
    pub fn extra(&self, model: &Model, alpha: f64, beta: f64) -> serde_json::Map<String, serde_json::Value> {
        let mut extra = serde_json::Map::new();
        extra.insert("file".into(), json!(model.file()));
        extra.insert("alpha".into(), json!(alpha));
        extra.insert("beta".into(), json!(beta));
        extra.insert("warnings".into(), json!(self.warnings));
        extra.insert("range_warnings".into(), json!(self.range_warnings));
        extra.insert("events".into(), events::to_json(model, &self.events));
        extra
    }

    /// The `--json` summary.
    pub fn summary(&self, model: &Model) -> serde_json::Value {
        let run = &self.run;
        json!({"file": model.file(), "points": run.len(), "max_residual": run.max_drift(),
            "max_velocity_residual": run.max_velocity_drift(), "steps": run.stats.steps,
            "range_warnings": self.range_warnings, "events": events::to_json(model, &self.events)})
    }
}

/// The integrator's options: the gains and the method (`dopri` with [`run::dopri_options`]).
pub fn options(alpha: f64, beta: f64, method: MethodArg) -> BaumgarteOptions {
    let method = match method {
        MethodArg::Rk4 => Method::Rk4,
        MethodArg::Dopri => Method::DormandPrince(run::dopri_options()),
    };
    BaumgarteOptions::default().with_gains(alpha, beta).with_method(method)
}

/// The method by its name on the command line (`rk4`, `dopri`).
pub fn method_named(name: &str) -> Result<MethodArg, Failure> {
    <MethodArg as clap::ValueEnum>::from_str(name, true)
        .map_err(|_| Failure::usage(format!("error: method: `{name}` is not one of rk4, dopri")))
}

/// Where an integration starts: consistent (solved from the start guess), or the given `q0`
/// and `qd0` taken as they are.
pub struct StartValues {
    q0: Vec<f64>,
    qd0: Vec<f64>,
    as_given: bool,
}

impl StartValues {
    /// `q0` from [`run::start_guess`]; `qd0` (default zero) goes with `as_given` only, one value
    /// per coordinate. `flags` name the two in messages (`("--qd0", "--as-given")`).
    pub fn new(
        model: &Model,
        q0: Vec<f64>,
        qd0: Option<Vec<f64>>,
        as_given: bool,
        flags: (&str, &str),
    ) -> Result<StartValues, Failure> {
        let n = model.dims().n;
        let (flag, with) = flags;
        let qd0 = match qd0 {
            Some(_) if !as_given => {
                return Err(Failure::usage(format!(
                    "error: {flag} goes with {with} (a consistent start solves its own velocities)"
                )))
            }
            Some(v) if v.len() != n || v.iter().any(|x| !x.is_finite()) => {
                return Err(Failure::usage(format!(
                    "error: {flag} needs {n} finite values ({}), found {v:?}",
                    args::coord_names(model)
                )))
            }
            Some(v) => v,
            None => vec![0.0; n],
        };
        Ok(StartValues { q0, qd0, as_given })
    }

    /// The integrator's start.
    pub fn start(&self) -> Start<'_> {
        if self.as_given {
            Start::AsGiven { q0: &self.q0, qd0: &self.qd0 }
        } else {
            Start::Consistent
        }
    }
}

/// Integrates `model` over `grid` from `start` and builds what `integrate` reports; prints
/// nothing. The inputs must cover the grid ([`run::check_coverage`]).
///
/// # Errors
///
/// The integration failed (exit 1, the CLI's message).
pub fn compute(
    model: &Model,
    inputs: &mut SplineInputs,
    grid: &TimeGrid,
    start: Start<'_>,
    opts: &BaumgarteOptions,
) -> Result<IntegrateRun, Failure> {
    let n = model.dims().n;
    let mut run = integrate(model, grid, start, inputs, opts)
        .map_err(|e| Failure::stopped(format!("{}: integration failed: {e}", model.file())))?;
    let warnings = run.warnings.iter().map(|w| w.to_string()).collect();
    // full-turn ranges wrap and partial ones warn, as in track
    let wraps = dragline::full_turn_wraps(model);
    run.wrap_coordinates(&wraps);
    let range_warnings = run::range_warnings(model, (0..run.len()).map(|k| (run.t[k], run.q(k))));
    // bounds located on the interpolant of the integrated points, to the tracker's tolerance
    let tol = TrackOptions::default().locate_tol;
    let decimals = events::time_decimals(tol);
    let knots: Vec<Knot<'_>> =
        (0..run.len()).map(|k| Knot { t: run.t[k], q: run.q(k), qd: run.qd(k) }).collect();
    let mut list: Vec<events::Event> = events::bounds_along(model, inputs, &knots, &wraps, tol)
        .into_iter()
        .map(|(b, q)| events::bound(&b, Some(q), decimals, false))
        .collect();
    list.extend(events::ranges(model, (0..run.len()).map(|k| (run.t[k], run.q(k))), decimals, false));
    events::sort(&mut list);

    let mut table = Table::for_model(model);
    let mut qdd = vec![0.0; n];
    let mut u = vec![[0.0; 3]; model.dims().supplied];
    for k in 0..run.len() {
        let (t, q, qd) = (run.t[k], run.q(k), run.qd(k));
        inputs.inputs_at(t, &mut u);
        // qdd of the stabilized equation; NaN where J is singular rather than a wrong number
        if baumgarte::acceleration(model, q, qd, t, &u, opts, &mut qdd).is_err() {
            qdd.fill(f64::NAN);
        }
        let row = Row { t, q, qd, qdd: &qdd, residual: run.max_g[k], cond: f64::NAN };
        table.push(model, &row, &u);
    }
    table.add_column("velocity_residual", run.max_gdot.clone());
    Ok(IntegrateRun { run, table, warnings, range_warnings, events: list })
}

/// Runs `integrate`.
pub fn run(a: &IntegrateArgs) -> Result<(), Failure> {
    let (model, mut inputs) = run::load(&a.model)?;
    let (t0, t_end, dt) = a.grid.parse()?;
    run::check_coverage(&model, &inputs, t0, t_end)?;
    let alpha = args::number(&a.alpha, "--alpha")?;
    let beta = args::number(&a.beta, "--beta")?;
    let n = model.dims().n;
    let q0 = run::start_guess(&model, run::parse_q0(&model, &a.model)?, "--q0")?;
    // parsed only with --as-given: without it, any --qd0 is refused as such
    let qd0 = match &a.qd0 {
        Some(s) if a.as_given => Some(args::list(s, n, "--qd0", &args::coord_names(&model))?),
        Some(_) => Some(Vec::new()),
        None => None,
    };
    let start = StartValues::new(&model, q0, qd0, a.as_given, ("--qd0", "--as-given"))?;
    let opts = options(alpha, beta, a.method);
    let result = compute(&model, &mut inputs, &TimeGrid::new(t0, t_end, dt), start.start(), &opts)?;
    for w in &result.warnings {
        eprintln!("{}: warning: {w}", model.file());
    }
    for w in &result.range_warnings {
        eprintln!("{}: {w}", model.file());
    }
    let extra = result.extra(&model, alpha, beta);
    run::write_outputs(&model, &result.table, &a.output, extra, &format!("Baumgarte ({alpha}, {beta})"))?;

    let run = &result.run;
    let mut out = String::new();
    let summary = format!(
        "{}: integrated {} points to t = {t_end} s; max|G| = {:.3e}, max|J qd + G_t| = {:.3e}",
        model.file(),
        run.len(),
        run.max_drift(),
        run.max_velocity_drift()
    );
    if a.json {
        let v = result.summary(&model);
        let _ = writeln!(out, "{}", serde_json::to_string_pretty(&v).unwrap_or_default());
    } else {
        let _ = writeln!(out, "{summary}");
    }
    args::print(&out)
}
