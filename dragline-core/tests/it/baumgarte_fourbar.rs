//! Baumgarte-stabilized integration of the crank-driven four-bar (a = 0.05, b = 0.20,
//! c = 0.15, d = 0.18, theta2 = 2 pi t), against the closed-form position analysis and the
//! exact constraint-error dynamics G'' + alpha G' + beta G = 0.
// Index loops mirror the formulas (x_j, row i) in these checks.
#![allow(clippy::needless_range_loop)]

use dragline_testkit::diag_models;

use diag_models::{paper_fourbar, Crank, Extra, FourBar};
use dragline_core::baumgarte::{
    check_gains, integrate, DopriOptions, Method, Start, Warning, RK4_RHO_DT_LIMIT,
};
use dragline_core::linalg::Lu;
use dragline_core::{BaumgarteError, BaumgarteOptions, BaumgarteRun, LsqOptions, Mechanism, SolveError};

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

fn opts(alpha: f64, beta: f64, dt: f64, t_end: f64, method: Method) -> BaumgarteOptions {
    BaumgarteOptions {
        alpha,
        beta,
        dt,
        t_end,
        method,
        start_lsq: LsqOptions { tol: 1e-13, ..LsqOptions::default() },
        ..BaumgarteOptions::default()
    }
}

fn wrap(x: f64) -> f64 {
    (x + std::f64::consts::PI).rem_euclid(TWO_PI) - std::f64::consts::PI
}

/// Largest angle error of the run against the closed-form position analysis.
fn closed_form_error(m: &FourBar, run: &BaumgarteRun) -> f64 {
    (0..run.len())
        .map(|k| {
            let want = m.closed_form(TWO_PI * run.t[k]);
            let q = run.q(k);
            wrap(q[0] - want[0]).abs().max(wrap(q[1] - want[1]).abs())
        })
        .fold(0.0, f64::max)
}

/// The consistent start solves position (from the rough guess) and velocity exactly.
#[test]
fn consistent_start_is_on_the_manifold() {
    let m = paper_fourbar();
    let run = integrate(&m, |_, _| {}, &Start::Consistent, &opts(6.0, 9.0, 1e-3, 0.0, Method::Rk4)).unwrap();
    assert_eq!(run.len(), 1);
    assert!(run.max_g[0] < 1e-12 && run.max_gdot[0] < 1e-12, "{run:?}");
    let want = m.closed_form(0.0);
    assert!((run.q(0)[0] - want[0]).abs() < 1e-10 && (run.q(0)[1] - want[1]).abs() < 1e-10);
}

/// (i) From a consistent start the drift stays below 1e-8 over 10 s: RK4 at dt = 1e-3 and
/// adaptive Dormand-Prince; both follow the closed-form motion.
#[test]
fn consistent_start_drift_stays_small() {
    let m = paper_fourbar();
    let rk4 = integrate(&m, |_, _| {}, &Start::Consistent, &opts(6.0, 9.0, 1e-3, 10.0, Method::Rk4)).unwrap();
    assert_eq!(rk4.len(), 10_001);
    assert!((rk4.t[10_000] - 10.0).abs() < 1e-12);
    assert!(rk4.warnings.is_empty(), "{:?}", rk4.warnings);
    let rk4_pos = closed_form_error(&m, &rk4);
    assert!(rk4.max_drift() < 1e-8, "RK4 drift {:e}", rk4.max_drift());
    assert!(rk4.max_velocity_drift() < 1e-8, "{:e}", rk4.max_velocity_drift());
    assert!(rk4_pos < 1e-8, "{rk4_pos:e}");

    let dp = DopriOptions { rtol: 1e-10, atol: 1e-12, ..DopriOptions::default() };
    let m2 = opts(6.0, 9.0, 0.01, 10.0, Method::DormandPrince(dp));
    let dopri = integrate(&m, |_, _| {}, &Start::Consistent, &m2).unwrap();
    assert_eq!(dopri.len(), 1001);
    let dopri_pos = closed_form_error(&m, &dopri);
    assert!(dopri.max_drift() < 1e-8, "DOPRI drift {:e}", dopri.max_drift());
    assert!(dopri_pos < 1e-8, "{dopri_pos:e}");
    eprintln!(
        "(i) RK4: drift {:.2e}, velocity drift {:.2e}, closed-form error {rk4_pos:.2e}; \
         DOPRI: drift {:.2e}, velocity drift {:.2e}, closed-form error {dopri_pos:.2e}, \
         {:?}",
        rk4.max_drift(),
        rk4.max_velocity_drift(),
        dopri.max_drift(),
        dopri.max_velocity_drift(),
        dopri.stats
    );
}

