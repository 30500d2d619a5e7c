//! `dragline report FILE --out DIR`: the model's experiments as figures and an HTML page.
//!
//! Tracking over the run (coordinates, inputs, outputs, constraint error), Baumgarte runs with
//! the paper's two parameter sets from the consistent start and from the file's guesses taken
//! as given, the mechanism drawn at several instants, and, for spatial motion, two projections
//! of the point paths. Written for any model; on `models/dragline.loop` and
//! `models/dragline_swing.loop` these are the paper's Figs. 6 to 10.

use crate::drawing::{draw, Pose};
use crate::plot::{Figure, Series};
use crate::run::{self, ModelArgs};
use crate::{args, output, shape, track, view, Failure};
use dragline::baumgarte::{integrate, Method, Start};
use dragline::{
    BaumgarteOptions, Describe, InputSource, Mechanism, Model, SplineInputs, TimeGrid, TrackOutcome,
    Trajectory,
};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Arguments of `report`.
// the help texts give units as `[s]`, which rustdoc would read as links
#[allow(rustdoc::broken_intra_doc_links)]
#[derive(clap::Args, Debug)]
pub struct ReportArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Directory for the figures and `index.html` (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// End time [s].
    #[arg(long = "t-end", default_value = "10", allow_hyphen_values = true)]
    pub t_end: String,
    /// Output step [s].
    #[arg(long, default_value = "0.01", allow_hyphen_values = true)]
    pub dt: String,
}

/// An index with its label (a coordinate, output or input).
type Named = (usize, String);

/// The page being assembled: figure files and text.
struct Page {
    dir: PathBuf,
    model_file: PathBuf,
    body: String,
}

impl Page {
    fn figure(&mut self, name: &str, caption: &str, svg: &str) -> Result<(), Failure> {
        output::write_atomic(&self.dir.join(name), svg, &self.model_file)?;
        let _ = writeln!(
            self.body,
            "<figure><img src=\"{name}\" alt=\"{caption}\"><figcaption>{caption}</figcaption></figure>"
        );
        Ok(())
    }

    fn para(&mut self, html: &str) {
        let _ = writeln!(self.body, "<p>{html}</p>");
    }
}

fn lines(traj: &Trajectory, names: &[Named], value: impl Fn(usize, usize) -> f64) -> Vec<Series> {
    let t: Vec<f64> = (0..traj.len()).map(|i| traj.time(i)).collect();
    names
        .iter()
        .map(|(k, label)| Series {
            label: label.clone(),
            x: t.clone(),
            y: (0..traj.len()).map(|i| value(i, *k)).collect(),
        })
        .collect()
}

fn figure(title: &str, y_label: &str, series: Vec<Series>, log_y: bool) -> String {
    Figure { title: title.into(), x_label: "t [s]".into(), y_label: y_label.into(), series, log_y }.to_svg()
}

/// Runs `report`.
pub fn run(a: &ReportArgs) -> Result<(), Failure> {
    let (model, mut inputs) = run::load(&a.model)?;
    let t_end = args::number(&a.t_end, "--t-end")?;
    let dt = args::number(&a.dt, "--dt")?;
    if !(t_end > 0.0 && dt > 0.0 && dt <= t_end) {
        return Err(Failure::usage(format!(
            "error: need 0 < --dt <= --t-end, found dt = {}, t-end = {}",
            args::show(dt),
            args::show(t_end)
        )));
    }
    run::check_grid(0.0, t_end, dt)?;
    run::check_coverage(&model, &inputs, 0.0, t_end)?;
    std::fs::create_dir_all(&a.out).map_err(|e| Failure {
        code: 3,
        message: format!("error: cannot create `{}`: {e}", a.out.display()),
    })?;
    let mut page = Page { dir: a.out.clone(), model_file: PathBuf::from(model.file()), body: String::new() };
    let name = model.name().to_string();

    // 1. tracking
    let q0 = run::start_guess(&model, run::parse_q0(&model, &a.model)?, "--q0")?;
    let opts = track::options(&model, false, false);
    let result = track::compute(&model, &mut inputs, &TimeGrid::new(0.0, t_end, dt), &q0, &opts);
    let (outcome, traj) = (&result.outcome, &result.outcome.trajectory);
    let last_t = if traj.is_empty() { 0.0 } else { traj.time(traj.len() - 1) };
    summary(&mut page, outcome, last_t, dt);
    coordinates(&mut page, &model, &name, traj)?;
    outputs(&mut page, &model, &name, traj, &mut inputs)?;
    inputs_figure(&mut page, &model, &name, traj, &mut inputs)?;
    residual(&mut page, &name, traj)?;
    // 2. Baumgarte, the paper's two parameter sets, from both starts
    baumgarte(&mut page, &model, &name, &q0, TimeGrid::new(0.0, last_t.max(dt), dt), &mut inputs)?;
    // 3. the mechanism at several instants, and spatial paths
    if model.dims().points > 0 && !traj.is_empty() {
        let paths = mechanism(&mut page, &model, &name, traj, &mut inputs)?;
        spatial_paths(&mut page, &model, &name, &paths)?;
    }

    let index = format!(
        "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>dragline report: {name}</title>\n<style>body{{font-family:Helvetica,Arial,sans-serif;max-width:780px;margin:2em auto;color:#222}}figure{{margin:1.5em 0}}img{{max-width:100%;border:1px solid #ddd}}figcaption{{font-size:90%;color:#555}}</style></head>\n<body><h1>{name}</h1><p>{}</p><p>Model file: <code>{}</code></p>\n{}{}</body></html>\n",
        html(&shape::description(&model)),
        html(model.file()),
        view::page::block(&view::data_of(&model, &result, (0.0, t_end, dt))),
        page.body
    );
    output::write_atomic(&a.out.join("index.html"), &index, Path::new(model.file()))?;
    args::print(&format!("{}: report written to {}\n", model.file(), a.out.join("index.html").display()))
}

