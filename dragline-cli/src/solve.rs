//! `dragline solve FILE [--t T] [--set NAME=VALUE].. [--q0 ..] [--json]`: a consistent
//! configuration (Newton), with the velocities and accelerations there.

use crate::events;
use crate::run::{self, ModelArgs};
use crate::{args, Failure};
use dragline::trajectory::Knot;
use dragline::{Describe, InputSource, Kinematics, Mechanism, Model, Newton, SplineInputs, TrackOptions};
use serde_json::json;
use std::fmt::Write as _;

/// Arguments of `solve`.
// the help texts give units as `[s]`, which rustdoc would read as links
#[allow(rustdoc::broken_intra_doc_links)]
#[derive(clap::Args, Debug)]
pub struct SolveArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// The time [s].
    #[arg(long, default_value = "0", allow_hyphen_values = true)]
    pub t: String,
    /// Print a JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

/// A consistent configuration at one time, as `solve --json` reports it.
pub struct Solved {
    /// The time.
    pub t: f64,
    /// Coordinates, velocities and accelerations.
    pub q: Vec<f64>,
    /// Velocities.
    pub qd: Vec<f64>,
    /// Accelerations.
    pub qdd: Vec<f64>,
    /// Newton's report.
    pub report: dragline::NewtonReport,
    /// Coordinates outside a partial declared range.
    pub range_warnings: Vec<String>,
    /// The bounds and ranges violated there.
    pub events: Vec<events::Event>,
}

impl Solved {
    /// The `solve --json` object.
    pub fn to_json(&self, model: &Model) -> serde_json::Value {
        let names: Vec<&str> = (0..model.dims().n).map(|i| model.coord_name(i)).collect();
        json!({
            "file": model.file(), "t": self.t, "coords": names, "q": self.q, "qd": self.qd,
            "qdd": self.qdd, "residual": self.report.residual, "iterations": self.report.iterations,
            "cond": self.report.cond_estimate, "events": events::to_json(model, &self.events),
        })
    }
}

/// Solves `model` at `t` from the guess `q`, with the velocities and accelerations there; prints
/// nothing. The inputs must cover `t` ([`run::check_coverage`]).
///
/// # Errors
///
/// Newton or the velocity and acceleration solves failed (exit 1, the CLI's message).
pub fn compute(model: &Model, inputs: &mut SplineInputs, t: f64, mut q: Vec<f64>) -> Result<Solved, Failure> {
    let mut u = vec![[0.0; 3]; model.dims().supplied];
    inputs.inputs_at(t, &mut u);
    let n = model.dims().n;
    let stopped = |e: &dyn std::fmt::Display| Failure::stopped(format!("error: {}: {e}", model.file()));
    let mut newton = Newton::new(model).map_err(|e| stopped(&e))?;
    let report = newton.solve(model, &mut q, t, &u, &run::newton_options(model)).map_err(|e| stopped(&e))?;
    let range_warnings = run::range_warnings(model, [(t, &q[..])]);
    let (mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n]);
    let mut kin = Kinematics::new(model).map_err(|e| stopped(&e))?;
    kin.velocity_acceleration(model, &q, t, &u, &mut qd, &mut qdd).map_err(|e| stopped(&e))?;
    // the bounds and ranges violated at the solved configuration
    let decimals = events::time_decimals(TrackOptions::default().locate_tol);
    let point = [Knot { t, q: &q, qd: &qd }];
    let mut list: Vec<events::Event> = events::bounds_along(model, inputs, &point, &[], 0.0)
        .into_iter()
        .map(|(b, q)| events::bound(&b, Some(q), decimals, true))
        .collect();
    list.extend(events::ranges(model, [(t, &q[..])], decimals, true));
    Ok(Solved { t, q, qd, qdd, report, range_warnings, events: list })
}

/// Runs `solve`.
pub fn run(a: &SolveArgs) -> Result<(), Failure> {
    let mut out = String::new();
    let (model, mut inputs) = run::load(&a.model)?;
    let t = args::number(&a.t, "--t")?;
    run::check_coverage(&model, &inputs, t, t)?;
    let q = run::start_guess(&model, run::parse_q0(&model, &a.model)?, "--q0")?;
    let solved = compute(&model, &mut inputs, t, q)?;
    for w in &solved.range_warnings {
        eprintln!("{}: {w}", model.file());
    }
    if a.json {
        let _ =
            writeln!(out, "{}", serde_json::to_string_pretty(&solved.to_json(&model)).unwrap_or_default());
    } else {
        let report = &solved.report;
        let _ = writeln!(
            out,
            "{}: consistent configuration at t = {t} s ({} Newton iterations, max|G| = {:.3e}, cond ~ {:.3e})",
            model.file(),
            report.iterations,
            report.residual,
            report.cond_estimate
        );
        for i in 0..model.dims().n {
            let _ = writeln!(
                out,
                "  {:<12} q = {:>20.12}  qd = {:>16.9e}  qdd = {:>16.9e}",
                model.coord_name(i),
                solved.q[i],
                solved.qd[i],
                solved.qdd[i]
            );
        }
    }
    args::print(&out)
}
