//! Rank-revealing least-squares (minimum-norm) Gauss-Newton for G(q, t) = 0.
//!
//! Plain Newton needs a square, regular Jacobian. This solver works for any m x n system
//! (m != n allowed) and for a rank-deficient J, e.g. a 3 x 3 system whose third equation is a
//! consequence of the first two: its Jacobian has rank 2 on the constraint manifold, so LU
//! reports it singular exactly where the solution lies.
//!
//! # The step
//!
//! With the singular value decomposition J = U S V^T (singular values s_1 >= s_2 >= ...), the
//! step is the minimum-norm least-squares solution of J dq = -G,
//!
//! ```text
//! dq = -J^+ G = - sum_{i : s_i > rcond * s_1}  v_i (u_i . G) / s_i,
//! ```
//!
//! where directions with singular values at or below `rcond * s_1` are truncated (they count as
//! the numerical null space). Among all minimisers of |J dq + G| it is the shortest, so from
//! q_0 on an underdetermined system the iteration moves to the nearest point of the manifold to
//! first order (for a linear G(q) = A q - b, one step lands exactly on q_0 - A^+ (A q_0 - b)).
//!
//! # Globalisation
//!
//! The step is a descent direction of f(q) = |G|^2: its slope is
//! grad f . dq = 2 G^T J dq = -2 |J dq|^2 <= 0 (J dq = -P G, the projection of -G onto the range
//! of J). The step length lambda = 1, 1/2, 1/4, ... is cut until the Armijo condition
//! f(q + lambda dq) <= f(q) - 2 c lambda |J dq|^2 holds (c = 1e-4). If no length is accepted the
//! iteration sits at a least-squares minimum off the manifold: the equations are inconsistent
//! there ([`LsqError::Stalled`]).
//!
//! Convergence is declared on max|G| <= `tol`. The report gives the numerical rank of J at the
//! solution (singular values above `rcond * s_1`).
//!
//! The SVD comes from nalgebra's dynamic `DMatrix` and allocates: this solver is meant for
//! start-up, diagnostics and recovery, not the per-step hot path.

use nalgebra::DMatrix;

use crate::error::Argument;
use crate::Mechanism;

/// Armijo sufficient-decrease constant.
const ARMIJO: f64 = 1e-4;
/// Iteration cap handed to nalgebra's SVD (its own default is "forever").
const SVD_MAX_ITER: usize = 10_000;

/// Settings of [`solve_lsq`], built from the defaults with the `with_*` methods:
///
/// ```
/// let opts = dragline_core::LsqOptions::default().with_tol(1e-13);
/// assert_eq!(opts.tol, 1e-13);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct LsqOptions {
    /// Convergence tolerance on max|G_i| (absolute, in the constraints' own units).
    pub tol: f64,
    /// Maximum number of Gauss-Newton iterations.
    pub max_iter: usize,
    /// Singular values at or below `rcond * sigma_max` are truncated (treated as zero).
    pub rcond: f64,
    /// Maximum number of step halvings in one line search.
    pub max_halvings: usize,
}

impl Default for LsqOptions {
    fn default() -> Self {
        LsqOptions { tol: 1e-10, max_iter: 100, rcond: 1e-10, max_halvings: 40 }
    }
}

impl LsqOptions {
    /// These options with `tol` set (the tolerance on max|G_i|).
    pub fn with_tol(mut self, tol: f64) -> Self {
        self.tol = tol;
        self
    }

    /// These options with `max_iter` set (the iteration limit).
    pub fn with_max_iter(mut self, max_iter: usize) -> Self {
        self.max_iter = max_iter;
        self
    }

    /// These options with `rcond` set (the relative singular value cutoff).
    pub fn with_rcond(mut self, rcond: f64) -> Self {
        self.rcond = rcond;
        self
    }

    /// These options with `max_halvings` set (the line search's halvings).
    pub fn with_max_halvings(mut self, max_halvings: usize) -> Self {
        self.max_halvings = max_halvings;
        self
    }
}

