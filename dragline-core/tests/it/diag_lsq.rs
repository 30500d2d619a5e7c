//! The rank-revealing least-squares Newton against independent truth.
// Index loops mirror the formulas (x_j, row i) in these checks.
#![allow(clippy::needless_range_loop)]

use dragline_testkit::diag_models;

use diag_models::{Crank, Extra, FourBar, Linear};
use dragline_core::{solve_lsq, Argument, BackendChoice, LinearSolver, LsqError, LsqOptions, Mechanism};

fn free_fourbar(extra: Extra) -> FourBar {
    FourBar { a: 0.05, b: 0.20, c: 0.15, d: 0.18, crank: Crank::Free, extra, guess: vec![] }
}

fn tight() -> LsqOptions {
    LsqOptions::default().with_tol(1e-13)
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a, x| a.max(x.abs()))
}

/// Plain Newton with LU, as a square solver would do it: how far does it get?
fn plain_newton<M: Mechanism>(m: &M, q: &mut [f64], iters: usize) -> Result<f64, String> {
    let n = q.len();
    let (mut g, mut j, mut s) = (vec![0.0; n], vec![0.0; n * n], vec![0.0; n]);
    let mut lu = LinearSolver::new(n, None, BackendChoice::Auto).unwrap();
    for k in 0..iters {
        m.residual_jacobian(q, 0.0, &[], &mut g, &mut j);
        if max_abs(&g) < 1e-13 {
            return Ok(max_abs(&g));
        }
        lu.factor(&j, 1e-12)
            .map_err(|e| format!("singular at iteration {k}: {e:?}, max|G| = {:e}", max_abs(&g)))?;
        lu.solve_in_place(&mut g, &mut s);
        for i in 0..n {
            q[i] -= g[i];
        }
    }
    m.residual(q, 0.0, &[], &mut g);
    Err(format!("no convergence: max|G| = {:e}", max_abs(&g)))
}

/// A consistent rank-2 3 x 3 system (loop.x repeated twice over): LU reports J singular
/// at the start; the least-squares Newton closes the loop.
#[test]
fn converges_where_lu_is_singular() {
    let m = free_fourbar(Extra::ScaledX(2.0));
    let guess = [0.5, 0.3, 1.2];
    let mut j = [0.0; 9];
    m.jacobian(&guess, 0.0, &[], &mut j);
    assert!(LinearSolver::new(3, None, BackendChoice::Auto).unwrap().factor(&j, 1e-12).is_err());
    assert!(plain_newton(&m, &mut guess.clone(), 50).is_err());

    let mut q = guess;
    let r = solve_lsq(&m, &mut q, 0.0, &[], &tight()).unwrap();
    let mut g = [0.0; 3];
    m.residual(&q, 0.0, &[], &mut g);
    assert!(max_abs(&g) < 1e-12, "{g:?}");
    assert_eq!(r.rank, 2);
    assert_eq!(r.residual, max_abs(&g));
    // the loop closes: theta3, theta4 agree with the closed form at the solved crank angle
    let [t3, t4] = m.closed_form(q[0]);
    let err = (q[1] - t3).abs().max((q[2] - t4).abs());
    assert!(err < 1e-10, "{err:e}");
    eprintln!(
        "duplicate: {} iterations, max|G| = {:.2e}, closed-form error {err:.2e}, q = {q:?}, closed form {:?}",
        r.iterations,
        r.residual,
        [t3, t4]
    );
}

/// The law-of-cosines model: J is regular off the manifold, singular on it. The least-squares
/// Newton reaches max|G| < 1e-12, where LU reports J singular.
#[test]
fn converges_onto_a_manifold_of_rank_drop() {
    let m = free_fourbar(Extra::LawOfCosines);
    let t2 = 0.7;
    let [t3, t4] = m.closed_form(t2);
    let guess = [t2 + 0.03, t3 - 0.02, t4 + 0.025];
    let mut q = guess;
    let r = solve_lsq(&m, &mut q, 0.0, &[], &tight()).unwrap();
    assert!(r.residual < 1e-12, "{r:?}");
    let mut j = [0.0; 9];
    m.jacobian(&q, 0.0, &[], &mut j);
    assert!(LinearSolver::new(3, None, BackendChoice::Auto).unwrap().factor(&j, 1e-12).is_err());
    let [t3, t4] = m.closed_form(q[0]);
    let err = (q[1] - t3).abs().max((q[2] - t4).abs());
    assert!(err < 1e-10, "{err:e}");
    let mut p = guess;
    let plain = plain_newton(&m, &mut p, 50);
    eprintln!(
        "law of cosines: {} iterations, max|G| = {:.2e}, rank {}, singular values {:?}, \
         closed-form error {err:.2e}; plain Newton: {plain:?}",
        r.iterations, r.residual, r.rank, r.singular_values
    );
}

