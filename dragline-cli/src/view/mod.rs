//! `dragline view FILE [track options] --out F.html`: the tracked run as one self-contained
//! interactive page (the mechanism moving, its plots, its events), and the same viewer inside
//! `report`'s `index.html`.

mod compact;
pub mod data;
pub mod page;

use crate::run;
use crate::track::{self, TrackArgs};
use crate::{args, dynamics, output, Failure};
use dragline::{Describe, Model, SplineInputs, TimeGrid, TrackOptions};
use std::path::{Path, PathBuf};

/// Arguments of `view`: every argument of `track`, and the page.
#[derive(clap::Args, Debug)]
pub struct ViewArgs {
    #[command(flatten)]
    pub track: TrackArgs,
    /// The HTML page to write (one file: script, style and data inline).
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `view`. A run that stops (even at its start) still gives a page that says why, and
/// exits 0: the page is the output asked for.
pub fn run(a: &ViewArgs) -> Result<(), Failure> {
    let (model, mut inputs) = run::load(&a.track.model)?;
    let (t0, t_end, dt) = a.track.grid.parse()?;
    run::check_coverage(&model, &inputs, t0, t_end)?;
    let q0 = run::start_guess(&model, run::parse_q0(&model, &a.track.model)?, "--q0")?;
    let opts = track::options(&model, a.track.stop_on_bound, a.track.exact_cond);
    let grid = TimeGrid::new(t0, t_end, dt);
    let (result, extra) = tracked_run(&model, &mut inputs, &grid, &q0, &opts);
    run::write_outputs(&model, &result.table, &a.track.output, extra, "tracked coordinates")?;
    let data = data_of(&model, &result, (t0, t_end, dt));
    let html = page::document(&format!("dragline view: {}", model.name()), &data);
    output::write_atomic(&a.out, &html, Path::new(model.file()))?;
    for w in result.violations.iter().chain(&result.range_warnings) {
        eprintln!("{}: {w}", model.file());
    }
    if let Some(e) = &result.stopped {
        eprintln!("{}: the run stopped at t = {:.4} s (the page says so): {e}", model.file(), result.last_t);
    }
    let summary = if a.track.json {
        serde_json::to_string_pretty(&result.summary(&model)).unwrap_or_default()
    } else {
        format!(
            "{}: tracked {} points, t = {} .. {:.4} s; page written to {}",
            model.file(),
            result.table.len(),
            args::show(t0),
            result.last_t,
            a.out.display()
        )
    };
    args::print(&format!("{summary}\n"))
}

/// The run the page shows, with the JSON fields written beside its columns. A model with
/// bodies gets its inverse dynamics along the run too, so the page plots the rope tensions,
/// reactions, powers and energies and marks the reaction-bound intervals; where the inverse
/// dynamics fails, the page shows the kinematic run and the failure is printed.
fn tracked_run(
    model: &Model,
    inputs: &mut SplineInputs,
    grid: &TimeGrid,
    q0: &[f64],
    opts: &TrackOptions,
) -> (track::TrackRun, serde_json::Map<String, serde_json::Value>) {
    if model.is_dynamic() {
        match dynamics::compute_inverse(model, inputs, grid, q0, opts) {
            Ok(inverse) => {
                let extra = inverse.extra(model);
                let mut run = inverse.track;
                run.table = inverse.table;
                run.events = inverse.events;
                return (run, extra);
            }
            Err(e) => eprintln!("{}", e.message),
        }
    }
    let run = track::compute(model, inputs, grid, q0, opts);
    let extra = run.extra(model);
    (run, extra)
}

/// The page's data for a tracked run over the grid `(t0, t_end, dt)`.
pub fn data_of(model: &Model, result: &track::TrackRun, grid: (f64, f64, f64)) -> serde_json::Value {
    let events = crate::events::to_json(model, &result.events);
    let mut warnings = model.warnings();
    warnings.extend(result.range_warnings.iter().cloned());
    data::build(&data::RunView {
        model,
        table: &result.table,
        events: &events,
        stopped: result.stopped.clone(),
        warnings,
        grid,
        max_residual: result.outcome.trajectory.max_residual(),
    })
}
