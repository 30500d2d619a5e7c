//! `dragline check`, `eval` and `expand` through the real binary: outputs, exit codes, errors.

use crate::common::*;
use std::process::Output;

fn json(o: &Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("not JSON ({e}): {}", stdout(o)))
}

#[test]
fn check_json_has_the_documented_keys() {
    let o = dragline(&["check", "models/fourbar.loop", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(v["coords"], serde_json::json!(["theta3", "theta4"]));
    assert_eq!(v["constraints"], serde_json::json!(["closure.x", "closure.y"]));
    assert_eq!(v["inputs"][0]["name"], "theta2");
    assert_eq!(v["params"].as_array().unwrap().len(), 4);
    assert_eq!((v["n"].as_u64(), v["m"].as_u64(), v["dof"].as_i64()), (Some(2), Some(2), Some(0)));
}

#[test]
fn eval_prints_g_and_every_derivative() {
    let o = dragline(&[
        "eval",
        "models/dragline_paper.loop",
        "--q",
        "-0.0437,0.2831,-0.4692",
        "--t",
        "0",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    let g: Vec<f64> = v["G"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let expected = [6.43341552, 92.13756882, 4628.98467229];
    for k in 0..3 {
        assert!((g[k] - expected[k]).abs() < 1e-7, "{g:?}");
    }
    for key in ["J", "J_t"] {
        let rows = v[key].as_array().unwrap();
        assert_eq!(rows.len(), 3);
        assert!(rows.iter().all(|r| r.as_array().unwrap().len() == 3));
    }
    for key in ["G_t", "G_tt", "gamma"] {
        assert_eq!(v[key].as_array().unwrap().len(), 3, "{key}");
    }
    // J[0][0] = -L8 sin q4 - q8 cos q4 at q4 = -0.0437, q8 = 75 (docs/paper-notes.md)
    let j00 = v["J"][0][0].as_f64().unwrap();
    let exact = -1.715 * (-0.0437f64).sin() - 75.0 * (-0.0437f64).cos();
    assert!((j00 - exact).abs() < 1e-12);
}

#[test]
fn eval_set_overrides_a_parameter() {
    let base = json(&dragline(&["eval", "models/fourbar.loop", "--q", "0.3,1.2", "--json"]));
    let o = dragline(&["eval", "models/fourbar.loop", "--q", "0.3,1.2", "--set", "d=0.2", "--json"]);
    let v = json(&o);
    let dx = v["G"][0].as_f64().unwrap() - base["G"][0].as_f64().unwrap();
    assert!((dx + 0.02).abs() < 1e-15, "closure.x = ... - d: {dx}");
}

#[test]
fn model_errors_exit_2_with_file_line_col() {
    let dir = std::env::temp_dir().join(format!("dragline-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.loop");
    std::fs::write(&bad, "mechanism m\ncoord x = 0\nconstraint c: x + nope = 1\n").unwrap();
    let o = dragline(&["check", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("bad.loop:3:19: error: unknown name `nope`"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_arguments_are_usage_errors_not_panics() {
    let cases: &[&[&str]] = &[
        &["eval", "models/fourbar.loop", "--q", "1,2,3"],
        &["eval", "models/fourbar.loop", "--q", "1,abc"],
        &["eval", "models/fourbar.loop", "--q", "1,inf"],
        &["eval", "models/fourbar.loop", "--q", "1,2", "--set", "zz=1"],
        &["eval", "models/fourbar.loop", "--q", "1,2", "--set", "a"],
        &["eval", "models/no_such.loop", "--q", "1"],
        &["check", "models"],
        &["expand", "models/fourbar.loop", "--emit", "c"],
        &["frobnicate"],
    ];
    for args in cases {
        let o = dragline(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let err = stderr(&o);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(!err.trim().is_empty(), "{args:?}: no message");
    }
}

#[test]
fn eval_refuses_to_print_non_finite_values() {
    let dir = std::env::temp_dir().join(format!("dragline-cli-nan-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("sqrt.loop");
    std::fs::write(&f, "mechanism m\ncoord x = 0\nconstraint c: sqrt(x) = 1\n").unwrap();
    let o = dragline(&["eval", f.to_str().unwrap(), "--q", "-1", "--json"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("sqrt.loop:3:15: error: sqrt of -1 in `sqrt(x)`"), "{}", stderr(&o));
    assert!(stdout(&o).is_empty());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn expand_emits_rust_that_parses_and_math_that_names_inputs() {
    let o = dragline(&["expand", "models/fourbar.loop"]);
    assert!(o.status.success());
    let src = stdout(&o);
    syn::parse_file(&src).expect("valid Rust");
    assert!(src.contains("pub struct Fourbar") && src.contains("impl ::dragline::Mechanism for Fourbar"));
    let o = dragline(&["expand", "models/dragline_paper.loop", "--emit", "math"]);
    let math = stdout(&o);
    assert!(math.contains("J[eq1][q4] = -(L8*sin(q4)) - cos(q4)*q8"), "{math}");
    assert!(math.contains("q7' = -1.32"), "{math}");
}
