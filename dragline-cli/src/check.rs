//! `dragline check FILE [--json]`: what the model declares and what looks wrong.

use crate::{args, Failure};
use dragline::{Describe, Mechanism};
use dragline_lang::quantity::Quantity;
use dragline_lang::semantics::model::InputKind;
use dragline_lang::symbolic::derive::Sizes;
use serde_json::json;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `check`.
#[derive(clap::Args, Debug)]
pub struct CheckArgs {
    /// The `.loop` file.
    pub file: PathBuf,
    /// Print a JSON object on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

/// The `check --json` object of a loaded model: what it declares, its warnings, its rank at a
/// solved configuration and the sizes of its expression graphs.
pub fn report(model: &dragline::Model) -> serde_json::Value {
    let m = &model.compiled().model;
    let d = model.dims();
    let dof = d.n as i64 - d.m as i64;
    let inputs: Vec<_> = m
        .inputs
        .iter()
        .map(|i| match i.kind {
            InputKind::Symbolic(_) => json!({"name": i.name, "kind": "symbolic"}),
            InputKind::Supplied { .. } => json!({"name": i.name, "kind": "supplied"}),
        })
        .collect();
    let c = model.compiled();
    let sizes = c.derived.sizes(&c.model.graph);
    let mut graph_sizes = serde_json::Map::new();
    for (q, size) in sized(&sizes) {
        graph_sizes.insert(q.symbol().into(), size.into());
        if q == Quantity::Jacobian {
            graph_sizes.insert("G_and_J".into(), sizes.residual_jacobian.into());
        }
    }
    let rank = rank_report(model);
    json!({
        "file": model.file(),
        "name": m.name,
        "description": m.description,
        "coords": m.coords.iter().map(|c| &c.name).collect::<Vec<_>>(),
        "constraints": m.constraints.iter().map(|c| &c.name).collect::<Vec<_>>(),
        "inputs": inputs,
        "params": m.params.iter().map(|p| json!({"name": p.name, "value": p.default})).collect::<Vec<_>>(),
        "points": m.points.iter().map(|p| &p.name).collect::<Vec<_>>(),
        "outputs": m.outputs.iter().map(|p| &p.name).collect::<Vec<_>>(),
        "bounds": m.bounds.iter().map(|b| &b.name).collect::<Vec<_>>(),
        "n": d.n,
        "m": d.m,
        "dof": dof,
        "warnings": model.warnings(),
        "rank": rank.rank,
        "dependent": rank.dependent,
        "contradictory": rank.contradictory,
        "undetermined": rank.undetermined,
        "diagnosed_at": rank.at,
        "graph_sizes": graph_sizes,
    })
}

/// Runs `check`.
pub fn run(a: &CheckArgs) -> Result<(), Failure> {
    let mut out = String::new();
    let model = args::load(&a.file)?;
    let m = &model.compiled().model;
    let d = model.dims();
    let dof = d.n as i64 - d.m as i64;
    if a.json {
        let _ = writeln!(out, "{}", serde_json::to_string_pretty(&report(&model)).unwrap_or_default());
    } else {
        let warnings = model.warnings();
        let c = model.compiled();
        let sizes = c.derived.sizes(&c.model.graph);
        let rank = rank_report(&model);
        let desc = m.description.as_deref().map(|s| format!(" ({s})")).unwrap_or_default();
        let _ = writeln!(out, "{}: mechanism `{}`{desc}", model.file(), m.name);
        let _ = writeln!(out, "  coordinates ({}): {}", d.n, args::coord_names(&model));
        let names: Vec<&str> = m.constraints.iter().map(|c| c.name.as_str()).collect();
        let _ = writeln!(out, "  constraints ({}): {}", d.m, names.join(", "));
        let _ = writeln!(out, "  degrees of freedom left by the constraints: {dof}");
        let inputs: Vec<String> = m
            .inputs
            .iter()
            .map(|i| match i.kind {
                InputKind::Symbolic(_) => i.name.clone(),
                InputKind::Supplied { .. } => format!("{} (supplied)", i.name),
            })
            .collect();
        let _ = writeln!(out, "  inputs ({}): {}", inputs.len(), inputs.join(", "));
        let params: Vec<String> = m.params.iter().map(|p| format!("{} = {}", p.name, p.default)).collect();
        let _ = writeln!(out, "  parameters ({}): {}", params.len(), params.join(", "));
        let _ = writeln!(out, "  points: {}, outputs: {}, bounds: {}", d.points, d.outputs, d.bounds);
        let mut ops = Vec::new();
        for (q, size) in sized(&sizes) {
            ops.push(format!("{} {size}", q.symbol()));
            if q == Quantity::Jacobian {
                ops.push(format!("G and J together {}", sizes.residual_jacobian));
            }
        }
        let _ = writeln!(out, "  operations: {}", ops.join(", "));
        let _ = writeln!(out, "  {}", rank.text);
        for w in &warnings {
            eprintln!("{w}");
        }
    }
    args::print(&out)
}

/// The sizes `check` reports: G and its derivatives.
fn sized(sizes: &Sizes) -> Vec<(Quantity, usize)> {
    sizes.each.iter().filter(|(q, _)| q.layout().per_constraint()).map(|(q, &s)| (q, s)).collect()
}

/// Rank, dependent constraints and undetermined coordinates, at a configuration that
/// satisfies the constraints (least-squares Newton from the file's guesses at t = 0), since a
/// dependency that holds only on the constraint manifold shows only there.
struct RankReport {
    rank: Option<usize>,
    dependent: Vec<String>,
    /// `{name, residual}` of the rows that depend on the others but fail where they hold.
    contradictory: Vec<serde_json::Value>,
    undetermined: Vec<String>,
    at: serde_json::Value,
    text: String,
}

fn rank_report(model: &dragline::Model) -> RankReport {
    let d = model.dims();
    let mut guess = vec![0.0; d.n];
    model.initial_guess(&mut guess);
    let none = |why: String| RankReport {
        rank: None,
        dependent: Vec::new(),
        contradictory: Vec::new(),
        undetermined: Vec::new(),
        at: json!({ "solved": false, "why": why }),
        text: format!("rank: not computed ({why})"),
    };
    if d.supplied > 0 {
        return none("inputs are supplied at run time".into());
    }
    if d.m == 0 || d.n == 0 {
        return none("no constraints or no coordinates".into());
    }
    let opts = dragline::DiagOptions::default();
    // plain Newton first where it applies (it reaches further from a poor guess), the
    // least-squares Newton otherwise or when Newton fails (it converges on rank-deficient sets)
    let mut q = guess.clone();
    let newton_ok = d.n == d.m
        && dragline::Newton::new(model)
            .and_then(|mut nw| nw.solve(model, &mut q, 0.0, &[], &crate::run::newton_options(model)))
            .is_ok();
    let diagnosed = if newton_ok {
        dragline::diagnose(model, &q, 0.0, &[], &opts).map(|diag| (diag, true))
    } else {
        dragline::diagnose_solved(model, &guess, 0.0, &[], &opts)
            .map(|diag| (diag, true))
            .or_else(|_| dragline::diagnose(model, &guess, 0.0, &[], &opts).map(|diag| (diag, false)))
    };
    let (diagnosis, solved) = match diagnosed {
        Ok(found) => found,
        Err(e) => return none(e.to_string()),
    };
    let (dependent, contradictory) = split_contradictory(model, &diagnosis, &guess, &opts);
    let dependent: Vec<String> =
        dependent.into_iter().map(|i| model.constraint_name(i).to_string()).collect();
    let undetermined: Vec<String> = diagnosis.undetermined_names().iter().map(|s| s.to_string()).collect();
    let place = if solved {
        format!("at a solved configuration, t = 0, max|G| = {:.1e}", diagnosis.max_residual)
    } else {
        format!("at the file's guesses, t = 0: no configuration satisfies the constraints nearby (max|G| = {:.3e})", diagnosis.max_residual)
    };
    let mut text = format!("rank {} of {} {place}", diagnosis.rank, d.m.min(d.n));
    if !dependent.is_empty() {
        text.push_str(&format!("; dependent: {}", dependent.join(", ")));
    }
    if !contradictory.is_empty() {
        let rows: Vec<String> = contradictory
            .iter()
            .map(|&(i, g)| {
                format!("{} (residual {g:.3e} where the other rows hold)", model.constraint_name(i))
            })
            .collect();
        text.push_str(&format!("; contradictory: {}", rows.join(", ")));
    }
    if !undetermined.is_empty() {
        text.push_str(&format!("; undetermined: {}", undetermined.join(", ")));
    }
    let contradictory = contradictory
        .iter()
        .map(|&(i, g)| json!({"name": model.constraint_name(i), "residual": g}))
        .collect();
    RankReport {
        rank: Some(diagnosis.rank),
        contradictory,
        dependent,
        undetermined,
        at: json!({ "solved": solved, "t": 0.0, "q": diagnosis.q, "max_residual": diagnosis.max_residual }),
        text,
    }
}

/// The dependent rows of `diagnosis` split into the redundant ones (indices) and the
/// contradictory ones (index, residual): a dependent row is contradictory when it fails at a
/// configuration that satisfies the independent rows (solved from the file's guesses), since no
/// configuration then satisfies all of them; redundant when it holds there too.
fn split_contradictory(
    model: &dragline::Model,
    diagnosis: &dragline::Diagnosis,
    guess: &[f64],
    opts: &dragline::DiagOptions,
) -> (Vec<usize>, Vec<(usize, f64)>) {
    let dependent: Vec<usize> = diagnosis.dependent.iter().map(|d| d.index).collect();
    if dependent.is_empty() || diagnosis.max_residual <= opts.lsq.tol {
        return (dependent, Vec::new());
    }
    let m = model.dims().m;
    let mut is_dependent = vec![false; m];
    dependent.iter().for_each(|&i| is_dependent[i] = true);
    let independent: Vec<usize> = (0..m).filter(|&i| !is_dependent[i]).collect();
    let rows = crate::subset::Rows::new(model, independent);
    let mut q = guess.to_vec();
    if dragline::solve_lsq(&rows, &mut q, 0.0, &[], &opts.lsq).is_err() {
        return (dependent, Vec::new());
    }
    let mut g = vec![0.0; m];
    model.residual(&q, 0.0, &[], &mut g);
    // a satisfied row is within a few times the solve's tolerance
    let fails = |i: usize| g[i].is_nan() || g[i].abs() > 10.0 * opts.lsq.tol;
    let contradictory = dependent.iter().filter(|&&i| fails(i)).map(|&i| (i, g[i])).collect();
    (dependent.into_iter().filter(|&i| !fails(i)).collect(), contradictory)
}
