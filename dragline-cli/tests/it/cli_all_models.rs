//! Every subcommand on every shipped model: it succeeds, or fails with a documented exit code
//! and a message (never a panic), and leaves no temporary files behind. Which subcommands fit
//! a model is chosen by its kind: `solve`, `track`, `integrate`, `report` and `dynamics` need
//! as many independent constraints as coordinates, `simulate` takes free degrees of freedom;
//! `dynamics` and `simulate` need a body (the others refuse with exit 2).

use crate::common::*;

/// The documented failures: the fixed-hoist model reaches the paper's singularity at 0.904 s
/// (a 1 s run stops, code 1); the loop + consistent Eq. (3) is rank-deficient wherever the loop
/// closes, so solving, tracking and integrating it stop at once with a singular Jacobian.
fn expected_code(model: &str, command: &str) -> i32 {
    let name = model.rsplit('/').next().unwrap_or(model);
    let dynamic = matches!(name, "dragline_dynamics.loop" | "dragline_release.loop");
    match (name, command) {
        ("dragline_fixed_hoist.loop", "track") => 1,
        ("dragline_eq3.loop", "solve" | "track" | "integrate") => 1,
        (_, "dynamics" | "simulate") if !dynamic => 2,
        // the digging dynamics is square: nothing left to simulate
        ("dragline_dynamics.loop", "simulate") => 2,
        _ => 0,
    }
}

#[test]
fn every_subcommand_runs_on_every_shipped_model() {
    let dir = scratch("all-models");
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut models: Vec<String> = std::fs::read_dir(root.join("models"))
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| format!("models/{}", e.file_name().to_string_lossy()))
        .filter(|n| n.ends_with(".loop"))
        .collect();
    models.sort();
    assert!(models.len() >= 10, "{models:?}");
    for model in &models {
        let check = dragline(&["check", model, "--json"]);
        assert!(check.status.success(), "{model} check: {}", stderr(&check));
        let v: serde_json::Value = serde_json::from_slice(&check.stdout).unwrap();
        let q0: Vec<String> = v["diagnosed_at"]["q"]
            .as_array()
            .map(|q| q.iter().map(|x| x.as_f64().unwrap().to_string()).collect())
            .unwrap_or_default();
        let q0 = q0.join(",");
        let free = v["dof"].as_u64().unwrap_or(0) > 0;
        let csv = dir.join("run.csv");
        let out = dir.join("report");
        let mut runs: Vec<Vec<&str>> = vec![
            vec!["eval", model, "--q", &q0, "--json"],
            vec!["expand", model],
            vec!["expand", model, "--emit", "math"],
            vec!["simulate", model, "--t-end", "1", "--dt", "0.1", "--csv", csv.to_str().unwrap()],
        ];
        if !free {
            runs.extend([
                vec!["solve", model, "--json"],
                vec!["track", model, "--t-end", "1", "--dt", "0.1", "--csv", csv.to_str().unwrap()],
                vec!["integrate", model, "--alpha", "6", "--beta", "9", "--t-end", "0.5", "--dt", "0.01"],
                vec!["report", model, "--out", out.to_str().unwrap(), "--t-end", "1", "--dt", "0.05"],
                vec!["dynamics", model, "--t-end", "1", "--dt", "0.1"],
            ]);
        }
        for args in runs {
            let o = dragline(&args);
            let err = stderr(&o);
            let want = expected_code(model, args[0]);
            assert_eq!(o.status.code(), Some(want), "{args:?}: {err}");
            assert!(!err.contains("panicked"), "{args:?}: {err}");
            if want == 1 {
                assert!(err.contains("singular"), "{args:?} says why it stopped: {err}");
            }
            if want == 2 {
                assert!(err.contains("dynamic model") || err.contains("free"), "{args:?} says why: {err}");
            }
        }
        assert!(csv.exists(), "{model}: the run's CSV was written");
        assert!(free || out.join("index.html").exists(), "{model}: the report was written");
    }
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}
