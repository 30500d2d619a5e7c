//! `solve`, `track` and `integrate` through the real binary: files, columns, exit codes.

use crate::common::*;
use std::path::PathBuf;

/// (header, rows) of a CSV file.
fn read_csv(path: &PathBuf) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    (header, rows)
}

#[test]
fn track_writes_the_documented_columns() {
    let dir = scratch("track");
    let csv = dir.join("fourbar.csv");
    let json = dir.join("fourbar.json");
    let svg = dir.join("fourbar.svg");
    let o = dragline(&[
        "track",
        "models/fourbar.loop",
        "--t-end",
        "1",
        "--dt",
        "0.01",
        "--csv",
        csv.to_str().unwrap(),
        "--json-out",
        json.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = read_csv(&csv);
    let expected_start = [
        "t",
        "theta3",
        "theta4",
        "theta2",
        "theta3_dot",
        "theta4_dot",
        "theta3_ddot",
        "theta4_ddot",
        "transmission_deg",
        "O2_x",
        "O2_y",
        "O2_z",
        "O2_vx",
        "O2_vy",
        "O2_vz",
    ];
    assert_eq!(&header[..expected_start.len()], expected_start);
    assert_eq!(&header[header.len() - 3..], ["residual", "cond", "iterations"]);
    assert_eq!(rows.len(), 101);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for r in &rows {
        assert!(r[col("residual")] < 1e-10);
        // the loop closes in the point columns: B = O4 + c (cos theta4, sin theta4)
        let th4 = r[col("theta4")];
        assert!((r[col("B_x")] - (0.18 + 0.15 * th4.cos())).abs() < 1e-10);
        assert!((r[col("B_y")] - 0.15 * th4.sin()).abs() < 1e-10);
        assert!((r[col("theta2")] - 2.0 * std::f64::consts::PI * r[col("t")]).abs() < 1e-12);
    }
    // positions, velocities and accelerations fit together: the fifth-order Hermite relation
    // q1 - q0 = h (v0 + v1) / 2 + h^2 (a0 - a1) / 12 + O(h^5)
    let h = 0.01;
    for w in rows.windows(2) {
        for name in ["theta3", "theta4"] {
            let (c, v, a) = (col(name), col(&format!("{name}_dot")), col(&format!("{name}_ddot")));
            let dq = w[1][c] - w[0][c];
            let hermite = h * (w[0][v] + w[1][v]) / 2.0 + h * h * (w[0][a] - w[1][a]) / 12.0;
            assert!((dq - hermite).abs() < 1e-6, "{name} at t = {}: {dq} vs {hermite}", w[0][0]);
        }
    }
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["t"].as_array().unwrap().len(), 101);
    assert_eq!(v["complete"], true);
    let plot = std::fs::read_to_string(&svg).unwrap();
    assert!(plot.starts_with("<svg") && plot.contains("t [s]"));
}

#[test]
fn a_singular_run_stops_with_the_time_and_keeps_what_it_computed() {
    let dir = scratch("singular");
    let csv = dir.join("paper.csv");
    let o = dragline(&[
        "track",
        "models/dragline_paper.loop",
        "--t-end",
        "10",
        "--dt",
        "0.01",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("run stopped early") && err.contains("singular Jacobian at t = 3.7"), "{err}");
    let (_, rows) = read_csv(&csv);
    assert!(rows.len() > 300 && rows.len() < 1001, "{} rows", rows.len());
}

#[test]
fn bounds_are_reported_and_can_stop_the_run() {
    let o = dragline(&["track", "models/dragline_swing.loop", "--t-end", "1", "--dt", "0.1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("bound q8 <= 100.18 violated at t = 0.0000 s (q8 = 100.4000)"),
        "{}",
        stderr(&o)
    );
    let o =
        dragline(&["track", "models/dragline_swing.loop", "--t-end", "1", "--dt", "0.1", "--stop-on-bound"]);
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
}

#[test]
fn integrate_reports_drift_and_warnings() {
    let o = dragline(&[
        "integrate",
        "models/fourbar.loop",
        "--alpha",
        "1",
        "--beta",
        "0.25",
        "--t-end",
        "1",
        "--dt",
        "0.001",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["max_residual"].as_f64().unwrap() < 1e-8, "{v}");
    assert!(!stderr(&o).contains("warning"));
    let o = dragline(&[
        "integrate",
        "models/fourbar.loop",
        "--alpha",
        "1",
        "--beta",
        "1",
        "--t-end",
        "0.1",
        "--dt",
        "0.01",
    ]);
    assert!(stderr(&o).contains("not critically damped"), "{}", stderr(&o));
    // from the file's guesses as given (not a solution): the residual starts large
    let o = dragline(&[
        "integrate",
        "models/fourbar.loop",
        "--alpha",
        "6",
        "--beta",
        "9",
        "--t-end",
        "2",
        "--dt",
        "0.001",
        "--as-given",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["max_residual"].as_f64().unwrap() > 1e-3, "{v}");
}

#[test]
fn solve_prints_a_consistent_configuration() {
    let o = dragline(&["solve", "models/slider_crank.loop", "--t", "0.1", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let q: Vec<f64> = v["q"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let th = 2.0 * std::f64::consts::PI * 0.1;
    let s = 0.05 * th.cos() + (0.04f64 - (0.05 * th.sin()).powi(2)).sqrt();
    assert!((q[1] - s).abs() < 1e-10, "{q:?} vs {s}");
}

#[test]
fn run_arguments_are_checked() {
    let dir = scratch("args");
    let cases: &[(&[&str], i32)] = &[
        (&["track", "models/fourbar.loop", "--t-end", "1", "--dt", "0"], 2),
        (&["track", "models/fourbar.loop", "--t-end", "1", "--dt", "2"], 2),
        (&["track", "models/fourbar.loop", "--t-end", "-1", "--dt", "0.1"], 2),
        (&["track", "models/fourbar.loop", "--t-end", "1", "--dt", "nan"], 2),
        (&["track", "models/fourbar.loop", "--t-end", "1", "--dt", "0.1", "--q0", "1"], 2),
        (
            &[
                "track",
                "models/fourbar.loop",
                "--t-end",
                "1",
                "--dt",
                "0.1",
                "--csv",
                "/nonexistent/dir/x.csv",
            ],
            3,
        ),
        (&["track", "models/fourbar.loop", "--t-end", "1", "--dt", "0.1", "--csv", "models/fourbar.loop"], 2),
        (&["integrate", "models/fourbar.loop", "--alpha", "1", "--t-end", "1", "--dt", "0.1"], 2),
        (
            &[
                "integrate",
                "models/fourbar.loop",
                "--alpha",
                "1",
                "--beta",
                "x",
                "--t-end",
                "1",
                "--dt",
                "0.1",
            ],
            2,
        ),
        (&["solve", "models/fourbar.loop", "--t", "abc"], 2),
    ];
    for (args, code) in cases {
        let o = dragline(args);
        assert_eq!(o.status.code(), Some(*code), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{args:?}");
    }
    let model =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../models/fourbar.loop")).unwrap();
    assert!(model.starts_with("# Planar four-bar"), "the model file was not overwritten");
    drop(dir);
}

#[test]
fn report_writes_the_figures_and_a_page() {
    let dir = scratch("report");
    let out = dir.join("digging");
    let o = dragline(&["report", "models/dragline.loop", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let index = std::fs::read_to_string(out.join("index.html")).unwrap();
    for fig in [
        "coordinates.svg",
        "outputs.svg",
        "inputs.svg",
        "residual.svg",
        "baumgarte_residual.svg",
        "baumgarte_1_0.25_consistent.svg",
        "baumgarte_6_9_as_given.svg",
        "mechanism.svg",
    ] {
        assert!(index.contains(fig), "index.html does not show {fig}");
        let svg = std::fs::read_to_string(out.join(fig)).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"), "{fig}");
    }
    assert!(index.contains("q8 &lt;= 100.18 violated at t = 9.9134 s"), "the bound crossing is on the page");
    // the swing leaves the boom plane: two projections of the paths
    let out = dir.join("swing");
    let o = dragline(&["report", "models/dragline_swing.loop", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("path_top.svg").exists() && out.join("path_side.svg").exists());
}

#[test]
fn check_names_the_dependent_eq3() {
    let o = dragline(&["check", "models/dragline_eq3.loop", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["rank"], 2);
    assert_eq!(v["dependent"], serde_json::json!(["eq3"]));
    assert_eq!(v["diagnosed_at"]["solved"], true);
}

/// A crank turned past half a revolution (`th = w(t) = 5 t`, declared in `-pi .. pi`) and a
/// slider pushed out of its declared range (`s = 0.5 + t` in `0 .. 1`): the full turn is
/// wrapped, the partial range is reported where it is left, and both stay solutions.
#[test]
fn full_turn_ranges_wrap_and_partial_ranges_warn() {
    let dir = scratch("ranges");
    let file = dir.join("spin.loop");
    std::fs::write(
        &file,
        "mechanism spin \"a crank past half a turn, a slider past its range\"\n\
         input w(t) = 5*t\n\
         coord th = 0.1 in -pi .. pi\n\
         coord s = 0.5 in 0 .. 1\n\
         constraint turn: sin(th - w) = 0\n\
         constraint slide: s = 0.5 + t\n",
    )
    .unwrap();
    // the motion is linear in t, which RK4 integrates exactly (3e-15 at dt = 0.01)
    for (command, gains, tol) in
        [("track", &[][..], 1e-9), ("integrate", &["--alpha", "10", "--beta", "25"][..], 1e-9)]
    {
        let csv = dir.join(format!("spin_{command}.csv"));
        let json = dir.join(format!("spin_{command}.json"));
        let mut argv = vec![command, file.to_str().unwrap(), "--t-end", "1", "--dt", "0.01"];
        argv.extend_from_slice(gains);
        argv.extend(["--csv", csv.to_str().unwrap(), "--json-out", json.to_str().unwrap()]);
        let o = dragline(&argv);
        assert!(o.status.success(), "{command}: {}", stderr(&o));
        let (header, rows) = read_csv(&csv);
        let col = |name: &str| header.iter().position(|h| h == name).unwrap();
        let (th, s, t) = (col("th"), col("s"), col("t"));
        for r in &rows {
            // wrapped into [-pi, pi), and the same angle as 5 t
            assert!((-std::f64::consts::PI..std::f64::consts::PI).contains(&r[th]), "{command}: {r:?}");
            let off = r[th] - 5.0 * r[t];
            assert!(off.sin().abs() < tol && off.cos() > 0.0, "{command}: {r:?}");
        }
        assert!(rows.iter().any(|r| r[th] < -3.0) && rows.iter().any(|r| r[th] > 3.0), "{command}");
        // 5 t passes pi at t = 0.628: the first grid point past it is wrapped
        let past = rows.iter().position(|r| r[t] > std::f64::consts::PI / 5.0).unwrap();
        assert!(rows[past][th] < 0.0 && rows[past - 1][th] > 3.0, "{command}");
        // s leaves 0 .. 1 at t = 0.5: the first grid point beyond (0.51) is named
        let err = stderr(&o);
        assert!(
            err.contains("warning: coordinate s left its range 0 .. 1 at t = 0.5100 s (s = 1.0100)"),
            "{command}: {err}"
        );
        assert!(!err.contains("coordinate th"), "{command}: {err}");
        assert!(rows.iter().all(|r| (r[s] - 0.5 - r[t]).abs() < tol), "{command}");
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        assert_eq!(summary["range_warnings"].as_array().unwrap().len(), 1, "{command}");
    }
}
