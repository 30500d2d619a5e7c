//! No silent wrong answer (issue 12, items 2-4, 6 and the output rules): a singular `solve`, an
//! integration past the end of the solution set, an equilibrium's multipliers from the file
//! alone, a contradictory row in `check`, two outputs naming one file, a FIFO nobody reads.

use crate::common::*;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn json(o: &std::process::Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", stdout(o)))
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

/// A four-bar whose crank angle is a coordinate, closed by the loop and by the distance |A B|
/// that the loop implies: square (3 x 3) and rank 2 wherever the loop closes. From these
/// guesses Newton converges (condition estimate 1.5e13) without its LU seeing the singularity.
const IMPLIED: &str = include_str!("../../../tests/models/implied_fourbar.loop");

#[test]
fn solve_at_a_rank_deficient_root_is_singular_with_exit_1() {
    let dir = scratch("trust-singular");
    let file = write(&dir, "implied.loop", IMPLIED);
    let o = dragline(&["solve", s(&file)]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}\n{}", stdout(&o));
    assert!(err.contains("singular") && err.contains("rank 2 of 3"), "{err}");
    assert!(err.contains("dependent: cosines"), "{err}");
    assert!(!stdout(&o).contains("qd ="), "no velocities printed: {}", stdout(&o));
    let o = dragline(&["solve", s(&file), "--json"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(v["singular"], true, "{v}");
    assert!(v["qd"].is_null() && v["qdd"].is_null(), "{v}");
    assert_eq!(v["dependent"], serde_json::json!(["cosines"]), "{v}");
    assert_eq!(v["events"][0]["kind"], "singular", "{v}");
    // the configuration reported closes the loop: B - (O4 + c e4) = 0 by hand
    let q = floats(&v["q"]);
    let (a, b, c, d) = (0.05, 0.20, 0.15, 0.18);
    let bx = a * q[0].cos() + b * q[1].cos() - d - c * q[2].cos();
    let by = a * q[0].sin() + b * q[1].sin() - c * q[2].sin();
    assert!(bx.abs() < 1e-10 && by.abs() < 1e-10, "{bx} {by}");
    // a regular configuration still solves, with velocities
    let o = dragline(&["solve", "models/fourbar.loop", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(json(&o)["singular"], false);
}

#[test]
fn check_calls_an_unsatisfiable_row_contradictory_not_dependent() {
    let dir = scratch("trust-contradictory");
    let text = std::fs::read_to_string("../models/fourbar.loop")
        .or_else(|_| std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../models/fourbar.loop")))
        .unwrap();
    let file = write(&dir, "pinned.loop", &format!("{text}\nconstraint pin: theta4 = 3.0\n"));
    let o = dragline(&["check", s(&file), "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(v["dependent"], serde_json::json!([]), "{v}");
    assert_eq!(v["contradictory"][0]["name"], "pin", "{v}");
    // the four-bar at t = 0 (crank along +x): triangle A O4 B with sides 0.13, c, b; the angle
    // phi at O4 by the law of cosines, theta4 = pi - phi (B above the ground line)
    let (a, b, c, d) = (0.05f64, 0.20f64, 0.15f64, 0.18f64);
    let ao4 = d - a;
    let phi = ((ao4 * ao4 + c * c - b * b) / (2.0 * ao4 * c)).acos();
    let expected = std::f64::consts::PI - phi - 3.0;
    let got = v["contradictory"][0]["residual"].as_f64().unwrap();
    assert!((got - expected).abs() < 1e-8, "{got} vs {expected}");
    let o = dragline(&["check", s(&file)]);
    assert!(stdout(&o).contains("contradictory: pin"), "{}", stdout(&o));
    assert!(!stdout(&o).contains("dependent"), "{}", stdout(&o));
    // a redundant row is still dependent
    let o = dragline(&["check", "models/dragline_eq3.loop", "--json"]);
    let v = json(&o);
    assert_eq!(v["dependent"], serde_json::json!(["eq3"]), "{v}");
    assert_eq!(v["contradictory"], serde_json::json!([]), "{v}");
}

#[test]
fn integrate_past_the_end_of_the_solution_set_stops_with_exit_1() {
    let dir = scratch("trust-integrate");
    let file = write(&dir, "sqrt.loop", "mechanism ending\ncoord x = 1\nconstraint c: sqrt(x) = 1 - t\n");
    let csv = dir.join("out.csv");
    let o = dragline(&[
        "integrate",
        s(&file),
        "--alpha",
        "10",
        "--beta",
        "25",
        "--t-end",
        "2",
        "--dt",
        "0.01",
        "--csv",
        s(&csv),
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}\n{}", stdout(&o));
    assert!(err.contains("integration stopped at t = "), "{err}");
    // the points kept are on the solution x = (1 - t)^2, and end before t = 1
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let (it, ix) =
        (head.iter().position(|h| *h == "t").unwrap(), head.iter().position(|h| *h == "x").unwrap());
    let rows: Vec<(f64, f64)> = lines
        .map(|l| {
            let c: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (c[it], c[ix])
        })
        .collect();
    let last = rows.last().unwrap().0;
    assert!(rows.len() > 50 && last < 1.0, "{} rows to t = {last}", rows.len());
    for (t, x) in &rows {
        assert!((x - (1.0 - t).powi(2)).abs() < 1e-6, "t = {t}: x = {x}");
    }
    // the JSON summary says so too
    let o = dragline(&[
        "integrate",
        s(&file),
        "--alpha",
        "10",
        "--beta",
        "25",
        "--t-end",
        "2",
        "--dt",
        "0.01",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let v = json(&o);
    assert_eq!(v["complete"], false, "{v}");
    assert!(v["max_residual"].as_f64().unwrap() < 1e-6, "{v}");
    // a bad limit is a usage error
    let o = dragline(&[
        "integrate",
        s(&file),
        "--alpha",
        "10",
        "--beta",
        "25",
        "--t-end",
        "2",
        "--dt",
        "0.01",
        "--max-residual",
        "0",
    ]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn the_papers_inconsistent_start_still_runs_to_the_end() {
    let o = dragline(&[
        "integrate",
        "models/dragline.loop",
        "--alpha",
        "6",
        "--beta",
        "9",
        "--t-end",
        "10",
        "--dt",
        "0.01",
        "--as-given",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(v["points"], 1001, "{v}");
    assert!(v["max_residual"].as_f64().unwrap() > 9.0, "starts far off: {v}");
}

#[test]
fn an_equilibrium_with_free_multipliers_solves_from_the_file_alone() {
    let dir = scratch("trust-rope");
    let file = write(
        &dir,
        "rope.loop",
        "mechanism hanging_point\nparam L = 2\ncoord x = 0.3\ncoord y = -1.5\ncoord z = 0.2\n\
         point A = (0, 0, 0)\npoint P = (x, y, z)\nconstraint rope: dist(A, P) = L\n\
         equilibrium hanging: minimize y(P)\n",
    );
    let o = dragline(&["solve", s(&file), "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v = json(&o);
    // lowest point of the sphere |P| = L: (0, -L, 0); dV/dy = 1 = lambda y/|P| * (-1) ... lambda = 1
    let names: Vec<&str> = v["coords"].as_array().unwrap().iter().map(|x| x.as_str().unwrap()).collect();
    let q = floats(&v["q"]);
    let at = |n: &str| q[names.iter().position(|x| *x == n).unwrap()];
    assert!(at("x").abs() < 1e-12 && (at("y") + 2.0).abs() < 1e-12 && at("z").abs() < 1e-12, "{q:?}");
    assert!((at("lambda.rope") - 1.0).abs() < 1e-12, "{q:?}");
}

#[test]
fn two_outputs_naming_one_file_are_refused_before_writing() {
    let dir = scratch("trust-collide");
    let run = |a: &str, b: &str| {
        dragline(&[
            "track",
            "models/fourbar.loop",
            "--t-end",
            "0.1",
            "--dt",
            "0.05",
            "--csv",
            a,
            "--json-out",
            b,
        ])
    };
    let x = dir.join("x");
    let spellings = [
        (s(&x).to_string(), s(&x).to_string()),
        (s(&x).to_string(), format!("{}/./x", s(&dir))),
        (s(&x).to_string(), format!("{}/../{}/x", s(&dir), dir.file_name().unwrap().to_str().unwrap())),
    ];
    for (a, b) in &spellings {
        let o = run(a, b);
        assert_eq!(o.status.code(), Some(3), "{a} {b}: {}", stderr(&o));
        assert!(!x.exists(), "nothing written for {a} {b}");
    }
    // through a symlink, dangling and then to an existing file (kept as it was)
    std::os::unix::fs::symlink(&x, dir.join("link")).unwrap();
    let o = run(s(&dir.join("link")), s(&x));
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(!x.exists());
    std::fs::write(&x, "keep").unwrap();
    let o = run(s(&x), s(&dir.join("link")));
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("names the same file"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&x).unwrap(), "keep");
    // a hard link and --plot count too
    std::fs::hard_link(&x, dir.join("hard")).unwrap();
    let o = dragline(&[
        "track",
        "models/fourbar.loop",
        "--t-end",
        "0.1",
        "--dt",
        "0.05",
        "--plot",
        s(&x),
        "--csv",
        s(&dir.join("hard")),
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&x).unwrap(), "keep");
    // distinct files and /dev/null twice are fine
    let o = run(s(&dir.join("a.csv")), s(&dir.join("a.json")));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = run("/dev/null", "/dev/null");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn a_fifo_output_that_nobody_reads_is_refused_with_exit_3() {
    let dir = scratch("trust-fifo");
    let fifo = dir.join("out.fifo");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let mut child = Command::new(env!("CARGO_BIN_EXE_dragline"))
        .args(["track", "models/fourbar.loop", "--t-end", "0.1", "--dt", "0.05", "--csv", s(&fifo)])
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let status = loop {
        if let Some(st) = child.try_wait().unwrap() {
            break Some(st);
        }
        if start.elapsed() > Duration::from_secs(20) {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let status = status.expect("no hang on a FIFO without a reader");
    assert_eq!(status.code(), Some(3));
    let mut err = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
    assert!(err.contains("no process reads"), "{err}");
}

#[test]
fn one_input_given_twice_is_a_usage_error() {
    let dir = scratch("trust-input-twice");
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../models/fourbar.loop")).unwrap();
    let model =
        write(&dir, "sup.loop", &text.replace("input theta2(t) = 2*pi*t", "input theta2(t) supplied"));
    let data = write(&dir, "th.csv", "t,value\n0,0\n0.5,3.14159\n1,6.28318\n");
    let arg = format!("theta2={}", s(&data));
    let o = dragline(&["track", s(&model), "--t-end", "1", "--dt", "0.1", "--input", &arg, "--input", &arg]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("more than once"), "{}", stderr(&o));
}
