//! The shipped four-bar and slider-crank against their closed-form solutions: the residual
//! vanishes on the closed-form motion, and velocities and accelerations of that motion (by
//! finite differences of the closed form) satisfy J qd = -G_t and J qdd = gamma.

use dragline::{Mechanism, Model};
use std::f64::consts::PI;

/// Rocker and coupler angles of the four-bar from the crank angle (Freudenstein's equation
/// solved as the intersection of two circles), on the branch `sign`.
fn fourbar_closed(a: f64, b: f64, c: f64, d: f64, th2: f64, sign: f64) -> [f64; 2] {
    // D = O4 - A; |D + c e^{i th4}| = b  =>  Dx cos th4 + Dy sin th4 = K
    let (dx, dy) = (d - a * th2.cos(), -a * th2.sin());
    let r = dx.hypot(dy);
    let k = (b * b - c * c - r * r) / (2.0 * c);
    let th4 = dy.atan2(dx) + sign * (k / r).acos();
    let (bx, by) = (d + c * th4.cos(), c * th4.sin());
    let th3 = (by - a * th2.sin()).atan2(bx - a * th2.cos());
    [th3, th4]
}

fn slider_closed(r: f64, l: f64, th: f64) -> [f64; 2] {
    let phi = -(r * th.sin() / l).asin();
    let s = r * th.cos() + (l * l - (r * th.sin()).powi(2)).sqrt();
    [phi, s]
}

/// Checks position, velocity and acceleration consistency of a closed-form motion `q(t)`.
fn check_motion(model: &Model, q_of: &dyn Fn(f64) -> Vec<f64>, times: usize) {
    let d = model.dims();
    let (n, m) = (d.n, d.m);
    // steps balancing truncation and rounding of first and second central differences
    let (h1, h2) = (1e-5, 1e-4);
    for k in 0..times {
        let t = k as f64 / times as f64;
        let q = q_of(t);
        let (qp, qm) = (q_of(t + h1), q_of(t - h1));
        let qd: Vec<f64> = (0..n).map(|i| (qp[i] - qm[i]) / (2.0 * h1)).collect();
        let (qp, qm) = (q_of(t + h2), q_of(t - h2));
        let qdd: Vec<f64> = (0..n).map(|i| (qp[i] - 2.0 * q[i] + qm[i]) / (h2 * h2)).collect();
        let mut g = vec![0.0; m];
        let mut j = vec![0.0; m * n];
        let mut g_t = vec![0.0; m];
        let mut gamma = vec![0.0; m];
        model.residual(&q, t, &[], &mut g);
        model.jacobian(&q, t, &[], &mut j);
        model.g_t(&q, t, &[], &mut g_t);
        model.gamma(&q, &qd, t, &[], &mut gamma);
        for r in 0..m {
            assert!(g[r].abs() < 1e-14, "t = {t}: G[{r}] = {}", g[r]);
            let jqd: f64 = (0..n).map(|c| j[r * n + c] * qd[c]).sum();
            assert!((jqd + g_t[r]).abs() < 1e-8, "t = {t}: J qd + G_t = {}", jqd + g_t[r]);
            let jqdd: f64 = (0..n).map(|c| j[r * n + c] * qdd[c]).sum();
            assert!(
                (jqdd - gamma[r]).abs() < 1e-5 * gamma[r].abs().max(1.0),
                "t = {t}: J qdd = {jqdd}, gamma = {}",
                gamma[r]
            );
        }
    }
}

#[test]
fn fourbar_follows_freudenstein() {
    let model = Model::load("models/fourbar.loop").unwrap();
    let (a, b, c, d) = (0.05, 0.20, 0.15, 0.18);
    // the branch through the file's initial guess (theta4 = 1.2 at theta2 = 0)
    let sign = if (fourbar_closed(a, b, c, d, 0.0, 1.0)[1] - 1.2).abs() < 0.5 { 1.0 } else { -1.0 };
    let q_of = |t: f64| fourbar_closed(a, b, c, d, 2.0 * PI * t, sign).to_vec();
    check_motion(&model, &q_of, 64);
}

#[test]
fn slider_crank_follows_the_crank_slider_formula() {
    let model = Model::load("models/slider_crank.loop").unwrap();
    let q_of = |t: f64| slider_closed(0.05, 0.20, 2.0 * PI * t).to_vec();
    check_motion(&model, &q_of, 64);
}