/// What a successful [`solve_lsq`] did.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct LsqReport {
    /// Gauss-Newton iterations taken (0 if the start already satisfied the tolerance).
    pub iterations: usize,
    /// max|G_i| at the solution.
    pub residual: f64,
    /// Numerical rank of J at the solution (singular values above `rcond * sigma_max`).
    pub rank: usize,
    /// Singular values of J at the solution, descending (min(m, n) of them).
    pub singular_values: Vec<f64>,
}

/// Why [`solve_lsq`] failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LsqError {
    /// A slice had the wrong length for the mechanism.
    #[error("`{what}` has length {got}, the mechanism needs {expected}")]
    Length {
        /// Which argument ([`Argument::Q`] or [`Argument::Inputs`]).
        what: Argument,
        /// The length the mechanism's dimensions require.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// G or J contained NaN or infinity.
    #[error("non-finite residual or Jacobian at iteration {iteration}")]
    NonFinite {
        /// The iteration (0 = the starting point).
        iteration: usize,
    },
    /// nalgebra's SVD did not converge.
    #[error("the SVD of the Jacobian did not converge at iteration {iteration}")]
    Svd {
        /// The iteration.
        iteration: usize,
    },
    /// The line search found no decrease of |G|^2: a least-squares minimum (or a point where
    /// the step is lost in rounding) with the constraints not satisfied.
    #[error(
        "stalled after {iterations} iterations at max|G| = {residual:e} (rank {rank}): \
         a least-squares minimum off the constraints, the equations are inconsistent here"
    )]
    Stalled {
        /// Iterations taken.
        iterations: usize,
        /// max|G_i| reached.
        residual: f64,
        /// Numerical rank of J there.
        rank: usize,
    },
    /// The iteration cap was reached.
    #[error("no convergence in {iterations} iterations: max|G| = {residual:e} (rank {rank})")]
    NoConvergence {
        /// Iterations taken.
        iterations: usize,
        /// max|G_i| reached.
        residual: f64,
        /// Numerical rank of J at the last iterate.
        rank: usize,
    },
}

/// A singular value decomposition of an m x n row-major matrix with the *full* right basis:
/// `v` is n x n even when m < n (the matrix is padded with zero rows first), so the right null
/// space is always available.
#[derive(Clone, Debug)]
pub(crate) struct FullSvd {
    /// Rows of the original matrix.
    pub m: usize,
    /// n singular values, descending; entries past min(m, n) are padding zeros.
    pub sigma: Vec<f64>,
    /// Left singular vectors, max(m, n) x n (rows past m belong to the padding).
    pub u: DMatrix<f64>,
    /// Right singular vectors as columns, n x n.
    pub v: DMatrix<f64>,
}

impl FullSvd {
    /// Decomposes the row-major m x n matrix `a`; `None` if nalgebra's SVD fails to converge
    /// or `a` holds non-finite values.
    pub fn new(a: &[f64], m: usize, n: usize) -> Option<FullSvd> {
        debug_assert_eq!(a.len(), m * n);
        if a.iter().any(|x| !x.is_finite()) {
            return None;
        }
        let rows = m.max(n);
        if n == 0 {
            return Some(FullSvd {
                m,
                sigma: Vec::new(),
                u: DMatrix::zeros(rows, 0),
                v: DMatrix::zeros(0, 0),
            });
        }
        let mut padded = DMatrix::<f64>::zeros(rows, n);
        for i in 0..m {
            for j in 0..n {
                padded[(i, j)] = a[i * n + j];
            }
        }
        let svd = padded.try_svd(true, true, f64::EPSILON, SVD_MAX_ITER)?;
        let u = svd.u?;
        let v = svd.v_t?.transpose();
        let sigma = svd.singular_values.iter().copied().collect();
        Some(FullSvd { m, sigma, u, v })
    }

    /// The largest singular value (0 for an empty or zero matrix).
    pub fn sigma_max(&self) -> f64 {
        self.sigma.iter().copied().fold(0.0, f64::max)
    }

    /// The truncation threshold `rcond * sigma_max`.
    pub fn threshold(&self, rcond: f64) -> f64 {
        rcond * self.sigma_max()
    }