/// Underdetermined linear G = A q - b (2 x 4, full row rank): one step from q0 lands on
/// q0 - A^T (A A^T)^{-1} (A q0 - b), the nearest solution; from 0 that is the pseudo-inverse
/// solution A^+ b.
#[test]
fn minimum_norm_step_on_an_underdetermined_linear_system() {
    let a = vec![1.0, 2.0, -1.0, 0.5, 0.0, 1.0, 3.0, -2.0];
    let b = vec![1.5, -0.5];
    let lin = Linear::new(2, 4, a.clone(), b.clone());
    // A A^T and its inverse, by hand
    let row = |i: usize| &a[i * 4..(i + 1) * 4];
    let dot = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>();
    let (s00, s01, s11) = (dot(row(0), row(0)), dot(row(0), row(1)), dot(row(1), row(1)));
    let det = s00 * s11 - s01 * s01;
    let nearest = |q0: [f64; 4]| -> [f64; 4] {
        let r = [dot(row(0), &q0) - b[0], dot(row(1), &q0) - b[1]];
        let y = [(s11 * r[0] - s01 * r[1]) / det, (s00 * r[1] - s01 * r[0]) / det];
        let mut x = q0;
        for j in 0..4 {
            x[j] -= row(0)[j] * y[0] + row(1)[j] * y[1];
        }
        x
    };
    let mut worst: f64 = 0.0;
    for q0 in [[0.0; 4], [1.0, -2.0, 0.3, 4.0]] {
        let want = nearest(q0);
        let mut q = q0;
        let r = solve_lsq(&lin, &mut q, 0.0, &[], &tight()).unwrap();
        assert_eq!(r.iterations, 1);
        assert_eq!(r.rank, 2);
        let err = (0..4).map(|j| (q[j] - want[j]).abs()).fold(0.0, f64::max);
        assert!(err < 1e-14, "{q:?} vs {want:?}");
        worst = worst.max(err);
    }
    eprintln!("min-norm: worst error {worst:.2e}");
}

/// Rank-deficient consistent linear system (r2 = r0 + r1): the solution from 0 is the
/// pseudo-inverse solution, i.e. the minimum-norm solution of the two independent rows.
#[test]
fn minimum_norm_on_a_rank_deficient_linear_system() {
    let r0 = [2.0, -1.0, 0.0];
    let r1 = [1.0, 1.0, 1.0];
    let r2 = [3.0, 0.0, 1.0];
    let b = [1.0, 2.0, 3.0];
    let lin = Linear::new(3, 3, [r0, r1, r2].concat(), b.to_vec());
    let dot = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>();
    let (s00, s01, s11) = (dot(&r0, &r0), dot(&r0, &r1), dot(&r1, &r1));
    let det = s00 * s11 - s01 * s01;
    let y = [(s11 * b[0] - s01 * b[1]) / det, (s00 * b[1] - s01 * b[0]) / det];
    let want: Vec<f64> = (0..3).map(|j| r0[j] * y[0] + r1[j] * y[1]).collect();
    let mut q = [0.0; 3];
    let r = solve_lsq(&lin, &mut q, 0.0, &[], &tight()).unwrap();
    assert_eq!(r.rank, 2);
    let err = (0..3).map(|j| (q[j] - want[j]).abs()).fold(0.0, f64::max);
    assert!(err < 1e-14, "{q:?} vs {want:?}");
    eprintln!("rank-deficient min-norm: error {err:.2e}");
}

/// Inconsistent equations x = 1, x = 2: Gauss-Newton finds the least-squares point 1.5 and
/// reports that it stalled there, with the residual 0.5.
#[test]
fn inconsistent_system_stalls_with_its_residual() {
    let lin = Linear::new(2, 1, vec![1.0, 1.0], vec![1.0, 2.0]);
    let mut q = [0.0];
    let err = solve_lsq(&lin, &mut q, 0.0, &[], &tight()).unwrap_err();
    match err {
        LsqError::Stalled { residual, rank, .. } => {
            assert!((residual - 0.5).abs() < 1e-15);
            assert_eq!(rank, 1);
        }
        e => panic!("{e}"),
    }
    assert!((q[0] - 1.5).abs() < 1e-15);
    let e = solve_lsq(&lin, &mut [0.0, 0.0], 0.0, &[], &tight()).unwrap_err();
    assert!(matches!(e, LsqError::Length { what: Argument::Q, expected: 1, got: 2 }));
}
