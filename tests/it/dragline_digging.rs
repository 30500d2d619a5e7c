//! `models/dragline.loop`, the digging phase, against independent truth: the start found by
//! Newton from both of the paper's guesses, the tracked 10 s against the four-bar closed by
//! circle intersection and a scalar root of the face distance (`dragline_support`), the
//! closed-form facts of every tracked point, velocities and accelerations against finite
//! differences of the tracked positions, and the hoist-rope bound crossing.

use crate::dragline_support as truth;
#[allow(dead_code)]
use dragline::{
    track, Describe, Mechanism, Model, Newton, NewtonOptions, NoInputs, TimeGrid, TrackError, TrackOptions,
    Trajectory,
};
use truth::DEG;

fn model() -> Model {
    Model::load("models/dragline.loop").unwrap_or_else(|e| panic!("{e}"))
}

fn newton_start(model: &Model, guess: [f64; 3]) -> [f64; 3] {
    let mut q = guess;
    let mut newton = Newton::new(model).unwrap();
    newton.solve(model, &mut q, 0.0, &[], &NewtonOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    q
}

fn table_2_guess(model: &Model) -> [f64; 3] {
    let mut q = [0.0; 3];
    model.initial_guess(&mut q);
    assert_eq!(q, [-0.0437, 0.2831, -0.4692], "the file's guess is the paper's Table 2");
    q
}

fn track_digging(model: &Model, dt: f64) -> (Trajectory, Vec<dragline::BoundViolation>) {
    let q0 = table_2_guess(model);
    let out = track(model, &TimeGrid::new(0.0, 10.0, dt), &q0, &mut NoInputs, &TrackOptions::default());
    assert!(out.is_complete(), "digging must track to 10 s: {:?}", out.error);
    (out.trajectory, out.bound_violations)
}

#[test]
fn both_guesses_find_the_same_digging_start() {
    let model = model();
    let from_table_2 = newton_start(&model, table_2_guess(&model));
    let from_degrees = newton_start(&model, [10.0 * DEG, 30.0 * DEG, -30.0 * DEG]);
    let independent = truth::digging_configuration(0.0, -0.3);
    for i in 0..3 {
        assert!((from_table_2[i] - from_degrees[i]).abs() < 1e-9, "{from_table_2:?} vs {from_degrees:?}");
        assert!((from_table_2[i] - independent[i]).abs() < 1e-12, "{from_table_2:?} vs {independent:?}");
    }
    // the start docs/dragline-model.md (section 4.1) states (q4, q5) and the bucket at the
    // face's reference point
    assert!((from_table_2[0] - truth::Q4_START).abs() < 1e-12);
    assert!((from_table_2[1] - truth::Q5_START).abs() < 1e-12);
    let p = truth::points(from_table_2[0], from_table_2[1], from_table_2[2], 75.0, 75.0);
    assert!((p.h1[0] - truth::X0).abs() < 1e-9 && (p.h1[1] - truth::Y0).abs() < 1e-9, "H1 = {:?}", p.h1);
    // in degrees: hoist 0.6603, dump 17.6659, drag -18.8093
    let deg: Vec<f64> = from_table_2.iter().map(|a| a / DEG).collect();
    let expected = [0.660_309_721_335_9, 17.665_928_848_533, -18.809_287_283_156];
    for (got, want) in deg.iter().zip(expected) {
        assert!((got - want).abs() < 1e-9, "start in degrees {deg:?}");
    }
}

#[test]
fn digging_tracks_ten_seconds_on_the_independent_solution() {
    let model = model();
    let (traj, _) = track_digging(&model, 0.01);
    assert_eq!(traj.len(), 1001);
    assert!(traj.max_residual() < 1e-10, "max|G| = {:e}", traj.max_residual());

    let d = model.dims();
    let mut g = vec![0.0; d.m];
    let mut outputs = vec![0.0; d.outputs];
    let mut pts = vec![[0.0; 3]; d.points];
    let h1_index = (0..d.points).find(|&i| model.point_name(i) == "H1").unwrap();
    let mut worst_truth: f64 = 0.0;
    for i in 0..traj.len() {
        let (t, q) = (traj.time(i), traj.q(i));
        let (q7, q8) = (truth::drag_rope(t), truth::hoist_rope(t));
        // the model's own residual, re-evaluated
        model.residual(q, t, &[], &mut g);
        assert!(g.iter().all(|r| r.abs() < 1e-10), "t = {t}: G = {g:?}");
        // closed-form facts from independently built points
        let p = truth::points(q[0], q[1], q[2], q7, q8);
        assert!((truth::norm(truth::sub(p.e1, p.f1)) - truth::DUMP).abs() < 1e-10, "t = {t}: |E1 F1|");
        assert!((truth::norm(truth::sub(p.e1, p.d1)) - q8).abs() < 1e-10, "t = {t}: |D1 E1|");
        assert!((truth::norm(p.f1) - q7).abs() < 1e-10, "t = {t}: |B1 F1|");
        assert!(truth::face_distance(p.h1).abs() < 1e-10, "t = {t}: H1 off the face");
        // the hoist rope leaves the sheave tangentially: D1 - D* is perpendicular to E1 - D1
        let dot = {
            let (a, b) = (truth::sub(p.d1, truth::sheave_centre()), truth::sub(p.e1, p.d1));
            a[0] * b[0] + a[1] * b[1]
        };
        assert!(dot.abs() < 1e-9, "t = {t}: hoist rope not tangent ({dot:e})");
        // the model's points and outputs agree with that geometry
        model.points(q, t, &[], &mut pts);
        model.outputs(q, t, &[], &mut outputs);
        assert!((pts[h1_index][0] - p.h1[0]).abs() < 1e-10 && (pts[h1_index][1] - p.h1[1]).abs() < 1e-10);
        let expected = [q[0] / DEG, q[1] / DEG, q[2] / DEG, p.h1[0], p.h1[1]];
        for k in 0..5 {
            assert!((outputs[k] - expected[k]).abs() < 1e-10, "t = {t}: output {k}");
        }
        // every second: the configuration solved independently by a scalar root on the face
        if i % 100 == 0 {
            let independent = truth::digging_configuration(t, q[2]);
            for k in 0..3 {
                worst_truth = worst_truth.max((q[k] - independent[k]).abs());
            }
        }
    }
    assert!(worst_truth < 1e-9, "tracked vs independent configuration: {worst_truth:e}");

    // the end of the digging phase, in degrees: hoist -19.2284, dump 39.4192, drag -51.0345
    let end = traj.q(traj.len() - 1);
    let expected = [-19.22837433752467, 39.41921464006354, -51.03446380103472];
    for k in 0..3 {
        assert!((end[k] / DEG - expected[k]).abs() < 1e-8, "end {:?}", end.iter().map(|a| a / DEG));
    }
}

/// Largest differences between the tracked qd, qdd and central differences of the tracked q,
/// qd over the interior grid points.
fn finite_difference_errors(traj: &Trajectory, dt: f64) -> (f64, f64) {
    let (mut worst_v, mut worst_a): (f64, f64) = (0.0, 0.0);
    for i in 1..traj.len() - 1 {
        for k in 0..3 {
            let v = (traj.q(i + 1)[k] - traj.q(i - 1)[k]) / (2.0 * dt);
            worst_v = worst_v.max((v - traj.qd(i)[k]).abs());
            let a = (traj.qd(i + 1)[k] - traj.qd(i - 1)[k]) / (2.0 * dt);
            worst_a = worst_a.max((a - traj.qdd(i)[k]).abs());
        }
    }
    (worst_v, worst_a)
}

#[test]
fn tracked_velocities_and_accelerations_match_finite_differences() {
    let model = model();
    let (fine, _) = track_digging(&model, 0.001);
    let (coarse, _) = track_digging(&model, 0.01);
    let (v_fine, a_fine) = finite_difference_errors(&fine, 0.001);
    let (v_coarse, a_coarse) = finite_difference_errors(&coarse, 0.01);
    // at 1 ms: 3.3e-7 rad/s and 2.2e-6 rad/s^2 (largest at the start, where the dump rope
    // swings fastest)
    assert!(v_fine < 1e-6, "velocity vs finite differences: {v_fine:e}");
    assert!(a_fine < 1e-5, "acceleration vs finite differences: {a_fine:e}");
    // and the differences are the O(dt^2) truncation of the central differences: ten times
    // the step, a hundred times the error
    for ratio in [v_coarse / v_fine, a_coarse / a_fine] {
        assert!((70.0..130.0).contains(&ratio), "error ratio {ratio} is not O(dt^2)");
    }
}

#[test]
fn digging_at_one_millisecond_agrees_with_ten() {
    let model = model();
    let (fine, _) = track_digging(&model, 0.001);
    let (coarse, _) = track_digging(&model, 0.01);
    assert_eq!(fine.len(), 10001);
    // the third-order predictor alone lands inside Newton's residual tolerance (1e-10) at
    // both steps, so the residual is that tolerance's, not rounding level
    assert!(fine.max_residual() <= 1e-10, "max|G| = {:e}", fine.max_residual());
    assert!(coarse.max_residual() <= 1e-10, "max|G| = {:e}", coarse.max_residual());
    for i in 0..coarse.len() {
        let (qc, qf) = (coarse.q(i), fine.q(10 * i));
        assert_eq!(coarse.time(i), fine.time(10 * i));
        for k in 0..3 {
            assert!((qc[k] - qf[k]).abs() < 1e-10, "t = {}: {qc:?} vs {qf:?}", coarse.time(i));
        }
    }
}

#[test]
fn hoist_rope_bound_is_crossed_before_ten_seconds() {
    let model = model();
    let (_, violations) = track_digging(&model, 0.01);
    let t_cross = (truth::Q8_MAX - 75.0) / 2.54;
    assert_eq!(violations.len(), 1, "only the hoist limit is crossed: {violations:?}");
    let v = &violations[0];
    assert_eq!(&*v.name, "hoist_rope");
    assert_eq!(v.side, dragline::BoundSide::Upper);
    assert_eq!(v.limit, truth::Q8_MAX);
    assert!((v.t - t_cross).abs() < 1e-6, "located at {} s, expected {t_cross} s", v.t);
    assert!(v.value >= truth::Q8_MAX && v.value - truth::Q8_MAX < 1e-6, "q8 = {}", v.value);
    assert!((v.detected_at - 9.92).abs() < 1e-12, "detected at the grid point after the crossing");

    // stopping on the bound instead: the run ends with the same violation at the grid point
    // where it was found
    let q0 = table_2_guess(&model);
    let opts = TrackOptions::default().with_stop_on_bound(true);
    let out = track(&model, &TimeGrid::new(0.0, 10.0, 0.01), &q0, &mut NoInputs, &opts);
    match &out.error {
        Some(TrackError::Bound(b)) => assert!((b.t - t_cross).abs() < 1e-6, "{b}"),
        other => panic!("expected a bound stop, got {other:?}"),
    }
    let last = out.trajectory.time(out.trajectory.len() - 1);
    assert!((last - 9.92).abs() < 1e-12, "stopped at {last}");
}