    /// Numerical rank: singular values strictly above `rcond * sigma_max`.
    pub fn rank(&self, rcond: f64) -> usize {
        let thr = self.threshold(rcond);
        self.sigma.iter().filter(|&&s| s > thr).count()
    }

    /// The min(m, n) genuine singular values, descending.
    pub fn singular_values(&self) -> Vec<f64> {
        let k = self.m.min(self.sigma.len());
        let mut s: Vec<f64> = self.sigma[..k].to_vec();
        s.sort_by(|a, b| b.total_cmp(a));
        s
    }

    /// x = A^+ b with singular values at or below `rcond * sigma_max` truncated.
    pub fn pinv_solve(&self, b: &[f64], rcond: f64, x: &mut [f64]) {
        let thr = self.threshold(rcond);
        x.iter_mut().for_each(|v| *v = 0.0);
        for (k, &s) in self.sigma.iter().enumerate() {
            if s <= thr || s == 0.0 {
                continue;
            }
            let coef: f64 = (0..self.m).map(|i| self.u[(i, k)] * b[i]).sum::<f64>() / s;
            for (j, xj) in x.iter_mut().enumerate() {
                *xj += coef * self.v[(j, k)];
            }
        }
    }

    /// Columns of V spanning the numerical right null space (singular values at or below
    /// `rcond * sigma_max`), each of unit 2-norm.
    pub fn null_space(&self, rcond: f64) -> Vec<Vec<f64>> {
        let thr = self.threshold(rcond);
        let n = self.v.nrows();
        let mut idx: Vec<usize> = (0..self.sigma.len()).filter(|&k| self.sigma[k] <= thr).collect();
        // smallest singular value first: the "most null" direction leads
        idx.sort_by(|&a, &b| self.sigma[a].total_cmp(&self.sigma[b]));
        idx.into_iter().map(|k| (0..n).map(|j| self.v[(j, k)]).collect()).collect()
    }
}

/// The minimum-norm least-squares solution of the row-major m x n system `A x = b`
/// (singular values at or below `rcond * sigma_max` truncated), with the numerical rank of A.
///
/// Returns `None` if A holds non-finite values or the SVD fails to converge.
///
/// ```
/// use dragline_core::lsq::min_norm_solve;
/// // one equation x + y = 2: the shortest solution is (1, 1)
/// let (x, rank) = min_norm_solve(&[1.0, 1.0], 1, 2, &[2.0], 1e-12).unwrap();
/// assert_eq!(rank, 1);
/// assert!((x[0] - 1.0).abs() < 1e-15 && (x[1] - 1.0).abs() < 1e-15);
/// ```
pub fn min_norm_solve(a: &[f64], m: usize, n: usize, b: &[f64], rcond: f64) -> Option<(Vec<f64>, usize)> {
    assert_eq!(a.len(), m * n, "min_norm_solve: A must be m x n");
    assert_eq!(b.len(), m, "min_norm_solve: b must have length m");
    let svd = FullSvd::new(a, m, n)?;
    let mut x = vec![0.0; n];
    svd.pinv_solve(b, rcond, &mut x);
    Some((x, svd.rank(rcond)))
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |acc, x| acc.max(x.abs()))
}

fn sum_sq(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum()
}

