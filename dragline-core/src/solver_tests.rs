//! The faer backends against the hand-written [`Lu`] (and an explicit inverse) on random
//! well-conditioned, near-singular, singular and patterned sparse matrices.

use super::*;

/// SplitMix64: deterministic random numbers without a dependency.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [-1, 1).
    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    fn below(&mut self, k: usize) -> usize {
        (self.next_u64() % k as u64) as usize
    }
}

/// A random n x n row-major matrix with a dominant diagonal (well conditioned).
fn well_conditioned(rng: &mut Rng, n: usize) -> Vec<f64> {
    let mut a: Vec<f64> = (0..n * n).map(|_| rng.uniform()).collect();
    for i in 0..n {
        a[i * n + i] += if i % 2 == 0 { 2.0 } else { -2.0 } * (n as f64).sqrt();
    }
    a
}

fn matvec(a: &[f64], x: &[f64], n: usize) -> Vec<f64> {
    (0..n).map(|i| (0..n).map(|j| a[i * n + j] * x[j]).sum()).collect()
}

fn matvec_t(a: &[f64], x: &[f64], n: usize) -> Vec<f64> {
    (0..n).map(|j| (0..n).map(|i| a[i * n + j] * x[i]).sum()).collect()
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

fn max_abs(a: &[f64]) -> f64 {
    a.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Solves with a dense-layout solver of the given backend: (x, x of the transposed system).
fn solve_both(backend: Backend, a: &[f64], b: &[f64], n: usize) -> (Vec<f64>, Vec<f64>, LinearSolver) {
    let mut s = LinearSolver::new(n, None, BackendChoice::Force(backend)).unwrap();
    assert_eq!(s.backend(), backend);
    s.factor(a, 1e-14).unwrap();
    let mut scratch = vec![0.0; n];
    let mut x = b.to_vec();
    s.solve_in_place(&mut x, &mut scratch);
    let mut xt = b.to_vec();
    s.solve_transpose_in_place(&mut xt, &mut scratch);
    (x, xt, s)
}

/// `||A^-1||_1` by solving for every unit vector.
fn exact_inverse_norm_1(s: &LinearSolver) -> f64 {
    let n = s.n();
    let mut scratch = vec![0.0; n];
    (0..n)
        .map(|j| {
            let mut e = vec![0.0; n];
            e[j] = 1.0;
            s.solve_in_place(&mut e, &mut scratch);
            e.iter().map(|x| x.abs()).sum::<f64>()
        })
        .fold(0.0, f64::max)
}

const ALL: [Backend; 3] = [Backend::SmallDense, Backend::FaerDense, Backend::FaerSparse];

#[test]
fn backends_agree_on_well_conditioned_matrices() {
    let mut rng = Rng(7);
    for n in [1, 2, 5, 17, 64, 130] {
        let a = well_conditioned(&mut rng, n);
        let x_true: Vec<f64> = (0..n).map(|_| rng.uniform()).collect();
        let b = matvec(&a, &x_true, n);
        let bt = matvec_t(&a, &x_true, n);
        let mut reference: Option<(f64, f64)> = None;
        for backend in ALL {
            let (x, _, mut s) = solve_both(backend, &a, &b, n);
            assert!(max_diff(&x, &x_true) < 1e-12, "{backend:?} n = {n}: {}", max_diff(&x, &x_true));
            let mut xt = bt.clone();
            s.solve_transpose_in_place(&mut xt, &mut vec![0.0; n]);
            assert!(max_diff(&xt, &x_true) < 1e-12, "{backend:?} n = {n} transpose");
            let exact = s.norm_1() * exact_inverse_norm_1(&s);
            let est = s.condition_estimate_1norm();
            assert!(est <= exact * (1.0 + 1e-10) && est >= 0.3 * exact, "{backend:?} n = {n}: {est} {exact}");
            assert!(s.condition_estimate() >= 1.0 && s.condition_estimate().is_finite());
            // the determinant and its sign agree with the small LU's
            let det = s.determinant();
            match reference {
                None => reference = Some((det, s.determinant_sign())),
                Some((d0, sign0)) => {
                    assert_eq!(s.determinant_sign(), sign0, "{backend:?} n = {n}");
                    if d0.is_finite() && d0 != 0.0 {
                        assert!((det - d0).abs() <= 1e-9 * d0.abs(), "{backend:?} n = {n}: {det} {d0}");
                    }
                }
            }
            assert_eq!(s.determinant_sign(), det.signum(), "{backend:?} n = {n}");
        }
    }
}

#[test]
fn dense_backends_have_the_same_pivots() {
    let mut rng = Rng(11);
    let n = 90;
    let a = well_conditioned(&mut rng, n);
    let (_, _, small) = solve_both(Backend::SmallDense, &a, &vec![1.0; n], n);
    let (_, _, faer) = solve_both(Backend::FaerDense, &a, &vec![1.0; n], n);
    let (p0, c0) = small.min_pivot();
    let (p1, c1) = faer.min_pivot();
    assert_eq!(c0, c1);
    assert!((p0 - p1).abs() <= 1e-12 * p0, "{p0} {p1}");
}

#[test]
fn backends_agree_near_singularity() {
    let mut rng = Rng(3);
    for (n, eps) in [(6, 1e-8), (48, 1e-9), (100, 1e-7)] {
        // the last row is the sum of the first two plus eps times a random row
        let mut a = well_conditioned(&mut rng, n);
        for j in 0..n {
            a[(n - 1) * n + j] = a[j] + a[n + j] + eps * rng.uniform();
        }
        let b: Vec<f64> = (0..n).map(|_| rng.uniform()).collect();
        let (x0, _, mut s0) = solve_both(Backend::SmallDense, &a, &b, n);
        let cond0 = s0.condition_estimate_1norm();
        assert!(cond0 > 0.01 / eps, "n = {n}: cond {cond0:e}");
        for backend in [Backend::FaerDense, Backend::FaerSparse] {
            let (x, _, mut s) = solve_both(backend, &a, &b, n);
            // both solutions have a backward error at rounding level; they differ by at most
            // cond * eps_machine relative
            let res = max_diff(&matvec(&a, &x, n), &b);
            assert!(res < 1e-9 * max_abs(&x).max(1.0), "{backend:?} n = {n}: residual {res:e}");
            let tol = 1e3 * cond0 * f64::EPSILON * max_abs(&x0);
            assert!(max_diff(&x, &x0) < tol, "{backend:?} n = {n}: {:e} > {tol:e}", max_diff(&x, &x0));
            let cond = s.condition_estimate_1norm();
            assert!(cond > 0.1 * cond0 && cond < 10.0 * cond0, "{backend:?} n = {n}: {cond:e} vs {cond0:e}");
        }
    }
}

/// A banded n x n pattern (bandwidth 2) plus `extra` random entries, in shuffled order, with
/// one duplicated entry; its values; and the dense matrix they sum to.
fn random_sparse(rng: &mut Rng, n: usize, extra: usize) -> (Vec<(u32, u32)>, Vec<f64>, Vec<f64>) {
    let mut pattern = Vec::new();
    for i in 0..n {
        for j in i.saturating_sub(2)..(i + 3).min(n) {
            pattern.push((i as u32, j as u32));
        }
    }
    for _ in 0..extra {
        pattern.push((rng.below(n) as u32, rng.below(n) as u32));
    }
    pattern.push(pattern[n / 2]);
    for k in (1..pattern.len()).rev() {
        pattern.swap(k, rng.below(k + 1));
    }
    let values: Vec<f64> =
        pattern.iter().map(|&(i, j)| if i == j { 4.0 + rng.uniform() } else { rng.uniform() }).collect();
    let mut dense = vec![0.0; n * n];
    scatter_dense(&pattern, &values, n, &mut dense);
    (pattern, values, dense)
}

#[test]
fn patterned_sparse_matrices_match_the_dense_lu() {
    let mut rng = Rng(5);
    for (n, extra) in [(3, 1), (40, 30), (300, 200), (1000, 500)] {
        let (pattern, values, dense) = random_sparse(&mut rng, n, extra);
        let b: Vec<f64> = (0..n).map(|_| rng.uniform()).collect();
        let mut lu = Lu::new(n);
        lu.factor(&dense, 1e-14).unwrap();
        let mut x0 = b.clone();
        lu.solve_in_place(&mut x0, &mut vec![0.0; n]);
        let mut xt0 = b.clone();
        lu.solve_transpose_in_place(&mut xt0, &mut vec![0.0; n]);
        assert_eq!(
            choose_backend(n, Some(&pattern)),
            if n <= SMALL_DENSE_MAX_N { Backend::SmallDense } else { Backend::FaerSparse }
        );
        for backend in ALL {
            let mut s = LinearSolver::new(n, Some(&pattern), BackendChoice::Force(backend)).unwrap();
            assert_eq!(s.values_len(), pattern.len());
            s.factor(&values, 1e-14).unwrap();
            let mut x = b.clone();
            s.solve_in_place(&mut x, &mut vec![0.0; n]);
            assert!(max_diff(&x, &x0) < 1e-12 * max_abs(&x0).max(1.0), "{backend:?} n = {n}");
            let mut xt = b.clone();
            s.solve_transpose_in_place(&mut xt, &mut vec![0.0; n]);
            assert!(max_diff(&xt, &xt0) < 1e-12 * max_abs(&xt0).max(1.0), "{backend:?} n = {n} T");
            assert_eq!(s.determinant_sign(), lu.determinant().signum(), "{backend:?} n = {n}");
            let mut back = vec![0.0; n * n];
            s.to_dense(&values, &mut back);
            assert_eq!(back, dense);
        }
        // refactoring with new values on the same pattern reuses the analysis
        let mut s = LinearSolver::new(n, Some(&pattern), BackendChoice::Force(Backend::FaerSparse)).unwrap();
        for round in 0..3 {
            let v: Vec<f64> = values.iter().map(|x| x * (1.0 + 0.1 * round as f64)).collect();
            s.factor(&v, 1e-14).unwrap();
            let mut x = b.clone();
            s.solve_in_place(&mut x, &mut vec![0.0; n]);
            let scaled: Vec<f64> = x0.iter().map(|x| x / (1.0 + 0.1 * round as f64)).collect();
            assert!(max_diff(&x, &scaled) < 1e-12 * max_abs(&x0).max(1.0));
        }
    }
}

#[test]
fn singular_matrices_name_the_dependent_column() {
    let mut rng = Rng(9);
    for n in [4, 50, 200] {
        let (pattern, mut values, _) = random_sparse(&mut rng, n, n / 2);
        let k = n / 3;
        // column k numerically zero (its entries stay in the pattern)
        for (v, &(_, c)) in values.iter_mut().zip(&pattern) {
            if c as usize == k {
                *v = 0.0;
            }
        }
        for backend in ALL {
            let mut s = LinearSolver::new(n, Some(&pattern), BackendChoice::Force(backend)).unwrap();
            let err = s.factor(&values, 1e-13).unwrap_err();
            assert_eq!(err.col, k, "{backend:?} n = {n}");
            assert!(!s.is_factored());
        }
        // column k structurally absent: found by the symbolic pass of the sparse LU
        let keep: Vec<usize> = (0..pattern.len()).filter(|&i| pattern[i].1 as usize != k).collect();
        let p2: Vec<(u32, u32)> = keep.iter().map(|&i| pattern[i]).collect();
        let v2: Vec<f64> = keep.iter().map(|&i| values[i]).collect();
        for backend in ALL {
            let mut s = LinearSolver::new(n, Some(&p2), BackendChoice::Force(backend)).unwrap();
            assert_eq!(s.factor(&v2, 1e-13).unwrap_err().col, k, "{backend:?} n = {n} structural");
        }
        // a NaN entry is singular, not a panic
        let mut v3 = values.clone();
        v3.iter_mut().for_each(|v| *v += 1.0);
        v3[0] = f64::NAN;
        for backend in ALL {
            let mut s = LinearSolver::new(n, Some(&pattern), BackendChoice::Force(backend)).unwrap();
            assert!(s.factor(&v3, 1e-13).is_err(), "{backend:?} n = {n} NaN");
        }
    }
}

#[test]
fn bad_patterns_are_typed_errors() {
    for backend in ALL {
        let err = LinearSolver::new(3, Some(&[(0, 0), (3, 1)]), BackendChoice::Force(backend)).unwrap_err();
        assert_eq!(err, PatternError::OutOfRange { index: 1, row: 3, col: 1, nrows: 3, ncols: 3 });
    }
}

#[test]
fn auto_choice_follows_size_and_density() {
    assert_eq!(choose_backend(6, None), Backend::SmallDense);
    assert_eq!(choose_backend(SMALL_DENSE_MAX_N + 1, None), Backend::FaerDense);
    let n = 100;
    let diag: Vec<(u32, u32)> = (0..n as u32).map(|i| (i, i)).collect();
    assert_eq!(choose_backend(n, Some(&diag)), Backend::FaerSparse);
    let full: Vec<(u32, u32)> = (0..n as u32).flat_map(|i| (0..n as u32).map(move |j| (i, j))).collect();
    assert_eq!(choose_backend(n, Some(&full)), Backend::FaerDense);
    let s = LinearSolver::new(n, Some(&full), BackendChoice::Auto).unwrap();
    assert_eq!(s.backend(), Backend::FaerDense);
}

#[test]
fn empty_systems_are_trivial() {
    for backend in ALL {
        let mut s = LinearSolver::new(0, None, BackendChoice::Force(backend)).unwrap();
        s.factor(&[], 1e-14).unwrap();
        s.solve_in_place(&mut [], &mut []);
        assert_eq!(s.condition_estimate_1norm(), 1.0);
        assert_eq!(s.determinant_sign(), 1.0);
    }
}
