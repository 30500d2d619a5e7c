//! The new models through `dragline::mechanism!` (compile-time code generation): each
//! generated type tracks its run as the run-time evaluator does (q and qd to 1e-12, qdd to
//! 1e-10), and its
//! generated finite-difference test module runs here too.

use dragline::{track, Describe, Mechanism, Model, NoInputs, TimeGrid, TrackOptions};

mod gen {
    dragline::mechanism!("models/dragline.loop");
    dragline::mechanism!("models/dragline_fixed_hoist.loop");
    dragline::mechanism!("models/dragline_eq3.loop");
    dragline::mechanism!("models/dragline_ik.loop");
    dragline::mechanism!("models/crane.loop");
    dragline::mechanism!("models/cable_robot.loop");
}

/// Tracks `generated` and the run-time model of `path` over `[0, t_end]` and compares q, qd
/// and qdd point by point; returns the number of points compared.
fn same_run(generated: &dyn Mechanism, path: &str, t_end: f64) -> usize {
    let runtime = Model::load(path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(generated.dims(), runtime.dims());
    let mut guess = vec![0.0; runtime.dims().n];
    runtime.initial_guess(&mut guess);
    let grid = TimeGrid::new(0.0, t_end, 0.01);
    let opts = TrackOptions::default();
    let a = track(generated, &grid, &guess, &mut NoInputs, &opts);
    let b = track(&runtime, &grid, &guess, &mut NoInputs, &opts);
    assert_eq!(a.error.is_some(), b.error.is_some(), "{path}: {:?} vs {:?}", a.error, b.error);
    assert_eq!(a.bound_violations.len(), b.bound_violations.len());
    for (x, y) in a.bound_violations.iter().zip(&b.bound_violations) {
        assert!((x.t - y.t).abs() < 1e-9, "{path}: {x} vs {y}");
    }
    let (ta, tb) = (&a.trajectory, &b.trajectory);
    assert_eq!(ta.len(), tb.len(), "{path}");
    for i in 0..ta.len() {
        // the two round differently (generated code expands sines of sums by angle addition);
        // q and qd agree to 1e-12, qdd to 1e-10: near the fixed hoist's dead point (its run
        // ends 4 ms before it) qdd ~ (t* - t)^(-3/2) magnifies the rounding of q
        for (x, y, tol) in
            [(ta.q(i), tb.q(i), 1e-12), (ta.qd(i), tb.qd(i), 1e-12), (ta.qdd(i), tb.qdd(i), 1e-10)]
        {
            for k in 0..x.len() {
                assert!(
                    (x[k] - y[k]).abs() <= tol * x[k].abs().max(1.0),
                    "{path} t = {}: {x:?} vs {y:?}, cond {:e}",
                    ta.time(i),
                    ta.cond(i)
                );
            }
        }
    }
    ta.len()
}

#[test]
fn generated_models_track_like_the_evaluator() {
    assert_eq!(same_run(&gen::Dragline::default(), "models/dragline.loop", 10.0), 1001);
    assert_eq!(same_run(&gen::DraglineFixedHoist::default(), "models/dragline_fixed_hoist.loop", 1.0), 91);
    assert_eq!(same_run(&gen::DraglineIk::default(), "models/dragline_ik.loop", 10.0), 1001);
    assert_eq!(same_run(&gen::Crane::default(), "models/crane.loop", 10.0), 1001);
    assert_eq!(same_run(&gen::CableRobot::default(), "models/cable_robot.loop", 10.0), 1001);
}

#[test]
fn generated_eq3_matches_the_evaluator_on_the_loop() {
    let generated = gen::DraglineEq3::default();
    let runtime = Model::load("models/dragline_eq3.loop").unwrap();
    // the digging start closes the loop; both evaluate the same residual and Jacobian there
    let q = [0.011524578720238118, 0.3083286238299465, -0.3282839930445666];
    let (mut g1, mut g2, mut j1, mut j2) = ([0.0; 3], [0.0; 3], [0.0; 9], [0.0; 9]);
    Mechanism::residual_jacobian(&generated, &q, 0.0, &[], &mut g1, &mut j1);
    runtime.residual_jacobian(&q, 0.0, &[], &mut g2, &mut j2);
    // G is near 0 here, a sum of terms up to ~2e4 (2 BD q7 cos(lambda - q6) ~ 1.6e4, -K): the
    // generated code expands that cosine by angle addition, the evaluator does not, so G agrees
    // to a few units in the last place of its terms, not of its value
    for (x, y) in g1.iter().zip(&g2) {
        assert!((x - y).abs() <= 1e-15 * 2e4, "G: {x} vs {y}");
    }
    for (x, y) in j1.iter().zip(&j2) {
        assert!((x - y).abs() <= 1e-12 * x.abs().max(1.0), "J: {x} vs {y}");
    }
}
