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
use dragline_core::{
    Argument, BackendChoice, BaumgarteError, BaumgarteOptions, BaumgarteRun, Describe, LinearSolver,
    LsqOptions, Mechanism, NoInputs, SolveError, TimeGrid, ValueKind,
};

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

fn opts(alpha: f64, beta: f64, method: Method) -> BaumgarteOptions {
    BaumgarteOptions::default()
        .with_gains(alpha, beta)
        .with_method(method)
        .with_start_lsq(LsqOptions::default().with_tol(1e-13))
}

/// The grid from 0 to `t_end` by `dt`.
fn grid(dt: f64, t_end: f64) -> TimeGrid {
    TimeGrid::new(0.0, t_end, dt)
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
    let run = integrate(&m, &grid(1e-3, 0.0), Start::Consistent, &mut NoInputs, &opts(6.0, 9.0, Method::Rk4))
        .unwrap();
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
    let rk4 =
        integrate(&m, &grid(1e-3, 10.0), Start::Consistent, &mut NoInputs, &opts(6.0, 9.0, Method::Rk4))
            .unwrap();
    assert_eq!(rk4.len(), 10_001);
    assert!((rk4.t[10_000] - 10.0).abs() < 1e-12);
    assert!(rk4.warnings.is_empty(), "{:?}", rk4.warnings);
    let rk4_pos = closed_form_error(&m, &rk4);
    assert!(rk4.max_drift() < 1e-8, "RK4 drift {:e}", rk4.max_drift());
    assert!(rk4.max_velocity_drift() < 1e-8, "{:e}", rk4.max_velocity_drift());
    assert!(rk4_pos < 1e-8, "{rk4_pos:e}");

    let dp = DopriOptions::default().with_tolerances(1e-10, 1e-12);
    let m2 = opts(6.0, 9.0, Method::DormandPrince(dp));
    let dopri = integrate(&m, &grid(0.01, 10.0), Start::Consistent, &mut NoInputs, &m2).unwrap();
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
    let start = Start::AsGiven { q0: &q0, qd0: &qd0 };
    let mut worst: f64 = 0.0;
    let mut decay_methods = Vec::new();
    let dp = DopriOptions::default().with_tolerances(1e-11, 1e-13);
    for method in [Method::Rk4, Method::DormandPrince(dp)] {
        let run = integrate(&m, &grid(1e-3, 3.0), start, &mut NoInputs, &opts(alpha, beta, method)).unwrap();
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
        integrate(&m, &grid(0.05, 10.0), Start::Consistent, &mut NoInputs, &opts(0.0, 0.0, Method::Rk4))
            .unwrap();
    let stab =
        integrate(&m, &grid(0.05, 10.0), Start::Consistent, &mut NoInputs, &opts(1.0, 0.25, Method::Rk4))
            .unwrap();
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
    let run =
        integrate(&m, &grid(1e-3, 0.01), Start::Consistent, &mut NoInputs, &opts(1.0, 1.0, Method::Rk4))
            .unwrap();
    assert_eq!(run.warnings, [Warning::NotCriticallyDamped { alpha: 1.0, beta: 1.0 }]);
    let run =
        integrate(&m, &grid(1e-3, 0.01), Start::Consistent, &mut NoInputs, &opts(6.0, 9.0, Method::Rk4))
            .unwrap();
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
    let start = Start::AsGiven { q0: &[0.5, 0.3, 1.2], qd0: &[0.0; 3] };
    let (g, o) = (TimeGrid::new(0.25, 1.0, 1e-3), opts(6.0, 9.0, Method::Rk4));
    let err = integrate(&m, &g, start, &mut NoInputs, &o).unwrap_err();
    assert!(matches!(err, BaumgarteError::Solve(SolveError::Singular { t, .. }) if t == 0.25), "{err}");
    assert!(err.to_string().contains("t = 0.25"), "{err}");

    // a non-square mechanism is refused
    let lin = diag_models::Linear::new(1, 2, vec![1.0, 1.0], vec![0.0]);
    let err = integrate(&lin, &g, Start::Consistent, &mut NoInputs, &o).unwrap_err();
    assert_eq!(err, BaumgarteError::Solve(SolveError::NotSquare { m: 1, n: 2 }));
    // sanity of the LU on the square singular model
    let mut j = [0.0; 9];
    m.jacobian(&[0.5, 0.3, 1.2], 0.25, &[], &mut j);
    assert!(LinearSolver::new(3, None, BackendChoice::Auto).unwrap().factor(&j, 1e-12).is_err());
}

/// NaN in the state is a `SolveError::NonFinite` naming the quantity and the coordinate.
#[test]
fn non_finite_state_names_the_coordinate() {
    let m = paper_fourbar();
    let start = Start::AsGiven { q0: &[f64::NAN, 0.3], qd0: &[0.0; 2] };
    let err =
        integrate(&m, &grid(1e-3, 0.1), start, &mut NoInputs, &opts(6.0, 9.0, Method::Rk4)).unwrap_err();
    match &err {
        BaumgarteError::Solve(SolveError::NonFinite { t, what, index, name }) => {
            assert_eq!((*t, *what, *index, name.as_str()), (0.0, ValueKind::Q, 0, m.coord_name(0)), "{err}");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(err.time(), Some(0.0));
}

/// Settings that make no sense are refused before any work, each by its own variant.
#[test]
fn invalid_settings_are_refused() {
    let m = paper_fourbar();
    let o = opts(6.0, 9.0, Method::Rk4);
    let run = |g: &TimeGrid, o: &BaumgarteOptions| integrate(&m, g, Start::Consistent, &mut NoInputs, o);
    for g in [grid(0.0, 1.0), grid(-1e-3, 1.0), grid(1e-3, -1.0), TimeGrid::new(f64::NAN, 1.0, 1e-3)] {
        assert!(matches!(run(&g, &o), Err(BaumgarteError::Grid { .. })), "{g:?}");
    }
    let bad_gains = opts(f64::INFINITY, 9.0, Method::Rk4);
    assert!(matches!(run(&grid(1e-3, 1.0), &bad_gains), Err(BaumgarteError::Gains { .. })));
    let dp = Method::DormandPrince(DopriOptions::default().with_tolerances(0.0, 0.0));
    let err = run(&grid(1e-3, 1.0), &opts(6.0, 9.0, dp)).unwrap_err();
    assert_eq!(err, BaumgarteError::Tolerances { rtol: 0.0, atol: 0.0 });
    assert_eq!(err.time(), None);
    let dp = Method::DormandPrince(DopriOptions::default().with_step_control(0.9, 2.0, 5.0));
    let err = run(&grid(1e-3, 1.0), &opts(6.0, 9.0, dp)).unwrap_err();
    assert!(matches!(err, BaumgarteError::StepControl { fac_min: 2.0, .. }), "{err}");
    // the adaptive method's step cap
    let dp = Method::DormandPrince(DopriOptions::default().with_max_steps(3));
    let err = run(&grid(0.5, 10.0), &opts(6.0, 9.0, dp)).unwrap_err();
    assert!(matches!(err, BaumgarteError::TooManySteps { steps: 3, .. }), "{err}");
}

/// A start of the wrong length is a typed error naming the argument, as in tracking.
#[test]
fn a_start_of_the_wrong_length_is_an_error() {
    let m = paper_fourbar();
    let start = Start::AsGiven { q0: &[0.5, 0.3], qd0: &[0.0; 3] };
    let err =
        integrate(&m, &grid(1e-3, 0.1), start, &mut NoInputs, &opts(6.0, 9.0, Method::Rk4)).unwrap_err();
    let length = SolveError::Length { what: Argument::Qd, expected: 2, got: 3 };
    assert_eq!(err, BaumgarteError::Solve(length), "{err}");
    let start = Start::ConsistentFrom { guess: &[0.5] };
    let err =
        integrate(&m, &grid(1e-3, 0.1), start, &mut NoInputs, &opts(6.0, 9.0, Method::Rk4)).unwrap_err();
    let length = SolveError::Length { what: Argument::Guess, expected: 2, got: 1 };
    assert_eq!(err, BaumgarteError::Solve(length), "{err}");
}

/// The consistent start solves its position with the caller's Newton options (here: the
/// first angle wrapped into [10, 10 + 2 pi)), from the mechanism's guess or the one given.
#[test]
fn the_consistent_start_uses_the_callers_newton_options() {
    let m = paper_fourbar();
    // a field set after `default()` (not a struct literal) keeps this working should
    // NewtonOptions become #[non_exhaustive]
    #[allow(clippy::field_reassign_with_default)]
    let newton = {
        let mut newton = dragline_core::NewtonOptions::default();
        newton.wrap = vec![(0, 10.0, 10.0 + TWO_PI)];
        newton
    };
    let o = opts(6.0, 9.0, Method::Rk4).with_newton(newton);
    let want = m.closed_form(0.0);
    let guess = m.guess.clone();
    for start in [Start::Consistent, Start::ConsistentFrom { guess: &guess }] {
        let run = integrate(&m, &grid(1e-3, 0.0), start, &mut NoInputs, &o).unwrap();
        let q = run.q(0);
        assert!((10.0..10.0 + TWO_PI).contains(&q[0]), "{start:?}: {q:?}");
        assert!(wrap(q[0] - want[0]).abs() < 1e-10 && (q[1] - want[1]).abs() < 1e-10, "{q:?}");
        assert!(run.max_g[0] < 1e-12 && run.max_gdot[0] < 1e-12, "{run:?}");
    }
}
