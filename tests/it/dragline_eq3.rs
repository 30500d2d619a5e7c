//! `models/dragline_eq3.loop`: the loop plus the paper's Eq. (3) written consistently with it
//! (the law of cosines for |D* F1|^2, constants from the model's own sheave position).
//!
//! Eq. (3) is then the squared distance the loop already fixes, computed a second way:
//! with the loop residual w = (E1 - 10.5 f1) - F1, Eq. (3) = |D* - F1 - w|^2 - |D* - F1|^2
//! = -2 (D* - F1) . w + |w|^2, so on the manifold (w = 0) its gradient is the combination
//! 2 (x(F1) - x(D*)) grad(closure.x) + 2 (y(F1) - y(D*)) grad(closure.y) of the loop rows.
//! That is what the diagnosis must report, naming Eq. (3) (the later constraint) dependent.

use crate::dragline_support as truth;
#[allow(dead_code)]
use dragline::{
    diagnose, diagnose_solved, track, Describe, DiagOptions, Mechanism, Model, NoInputs, TimeGrid,
    TrackOptions,
};

fn model() -> Model {
    Model::load("models/dragline_eq3.loop").unwrap_or_else(|e| panic!("{e}"))
}

/// Checks the rank-2 diagnosis at a configuration on the loop manifold, with the expected
/// combination computed from the independent geometry; returns the relative fit residual.
fn check_dependency(d: &dragline::Diagnosis, t: f64) -> f64 {
    assert_eq!(d.rank, 2, "t = {t}: {d}");
    assert_eq!(d.dependent_names(), ["eq3"], "t = {t}: {d}");
    let q = &d.q;
    let p = truth::points(q[0], q[1], q[2], truth::drag_rope(t), truth::hoist_rope(t));
    let ds = truth::sheave_centre();
    let expected = [2.0 * (p.f1[0] - ds[0]), 2.0 * (p.f1[1] - ds[1])];
    let dep = &d.dependent[0];
    let names: Vec<&str> = dep.combination.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["closure.x", "closure.y"]);
    for (term, want) in dep.combination.iter().zip(expected) {
        assert!(
            (term.coefficient - want).abs() < 1e-6 * want.abs().max(1.0),
            "t = {t}: coefficient of {} is {}, expected {want}",
            term.name,
            term.coefficient
        );
    }
    // relative to the row's own size (|grad eq3| is about 1.2e4 here)
    let mut j = vec![0.0; 9];
    let mut g = vec![0.0; 3];
    let m = model();
    m.residual_jacobian(q, t, &[], &mut g, &mut j);
    let row_norm = (j[6] * j[6] + j[7] * j[7] + j[8] * j[8]).sqrt();
    dep.fit_residual / row_norm
}

#[test]
fn eq3_is_reported_dependent_on_the_loop_at_the_digging_start() {
    let model = model();
    let mut guess = [0.0; 3];
    model.initial_guess(&mut guess);
    assert_eq!(guess, [-0.0437, 0.2831, -0.4692], "the Table 2 guess");
    let d =
        diagnose_solved(&model, &guess, 0.0, &[], &DiagOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    println!("{d}");
    assert!(d.max_residual < 1e-10, "{d}");
    let relative_misfit = check_dependency(&d, 0.0);
    assert!(relative_misfit < 1e-9, "relative fit residual {relative_misfit:e}");

    // the configuration reached closes the loop (independent geometry) and lies on the
    // four-bar's one-parameter family: given its drag angle, the circle intersection gives
    // the same hoist and dump angles
    let q = &d.q;
    let p = truth::points(q[0], q[1], q[2], 75.0, 75.0);
    assert!((truth::norm(truth::sub(p.e1, p.f1)) - truth::DUMP).abs() < 1e-10);
    let (q4, q5) = truth::close_from_drag_angle(q[2], 75.0, 75.0).unwrap();
    assert!((q[0] - q4).abs() < 1e-10 && (q[1] - q5).abs() < 1e-10, "{q:?} vs ({q4}, {q5})");

    // one undetermined direction: the four-bar's motion, (dq4, dq5, dq6) along the family
    assert_eq!(d.null_space.len(), 1);
    assert_eq!(d.undetermined_names(), ["q4", "q5", "q6"]);
    let h = 1e-6;
    let (a4, a5) = truth::close_from_drag_angle(q[2] + h, 75.0, 75.0).unwrap();
    let (b4, b5) = truth::close_from_drag_angle(q[2] - h, 75.0, 75.0).unwrap();
    let tangent = [(a4 - b4) / (2.0 * h), (a5 - b5) / (2.0 * h), 1.0];
    let len = tangent.iter().map(|x| x * x).sum::<f64>().sqrt();
    let null: Vec<f64> = d.null_space[0].components.iter().map(|c| c.value).collect();
    let cos = null.iter().zip(&tangent).map(|(a, b)| a * b / len).sum::<f64>().abs();
    assert!((cos - 1.0).abs() < 1e-8, "null vector {null:?} vs four-bar tangent {tangent:?}");
}

#[test]
fn off_the_loop_the_three_equations_are_barely_regular() {
    // at the Table 2 angles themselves the loop does not close and J has full rank 3
    let model = model();
    let guess = [-0.0437, 0.2831, -0.4692];
    let d = diagnose(&model, &guess, 0.0, &[], &DiagOptions::default()).unwrap();
    assert!(d.max_residual > 1.0, "Table 2 does not close the loop: {d}");
    assert_eq!(d.rank, 3, "{d}");
    assert!(d.dependent.is_empty(), "{d}");
    assert!(d.condition > 1e2, "condition {:e}", d.condition);
}

#[test]
fn eq3_is_dependent_all_along_the_digging_phase() {
    // every configuration of the tracked digging phase closes the loop: there the Eq. (3)
    // model's Jacobian has rank 2, with the coefficients the geometry predicts
    let digging = Model::load("models/dragline.loop").unwrap();
    let out = track(
        &digging,
        &TimeGrid::new(0.0, 10.0, 0.5),
        &[-0.0437, 0.2831, -0.4692],
        &mut NoInputs,
        &TrackOptions::default(),
    );
    assert!(out.is_complete());
    let model = model();
    let mut g = [0.0; 3];
    for i in 0..out.trajectory.len() {
        let (t, q) = (out.trajectory.time(i), out.trajectory.q(i));
        model.residual(q, t, &[], &mut g);
        // Eq. (3) = -2 (D* - F1) . w + |w|^2 with w the loop residual (rounding level)
        let p = truth::points(q[0], q[1], q[2], truth::drag_rope(t), truth::hoist_rope(t));
        let w = g[0].hypot(g[1]);
        let allowed = 2.0 * truth::norm(truth::sub(truth::sheave_centre(), p.f1)) * w + w * w + 1e-10;
        assert!(g[2].abs() <= allowed, "t = {t}: Eq. (3) residual {} on the loop (|w| = {w:e})", g[2]);
        let d = diagnose(&model, q, t, &[], &DiagOptions::default()).unwrap();
        let relative_misfit = check_dependency(&d, t);
        assert!(relative_misfit < 1e-9, "t = {t}: relative fit residual {relative_misfit:e}");
    }
}
