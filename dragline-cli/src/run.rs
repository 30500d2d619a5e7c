//! What `solve`, `track` and `integrate` share: the model with its overrides, the start, the
//! time grid, and writing a run's table to the files asked for.

use crate::plot::{Figure, Series};
use crate::table::Table;
use crate::{args, field_data, output, Failure};
use dragline::{CubicSpline, Describe, Mechanism, Model, NewtonOptions, SplineInputs};
use std::path::{Path, PathBuf};

/// The model and start options every run takes.
#[derive(clap::Args, Debug)]
pub struct ModelArgs {
    /// The `.loop` file.
    pub file: PathBuf,
    /// Override a parameter (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub sets: Vec<String>,
    /// Start guess for the coordinates (default: the file's guesses), comma-separated.
    #[arg(long, allow_hyphen_values = true)]
    pub q0: Option<String>,
    /// Tabulated values of a supplied input (CSV with columns `t`, `value`; repeatable).
    #[arg(long = "input", value_name = "NAME=FILE.csv")]
    pub inputs: Vec<String>,
}

/// Output files of a run.
#[derive(clap::Args, Debug)]
pub struct OutputArgs {
    /// Write the run as CSV.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Write the run as JSON (an object of arrays).
    #[arg(long = "json-out")]
    pub json_out: Option<PathBuf>,
    /// Plot the coordinates against time (SVG).
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// The time grid of a run.
// the help texts give units as `[s]`, which rustdoc would read as links
#[allow(rustdoc::broken_intra_doc_links)]
#[derive(clap::Args, Debug)]
pub struct GridArgs {
    /// Start time [s].
    #[arg(long, default_value = "0", allow_hyphen_values = true)]
    pub t0: String,
    /// End time [s].
    #[arg(long = "t-end", allow_hyphen_values = true)]
    pub t_end: String,
    /// Output step [s].
    #[arg(long, allow_hyphen_values = true)]
    pub dt: String,
}

impl GridArgs {
    /// (t0, t_end, dt), validated by [`check_grid`].
    pub fn parse(&self) -> Result<(f64, f64, f64), Failure> {
        let t0 = args::number(&self.t0, "--t0")?;
        let t_end = args::number(&self.t_end, "--t-end")?;
        let dt = args::number(&self.dt, "--dt")?;
        check_grid(t0, t_end, dt)?;
        Ok((t0, t_end, dt))
    }
}

/// The most points a time grid may have (10 million: a run stores every point, about 200 bytes
/// a point for a small model, so 2 GB; the dragline model's 10 s at 1 ms is 10,001).
pub const MAX_GRID_POINTS: f64 = 1e7;

/// The most steps (accepted and rejected) of an adaptive Dormand-Prince run: 1 million, a few
/// seconds to a minute; the four-bar takes about 111 a second of motion, so about 9,000 s of it.
pub const MAX_DOPRI_STEPS: usize = 1_000_000;

/// The Dormand-Prince options of `integrate --method dopri`: the defaults, with at most
/// [`MAX_DOPRI_STEPS`] steps.
pub fn dopri_options() -> dragline::baumgarte::DopriOptions {
    dragline::baumgarte::DopriOptions::default().with_max_steps(MAX_DOPRI_STEPS)
}

/// The largest |time| of a grid (1e9 s, about 30 years: beyond it a step of 1e-12 s, the
/// adaptive integrator's smallest, is lost in the rounding of t).
pub const MAX_TIME: f64 = 1e9;

/// The one validation of a time grid `t0, t0 + dt, ..., t_end`, for every subcommand that takes
/// one (exit 2): finite times of at most [`MAX_TIME`], `t_end >= t0`, `0 < dt <= t_end - t0`, at most
/// [`MAX_GRID_POINTS`] points, and a step that the times can resolve (`t + dt` must differ from
/// `t` by more than rounding: dt at least 1e-12 of the largest |t|). Returns the number of points.
pub fn check_grid(t0: f64, t_end: f64, dt: f64) -> Result<usize, Failure> {
    let s = args::show;
    if t_end < t0 {
        return Err(Failure::usage(format!("error: --t-end {} is before --t0 {}", s(t_end), s(t0))));
    }
    if dt <= 0.0 {
        return Err(Failure::usage(format!("error: --dt must be positive, found {}", s(dt))));
    }
    if t0.abs().max(t_end.abs()) > MAX_TIME {
        return Err(Failure::usage(format!(
            "error: the times {} .. {} s are beyond the largest allowed, |t| <= {} s (about 30 years)",
            s(t0),
            s(t_end),
            s(MAX_TIME)
        )));
    }
    let span = t_end - t0;
    if !span.is_finite() {
        return Err(Failure::usage(format!(
            "error: the span --t0 {} .. --t-end {} is too large",
            s(t0),
            s(t_end)
        )));
    }
    if t_end > t0 && dt > span {
        return Err(Failure::usage(format!("error: --dt {} is larger than the span {}", s(dt), s(span))));
    }
    let scale = t0.abs().max(t_end.abs());
    if dt < 1e-12 * scale {
        return Err(Failure::usage(format!(
            "error: --dt {} is below the resolution of the times near {} s (at least {} is needed)",
            s(dt),
            s(scale),
            s(1e-12 * scale)
        )));
    }
    let points = (span / dt + 1e-9).floor() + 1.0;
    if points.is_nan() || points > MAX_GRID_POINTS {
        return Err(Failure::usage(format!(
            "error: the grid {} .. {} s by {} s has {} points; at most {} are allowed (a larger --dt, or a shorter run)",
            s(t0),
            s(t_end),
            s(dt),
            s(points),
            MAX_GRID_POINTS as u64
        )));
    }
    Ok(points as usize)
}

/// Loads the model, applies `--set`, reads `--input` data, and checks it can be run (as many
/// constraints as coordinates).
pub fn load(a: &ModelArgs) -> Result<(Model, SplineInputs), Failure> {
    let (model, inputs) = load_any(a)?;
    require_square(&model)?;
    Ok((model, inputs))
}

/// [`load`] without the square check, for `simulate` (free degrees of freedom).
pub fn load_any(a: &ModelArgs) -> Result<(Model, SplineInputs), Failure> {
    let mut model = args::load(&a.file)?;
    args::apply_sets(&mut model, &a.sets)?;
    let flags = a
        .inputs
        .iter()
        .map(|f| {
            let (name, file) = f.split_once('=').ok_or_else(|| {
                Failure::usage(format!("error: --input expects NAME=FILE.csv, found `{f}`"))
            })?;
            Ok((name, move || field_data::read(Path::new(file.trim()))))
        })
        .collect::<Result<Vec<_>, Failure>>()?;
    let inputs = assign_inputs(&model, flags, "--input", "--input NAME=FILE.csv")?;
    Ok((model, inputs))
}

/// Solving, tracking and integrating need as many coordinates as constraints (exit 2).
pub fn require_square(model: &Model) -> Result<(), Failure> {
    let d = model.dims();
    if d.n != d.m {
        return Err(Failure::usage(format!(
            "error: {} has {} coordinates and {} constraints; solving and tracking need as many of each (`dragline check` shows which)",
            model.file(),
            d.n,
            d.m
        )));
    }
    Ok(())
}

/// The slot of the supplied input `name` (its index among the model's `supplied` inputs).
pub fn supplied_slot(model: &Model, name: &str) -> Option<usize> {
    (0..model.dims().supplied).find(|&k| model.input_name(model.supplied_input(k)) == name.trim())
}

/// The model's supplied inputs from `(name, data)` pairs of any source (`--input` files, arrays
/// of a binding): each name must be a supplied input, and every supplied input needs data.
/// `data` is called only once its name is known, so a wrong name is reported before any file
/// is read. `flag` names the source in messages, `how` says how to give the data.
pub fn assign_inputs<N, F>(
    model: &Model,
    items: impl IntoIterator<Item = (N, F)>,
    flag: &str,
    how: &str,
) -> Result<SplineInputs, Failure>
where
    N: AsRef<str>,
    F: FnOnce() -> Result<CubicSpline, Failure>,
{
    let d = model.dims();
    let mut splines: Vec<Option<CubicSpline>> = vec![None; d.supplied];
    for (name, data) in items {
        let name = name.as_ref();
        let slot = supplied_slot(model, name).ok_or_else(|| {
            Failure::usage(format!("error: {flag}: `{name}` is not an input the model declares `supplied`"))
        })?;
        splines[slot] = Some(data()?);
    }
    let missing: Vec<&str> = (0..d.supplied)
        .filter(|&k| splines[k].is_none())
        .map(|k| model.input_name(model.supplied_input(k)))
        .collect();
    if !missing.is_empty() {
        return Err(Failure::usage(format!(
            "error: the model's inputs {} are supplied at run time: give their data with {how}",
            missing.join(", ")
        )));
    }
    Ok(SplineInputs { splines: splines.into_iter().flatten().collect() })
}

/// Every tabulated input must cover the run's time span.
pub fn check_coverage(model: &Model, inputs: &SplineInputs, t0: f64, t_end: f64) -> Result<(), Failure> {
    for (k, s) in inputs.splines.iter().enumerate() {
        let (lo, hi) = s.range();
        if t0 < lo || t_end > hi {
            return Err(Failure::usage(format!(
                "error: the data of input `{}` covers t = {} .. {} s; the run needs {} .. {} s",
                model.input_name(model.supplied_input(k)),
                args::show(lo),
                args::show(hi),
                args::show(t0),
                args::show(t_end)
            )));
        }
    }
    Ok(())
}

/// The start guess: `given` (already parsed, e.g. from `--q0`) or the file's guesses. `flag`
/// names it in messages: it needs one finite value per coordinate (exit 2).
pub fn start_guess(model: &Model, given: Option<Vec<f64>>, flag: &str) -> Result<Vec<f64>, Failure> {
    let n = model.dims().n;
    match given {
        Some(q) if q.len() != n => Err(Failure::usage(format!(
            "error: {flag} needs {n} values ({}), found {}",
            args::coord_names(model),
            q.len()
        ))),
        Some(q) => match q.iter().position(|v| !v.is_finite()) {
            Some(k) => Err(Failure::usage(format!(
                "error: {flag}: value {} ({}) is not a finite number",
                k + 1,
                model.coord_name(k)
            ))),
            None => Ok(q),
        },
        None => {
            let mut q = vec![0.0; n];
            model.initial_guess(&mut q);
            Ok(q)
        }
    }
}

/// `--q0` parsed (one number per coordinate), or `None` when not given.
pub fn parse_q0(model: &Model, a: &ModelArgs) -> Result<Option<Vec<f64>>, Failure> {
    a.q0.as_deref().map(|s| args::list(s, model.dims().n, "--q0", &args::coord_names(model))).transpose()
}

/// The options of the Newton solves: angles whose declared range is a full turn are wrapped
/// into it ([`dragline::full_turn_wraps`]).
pub fn newton_options(model: &Model) -> NewtonOptions {
    NewtonOptions::default().with_full_turn_wraps(model)
}

/// A warning for each coordinate that leaves a partial declared range (`coord s in 0 .. 1`;
/// full turns are wrapped instead), at the first of `points` (time, q) outside it. A range is
/// a description, not a constraint: the solution there is still a solution. (Every interval
/// outside a range: [`crate::events::ranges`].)
pub fn range_warnings<'a>(model: &Model, points: impl IntoIterator<Item = (f64, &'a [f64])>) -> Vec<String> {
    let ranges = crate::events::checked_ranges(model);
    let mut left: Vec<Option<String>> = vec![None; ranges.len()];
    for (t, q) in points {
        for (k, &(i, lo, hi)) in ranges.iter().enumerate() {
            if left[k].is_none() && crate::events::out_of_range(lo, hi, q[i]) {
                let name = model.coord_name(i);
                left[k] = Some(format!(
                    "warning: coordinate {name} left its range {lo} .. {hi} at t = {t:.4} s ({name} = {:.4})",
                    q[i]
                ));
            }
        }
    }
    left.into_iter().flatten().collect()
}

/// Writes the table to every file asked for; `extra` goes into the JSON file.
pub fn write_outputs(
    model: &Model,
    table: &Table,
    out: &OutputArgs,
    extra: serde_json::Map<String, serde_json::Value>,
    title: &str,
) -> Result<(), Failure> {
    let src = std::path::Path::new(model.file());
    if let Some(p) = &out.csv {
        output::write_atomic(p, &table.to_csv(), src)?;
    }
    if let Some(p) = &out.json_out {
        output::write_atomic(p, &table.to_json(extra), src)?;
    }
    if let Some(p) = &out.plot {
        let t = table.column("t").unwrap_or_default().to_vec();
        let series = (0..model.dims().n)
            .map(|i| {
                let name = model.coord_name(i);
                Series {
                    label: name.to_string(),
                    x: t.clone(),
                    y: table.column(name).unwrap_or_default().to_vec(),
                }
            })
            .collect();
        let fig = Figure {
            title: format!("{}: {title}", model.name()),
            x_label: "t [s]".into(),
            y_label: "coordinates [rad or m]".into(),
            series,
            log_y: false,
        };
        output::write_atomic(p, &fig.to_svg(), src)?;
    }
    Ok(())
}
