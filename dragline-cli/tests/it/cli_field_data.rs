//! `--input NAME=FILE.csv`: tabulated rope lengths through a C2 spline reproduce the run with
//! the symbolic drivers, and bad data files are rejected with their line.

use crate::common::*;
use std::path::{Path, PathBuf};

fn column(path: &Path, name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let k = lines.next().unwrap().split(',').position(|h| h == name).unwrap();
    lines.map(|l| l.split(',').nth(k).unwrap().parse().unwrap()).collect()
}

/// The shipped model with its two drivers turned into supplied inputs.
fn supplied_copy(model: &str, dir: &Path) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let src = std::fs::read_to_string(root.join(model)).unwrap();
    let src = src
        .replace("input q7(t) = 75 - 1.32*t", "input q7(t) supplied")
        .replace("input q8(t) = 75 + 2.54*t", "input q8(t) supplied");
    assert_eq!(src.matches("supplied").count(), 2, "both drivers found in {model}");
    let path = dir.join("supplied.loop");
    std::fs::write(&path, src).unwrap();
    path
}

fn samples(dir: &Path, name: &str, f: impl Fn(f64) -> f64) -> PathBuf {
    let mut text = String::from("t,value\n");
    for k in 0..=40 {
        let t = 0.25 * k as f64;
        text.push_str(&format!("{t},{}\n", f(t)));
    }
    let path = dir.join(format!("{name}.csv"));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn tabulated_drivers_reproduce_the_symbolic_run() {
    let dir = scratch("field");
    let model = "models/dragline.loop";
    let copy = supplied_copy(model, &dir);
    let q7 = samples(&dir, "q7", |t| 75.0 - 1.32 * t);
    let q8 = samples(&dir, "q8", |t| 75.0 + 2.54 * t);
    let (symbolic, tabulated) = (dir.join("symbolic.csv"), dir.join("tabulated.csv"));
    // the 10 s digging phase of the Marion 7800
    let o = dragline(&["track", model, "--t-end", "10", "--dt", "0.01", "--csv", symbolic.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let q7_arg = format!("q7={}", q7.display());
    let q8_arg = format!("q8={}", q8.display());
    let o = dragline(&[
        "track",
        copy.to_str().unwrap(),
        "--t-end",
        "10",
        "--dt",
        "0.01",
        "--input",
        &q7_arg,
        "--input",
        &q8_arg,
        "--csv",
        tabulated.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for name in ["q4", "q5", "q6", "q4_dot", "q6_ddot", "q7", "q8", "bucket_x", "bucket_y"] {
        let (a, b) = (column(&symbolic, name), column(&tabulated, name));
        assert_eq!(a.len(), b.len());
        let worst = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-8, "{name}: worst difference {worst:e}");
    }
}

#[test]
fn input_data_problems_are_usage_errors() {
    let dir = scratch("field-bad");
    let copy = supplied_copy("models/dragline_paper.loop", &dir);
    let good = samples(&dir, "q7", |t| 75.0 - 1.32 * t);
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "t,value\n0,75\n0.5,x\n").unwrap();
    let model = copy.to_str().unwrap();
    let q7 = format!("q7={}", good.display());
    let bad_q8 = format!("q8={}", bad.display());
    let short_q8 = format!("q8={}", good.display());
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["track", model, "--t-end", "1", "--dt", "0.1"], "give their data with --input"),
        (vec!["track", model, "--t-end", "1", "--dt", "0.1", "--input", &q7], "q8"),
        (
            vec!["track", model, "--t-end", "1", "--dt", "0.1", "--input", &q7, "--input", &bad_q8],
            "bad.csv:3: error: `x` is not a number",
        ),
        (
            vec!["track", model, "--t-end", "12", "--dt", "0.1", "--input", &q7, "--input", &short_q8],
            "covers t = 0 .. 10 s",
        ),
        (
            vec!["track", model, "--t-end", "1", "--dt", "0.1", "--input", "nope=x.csv"],
            "not an input the model declares",
        ),
    ];
    for (args, expected) in cases {
        let o = dragline(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(expected), "{args:?}: {}", stderr(&o));
    }
}