/// (ii) From an inconsistent start every constraint's residual follows the critically damped
/// solution G(t) = (G0 + (G0' + alpha G0 / 2) t) exp(-alpha t / 2) (alpha = 6, beta = 9).
#[test]
fn inconsistent_start_decays_as_critically_damped() {
    let m = paper_fourbar();
    let (alpha, beta) = (6.0, 9.0);
    let [t3, t4] = m.closed_form(0.0);
    let q0 = vec![t3 + 0.02, t4 - 0.03];
    let qd0 = vec![0.5, -0.4];
    let (mut g0, mut j, mut gt) = ([0.0; 2], [0.0; 4], [0.0; 2]);
    m.residual_jacobian(&q0, 0.0, &[], &mut g0, &mut j);
    m.g_t(&q0, 0.0, &[], &mut gt);
    let gd0 = [j[0] * qd0[0] + j[1] * qd0[1] + gt[0], j[2] * qd0[0] + j[3] * qd0[1] + gt[1]];
    let start = Start::AsGiven { q0, qd0 };
    let mut worst: f64 = 0.0;
    let mut decay_methods = Vec::new();
    let dp = DopriOptions { rtol: 1e-11, atol: 1e-13, ..DopriOptions::default() };
    for method in [Method::Rk4, Method::DormandPrince(dp)] {
        let run = integrate(&m, |_, _| {}, &start, &opts(alpha, beta, 1e-3, 3.0, method)).unwrap();
        let mut err: f64 = 0.0;
        let mut g = [0.0; 2];
        for k in 0..run.len() {
            let t = run.t[k];
            m.residual(run.q(k), t, &[], &mut g);
            for i in 0..2 {
                let want = (g0[i] + (gd0[i] + alpha * g0[i] / 2.0) * t) * (-alpha * t / 2.0).exp();
                err = err.max((g[i] - want).abs());
            }
        }
        assert!(err < 1e-6, "{method:?}: {err:e}");
        worst = worst.max(err);
        decay_methods.push((err, run.max_g[0], *run.max_g.last().unwrap()));
    }
    eprintln!(
        "(ii) G0 = {g0:?}, G0' = {gd0:?}; [error vs closed-form decay, max|G| at 0, at 3 s]: \
         RK4 {:?}, DOPRI {:?}",
        decay_methods[0], decay_methods[1]
    );
    assert!(worst < 1e-6);
}

/// (iii) At a coarse step (dt = 0.05 s) without stabilization the drift over 10 s is at least
/// ten times that with (alpha, beta) = (1, 0.25).
#[test]
fn stabilization_reduces_coarse_step_drift() {
    let m = paper_fourbar();
    let plain =
        integrate(&m, |_, _| {}, &Start::Consistent, &opts(0.0, 0.0, 0.05, 10.0, Method::Rk4)).unwrap();
    let stab =
        integrate(&m, |_, _| {}, &Start::Consistent, &opts(1.0, 0.25, 0.05, 10.0, Method::Rk4)).unwrap();
    let ratio = plain.max_drift() / stab.max_drift();
    eprintln!(
        "(iii) dt = 0.05: drift (0, 0) {:.3e}, (1, 0.25) {:.3e}, ratio {ratio:.1}; \
         velocity drift {:.3e} vs {:.3e}",
        plain.max_drift(),
        stab.max_drift(),
        plain.max_velocity_drift(),
        stab.max_velocity_drift()
    );
    assert!(ratio >= 10.0, "ratio {ratio}");
}