/// The run in a sentence, what stopped it, and every bound it crossed.
fn summary(page: &mut Page, outcome: &TrackOutcome, last_t: f64, dt: f64) {
    let traj = &outcome.trajectory;
    page.para(&format!(
        "Feedforward tracking from t = 0 to {last_t:.4} s at dt = {dt} s: {} points, max|G| = {:.3e}.",
        traj.len(),
        traj.max_residual()
    ));
    if let Some(e) = &outcome.error {
        page.para(&format!("<b>The run stopped:</b> {}", html(&e.to_string())));
    }
    for v in &outcome.bound_violations {
        page.para(&format!("<b>Bound:</b> {}", html(&v.to_string())));
    }
}

/// The tracked coordinates against time.
fn coordinates(page: &mut Page, model: &Model, name: &str, traj: &Trajectory) -> Result<(), Failure> {
    let coords: Vec<Named> = (0..model.dims().n).map(|k| (k, model.coord_name(k).to_string())).collect();
    page.figure(
        "coordinates.svg",
        "Tracked coordinates",
        &figure(
            &format!("{name}: coordinates"),
            "q [rad or m]",
            lines(traj, &coords, |i, k| traj.q(i)[k]),
            false,
        ),
    )
}

/// The outputs: angles in degrees (outputs named `*_deg`) apart from the rest, so each axis
/// has one unit.
fn outputs(
    page: &mut Page,
    model: &Model,
    name: &str,
    traj: &Trajectory,
    inputs: &mut SplineInputs,
) -> Result<(), Failure> {
    let d = model.dims();
    if d.outputs == 0 {
        return Ok(());
    }
    let mut u = vec![[0.0; 3]; d.supplied];
    let mut values = vec![vec![0.0; d.outputs]; traj.len()];
    for (i, row) in values.iter_mut().enumerate() {
        inputs.inputs_at(traj.time(i), &mut u);
        model.outputs(traj.q(i), traj.time(i), &u, row);
    }
    let (angles, others): (Vec<Named>, Vec<Named>) =
        (0..d.outputs).map(|k| (k, model.output_name(k).to_string())).partition(|(_, n)| n.ends_with("_deg"));
    if !angles.is_empty() {
        let fig = figure(
            &format!("{name}: angles"),
            "angle [deg]",
            lines(traj, &angles, |i, k| values[i][k]),
            false,
        );
        page.figure(
            "angles.svg",
            "Angles along the run (outputs in degrees; the paper's Figs. 7a, 8b, 9)",
            &fig,
        )?;
    }
    if !others.is_empty() {
        let fig = figure(
            &format!("{name}: outputs"),
            "output (units as named)",
            lines(traj, &others, |i, k| values[i][k]),
            false,
        );
        page.figure("outputs.svg", "Other outputs along the run", &fig)?;
    }
    Ok(())
}

/// The inputs (drivers) against time.
fn inputs_figure(
    page: &mut Page,
    model: &Model,
    name: &str,
    traj: &Trajectory,
    inputs: &mut SplineInputs,
) -> Result<(), Failure> {
    let d = model.dims();
    if d.inputs == 0 {
        return Ok(());
    }
    let mut u = vec![[0.0; 3]; d.supplied];
    let mut values = vec![vec![[0.0; 3]; d.inputs]; traj.len()];
    for (i, row) in values.iter_mut().enumerate() {
        inputs.inputs_at(traj.time(i), &mut u);
        model.inputs(traj.time(i), &u, row);
    }
    let names: Vec<Named> = (0..d.inputs).map(|k| (k, model.input_name(k).to_string())).collect();
    page.figure(
        "inputs.svg",
        "Inputs (drivers)",
        &figure(
            &format!("{name}: inputs"),
            "input [m or rad]",
            lines(traj, &names, |i, k| values[i][k][0]),
            false,
        ),
    )
}

/// The constraint error of the tracked run (log scale).
fn residual(page: &mut Page, name: &str, traj: &Trajectory) -> Result<(), Failure> {
    let residual = vec![(0, "max|G|".to_string())];
    page.figure(
        "residual.svg",
        "Constraint error along the tracked run (the paper's Fig. 6)",
        &figure(
            &format!("{name}: constraint error"),
            "max |G|",
            lines(traj, &residual, |i, _| traj.residual(i).max(1e-17)),
            true,
        ),
    )
}

