//! `dragline view` and the viewer inside `report`: the data the page embeds, read back out of
//! the HTML, against closed forms, against `track --json`, and its size.

use crate::common::{dragline, scratch, stderr, stdout};
use serde_json::Value;
use std::path::Path;

/// The page's data (`<script type="application/json" id="dragline-data">`), as JSON.
fn page_data(html: &Path) -> Value {
    let text = std::fs::read_to_string(html).unwrap();
    let tag = "id=\"dragline-data\">";
    let start = text.find(tag).expect("the page holds its data") + tag.len();
    let end = start + text[start..].find("</script>").unwrap();
    serde_json::from_str(&text[start..end]).unwrap()
}

/// Runs `view` to a page in `dir` and reads its data back; exit 0 expected.
fn view(dir: &Path, name: &str, args: &[&str]) -> (Value, u64) {
    let out = dir.join(format!("{name}.html"));
    let mut all = vec!["view"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--out", out.to_str().unwrap()]);
    let o = dragline(&all);
    assert!(o.status.success(), "{}\n{}", stdout(&o), stderr(&o));
    (page_data(&out), std::fs::metadata(&out).unwrap().len())
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

/// A point's (x, y, z) paths by name (z zero when the page leaves it out).
fn point(data: &Value, name: &str) -> [Vec<f64>; 3] {
    let p = data["points"].as_array().unwrap().iter().find(|p| p["name"] == name).unwrap();
    let x = numbers(&p["x"]);
    let z = if p["z"].is_null() { vec![0.0; x.len()] } else { numbers(&p["z"]) };
    [x, numbers(&p["y"]), z]
}

fn index(data: &Value, name: &str) -> u64 {
    data["points"].as_array().unwrap().iter().position(|p| p["name"] == name).unwrap() as u64
}

/// Six significant digits: the page's numbers are within 5e-6 relative of the run's (and an
/// absolute floor for values near zero).
fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-5 * scale
}

#[test]
fn fourbar_crank_and_link_lengths_follow_the_closed_form() {
    let dir = scratch("view-fourbar");
    let (data, _) = view(&dir, "fourbar", &["models/fourbar.loop", "--t-end", "2", "--dt", "0.01"]);
    let t = numbers(&data["t"]);
    assert_eq!(t.len(), 201);
    assert_eq!(data["spatial"], false);
    let [ax, ay, _] = point(&data, "A");
    let [bx, by, _] = point(&data, "B");
    let (o4x, o4y) = (0.18, 0.0);
    for i in 0..t.len() {
        let angle = 2.0 * std::f64::consts::PI * t[i];
        assert!(
            close(ax[i], 0.05 * angle.cos(), 0.05) && close(ay[i], 0.05 * angle.sin(), 0.05),
            "A at t = {}",
            t[i]
        );
        let coupler = (bx[i] - ax[i]).hypot(by[i] - ay[i]);
        let rocker = (bx[i] - o4x).hypot(by[i] - o4y);
        assert!(close(coupler, 0.20, 1.0) && close(rocker, 0.15, 1.0), "|AB| = {coupler}, |O4B| = {rocker}");
    }
    // the drawing's links: each point to its parent, and the loop closed from B to O4
    let (o2, o4, a, b) = (index(&data, "O2"), index(&data, "O4"), index(&data, "A"), index(&data, "B"));
    assert_eq!(data["segments"], serde_json::json!([[o2, o4], [o2, a], [a, b]]));
    assert_eq!(data["loops"], serde_json::json!([[b, o4]]));
    assert_eq!(data["complete"], true);
}

#[test]
fn swing_boom_point_turns_about_the_vertical() {
    let dir = scratch("view-swing");
    let (data, _) = view(&dir, "swing", &["models/dragline_swing.loop", "--t-end", "10", "--dt", "0.05"]);
    assert_eq!(data["spatial"], true);
    let t = numbers(&data["t"]);
    let [x, y, z] = point(&data, "C1");
    // C1 in the house frame: (L11 + (L5 + L6) cos q2, L0 + (L5 + L6) sin q2, 0), the house
    // turned by q1(t) = -80 deg * t / 10 about y
    let q2 = 32f64.to_radians();
    let (r, h) = (2.29 + 91.4 * q2.cos(), 7.0 + 91.4 * q2.sin());
    for i in 0..t.len() {
        let q1 = (-80.0 * t[i] / 10.0).to_radians();
        assert!(close(x[i], r * q1.cos(), r), "x at t = {}: {} vs {}", t[i], x[i], r * q1.cos());
        assert!(close(y[i], h, h), "y at t = {}", t[i]);
        assert!(close(z[i], -r * q1.sin(), r), "z at t = {}: {} vs {}", t[i], z[i], -r * q1.sin());
    }
}

#[test]
fn events_are_those_of_track_json() {
    let dir = scratch("view-events");
    for model in ["models/dragline.loop", "models/dragline_fixed_hoist.loop"] {
        let args = [model, "--t-end", "10", "--dt", "0.05"];
        let (data, _) = view(&dir, "events", &args);
        let mut track = vec!["track", "--json"];
        track.extend_from_slice(&args);
        let summary: Value = serde_json::from_slice(&dragline(&track).stdout).unwrap();
        assert!(!summary["events"].as_array().unwrap().is_empty(), "{model} has events");
        assert_eq!(data["events"], summary["events"], "{model}");
        assert_eq!(data["stopped"], summary["stopped"], "{model}");
    }
}

/// Whether `dragline dynamics` takes the model (it refuses one without bodies with exit 2).
fn dynamic(file: &str) -> bool {
    dragline(&["dynamics", file, "--t-end", "0", "--dt", "0.1", "--json"]).status.code() != Some(2)
}

/// A plotted series of the page by name.
fn series(data: &Value, name: &str) -> Vec<f64> {
    let groups = data["groups"].as_array().unwrap();
    let s = groups.iter().flat_map(|g| g["series"].as_array().unwrap()).find(|s| s["name"] == name);
    numbers(&s.unwrap_or_else(|| panic!("no series {name}"))["y"])
}

#[test]
fn a_model_with_bodies_shows_its_tensions_reactions_and_powers() {
    let dir = scratch("view-dynamics");
    let args = ["models/dragline_dynamics.loop", "--t-end", "10", "--dt", "0.1"];
    let (data, _) = view(&dir, "dig", &args);
    // section 7's independent Newton-Euler balance at t = 0: T_h 617.9 kN, T_d 336.1 kN,
    // N -246.3 kN (the bank would pull: the face_contact interval starts there)
    let (th, td, n) =
        (series(&data, "hoist_tension"), series(&data, "drag_tension"), series(&data, "face_force"));
    assert!((th[0] - 617.9e3).abs() < 0.1e3 && (td[0] - 336.1e3).abs() < 0.1e3, "{} {}", th[0], td[0]);
    assert!((n[0] + 246.3e3).abs() < 0.1e3, "{}", n[0]);
    for name in ["hoist_power", "drag_power", "kinetic_energy", "potential_energy"] {
        assert_eq!(series(&data, name).len(), 101, "{name}");
    }
    let events = data["events"].as_array().unwrap();
    let contact = events.iter().find(|e| e["name"] == "face_contact").expect("the face_contact interval");
    assert!((contact["t_start"].as_f64().unwrap()).abs() < 1e-12, "{contact}");
    assert!((contact["t_end"].as_f64().unwrap() - 0.5278836958).abs() < 1e-6, "{contact}");
    // the page's columns are the `dynamics` run's, to the page's six digits
    let csv = dir.join("dig.csv");
    let mut all = vec!["dynamics"];
    all.extend_from_slice(&args);
    all.extend_from_slice(&["--csv", csv.to_str().unwrap()]);
    assert!(dragline(&all).status.success());
    let text = std::fs::read_to_string(&csv).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let k = header.iter().position(|h| *h == "hoist_tension").unwrap();
    let column: Vec<f64> =
        text.lines().skip(1).map(|l| l.split(',').nth(k).unwrap().parse().unwrap()).collect();
    assert_eq!(column.len(), th.len());
    let peak = column.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    assert!(
        column.iter().zip(&th).all(|(a, b)| close(*a, *b, peak)),
        "the page's hoist_tension is the run's"
    );
}

#[test]
fn the_ten_second_dig_at_ten_milliseconds_is_under_a_megabyte() {
    let dir = scratch("view-size");
    let (data, bytes) = view(&dir, "dig", &["models/dragline.loop", "--t-end", "10", "--dt", "0.01"]);
    assert_eq!(data["steps"], 1001);
    assert!(bytes < 1 << 20, "{bytes} bytes");
}

#[test]
fn a_run_that_stops_at_its_start_gives_a_page_that_says_why() {
    let dir = scratch("view-eq3");
    let (data, _) = view(&dir, "eq3", &["models/dragline_eq3.loop", "--t-end", "10", "--dt", "0.05"]);
    assert_eq!(data["complete"], false);
    assert!(data["t"].as_array().unwrap().len() <= 1);
    let stopped = data["stopped"].as_str().unwrap();
    assert!(stopped.contains("singular"), "{stopped}");
}

#[test]
fn report_embeds_the_same_viewer_data() {
    let dir = scratch("view-report");
    let o = dragline(&[
        "report",
        "models/fourbar.loop",
        "--t-end",
        "1",
        "--dt",
        "0.02",
        "--out",
        dir.join("r").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let embedded = page_data(&dir.join("r/index.html"));
    let (data, _) = view(&dir, "fourbar", &["models/fourbar.loop", "--t-end", "1", "--dt", "0.02"]);
    assert_eq!(embedded, data);
    assert!(dir.join("r/coordinates.svg").exists(), "the report keeps its figures");
}

#[test]
fn a_long_run_is_thinned_and_keeps_its_last_step() {
    let dir = scratch("view-thin");
    let (data, _) = view(&dir, "long", &["models/fourbar.loop", "--t-end", "30", "--dt", "0.001"]);
    assert_eq!(data["steps"], 30_001);
    let every = data["every"].as_u64().unwrap() as usize;
    let t = numbers(&data["t"]);
    assert!(every == 2 && t.len() <= 20_001, "every {every}, {} frames", t.len());
    assert!(close(*t.last().unwrap(), 30.0, 30.0));
    let [ax, ay, _] = point(&data, "A");
    for (k, &tk) in t.iter().enumerate() {
        let grid = (k * every).min(30_000) as f64 * 0.001;
        assert!(close(tk, grid, 30.0), "frame {k} at t = {tk}, not {grid}");
        let angle = 2.0 * std::f64::consts::PI * grid;
        assert!(close(ax[k], 0.05 * angle.cos(), 0.05) && close(ay[k], 0.05 * angle.sin(), 0.05));
    }
}

#[test]
fn track_flags_reach_view_and_bad_arguments_are_usage_errors() {
    let dir = scratch("view-args");
    // --stop-on-bound is track's: the dig stops at its hoist-rope bound, and the page says so
    let (data, _) =
        view(&dir, "stop", &["models/dragline.loop", "--t-end", "10", "--dt", "0.05", "--stop-on-bound"]);
    assert_eq!(data["complete"], false);
    assert!(data["stopped"].as_str().unwrap().contains("bound"), "{}", data["stopped"]);
    let csv = dir.join("run.csv");
    view(
        &dir,
        "csv",
        &["models/fourbar.loop", "--t-end", "1", "--dt", "0.1", "--csv", csv.to_str().unwrap()],
    );
    assert_eq!(std::fs::read_to_string(&csv).unwrap().lines().count(), 12, "track's --csv works in view");
    for bad in [
        vec!["view", "models/fourbar.loop", "--t-end", "1", "--dt", "0.1"],
        vec!["view", "models/fourbar.loop", "--t-end", "1", "--dt", "0", "--out", "x.html"],
        vec!["view", "models/nope.loop", "--t-end", "1", "--dt", "0.1", "--out", "x.html"],
    ] {
        let o = dragline(&bad);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", stderr(&o));
    }
}

#[test]
fn every_shipped_model_gives_consistent_page_data() {
    let dir = scratch("view-all");
    let mut models: Vec<_> = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../models"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "loop"))
        .collect();
    models.sort();
    assert!(models.len() >= 10);
    for path in &models {
        let file = format!("models/{}", path.file_name().unwrap().to_str().unwrap());
        let check: Value = serde_json::from_slice(&dragline(&["check", "--json", &file]).stdout).unwrap();
        if check["dof"].as_i64() != Some(0) {
            continue; // `view` tracks: free degrees of freedom are `simulate`'s
        }
        let args = [file.as_str(), "--t-end", "2", "--dt", "0.1"];
        let (data, _) = view(&dir, "all", &args);
        let names: Vec<&Value> = data["points"].as_array().unwrap().iter().map(|p| &p["name"]).collect();
        assert_eq!(names, check["points"].as_array().unwrap().iter().collect::<Vec<_>>(), "{file}");
        let frames = data["t"].as_array().unwrap().len();
        for p in data["points"].as_array().unwrap() {
            for c in ["x", "y", "z"] {
                assert!(
                    p[c].is_null() || p[c].as_array().unwrap().len() == frames,
                    "{file}: {}_{c}",
                    p["name"]
                );
            }
        }
        for pair in data["segments"].as_array().unwrap().iter().chain(data["loops"].as_array().unwrap()) {
            assert!(
                pair.as_array().unwrap().iter().all(|i| (i.as_u64().unwrap() as usize) < names.len()),
                "{file}"
            );
        }
        // a model with bodies is viewed with its inverse dynamics: its events are `dynamics`'
        let sub = if dynamic(&file) { "dynamics" } else { "track" };
        let mut track = vec![sub, "--json"];
        track.extend_from_slice(&args);
        let summary: Value = serde_json::from_slice(&dragline(&track).stdout).unwrap();
        assert_eq!(data["events"], summary["events"], "{file}");
        assert_eq!(data["steps"], summary["points"], "{file}");
    }
}
