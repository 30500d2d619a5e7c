//! Proves the hand-written test models and their closed forms: every hand derivative against
//! central finite differences, and every closed-form velocity and acceleration against finite
//! differences of the closed-form positions.

use dragline_core::Mechanism;
use dragline_testkit::hand::*;

fn eval_g<M: Mechanism>(m: &M, drive: Drive, q: &[f64], t: f64) -> Vec<f64> {
    let mut g = vec![0.0; m.dims().m];
    m.residual(q, t, &u_at(drive, t), &mut g);
    g
}

fn eval_j<M: Mechanism>(m: &M, drive: Drive, q: &[f64], t: f64) -> Vec<f64> {
    let d = m.dims();
    let mut j = vec![0.0; d.m * d.n];
    m.jacobian(q, t, &u_at(drive, t), &mut j);
    j
}

fn eval_gt<M: Mechanism>(m: &M, drive: Drive, q: &[f64], t: f64) -> Vec<f64> {
    let mut g = vec![0.0; m.dims().m];
    m.g_t(q, t, &u_at(drive, t), &mut g);
    g
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

/// Max abs error of J, G_t, G_tt, J_t and gamma against finite differences at (q, qd, qdd, t).
fn derivative_errors<M: Mechanism>(
    m: &M,
    drive: Drive,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    t: f64,
) -> [f64; 5] {
    let d = m.dims();
    let (n, rows) = (d.n, d.m);
    let u = u_at(drive, t);
    let h = 1e-6;

    // J = dG/dq, column by column
    let j = eval_j(m, drive, q, t);
    let mut j_fd = vec![0.0; rows * n];
    for c in 0..n {
        let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
        qp[c] += h;
        qm[c] -= h;
        let (gp, gm) = (eval_g(m, drive, &qp, t), eval_g(m, drive, &qm, t));
        for r in 0..rows {
            j_fd[r * n + c] = (gp[r] - gm[r]) / (2.0 * h);
        }
    }
    // G_t at fixed q
    let gt = eval_gt(m, drive, q, t);
    let (gp, gm) = (eval_g(m, drive, q, t + h), eval_g(m, drive, q, t - h));
    let gt_fd: Vec<f64> = (0..rows).map(|r| (gp[r] - gm[r]) / (2.0 * h)).collect();
    // G_tt = d(G_t)/dt at fixed q
    let mut gtt = vec![0.0; rows];
    m.g_tt(q, t, &u, &mut gtt);
    let (tp, tm) = (eval_gt(m, drive, q, t + h), eval_gt(m, drive, q, t - h));
    let gtt_fd: Vec<f64> = (0..rows).map(|r| (tp[r] - tm[r]) / (2.0 * h)).collect();
    // J_t = dJ/dt at fixed q
    let mut jt = vec![0.0; rows * n];
    m.j_t(q, t, &u, &mut jt);
    let (jp, jm) = (eval_j(m, drive, q, t + h), eval_j(m, drive, q, t - h));
    let jt_fd: Vec<f64> = (0..rows * n).map(|k| (jp[k] - jm[k]) / (2.0 * h)).collect();
    // gamma through the total second derivative along q(s) = q + qd s + qdd s^2/2, t + s:
    // d^2 G / ds^2 = J qdd - gamma. Central second difference, Richardson-extrapolated.
    let mut gamma = vec![0.0; rows];
    m.gamma(q, qd, t, &u, &mut gamma);
    let path = |s: f64| {
        let qs: Vec<f64> = (0..n).map(|i| q[i] + qd[i] * s + 0.5 * qdd[i] * s * s).collect();
        eval_g(m, drive, &qs, t + s)
    };
    let second = |hh: f64| {
        let (p, z, mm) = (path(hh), path(0.0), path(-hh));
        (0..rows).map(|r| (p[r] - 2.0 * z[r] + mm[r]) / (hh * hh)).collect::<Vec<f64>>()
    };
    let (d1, d2) = (second(2e-3), second(1e-3));
    let jqdd: Vec<f64> = (0..rows).map(|r| (0..n).map(|c| j[r * n + c] * qdd[c]).sum::<f64>()).collect();
    let gamma_fd: Vec<f64> = (0..rows).map(|r| jqdd[r] - (4.0 * d2[r] - d1[r]) / 3.0).collect();
    [
        max_diff(&j, &j_fd),
        max_diff(&gt, &gt_fd),
        max_diff(&gtt, &gtt_fd),
        max_diff(&jt, &jt_fd),
        max_diff(&gamma, &gamma_fd),
    ]
}

/// Deterministic pseudo-random numbers in [-1, 1).
fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

fn check_model<M: Mechanism>(label: &str, m: &M, drive: Drive, scale: [f64; 3]) {
    let n = m.dims().n;
    let mut seed = 12345;
    let mut worst = [0.0_f64; 5];
    for _ in 0..20 {
        let q: Vec<f64> = (0..n).map(|_| scale[0] * lcg(&mut seed) * 3.0).collect();
        let qd: Vec<f64> = (0..n).map(|_| scale[1] * lcg(&mut seed)).collect();
        let qdd: Vec<f64> = (0..n).map(|_| scale[2] * lcg(&mut seed)).collect();
        let t = lcg(&mut seed);
        let e = derivative_errors(m, drive, &q, &qd, &qdd, t);
        for k in 0..5 {
            worst[k] = worst[k].max(e[k]);
        }
    }
    let [ej, egt, egtt, ejt, egam] = worst;
    eprintln!(
        "{label}: worst |. - FD|: J {ej:.1e}, G_t {egt:.1e}, G_tt {egtt:.1e}, J_t {ejt:.1e}, \
         gamma {egam:.1e}"
    );
    let tol = [1e-8, 1e-8, 1e-7, 1e-8, 1e-6];
    for k in 0..5 {
        assert!(worst[k] < tol[k], "{label}: derivative {k} off by {}", worst[k]);
    }
}

#[test]
fn hand_derivatives_match_finite_differences() {
    let drive = Drive::quadratic(0.3, 2.0, -1.5);
    check_model("fourbar", &Hand::new(crank_rocker(drive)), drive, [1.0, 5.0, 5.0]);
    let sup = drive.supplied();
    check_model("fourbar (supplied)", &Hand::new(crank_rocker(sup)), sup, [1.0, 5.0, 5.0]);
    let sc = SliderCrank { r: 0.1, l: 0.3, drive };
    check_model("slider-crank", &Hand::new(sc), drive, [1.0, 5.0, 5.0]);
    let xd = Drive::quadratic(0.35, 0.3, 0.2);
    let sd = SliderDriven { r: 0.1, l: 0.3, drive: xd };
    check_model("slider-driven", &Hand::new(sd), xd, [1.0, 5.0, 5.0]);
    let rd = RockerDriven { a: 0.05, b: 0.2, c: 0.15, d: 0.18, drive };
    check_model("rocker-driven", &Hand::new(rd), drive, [1.0, 5.0, 5.0]);
    check_model("fourbar3", &Hand::new(FourBar3 { bar: crank_rocker(drive) }), drive, [1.0, 5.0, 5.0]);
}

#[test]
fn four_bar_closed_form_is_a_solution_with_consistent_derivatives() {
    let drive = Drive::quadratic(0.2, 2.0 * std::f64::consts::PI, 3.0);
    let bar = crank_rocker(drive);
    let m = Hand::new(bar);
    let (mut worst_g, mut worst_f, mut worst_v, mut worst_a) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    let h = 1e-4;
    for k in 0..200 {
        let t = k as f64 / 200.0;
        let s = bar.closed_form(drive.poly(t));
        worst_g = worst_g.max(eval_g(&m, drive, &s.q, t).iter().fold(0.0, |a, x| a.max(x.abs())));
        worst_f = worst_f.max(bar.freudenstein(drive.poly(t)[0], s.q[1]).abs());
        // central differences, Richardson-extrapolated (error O(h^4))
        let fd = |h: f64, i: usize| {
            let (sp, sm) = (bar.closed_form(drive.poly(t + h)), bar.closed_form(drive.poly(t - h)));
            (angle_diff(sp.q[i], sm.q[i]) / (2.0 * h), (sp.qd[i] - sm.qd[i]) / (2.0 * h))
        };
        for i in 0..2 {
            let ((v1, a1), (v2, a2)) = (fd(2.0 * h, i), fd(h, i));
            let (v_fd, a_fd) = ((4.0 * v2 - v1) / 3.0, (4.0 * a2 - a1) / 3.0);
            worst_v = worst_v.max((v_fd - s.qd[i]).abs() / (1.0 + s.qd[i].abs()));
            worst_a = worst_a.max((a_fd - s.qdd[i]).abs() / (1.0 + s.qdd[i].abs()));
        }
    }
    eprintln!(
        "four-bar closed form: |G| {worst_g:.1e}, Freudenstein {worst_f:.1e}, \
         qd vs FD {worst_v:.1e}, qdd vs FD {worst_a:.1e} (relative)"
    );
    assert!(worst_g < 1e-14 && worst_f < 1e-12);
    assert!(worst_v < 1e-9 && worst_a < 1e-9);
}

#[test]
fn slider_crank_closed_form_is_a_solution_with_consistent_derivatives() {
    let drive = Drive::quadratic(0.1, 2.0 * std::f64::consts::PI, -2.0);
    let sc = SliderCrank { r: 0.1, l: 0.3, drive };
    let m = Hand::new(sc);
    let (mut worst_g, mut worst_v, mut worst_a) = (0.0_f64, 0.0_f64, 0.0_f64);
    let h = 1e-5;
    for k in 0..200 {
        let t = k as f64 / 200.0;
        let (q, qd, qdd) = sc.closed_form(drive.poly(t));
        worst_g = worst_g.max(eval_g(&m, drive, &q, t).iter().fold(0.0, |a, x| a.max(x.abs())));
        let (qp, qdp, _) = sc.closed_form(drive.poly(t + h));
        let (qm, qdm, _) = sc.closed_form(drive.poly(t - h));
        for i in 0..2 {
            let v_fd = (qp[i] - qm[i]) / (2.0 * h);
            let a_fd = (qdp[i] - qdm[i]) / (2.0 * h);
            worst_v = worst_v.max((v_fd - qd[i]).abs() / (1.0 + qd[i].abs()));
            worst_a = worst_a.max((a_fd - qdd[i]).abs() / (1.0 + qdd[i].abs()));
        }
    }
    eprintln!(
        "slider-crank closed form: |G| {worst_g:.1e}, qd vs FD {worst_v:.1e}, \
         qdd vs FD {worst_a:.1e}"
    );
    assert!(worst_g < 1e-15 && worst_v < 1e-7 && worst_a < 1e-7);
}

#[test]
fn singular_configurations_in_closed_form_are_singular() {
    // slider-driven at the dead centre x = r + l: theta = phi = 0, det J = r l sin(phi - th)
    let sd = SliderDriven { r: 0.1, l: 0.3, drive: Drive::linear(0.4, 0.0) };
    let q = sd.closed_form(0.4 - 1e-12);
    assert!(q[0].abs() < 1e-4 && q[1].abs() < 1e-4, "{q:?}");
    // rocker-driven at the aligned rocker angle: crank and coupler aligned
    let rd = RockerDriven { a: 0.05, b: 0.2, c: 0.15, d: 0.18, drive: Drive::linear(0.0, 0.0) };
    let th4 = rd.aligned_rocker_angle();
    let q = rd.closed_form(th4);
    let m = Hand::new(RockerDriven { drive: Drive::linear(th4, 0.0), ..rd });
    let j = eval_j(&m, m.model.drive, &q, 0.0);
    let det = j[0] * j[3] - j[1] * j[2];
    assert!(angle_diff(q[0], q[1]).abs() < 1e-6, "{q:?}");
    assert!(det.abs() < 1e-8, "{det}");
    assert!(eval_g(&m, m.model.drive, &q, 0.0).iter().all(|g| g.abs() < 1e-15));
}