/// Baumgarte runs with the paper's two parameter sets, from the consistent start and from the
/// file's guesses taken as given, and their constraint error.
fn baumgarte(
    page: &mut Page,
    model: &Model,
    name: &str,
    q0: &[f64],
    grid: TimeGrid,
    inputs: &mut SplineInputs,
) -> Result<(), Failure> {
    let n = model.dims().n;
    let mut drift = Vec::new();
    let qd0 = vec![0.0; n];
    for (alpha, beta) in [(1.0, 0.25), (6.0, 9.0)] {
        for (label, start) in
            [("consistent", Start::Consistent), ("as given", Start::AsGiven { q0, qd0: &qd0 })]
        {
            let opts = BaumgarteOptions::default().with_gains(alpha, beta).with_method(Method::Rk4);
            match integrate(model, &grid, start, inputs, &opts) {
                Ok(mut r) => {
                    r.wrap_coordinates(&dragline::full_turn_wraps(model));
                    let file = format!("baumgarte_{alpha}_{beta}_{}.svg", label.replace(' ', "_"));
                    let series = (0..n)
                        .map(|k| Series {
                            label: model.coord_name(k).to_string(),
                            x: r.t.clone(),
                            y: (0..r.len()).map(|i| r.q(i)[k]).collect(),
                        })
                        .collect();
                    let title = format!("{name}: Baumgarte ({alpha}, {beta}), {label} start");
                    let caption = format!(
                        "Baumgarte integration, alpha = {alpha}, beta = {beta}, {label} start (the paper's Fig. 7)"
                    );
                    page.figure(&file, &caption, &figure(&title, "q [rad or m]", series, false))?;
                    drift.push(Series {
                        label: format!("({alpha}, {beta}) {label}"),
                        x: r.t.clone(),
                        y: r.max_g.iter().map(|g| g.max(1e-17)).collect(),
                    });
                }
                Err(e) => page.para(&format!(
                    "Baumgarte ({alpha}, {beta}) from the {label} start failed: {}",
                    html(&e.to_string())
                )),
            }
        }
    }
    if !drift.is_empty() {
        page.figure(
            "baumgarte_residual.svg",
            "Constraint error of the Baumgarte runs",
            &figure(&format!("{name}: Baumgarte constraint error"), "max |G|", drift, true),
        )?;
    }
    Ok(())
}

/// The mechanism at five instants; returns every point's world path along the run.
fn mechanism(
    page: &mut Page,
    model: &Model,
    name: &str,
    traj: &Trajectory,
    inputs: &mut SplineInputs,
) -> Result<Vec<Vec<[f64; 3]>>, Failure> {
    let d = model.dims();
    let links = shape::construction_links(model);
    let names: Vec<String> = (0..d.points).map(|i| model.point_name(i).to_string()).collect();
    let mut u = vec![[0.0; 3]; d.supplied];
    let mut poses = Vec::new();
    let mut world = vec![[0.0; 3]; d.points];
    let mut paths = vec![Vec::new(); d.points];
    for i in 0..traj.len() {
        inputs.inputs_at(traj.time(i), &mut u);
        model.points(traj.q(i), traj.time(i), &u, &mut world);
        for (path, p) in paths.iter_mut().zip(&world) {
            path.push(*p);
        }
        if i % (traj.len() / 4).max(1) == 0 || i + 1 == traj.len() {
            poses.push(Pose {
                label: format!("t = {:.2} s", traj.time(i)),
                points: world.iter().map(|p| [p[0], p[1]]).collect(),
            });
        }
    }
    page.figure(
        "mechanism.svg",
        "The mechanism at several instants (x-y plane, equal scale)",
        &draw(&format!("{name}: mechanism"), &names, &links, &poses),
    )?;
    Ok(paths)
}

/// For spatial motion, the top and side projections of the paths of the points that leave
/// the x-y plane.
fn spatial_paths(page: &mut Page, model: &Model, name: &str, paths: &[Vec<[f64; 3]>]) -> Result<(), Failure> {
    let spatial: Vec<usize> =
        (0..paths.len()).filter(|&i| paths[i].iter().any(|p| p[2].abs() > 1e-9)).collect();
    if spatial.is_empty() {
        return Ok(());
    }
    for (file, (a, b), (xl, yl)) in
        [("path_top.svg", (0, 2), ("x [m]", "z [m]")), ("path_side.svg", (0, 1), ("x [m]", "y [m]"))]
    {
        let series = spatial
            .iter()
            .map(|&i| Series {
                label: model.point_name(i).to_string(),
                x: paths[i].iter().map(|p| p[a]).collect(),
                y: paths[i].iter().map(|p| p[b]).collect(),
            })
            .collect();
        let fig = Figure {
            title: format!(
                "{name}: point paths, {} projection",
                if b == 2 { "top (x-z)" } else { "side (x-y)" }
            ),
            x_label: xl.into(),
            y_label: yl.into(),
            series,
            log_y: false,
        };
        page.figure(file, "Paths of the points that leave the plane (the paper's Fig. 10)", &fig.to_svg())?;
    }
    Ok(())
}

fn html(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}
