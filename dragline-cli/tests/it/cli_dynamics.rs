//! `dragline dynamics` and `dragline simulate` on section 7's models: the columns, the
//! reactions against an independent Newton-Euler balance's values, the power balance from the
//! rope and load powers' own formulas against differences of the energies, the released
//! bucket's period and energy, and the reaction-bound intervals on stderr and in `events`.

use crate::common::*;
use std::collections::HashMap;

/// The columns of a CSV by name.
fn columns(path: &std::path::Path) -> HashMap<String, Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let names: Vec<String> = lines.next().unwrap().split(',').map(str::to_string).collect();
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for line in lines {
        for (c, v) in cols.iter_mut().zip(line.split(',')) {
            c.push(v.parse().unwrap());
        }
    }
    names.into_iter().zip(cols).collect()
}

#[test]
fn digging_dynamics_reports_tensions_face_force_and_a_balanced_power() {
    let dir = scratch("dig-dynamics");
    let csv = dir.join("dig.csv");
    let json = dir.join("dig.json");
    let o = dragline(&[
        "dynamics",
        "models/dragline_dynamics.loop",
        "--t-end",
        "10",
        "--dt",
        "0.002",
        "--csv",
        csv.to_str().unwrap(),
        "--json-out",
        json.to_str().unwrap(),
    ]);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    let c = columns(&csv);
    for name in [
        "t",
        "q4",
        "q5",
        "q6",
        "q7",
        "q8",
        "hoist_tension",
        "drag_tension",
        "face_force",
        "hoist_power",
        "drag_power",
        "kinetic_energy",
        "potential_energy",
        "cutting_power",
        "closure.x_force",
    ] {
        assert!(c.contains_key(name), "column {name}");
    }
    // an input that is a rope's length gets the rope's columns only
    assert!(!c.contains_key("q8_force") && !c.contains_key("q7_force"));
    let last = c["t"].len() - 1;
    // section 7's independent Newton-Euler values (kN)
    for (k, want) in [(0, [618.0, 336.0, -246.0]), (last, [97.0, 185.0, 266.0])] {
        let got = [c["hoist_tension"][k], c["drag_tension"][k], c["face_force"][k]].map(|x| x / 1e3);
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1.0, "t = {}: {got:?} vs {want:?}", c["t"][k]);
        }
    }
    // the rope powers from tension times rope speed, the cutting force's from F . v: their sum
    // is dE/dt (4th-order differences of the energy columns), to 1e-8 of the largest power
    let dt = 0.002;
    let e: Vec<f64> = (0..=last).map(|k| c["kinetic_energy"][k] + c["potential_energy"][k]).collect();
    let p: Vec<f64> =
        (0..=last).map(|k| c["hoist_power"][k] + c["drag_power"][k] + c["cutting_power"][k]).collect();
    let pmax = p.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for k in 2..last - 1 {
        let de = (-e[k + 2] + 8.0 * e[k + 1] - 8.0 * e[k - 1] + e[k - 2]) / (12.0 * dt);
        assert!((de - p[k]).abs() < 1e-8 * pmax, "t = {}: dE/dt {de} vs {}", c["t"][k], p[k]);
    }
    // the bank pulls at the start: the face-contact bound, from the start to its located return
    let line = err.lines().find(|l| l.contains("face_contact")).expect("face_contact reported");
    assert!(line.contains("violated from the start, t = 0.0000000000 s"), "{line}");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let face = v["events"].as_array().unwrap().iter().find(|e| e["name"] == "face_contact").expect("event");
    let back = face["t_end"].as_f64().unwrap();
    assert!((back - 0.5279).abs() < 1e-3, "{back}");
    // where it returns, the face force is zero (interpolated between the grid's columns)
    let k = c["t"].iter().position(|&t| t > back).unwrap();
    let (t0, t1, f0, f1) = (c["t"][k - 1], c["t"][k], c["face_force"][k - 1], c["face_force"][k]);
    let at = f0 + (f1 - f0) * (back - t0) / (t1 - t0);
    assert!(at.abs() < 1.0, "{at}");
}

#[test]
fn the_released_bucket_swings_with_constant_energy() {
    let dir = scratch("release-simulate");
    let run = |dt: &str, name: &str| {
        let csv = dir.join(name);
        let o = dragline(&[
            "simulate",
            "models/dragline_release.loop",
            "--t-end",
            "10",
            "--dt",
            dt,
            "--rtol",
            "1e-12",
            "--atol",
            "1e-12",
            "--csv",
            csv.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        (columns(&csv), stderr(&o))
    };
    let (c, err) = run("0.01", "a.csv");
    for name in [
        "t",
        "q4",
        "q5",
        "q6",
        "q8",
        "q4_dot",
        "q5_dot",
        "q6_dot",
        "q8_dot",
        "hoist_tension",
        "drag_tension",
        "kinetic_energy",
        "potential_energy",
        "residual",
        "velocity_residual",
    ] {
        assert!(c.contains_key(name), "column {name}");
    }
    let e: Vec<f64> = c["kinetic_energy"].iter().zip(&c["potential_energy"]).map(|(a, b)| a + b).collect();
    let kmax = c["kinetic_energy"].iter().fold(0.0f64, |m, &x| m.max(x));
    let drift = e.iter().fold(0.0f64, |m, x| m.max((x - e[0]).abs()));
    assert!(drift < 1e-9 * kmax, "energy drift {drift} J against a largest kinetic energy {kmax} J");
    // the period: upward crossings of q5's mid-swing value, on two grids
    let period = |c: &HashMap<String, Vec<f64>>| {
        let (t, q) = (&c["t"], &c["q5"]);
        let mid =
            (q.iter().cloned().fold(f64::MIN, f64::max) + q.iter().cloned().fold(f64::MAX, f64::min)) / 2.0;
        let ups: Vec<f64> = (1..t.len())
            .filter(|&k| q[k - 1] < mid && q[k] >= mid)
            .map(|k| t[k - 1] + (mid - q[k - 1]) / (q[k] - q[k - 1]) * (t[k] - t[k - 1]))
            .collect();
        ups[1] - ups[0]
    };
    let (fine, _) = run("0.002", "b.csv");
    let (p1, p2) = (period(&c), period(&fine));
    assert!((p1 - 5.03).abs() < 0.01, "{p1}");
    assert!((p1 - p2).abs() < 1e-3, "{p1} vs {p2}");
    // the drag rope would go slack for part of each swing: two intervals, located
    let slack: Vec<&str> = err.lines().filter(|l| l.contains("bound drag_taut")).collect();
    assert_eq!(slack.len(), 2, "{err}");
    assert!(slack.iter().all(|l| l.contains("violated from t = ") && l.contains(", to t = ")), "{slack:?}");
}

#[test]
fn dynamics_needs_a_body_and_simulate_free_coordinates() {
    let o = dragline(&["dynamics", "models/dragline.loop", "--t-end", "1", "--dt", "0.1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("needs a dynamic model"), "{}", stderr(&o));
    let o = dragline(&["simulate", "models/dragline_dynamics.loop", "--t-end", "1", "--dt", "0.1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("leave none of the 5 coordinates free"), "{}", stderr(&o));
}
