//! Every hand-written test mechanism's derivatives against central finite differences.
// Index loops mirror the formulas (x_j, row i) in these checks.
#![allow(clippy::needless_range_loop)]

use dragline_testkit::diag_models;

use diag_models::{fd_check, Circle, Crank, Extra, FourBar, Linear};
use dragline_core::Mechanism;

fn fourbars() -> Vec<FourBar> {
    let mut out = Vec::new();
    for crank in [Crank::Driven { omega: 2.0 * std::f64::consts::PI }, Crank::Free] {
        for extra in [Extra::None, Extra::ScaledX(2.0), Extra::LawOfCosines, Extra::UnusedCoord] {
            out.push(FourBar { a: 0.05, b: 0.20, c: 0.15, d: 0.18, crank, extra, guess: vec![] });
        }
    }
    out
}

/// Deterministic, irregular test values.
fn values(n: usize, seed: f64) -> Vec<f64> {
    (0..n).map(|k| (seed * (k as f64 + 1.3)).sin() * 1.7 + 0.1 * k as f64).collect()
}

fn check<M: Mechanism>(mech: &M, label: &str) -> f64 {
    let n = mech.dims().n;
    let mut worst: f64 = 0.0;
    for (s, t) in [(0.37, 0.0), (1.91, 0.123), (2.72, 0.61), (5.3, 1.37)] {
        let (q, qd, qdd) = (values(n, s), values(n, s + 1.1), values(n, s + 2.3));
        let e = fd_check(mech, &q, &qd, &qdd, t, &[]);
        assert!(e.max() < 2e-6, "{label} at seed {s}: {e:?}");
        worst = worst.max(e.max());
    }
    worst
}

#[test]
fn fourbar_variants_match_finite_differences() {
    let mut worst: f64 = 0.0;
    for m in fourbars() {
        worst = worst.max(check(&m, &format!("{:?} {:?}", m.crank, m.extra)));
    }
    eprintln!("four-bar variants: worst finite-difference error {worst:.2e}");
}

#[test]
fn circle_and_linear_match_finite_differences() {
    let w1 = check(&Circle { r: 1.0 }, "circle");
    let lin = Linear::new(2, 3, vec![1.0, -2.0, 0.5, 3.0, 0.0, 1.0], vec![1.0, 2.0]);
    let w2 = check(&lin, "linear");
    eprintln!("circle {w1:.2e}, linear {w2:.2e}");
}

#[test]
fn closed_form_closes_the_loop() {
    let m = diag_models::paper_fourbar();
    let mut worst: f64 = 0.0;
    for k in 0..64 {
        let t = k as f64 / 64.0;
        let q = m.closed_form(2.0 * std::f64::consts::PI * t);
        let mut g = [0.0; 2];
        m.residual(&q, t, &[], &mut g);
        worst = worst.max(g[0].abs()).max(g[1].abs());
    }
    assert!(worst < 1e-15, "{worst:e}");
}
