//! `dragline solve FILE [--t T] [--set NAME=VALUE].. [--q0 ..] [--json]`: a consistent
//! configuration (Newton), with the velocities and accelerations there.

use crate::events;
use crate::run::{self, ModelArgs};
use crate::{args, Failure};
use dragline::trajectory::Knot;
use dragline::{
    Describe, DiagOptions, Diagnosis, InputSource, Kinematics, Mechanism, Model, Newton, NewtonReport,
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

/// Runs `solve`.
pub fn run(a: &SolveArgs) -> Result<(), Failure> {
    let mut out = String::new();
    let (model, mut inputs) = run::load(&a.model)?;
    let t = args::number(&a.t, "--t")?;
    run::check_coverage(&model, &inputs, t, t)?;
    let mut u = vec![[0.0; 3]; model.dims().supplied];
    inputs.inputs_at(t, &mut u);
    let mut q = run::start_guess(&model, run::parse_q0(&model, &a.model)?, "--q0")?;
    let n = model.dims().n;
    let stopped = |e: &dyn std::fmt::Display| Failure::stopped(format!("error: {}: {e}", model.file()));
    let mut newton = Newton::new(&model).map_err(|e| stopped(&e))?;
    let report =
        newton.solve(&model, &mut q, t, &u, &run::newton_options(&model)).map_err(|e| stopped(&e))?;
    for w in run::range_warnings(&model, [(t, &q[..])]) {
        eprintln!("{}: {w}", model.file());
    }
    let singular = singular_at(&model, &q, t, &u, report.cond_estimate);
    let (mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n]);
    if singular.is_none() {
        let mut kin = Kinematics::new(&model).map_err(|e| stopped(&e))?;
        kin.velocity_acceleration(&model, &q, t, &u, &mut qd, &mut qdd).map_err(|e| stopped(&e))?;
    }
    let names: Vec<&str> = (0..n).map(|i| model.coord_name(i)).collect();
    if let Some(s) = &singular {
        return singular_failure(&model, a.json, t, &q, &report, s);
    }
    if a.json {
        // the bounds and ranges violated at the solved configuration
        let decimals = events::time_decimals(TrackOptions::default().locate_tol);
        let point = [Knot { t, q: &q, qd: &qd }];
        let mut list: Vec<events::Event> = events::bounds_along(&model, &mut inputs, &point, &[], 0.0)
            .into_iter()
            .map(|(b, q)| events::bound(&b, Some(q), decimals, true))
            .collect();
        list.extend(events::ranges(&model, [(t, &q[..])], decimals, true));
        let report = json!({
            "file": model.file(), "t": t, "coords": names, "q": q, "qd": qd, "qdd": qdd,
            "residual": report.residual, "iterations": report.iterations, "cond": report.cond_estimate,
            "singular": false, "events": events::to_json(&model, &list),
        });
        let _ = writeln!(out, "{}", serde_json::to_string_pretty(&report).unwrap_or_default());
    } else {
        let _ = writeln!(
            out,
            "{}: consistent configuration at t = {t} s ({} Newton iterations, max|G| = {:.3e}, cond ~ {:.3e})",
            model.file(),
            report.iterations,
            report.residual,
            report.cond_estimate
        );
        for i in 0..n {
            let _ = writeln!(
                out,
                "  {:<12} q = {:>20.12}  qd = {:>16.9e}  qdd = {:>16.9e}",
                names[i], q[i], qd[i], qdd[i]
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
fn singular_failure(
    model: &Model,
    json: bool,
    t: f64,
    q: &[f64],
    report: &NewtonReport,
    d: &Diagnosis,
) -> Result<(), Failure> {
    let n = q.len();
    let mut what = format!("rank {} of {n}", d.rank);
    if !d.dependent.is_empty() {
        what.push_str(&format!("; dependent: {}", d.dependent_names().join(", ")));
    }
    if !d.undetermined.is_empty() {
        what.push_str(&format!("; undetermined: {}", d.undetermined_names().join(", ")));
    }
    let message = format!(
        "{}: the configuration at t = {} s is singular ({what}; condition number {:.3e}): \
         the velocities and accelerations are not determined there",
        model.file(),
        args::show(t),
        d.condition
    );
    let mut out = String::new();
    let names: Vec<&str> = (0..n).map(|i| model.coord_name(i)).collect();
    if json {
        let decimals = events::time_decimals(TrackOptions::default().locate_tol);
        let coord = d.undetermined.first().map(|&j| model.coord_name(j).to_string());
        let event = events::Event {
            kind: "singular",
            name: coord,
            t_start: t,
            t_end: None,
            q: Some(q.to_vec()),
            message: format!("singular configuration at t = {t:.decimals$} s ({what})"),
        };
        let v = json!({
            "file": model.file(), "t": t, "coords": names, "q": q, "qd": null, "qdd": null,
            "residual": report.residual, "iterations": report.iterations, "cond": report.cond_estimate,
            "singular": true, "rank": d.rank, "dependent": d.dependent_names(),
            "undetermined": d.undetermined_names(), "events": events::to_json(model, &[event]),
        });
        let _ = writeln!(out, "{}", serde_json::to_string_pretty(&v).unwrap_or_default());
    } else {
        for (name, v) in names.iter().zip(q) {
            let _ = writeln!(out, "  {name:<12} q = {v:>20.12}");
        }
    }
    args::print(&out)?;
    Err(Failure::stopped(format!("error: {message}")))
}
