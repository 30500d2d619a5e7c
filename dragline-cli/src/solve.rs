//! `dragline solve FILE [--t T] [--set NAME=VALUE].. [--q0 ..] [--json]`: a consistent
//! configuration (Newton), with the velocities and accelerations there.

use crate::events;
use crate::run::{self, ModelArgs};
use crate::{args, Failure};
use dragline::trajectory::Knot;
use dragline::{Describe, InputSource, Kinematics, Mechanism, Newton, TrackOptions};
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
    let (mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n]);
    let mut kin = Kinematics::new(&model).map_err(|e| stopped(&e))?;
    kin.velocity_acceleration(&model, &q, t, &u, &mut qd, &mut qdd).map_err(|e| stopped(&e))?;
    let names: Vec<&str> = (0..n).map(|i| model.coord_name(i)).collect();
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
            "events": events::to_json(&model, &list),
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
