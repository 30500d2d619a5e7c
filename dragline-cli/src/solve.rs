//! `dragline solve FILE [--t T] [--set NAME=VALUE].. [--q0 ..] [--json]`: a consistent
//! configuration (Newton), with the velocities and accelerations there.

use crate::events;
use crate::run::{self, ModelArgs};
use crate::{args, Failure};
use dragline::trajectory::Knot;
use dragline::{
    Describe, DiagOptions, Diagnosis, InputSource, Kinematics, Mechanism, Model, Newton, SplineInputs,
    TrackOptions,
};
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
    /// J's diagnosis where the configuration is singular (rank below n): Newton converged, but
    /// the velocities and accelerations are not determined there (`qd`, `qdd` are zero).
    pub singular: Option<Diagnosis>,
}

impl Solved {
    /// The `solve --json` object.
    /// The `solve --json` object; at a singular configuration `qd` and `qdd` are null and
    /// `rank`, `dependent`, `undetermined` and a `singular` event say why.
    pub fn to_json(&self, model: &Model) -> serde_json::Value {
        let names: Vec<&str> = (0..model.dims().n).map(|i| model.coord_name(i)).collect();
        let r = &self.report;
        match &self.singular {
            None => json!({
                "file": model.file(), "t": self.t, "coords": names, "q": self.q, "qd": self.qd,
                "qdd": self.qdd, "residual": r.residual, "iterations": r.iterations,
                "cond": r.cond_estimate, "singular": false,
                "events": events::to_json(model, &self.events),
            }),
            Some(d) => {
                let decimals = events::time_decimals(TrackOptions::default().locate_tol);
                let event = events::Event {
                    kind: "singular",
                    name: d.undetermined.first().map(|&j| model.coord_name(j).to_string()),
                    t_start: self.t,
                    t_end: None,
                    q: Some(self.q.clone()),
                    message: format!(
                        "singular configuration at t = {:.decimals$} s ({})",
                        self.t,
                        rank_summary(d, self.q.len())
                    ),
                };
                json!({
                    "file": model.file(), "t": self.t, "coords": names, "q": self.q, "qd": null,
                    "qdd": null, "residual": r.residual, "iterations": r.iterations,
                    "cond": r.cond_estimate, "singular": true, "rank": d.rank,
                    "dependent": d.dependent_names(), "undetermined": d.undetermined_names(),
                    "events": events::to_json(model, &[event]),
                })
            }
        }
    }

    /// At a singular configuration, the message that says so (the run's stop), else `None`.
    pub fn singular_message(&self, model: &Model) -> Option<String> {
        let d = self.singular.as_ref()?;
        Some(format!(
            "{}: the configuration at t = {} s is singular ({}; condition number {:.3e}): \
             the velocities and accelerations are not determined there",
            model.file(),
            args::show(self.t),
            rank_summary(d, self.q.len()),
            d.condition
        ))
    }
}

/// `rank R of N; dependent: ..; undetermined: ..`.
fn rank_summary(d: &Diagnosis, n: usize) -> String {
    let mut what = format!("rank {} of {n}", d.rank);
    if !d.dependent.is_empty() {
        what.push_str(&format!("; dependent: {}", d.dependent_names().join(", ")));
    }
    if !d.undetermined.is_empty() {
        what.push_str(&format!("; undetermined: {}", d.undetermined_names().join(", ")));
    }
    what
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
    let singular = singular_at(model, &q, t, &u, report.cond_estimate);
    if singular.is_some() {
        let events = Vec::new();
        return Ok(Solved { t, q, qd, qdd, report, range_warnings, events, singular });
    }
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
    Ok(Solved { t, q, qd, qdd, report, range_warnings, events: list, singular })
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
    if let Some(message) = solved.singular_message(&model) {
        return singular_failure(&model, a.json, &solved, message);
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

/// Newton's condition estimate above which `solve` looks at J's rank with an SVD: a regular J
/// that ill-conditioned is rare, and the SVD is what tells the two apart.
const SUSPECT_COND: f64 = 1e8;

/// The diagnosis of J at a solved configuration whose rank is below n (a singular
/// configuration: Newton converges there, but J qd = -G_t has no unique solution), else `None`.
fn singular_at(model: &Model, q: &[f64], t: f64, u: &[[f64; 3]], cond: f64) -> Option<Diagnosis> {
    if cond.is_finite() && cond <= SUSPECT_COND {
        return None;
    }
    dragline::diagnose(model, q, t, u, &DiagOptions::default()).ok().filter(|d| !d.full_rank())
}

/// `solve` at a singular configuration: the configuration and what is dependent and
/// undetermined, no velocities or accelerations, exit 1 (with `--json`, the report on stdout
/// with `"singular": true` and `qd`/`qdd` null).
fn singular_failure(model: &Model, json: bool, solved: &Solved, message: String) -> Result<(), Failure> {
    let mut out = String::new();
    if json {
        let _ = writeln!(out, "{}", serde_json::to_string_pretty(&solved.to_json(model)).unwrap_or_default());
    } else {
        for (i, v) in solved.q.iter().enumerate() {
            let _ = writeln!(out, "  {:<12} q = {v:>20.12}", model.coord_name(i));
        }
    }
    args::print(&out)?;
    Err(Failure::stopped(format!("error: {message}")))
}