/// Solves G(q, t) = 0 for q in place by the rank-revealing least-squares Gauss-Newton described
/// in the [module docs](self). `q` holds the starting guess on entry and the last iterate on
/// return (also on error).
///
/// Works for any m x n mechanism, including rank-deficient ones. On success the report gives the
/// iterations, max|G| and the numerical rank of J at the solution.
///
/// # Errors
/// [`LsqError::Length`] when `q` or `u` does not fit the mechanism; [`LsqError::NonFinite`]
/// for NaN or infinity in G or J; [`LsqError::Svd`] when the SVD does not converge;
/// [`LsqError::Stalled`] at a least-squares minimum off the constraints;
/// [`LsqError::NoConvergence`] at the iteration limit.
pub fn solve_lsq<M: Mechanism + ?Sized>(
    mech: &M,
    q: &mut [f64],
    t: f64,
    u: &[[f64; 3]],
    opts: &LsqOptions,
) -> Result<LsqReport, LsqError> {
    let dims = mech.dims();
    let (m, n) = (dims.m, dims.n);
    if q.len() != n {
        return Err(LsqError::Length { what: Argument::Q, expected: n, got: q.len() });
    }
    if u.len() != dims.supplied {
        return Err(LsqError::Length { what: Argument::Inputs, expected: dims.supplied, got: u.len() });
    }
    let mut g = vec![0.0; m];
    let mut jac = vec![0.0; m * n];
    let mut dq = vec![0.0; n];
    let mut jdq = vec![0.0; m];
    let mut trial = vec![0.0; n];
    let mut g_trial = vec![0.0; m];

    mech.residual_jacobian(q, t, u, &mut g, &mut jac);
    if g.iter().chain(jac.iter()).any(|x| !x.is_finite()) {
        return Err(LsqError::NonFinite { iteration: 0 });
    }
    let mut iter = 0;
    loop {
        let svd = FullSvd::new(&jac, m, n).ok_or(LsqError::Svd { iteration: iter })?;
        let residual = max_abs(&g);
        let rank = svd.rank(opts.rcond);
        if residual <= opts.tol {
            return Ok(LsqReport {
                iterations: iter,
                residual,
                rank,
                singular_values: svd.singular_values(),
            });
        }
        if iter >= opts.max_iter {
            return Err(LsqError::NoConvergence { iterations: iter, residual, rank });
        }
        // dq = -J^+ G
        svd.pinv_solve(&g, opts.rcond, &mut dq);
        dq.iter_mut().for_each(|x| *x = -*x);
        for (i, out) in jdq.iter_mut().enumerate() {
            *out = (0..n).map(|j| jac[i * n + j] * dq[j]).sum();
        }
        let f0 = sum_sq(&g);
        let slope = -2.0 * sum_sq(&jdq);
        let mut lambda = 1.0;
        let mut accepted = false;
        for _ in 0..=opts.max_halvings {
            for j in 0..n {
                trial[j] = q[j] + lambda * dq[j];
            }
            mech.residual(&trial, t, u, &mut g_trial);
            let f1 = sum_sq(&g_trial);
            if f1.is_finite() && f1 <= f0 + ARMIJO * lambda * slope && f1 < f0 {
                accepted = true;
                break;
            }
            lambda *= 0.5;
        }
        iter += 1;
        if !accepted {
            return Err(LsqError::Stalled { iterations: iter, residual, rank });
        }
        q.copy_from_slice(&trial);
        mech.residual_jacobian(q, t, u, &mut g, &mut jac);
        if g.iter().chain(jac.iter()).any(|x| !x.is_finite()) {
            return Err(LsqError::NonFinite { iteration: iter });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_svd_of_a_wide_matrix_has_a_full_right_basis() {
        // 1 x 3: rank 1, null space of dimension 2
        let svd = FullSvd::new(&[1.0, 2.0, 2.0], 1, 3).unwrap();
        assert_eq!(svd.rank(1e-12), 1);
        assert_eq!(svd.singular_values().len(), 1);
        assert!((svd.singular_values()[0] - 3.0).abs() < 1e-14);
        let ns = svd.null_space(1e-12);
        assert_eq!(ns.len(), 2);
        for v in &ns {
            let dot = v[0] + 2.0 * v[1] + 2.0 * v[2];
            assert!(dot.abs() < 1e-14);
        }
    }

    #[test]
    fn pinv_truncates_a_dependent_row() {
        // rows (1, 0) and (2, 0): consistent b = (1, 2) gives x = (1, 0)
        let (x, rank) = min_norm_solve(&[1.0, 0.0, 2.0, 0.0], 2, 2, &[1.0, 2.0], 1e-12).unwrap();
        assert_eq!(rank, 1);
        assert!((x[0] - 1.0).abs() < 1e-15 && x[1].abs() < 1e-15, "{x:?}");
    }
}
