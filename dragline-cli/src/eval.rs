//! `dragline eval FILE --q A,B,.. [--qd ..] [--t T] [--set NAME=VALUE].. [--u NAME=V,D1,D2].. [--json]`:
//! every generated quantity at one configuration.

use crate::{args, Failure};
use dragline::{Describe, Mechanism, Model};
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `eval`.
#[derive(clap::Args, Debug)]
pub struct EvalArgs {
    /// The `.loop` file.
    pub file: PathBuf,
    /// The coordinates, comma-separated, in file order.
    #[arg(long, allow_hyphen_values = true)]
    pub q: String,
    /// The coordinate velocities (default: zero).
    #[arg(long, allow_hyphen_values = true)]
    pub qd: Option<String>,
    /// The time.
    #[arg(long, default_value = "0", allow_hyphen_values = true)]
    pub t: String,
    /// Override a parameter (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub sets: Vec<String>,
    /// Value and first two derivatives of a supplied input (repeatable).
    #[arg(long = "u", value_name = "NAME=V,D1,D2", allow_hyphen_values = true)]
    pub supplied: Vec<String>,
    /// Print a JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Every quantity of `eval`, in the order printed.
pub struct Evaluation {
    /// Name and values (matrices row-major with their column count).
    pub entries: Vec<(&'static str, Vec<f64>, Option<usize>)>,
}

/// Evaluates G, J, G_t, G_tt, J_t and gamma.
pub fn evaluate(model: &Model, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]]) -> Evaluation {
    let d = model.dims();
    let (n, m) = (d.n, d.m);
    let mut g = vec![0.0; m];
    let mut j = vec![0.0; m * n];
    let mut g_t = vec![0.0; m];
    let mut g_tt = vec![0.0; m];
    let mut j_t = vec![0.0; m * n];
    let mut gamma = vec![0.0; m];
    model.residual(q, t, u, &mut g);
    model.jacobian(q, t, u, &mut j);
    model.g_t(q, t, u, &mut g_t);
    model.g_tt(q, t, u, &mut g_tt);
    model.j_t(q, t, u, &mut j_t);
    model.gamma(q, qd, t, u, &mut gamma);
    Evaluation {
        entries: vec![
            ("G", g, None),
            ("J", j, Some(n)),
            ("G_t", g_t, None),
            ("G_tt", g_tt, None),
            ("J_t", j_t, Some(n)),
            ("gamma", gamma, None),
        ],
    }
}

/// Parses `--u NAME=V,D1,D2` flags into the supplied-input array.
pub fn supplied_inputs(model: &Model, flags: &[String]) -> Result<Vec<[f64; 3]>, Failure> {
    let values = flags
        .iter()
        .map(|f| {
            let (name, values) = f
                .split_once('=')
                .ok_or_else(|| Failure::usage(format!("error: --u expects NAME=V,D1,D2, found `{f}`")))?;
            Ok((name, values))
        })
        .collect::<Result<Vec<_>, Failure>>()?;
    let values = values.into_iter().map(|(name, values)| {
        (name, move || {
            let v = args::list(values, 3, "--u", "value, first and second derivative")?;
            Ok([v[0], v[1], v[2]])
        })
    });
    assign_supplied(model, values, "--u", |name| format!("--u {name}=V,D1,D2"))
}

/// The supplied-input array from `(name, value)` pairs of any source: each name a supplied
/// input ([`crate::run::supplied_slot`]), every supplied input given a value, its first and
/// second derivative. `value` is called once its name is known; `flag` names the source in
/// messages, `how(name)` says how to give a value.
pub fn assign_supplied<N, F>(
    model: &Model,
    items: impl IntoIterator<Item = (N, F)>,
    flag: &str,
    how: impl Fn(&str) -> String,
) -> Result<Vec<[f64; 3]>, Failure>
where
    N: AsRef<str>,
    F: FnOnce() -> Result<[f64; 3], Failure>,
{
    let mut u = vec![None; model.dims().supplied];
    for (name, value) in items {
        let name = name.as_ref();
        let slot = crate::run::supplied_slot(model, name).ok_or_else(|| {
            Failure::usage(format!("error: {flag}: `{name}` is not a supplied input of the model"))
        })?;
        u[slot] = Some(value()?);
    }
    u.iter()
        .enumerate()
        .map(|(k, v)| {
            v.ok_or_else(|| {
                let name = model.input_name(model.supplied_input(k));
                Failure::usage(format!("error: supplied input `{name}` needs a value: {}", how(name)))
            })
        })
        .collect()
}

/// Evaluates every quantity and checks it: an operation outside its domain (located in the
/// file) or a value that is not finite stops (exit 1).
pub fn compute(model: &Model, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]]) -> Result<Evaluation, Failure> {
    let ev = evaluate(model, q, qd, t, u);
    if let Some(failure) = model.check_domain(q, qd, t, u) {
        return Err(Failure::stopped(failure.to_string()));
    }
    for (name, values, cols) in &ev.entries {
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            let at = match cols {
                Some(c) => format!("[{}][{}]", k / c, k % c),
                None => format!("[{k}]"),
            };
            return Err(Failure::stopped(format!(
                "error: {name}{at} is not finite at q = {q:?}, t = {t} (an operation left its domain: sqrt or ln of a negative number, division by zero, ...)"
            )));
        }
    }
    Ok(ev)
}

/// Runs `eval`.
pub fn run(a: &EvalArgs) -> Result<(), Failure> {
    let mut out = String::new();
    let mut model = args::load(&a.file)?;
    args::apply_sets(&mut model, &a.sets)?;
    let n = model.dims().n;
    let names = args::coord_names(&model);
    let q = args::list(&a.q, n, "--q", &names)?;
    let qd = match &a.qd {
        Some(s) => args::list(s, n, "--qd", &names)?,
        None => vec![0.0; n],
    };
    let t = args::number(&a.t, "--t")?;
    let u = supplied_inputs(&model, &a.supplied)?;
    let ev = compute(&model, &q, &qd, t, &u)?;
    if a.json {
        let mut obj = serde_json::Map::new();
        for (name, values, cols) in &ev.entries {
            obj.insert(name.to_string(), shaped(values, *cols));
        }
        let _ = writeln!(out, "{}", serde_json::to_string_pretty(&Value::Object(obj)).unwrap_or_default());
    } else {
        for (name, values, cols) in &ev.entries {
            match cols {
                Some(c) if *c > 0 => {
                    let _ = writeln!(out, "{name} =");
                    for row in values.chunks(*c) {
                        let _ = writeln!(
                            out,
                            "  {}",
                            row.iter().map(|v| format!("{v:>22.15e}")).collect::<String>()
                        );
                    }
                }
                _ => {
                    let row: Vec<String> = values.iter().map(|v| format!("{v:.15e}")).collect();
                    let _ = writeln!(out, "{name} = {}", row.join(", "));
                }
            }
        }
    }
    args::print(&out)
}

fn shaped(values: &[f64], cols: Option<usize>) -> Value {
    match cols {
        Some(c) if c > 0 => Value::Array(values.chunks(c).map(|r| json!(r)).collect()),
        Some(_) => json!([]),
        None => json!(values),
    }
}
