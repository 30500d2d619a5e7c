//! The swing/carry phase (`models/dragline_swing.loop`): along the whole swing the hanging
//! closure makes the bucket height stationary on the loop's one-degree-of-freedom manifold and
//! a minimum there. Checked independently of the closure: the manifold is walked by fixing the
//! drag angle and re-closing the loop alone (rows `rig.x`, `rig.y`) by Newton in (q4, q5).

use dragline::{track, Describe, Mechanism, Model, NoInputs, TimeGrid, TrackOptions};

/// The bucket height after moving the drag angle by `s` and re-closing the loop.
fn height_along_manifold(model: &Model, q: &[f64], t: f64, s: f64) -> f64 {
    let mut x = [q[0], q[1], q[2] + s];
    for _ in 0..30 {
        let (mut g, mut j) = ([0.0; 3], [0.0; 9]);
        model.residual_jacobian(&x, t, &[], &mut g, &mut j);
        // 2 x 2 Newton on the loop rows in (q4, q5)
        let (a, b, c, d) = (j[0], j[1], j[3], j[4]);
        let det = a * d - b * c;
        let (d4, d5) = ((d * g[0] - b * g[1]) / det, (a * g[1] - c * g[0]) / det);
        x[0] -= d4;
        x[1] -= d5;
        if d4.abs().max(d5.abs()) < 1e-15 {
            break;
        }
    }
    let mut p = vec![[0.0; 3]; model.dims().points];
    model.points(&x, t, &[], &mut p);
    let h1 = (0..model.dims().points).find(|&i| model.point_name(i) == "H1").unwrap();
    p[h1][1]
}

#[test]
fn the_bucket_hangs_at_a_minimum_of_its_height_all_along_the_swing() {
    let model = Model::load("models/dragline_swing.loop").unwrap();
    let mut q0 = [0.0; 3];
    model.initial_guess(&mut q0);
    let out = track(&model, &TimeGrid::new(0.0, 10.0, 0.05), &q0, &mut NoInputs, &TrackOptions::default());
    assert!(out.is_complete(), "{:?}", out.error);
    let traj = &out.trajectory;
    assert!(traj.max_residual() < 1e-9, "{}", traj.max_residual());
    // steps balancing truncation and rounding of the first and second differences
    let (h1, h2) = (1e-5, 1e-3);
    let (mut worst_slope, mut least_curvature) = (0.0f64, f64::INFINITY);
    for i in (0..traj.len()).step_by(10) {
        let (q, t) = (traj.q(i), traj.time(i));
        let at = |s: f64| height_along_manifold(&model, q, t, s);
        let slope = (at(h1) - at(-h1)) / (2.0 * h1);
        let curvature = (at(h2) - 2.0 * at(0.0) + at(-h2)) / (h2 * h2);
        assert!(slope.abs() < 1e-6, "t = {t}: dy(H1)/ds = {slope} along the manifold");
        assert!(curvature > 1.0, "t = {t}: second variation {curvature} is not positive");
        worst_slope = worst_slope.max(slope.abs());
        least_curvature = least_curvature.min(curvature);
    }
    eprintln!("largest |dy(H1)/ds| {worst_slope:.2e} m/rad, least d2y/ds2 {least_curvature:.1} m/rad^2");
}

#[test]
fn the_swing_carries_the_bucket_out_of_the_boom_plane() {
    let model = Model::load("models/dragline_swing.loop").unwrap();
    let mut q0 = [0.0; 3];
    model.initial_guess(&mut q0);
    let out = track(&model, &TimeGrid::new(0.0, 10.0, 0.1), &q0, &mut NoInputs, &TrackOptions::default());
    let traj = out.trajectory;
    let mut p = vec![[0.0; 3]; model.dims().points];
    let h1 = (0..model.dims().points).find(|&i| model.point_name(i) == "H1").unwrap();
    let last = traj.len() - 1;
    model.points(traj.q(last), traj.time(last), &[], &mut p);
    // world position of a boom-plane point (x, y): r = x + L11, X = r cos q1, Z = -r sin q1,
    // with q1 = -80 deg at the end
    let q1 = -80f64.to_radians();
    let r = p[h1][0].hypot(p[h1][2]);
    assert!((p[h1][0] - r * q1.cos()).abs() < 1e-9 && (p[h1][2] + r * q1.sin()).abs() < 1e-9, "{:?}", p[h1]);
    assert!(p[h1][2] > 0.0);
}
