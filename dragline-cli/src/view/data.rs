//! The run as the page's data: every point's world path, the links a drawing joins, the named
//! columns as plot series in groups, the run's events, warnings and why it stopped.
//!
//! Series come from the run's table by name, so a column a run adds (a rope tension, a power)
//! is plotted without a change here: a column that is not a point's is a series, grouped by
//! what the model says it is, or by its name.

use super::compact;
use crate::shape;
use crate::table::Table;
use dragline::{Describe, Mechanism, Model};
use serde_json::{json, Map, Value};

/// The most frames a page holds (a longer run shows every k-th step and the last).
pub const MAX_FRAMES: usize = 20_001;

/// What the page shows of one tracked run.
pub struct RunView<'a> {
    /// The model.
    pub model: &'a Model,
    /// The run's columns (`track`'s, and any a run adds).
    pub table: &'a Table,
    /// The run's `events`, as the JSON key has them.
    pub events: &'a Value,
    /// Why the run stopped, if it did.
    pub stopped: Option<String>,
    /// The model's warnings and the run's (ranges left).
    pub warnings: Vec<String>,
    /// The grid asked for: start, end, step.
    pub grid: (f64, f64, f64),
    /// max |G| over the run.
    pub max_residual: f64,
}

/// A plot group: its title, unit, scale, and whether a column belongs to it.
struct Group {
    title: &'static str,
    unit: &'static str,
    log: bool,
    series: Vec<(String, Value)>,
}

/// The page's data.
pub fn build(run: &RunView) -> Value {
    let model = run.model;
    let d = model.dims();
    let (keep, every) = compact::frames(run.table.len(), MAX_FRAMES);
    let col = |name: &str| run.table.column(name);
    let t = col("t").map_or(Value::Array(Vec::new()), |c| compact::series(c, &keep));

    let mut spatial = false;
    let mut point_columns = Vec::new();
    let points: Vec<Value> = (0..d.points)
        .map(|i| {
            let name = model.point_name(i);
            let mut p = Map::new();
            p.insert("name".into(), json!(name));
            for c in ["x", "y", "z"] {
                let column = format!("{name}_{c}");
                let values = col(&column).unwrap_or_default();
                let planar = c == "z" && values.iter().all(|v| v.abs() <= 1e-9);
                spatial |= c == "z" && !planar;
                if !planar {
                    p.insert(c.into(), compact::series(values, &keep));
                }
            }
            point_columns.extend(["x", "y", "z", "vx", "vy", "vz"].map(|c| format!("{name}_{c}")));
            Value::Object(p)
        })
        .collect();

    let groups = groups(run, &keep, &point_columns);
    let pairs = |v: Vec<(usize, usize)>| -> Value { v.into_iter().map(|(a, b)| json!([a, b])).collect() };
    let (t0, t_end, dt) = run.grid;
    let last = run.table.column("t").and_then(|c| c.last().copied()).unwrap_or(t0);
    json!({
        "format": 1,
        "name": model.name(),
        "description": shape::description(model),
        "file": model.file(),
        "summary": if run.table.is_empty() {
            format!("no step tracked from t = {} s", crate::args::show(t0))
        } else {
            format!(
                "tracked from t = {} to {} s at dt = {} s: {} steps, max|G| = {:.3e}",
                crate::args::show(t0),
                crate::args::show(last),
                crate::args::show(dt),
                run.table.len(),
                run.max_residual
            )
        },
        "t0": t0,
        "t_end_requested": t_end,
        "dt": dt,
        "steps": run.table.len(),
        "every": every,
        "t": t,
        "spatial": spatial,
        "points": points,
        "segments": pairs(shape::construction_links(model)),
        "loops": pairs(shape::loop_links(model)),
        "trails": trails(run, &keep),
        "groups": groups,
        "events": run.events,
        "stopped": run.stopped,
        "complete": run.stopped.is_none(),
        "warnings": run.warnings,
    })
}

/// The series in groups: coordinates, velocities, inputs, angles (`*_deg` outputs), other
/// outputs, constraint error, condition number, then every other column grouped by its name
/// (tensions, powers, the rest). Point columns and accelerations are left out.
fn groups(run: &RunView, keep: &[usize], point_columns: &[String]) -> Value {
    let model = run.model;
    let d = model.dims();
    let coords: Vec<&str> = (0..d.n).map(|i| model.coord_name(i)).collect();
    let inputs: Vec<&str> = (0..d.inputs).map(|i| model.input_name(i)).collect();
    let outputs: Vec<&str> = (0..d.outputs).map(|i| model.output_name(i)).collect();
    let mut groups = [
        ("Coordinates", "rad or m", false),
        ("Velocities", "rad/s or m/s", false),
        ("Inputs (drivers)", "rad or m", false),
        ("Angles", "deg", false),
        ("Outputs", "as named", false),
        ("Constraint error max|G|", "", true),
        ("Condition number of J", "", true),
        ("Tensions", "N", false),
        ("Powers", "W", false),
        ("Other columns", "", false),
    ]
    .map(|(title, unit, log)| Group { title, unit, log, series: Vec::new() });
    for (name, values) in &run.table.columns {
        let n = name.as_str();
        let stem = n.strip_suffix("_dot");
        let k = if n == "t"
            || n == "iterations"
            || n.ends_with("_ddot")
            || point_columns.iter().any(|p| p == n)
        {
            continue;
        } else if coords.contains(&n) {
            0
        } else if stem.is_some_and(|s| coords.contains(&s)) {
            1
        } else if inputs.contains(&n) {
            2
        } else if outputs.contains(&n) {
            if n.ends_with("_deg") {
                3
            } else {
                4
            }
        } else if n == "residual" {
            5
        } else if n == "cond" {
            6
        } else if n.contains("tension") {
            7
        } else if n.contains("power") {
            8
        } else {
            9
        };
        groups[k].series.push((name.clone(), compact::series(values, keep)));
    }
    groups
        .into_iter()
        .filter(|g| !g.series.is_empty())
        .map(|g| {
            let series: Vec<Value> =
                g.series.into_iter().map(|(name, y)| json!({"name": name, "y": y})).collect();
            json!({"title": g.title, "unit": g.unit, "log": g.log, "series": series})
        })
        .collect()
}

