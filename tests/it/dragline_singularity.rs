//! `models/dragline_fixed_hoist.loop`: with the hoist angle held, the dump and drag ropes
//! become collinear inside the first second and the tracker must stop there, naming a
//! singular Jacobian. The time is computed independently: with q4 fixed, E1(t) is known, and
//! the ropes are collinear exactly when |B1 E1| = q7 + 10.5, a quadratic in t.

use crate::dragline_support as truth;
#[allow(dead_code)]
use dragline::{
    track, Describe, Mechanism, Model, NoInputs, SingularityKind, TimeGrid, TrackError, TrackOptions,
};
use std::f64::consts::FRAC_PI_2;

/// The hoist rope end with the hoist angle held: E1(t) = D1 + q8(t) u, u = polar(1, q4 - pi/2).
fn hoist_end(t: f64) -> truth::V2 {
    let d1 = truth::add(truth::sheave_centre(), truth::polar(truth::RS, truth::Q4_START));
    truth::add(d1, truth::polar(truth::hoist_rope(t), truth::Q4_START - FRAC_PI_2))
}

/// The time the ropes become collinear: |D1 + q8(t) u|^2 = (q7(t) + 10.5)^2 with
/// q8 = 75 + 2.54 t, q7 + 10.5 = 85.5 - 1.32 t, solved as a t^2 + b t + c = 0.
fn collinear_time() -> f64 {
    let d1 = truth::add(truth::sheave_centre(), truth::polar(truth::RS, truth::Q4_START));
    let u = truth::polar(1.0, truth::Q4_START - FRAC_PI_2);
    let du = d1[0] * u[0] + d1[1] * u[1];
    let reach0 = 75.0 + truth::DUMP;
    let a = 2.54f64.powi(2) - 1.32f64.powi(2);
    let b = 2.0 * 2.54 * (75.0 + du) + 2.0 * 1.32 * reach0;
    let c = d1[0] * d1[0] + d1[1] * d1[1] + 2.0 * 75.0 * du + 75.0 * 75.0 - reach0 * reach0;
    // the root in (0, 1): c < 0 (the loop closes at t = 0), so it is the positive one
    assert!(c < 0.0);
    let q = -0.5 * (b + b.signum() * (b * b - 4.0 * a * c).sqrt());
    let roots = [q / a, c / q];
    roots.into_iter().find(|t| (0.0..1.0).contains(t)).expect("a root inside the first second")
}

/// (q5, q6) of the triangle B1-F1-E1 with E1 known, on the digging branch (F1 below the line
/// B1 -> E1).
fn triangle(t: f64) -> Option<(f64, f64)> {
    let e1 = hoist_end(t);
    let f1 = truth::circles_right([0.0, 0.0], truth::drag_rope(t), e1, truth::DUMP)?;
    Some((truth::angle(truth::sub(e1, f1)), truth::angle(f1)))
}

#[test]
fn the_collinear_time_is_where_the_triangle_degenerates() {
    let t_star = collinear_time();
    // cross-check the quadratic with a bisection on |B1 E1| - (q7 + 10.5)
    let gap = |t: f64| truth::norm(hoist_end(t)) - (truth::drag_rope(t) + truth::DUMP);
    let t_bisect = truth::bisect(gap, 0.0, 1.0);
    assert!((t_star - t_bisect).abs() < 1e-12, "{t_star} vs {t_bisect}");
    assert!((t_star - 0.9037821557708537).abs() < 1e-12, "t* = {t_star}");
    assert!(triangle(t_star - 1e-6).is_some() && triangle(t_star + 1e-6).is_none());
}

#[test]
fn tracking_stops_where_dump_and_drag_ropes_become_collinear() {
    let model = Model::load("models/dragline_fixed_hoist.loop").unwrap_or_else(|e| panic!("{e}"));
    let mut guess = [0.0; 2];
    model.initial_guess(&mut guess);
    let out = track(&model, &TimeGrid::new(0.0, 10.0, 0.01), &guess, &mut NoInputs, &TrackOptions::default());

    // up to the stop, the tracked configuration is the independent triangle
    let traj = &out.trajectory;
    assert_eq!(traj.len(), 91, "the last regular grid point is t = 0.90 s");
    for i in 0..traj.len() {
        let (t, q) = (traj.time(i), traj.q(i));
        let (q5, q6) = triangle(t).expect("the triangle closes before t*");
        assert!((q[0] - q5).abs() < 1e-9 && (q[1] - q6).abs() < 1e-9, "t = {t}: {q:?} vs ({q5}, {q6})");
    }
    // the start is the digging start of models/dragline.loop
    assert!((traj.q(0)[0] - truth::Q5_START).abs() < 1e-12);

    let t_star = collinear_time();
    match out.error {
        Some(TrackError::Singular { t, cond, ref coord, bracket, ref q, ref kind, .. }) => {
            assert!((t - t_star).abs() < 1e-6, "singular at {t} s, expected {t_star} s");
            assert!(bracket.0 <= t_star + 1e-9 && t_star <= bracket.1 + 1e-6, "{bracket:?} vs {t_star}");
            assert!(cond > 1e3, "J is nearly singular there: condition {cond:e}");
            assert!(coord == "q5" || coord == "q6", "{coord}");
            // collinear: sin(q6 - q5) -> 0, so det J = 10.5 q7 sin(q6 - q5) -> 0
            assert!((q[1] - q[0]).sin().abs() < 1e-3, "q6 - q5 = {}", q[1] - q[0]);
            assert!(
                matches!(kind, SingularityKind::BranchLost { t_fail, .. } if (*t_fail - 0.91).abs() < 1e-12),
                "{kind:?}"
            );
            let mut outputs = [0.0; 3];
            model.outputs(q, t, &[], &mut outputs);
            assert!(outputs[2].abs() < 0.1, "angle between the ropes {} deg", outputs[2]);
        }
        other => panic!("expected a located singularity, got {other:?}"),
    }
}
