//! What `solve`, `track` and `integrate` share: the model with its overrides, the start, the
//! time grid, and writing a run's table to the files asked for.

use crate::plot::{Figure, Series};
use crate::table::Table;
use crate::{args, output, Failure};
use dragline::{Mechanism, Model};
use std::path::PathBuf;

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
    /// (t0, t_end, dt), validated.
    pub fn parse(&self) -> Result<(f64, f64, f64), Failure> {
        let t0 = args::number(&self.t0, "--t0")?;
        let t_end = args::number(&self.t_end, "--t-end")?;
        let dt = args::number(&self.dt, "--dt")?;
        if t_end < t0 {
            return Err(Failure::usage(format!("error: --t-end {t_end} is before --t0 {t0}")));
        }
        if dt <= 0.0 {
            return Err(Failure::usage(format!("error: --dt must be positive, found {dt}")));
        }
        if t_end > t0 && dt > t_end - t0 {
            return Err(Failure::usage(format!("error: --dt {dt} is larger than the span {}", t_end - t0)));
        }
        Ok((t0, t_end, dt))
    }
}

/// Loads the model, applies `--set`, and checks it can be run.
pub fn load(a: &ModelArgs) -> Result<Model, Failure> {
    let mut model = args::load(&a.file)?;
    args::apply_sets(&mut model, &a.sets)?;
    let d = model.dims();
    if d.supplied > 0 {
        let names: Vec<&str> = (0..d.supplied).map(|k| model.input_name(model.supplied_input(k))).collect();
        return Err(Failure::usage(format!(
            "error: the model's inputs {} are supplied at run time; this command has no source for them",
            names.join(", ")
        )));
    }
    if d.n != d.m {
        return Err(Failure::usage(format!(
            "error: {} has {} coordinates and {} constraints; solving and tracking need as many of each (`dragline check` shows which)",
            model.file(),
            d.n,
            d.m
        )));
    }
    Ok(model)
}

/// The start guess: `--q0` or the file's.
pub fn start_guess(model: &Model, a: &ModelArgs) -> Result<Vec<f64>, Failure> {
    let n = model.dims().n;
    match &a.q0 {
        Some(s) => args::list(s, n, "--q0", &args::coord_names(model)),
        None => {
            let mut q = vec![0.0; n];
            model.initial_guess(&mut q);
            Ok(q)
        }
    }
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