/// The points whose trails are on at first: the one that travels farthest, and the last one
/// declared that moves (a model ends with its end effector: the bucket of a dragline).
fn trails(run: &RunView, keep: &[usize]) -> Value {
    let model = run.model;
    let lengths: Vec<f64> = (0..model.dims().points)
        .map(|i| {
            let name = model.point_name(i);
            let c: Vec<&[f64]> =
                ["x", "y", "z"].iter().filter_map(|a| run.table.column(&format!("{name}_{a}"))).collect();
            keep.windows(2)
                .map(|w| c.iter().map(|v| (v[w[1]] - v[w[0]]).powi(2)).sum::<f64>().sqrt())
                .filter(|l| l.is_finite())
                .sum()
        })
        .collect();
    let moving = |i: &usize| lengths[*i] > 1e-9;
    let farthest = (0..lengths.len()).filter(moving).max_by(|&a, &b| lengths[a].total_cmp(&lengths[b]));
    let last = (0..lengths.len()).rev().find(moving);
    let mut list: Vec<usize> = farthest.into_iter().chain(last).collect();
    list.dedup();
    json!(list)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track;
    use dragline::TimeGrid;

    fn fourbar_run() -> (Model, track::TrackRun) {
        let file = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../models/fourbar.loop"));
        let model = crate::args::load(file).unwrap();
        let mut inputs = dragline::SplineInputs { splines: Vec::new() };
        let mut q0 = vec![0.0; 2];
        dragline::Describe::initial_guess(&model, &mut q0);
        let opts = track::options(&model, false, false);
        let result = track::compute(&model, &mut inputs, &TimeGrid::new(0.0, 0.5, 0.1), &q0, &opts);
        (model, result)
    }

    fn view(model: &Model, table: &Table) -> Value {
        let events = json!([]);
        build(&RunView {
            model,
            table,
            events: &events,
            stopped: None,
            warnings: Vec::new(),
            grid: (0.0, 0.5, 0.1),
            max_residual: 0.0,
        })
    }

    fn titles(data: &Value) -> Vec<(String, Vec<String>)> {
        data["groups"]
            .as_array()
            .unwrap()
            .iter()
            .map(|g| {
                let names =
                    g["series"].as_array().unwrap().iter().map(|s| s["name"].as_str().unwrap().to_string());
                (g["title"].as_str().unwrap().to_string(), names.collect())
            })
            .collect()
    }

    #[test]
    fn any_named_column_is_a_series() {
        let (model, mut result) = fourbar_run();
        let rows = result.table.len();
        result.table.add_column("hoist_tension", vec![1.0; rows]);
        result.table.add_column("drag_power", vec![2.0; rows]);
        result.table.add_column("slack", vec![3.0; rows]);
        let groups = titles(&view(&model, &result.table));
        let find = |t: &str| groups.iter().find(|g| g.0 == t).map(|g| g.1.clone());
        assert_eq!(find("Coordinates").unwrap(), ["theta3", "theta4"]);
        assert_eq!(find("Velocities").unwrap(), ["theta3_dot", "theta4_dot"]);
        assert_eq!(find("Inputs (drivers)").unwrap(), ["theta2"]);
        assert_eq!(find("Angles").unwrap(), ["transmission_deg"]);
        assert_eq!(find("Tensions").unwrap(), ["hoist_tension"]);
        assert_eq!(find("Powers").unwrap(), ["drag_power"]);
        assert_eq!(find("Other columns").unwrap(), ["slack"]);
        // point columns are the drawing's, accelerations and iterations are left out
        let all: Vec<String> = groups.iter().flat_map(|g| g.1.clone()).collect();
        assert!(!all
            .iter()
            .any(|n| n.ends_with("_ddot") || n.starts_with("A_") || n == "iterations" || n == "t"));
    }

    #[test]
    fn points_are_the_table_columns_at_six_digits() {
        let (model, result) = fourbar_run();
        let data = view(&model, &result.table);
        let b = &data["points"][3];
        assert_eq!(b["name"], "B");
        assert!(b["z"].is_null(), "a planar point has no z");
        let x = result.table.column("B_x").unwrap();
        for (i, v) in b["x"].as_array().unwrap().iter().enumerate() {
            assert!((v.as_f64().unwrap() - x[i]).abs() <= 5e-6 * x[i].abs(), "{v} vs {}", x[i]);
        }
        // the trails on at first: the point that travels farthest, and the last that moves (B)
        let length = |p: &str| {
            let (x, y) = (
                result.table.column(&format!("{p}_x")).unwrap(),
                result.table.column(&format!("{p}_y")).unwrap(),
            );
            (1..x.len()).map(|i| (x[i] - x[i - 1]).hypot(y[i] - y[i - 1])).sum::<f64>()
        };
        let expected = if length("A") > length("B") { json!([2, 3]) } else { json!([3]) };
        assert_eq!(data["trails"], expected);
    }
}