/// (iv) Warnings for gains off the critical-damping rule, a large step, negative gains; none
/// for (6, 9) at dt = 1e-3.
#[test]
fn warnings_follow_the_rules() {
    let m = paper_fourbar();
    let run = integrate(&m, |_, _| {}, &Start::Consistent, &opts(1.0, 1.0, 1e-3, 0.01, Method::Rk4)).unwrap();
    assert_eq!(run.warnings, [Warning::NotCriticallyDamped { alpha: 1.0, beta: 1.0 }]);
    let run = integrate(&m, |_, _| {}, &Start::Consistent, &opts(6.0, 9.0, 1e-3, 0.01, Method::Rk4)).unwrap();
    assert!(run.warnings.is_empty());
    assert!(check_gains(1.0, 0.25, 0.05, &Method::Rk4).is_empty());
    assert!(check_gains(0.0, 0.0, 0.05, &Method::Rk4).is_empty());
    // alpha dt = 0.6 > 0.5: too large for RK4 (rho = alpha / 2 = 12), not for DOPRI
    let w = check_gains(24.0, 144.0, 0.025, &Method::Rk4);
    assert!(
        matches!(w[..], [Warning::StepTooLarge { rho_dt, limit }]
            if (rho_dt - 0.3).abs() < 1e-12 && limit == RK4_RHO_DT_LIMIT),
        "{w:?}"
    );
    assert!(check_gains(24.0, 144.0, 0.025, &Method::DormandPrince(DopriOptions::default())).is_empty());
    assert!(check_gains(20.0, 100.0, 0.025, &Method::Rk4).is_empty());
    let w = check_gains(-1.0, 0.25, 1e-3, &Method::Rk4);
    assert!(matches!(w[..], [Warning::NegativeGain { .. }]), "{w:?}");
    assert!(w[0].to_string().contains("negative"));
}

/// A singular Jacobian stops the run with a typed error naming the time.
#[test]
fn singular_jacobian_names_the_time() {
    // loop.x stated twice over: J is 3 x 3 of rank 2 everywhere
    let m = FourBar {
        a: 0.05,
        b: 0.20,
        c: 0.15,
        d: 0.18,
        crank: Crank::Free,
        extra: Extra::ScaledX(2.0),
        guess: vec![0.5, 0.3, 1.2],
    };
    let start = Start::AsGiven { q0: vec![0.5, 0.3, 1.2], qd0: vec![0.0; 3] };
    let o = BaumgarteOptions { t0: 0.25, t_end: 1.0, ..opts(6.0, 9.0, 1e-3, 1.0, Method::Rk4) };
    let err = integrate(&m, |_, _| {}, &start, &o).unwrap_err();
    assert!(matches!(err, BaumgarteError::Solve(SolveError::Singular { t, .. }) if t == 0.25), "{err}");
    assert!(err.to_string().contains("t = 0.25"), "{err}");

    // a non-square mechanism is refused
    let lin = diag_models::Linear::new(1, 2, vec![1.0, 1.0], vec![0.0]);
    let err = integrate(&lin, |_, _| {}, &Start::Consistent, &o).unwrap_err();
    assert_eq!(err, BaumgarteError::Solve(SolveError::NotSquare { m: 1, n: 2 }));
    // sanity of the LU on the square singular model
    let mut j = [0.0; 9];
    m.jacobian(&[0.5, 0.3, 1.2], 0.25, &[], &mut j);
    assert!(Lu::new(3).factor(&j, 1e-12).is_err());
}
