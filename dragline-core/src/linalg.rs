//! Small dense linear algebra on row-major slices, allocation-free after construction.
//!
//! Why hand-written: the per-step solves are n = 2..6 and must not allocate; nalgebra's dynamic
//! LU allocates on every factorization and its fixed-size one needs n at compile time, which the
//! solvers (generic over any `Mechanism`) do not have.
//!
//! [`Lu`] factors `P A = L U` with partial (row) pivoting. Columns are never permuted, so a
//! failing column index is a coordinate index. Besides solves with `A` and `A^T` it offers
//!
//! - `det A = sign(P) * prod u_kk` ([`Lu::determinant`]), continuous along a solution branch,
//!   whose sign change between two configurations means a singular one lies between;
//! - two cheap condition estimates: `||A||_inf / min |u_kk|` ([`Lu::condition_estimate`]) and
//!   Hager's 1-norm estimator as refined by Higham (LAPACK's `xLACON`),
//!   `kappa_1 ~ ||A||_1 ||A^-1||_1` ([`Lu::condition_estimate_1norm`]), a few O(n^2) solves and
//!   usually exact.
//!
//! [`singular_summary`] gives the exact 2-norm condition number through nalgebra's SVD. It
//! allocates and is meant for error paths and diagnostics, not for the per-step hot path.

/// An LU factorization with partial pivoting, `P A = L U`, reusing its storage.
#[derive(Clone, Debug)]
pub struct Lu {
    n: usize,
    lu: Vec<f64>,
    /// 1 / u_kk: the solves multiply instead of divide (a 3 x 3 factor and solve is
    /// otherwise a chain of six divisions).
    inv_diag: Vec<f64>,
    perm: Vec<usize>,
    /// Max-norm of the factored matrix's rows, for the cheap condition estimate.
    norm_inf: f64,
    /// Max column sum of the factored matrix (its 1-norm).
    norm_1: f64,
    /// Sign of the row permutation (+1 or -1).
    perm_sign: f64,
    /// Whether `lu` holds a complete factorization (a failed `factor` leaves it partial).
    valid: bool,
    /// Work space of the condition estimator (4 n).
    work: Vec<f64>,
}

/// The factored matrix had no usable pivot in column `col`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingularPivot {
    /// 0-based column where elimination found only (near) zeros.
    pub col: usize,
    /// The largest absolute value available there.
    pub pivot: f64,
}

impl Lu {
    /// Storage for n x n systems.
    pub fn new(n: usize) -> Self {
        Lu {
            n,
            lu: vec![0.0; n * n],
            inv_diag: vec![0.0; n],
            perm: (0..n).collect(),
            norm_inf: 0.0,
            norm_1: 0.0,
            perm_sign: 1.0,
            valid: false,
            work: vec![0.0; 4 * n],
        }
    }

    /// Factors the row-major n x n matrix `a`. A pivot below `tiny * ||A||_inf` (or a
    /// non-finite one) counts as singular; the factorization is then unusable
    /// ([`Lu::is_factored`] is false) until the next successful call.
    pub fn factor(&mut self, a: &[f64], tiny: f64) -> Result<(), SingularPivot> {
        let n = self.n;
        debug_assert_eq!(a.len(), n * n);
        self.valid = false;
        let f = by_size!(
            n,
            factor_sized(n, &mut self.lu, &mut self.inv_diag, &mut self.perm, &a[..n * n], tiny)
        )?;
        (self.norm_inf, self.norm_1, self.perm_sign) = (f.norm_inf, f.norm_1, f.perm_sign);
        self.valid = true;
        Ok(())
    }

    /// [`Lu::factor`], then [`Lu::solve_in_place`] on `b` (on success). For n <= 6 the solve
    /// runs on the factors still in registers: cheaper than the two calls when a matrix is
    /// factored for one solve (a Baumgarte stage).
    pub fn factor_solve_in_place(
        &mut self,
        a: &[f64],
        tiny: f64,
        b: &mut [f64],
        scratch: &mut [f64],
    ) -> Result<(), SingularPivot> {
        let n = self.n;
        debug_assert_eq!(a.len(), n * n);
        self.valid = false;
        let (lu, inv, perm) = (&mut self.lu, &mut self.inv_diag, &mut self.perm);
        let f = match n {
            1 => factor_fixed::<1>(lu, inv, perm, a, tiny, Some(b)),
            2 => factor_fixed::<2>(lu, inv, perm, a, tiny, Some(b)),
            3 => factor_fixed::<3>(lu, inv, perm, a, tiny, Some(b)),
            4 => factor_fixed::<4>(lu, inv, perm, a, tiny, Some(b)),
            5 => factor_fixed::<5>(lu, inv, perm, a, tiny, Some(b)),
            6 => factor_fixed::<6>(lu, inv, perm, a, tiny, Some(b)),
            _ => {
                let f = factor_sized::<0>(n, lu, inv, perm, &a[..n * n], tiny)?;
                lu_solve::<0>(n, lu, inv, perm, b, scratch);
                Ok(f)
            }
        }?;
        (self.norm_inf, self.norm_1, self.perm_sign) = (f.norm_inf, f.norm_1, f.perm_sign);
        self.valid = true;
        Ok(())
    }

    /// Whether the last call to [`Lu::factor`] succeeded (solves and estimates need it).
    pub fn is_factored(&self) -> bool {
        self.valid
    }

    /// Solves `A x = b` in place (b becomes x) with the current factorization (which must
    /// exist: [`Lu::is_factored`]). `scratch` must have length n.
    pub fn solve_in_place(&self, b: &mut [f64], scratch: &mut [f64]) {
        debug_assert!(self.valid, "Lu::solve_in_place without a successful factorization");
        by_size!(self.n, lu_solve(self.n, &self.lu, &self.inv_diag, &self.perm, b, scratch));
    }

    /// Solves `A^T x = b` in place (b becomes x) with the current factorization.
    /// `scratch` must have length n.
    pub fn solve_transpose_in_place(&self, b: &mut [f64], scratch: &mut [f64]) {
        debug_assert!(self.valid, "Lu::solve_transpose_in_place without a factorization");
        by_size!(self.n, lu_solve_transpose(self.n, &self.lu, &self.inv_diag, &self.perm, b, scratch));
    }

    /// `det A = sign(P) * prod u_kk` of the last successful factorization (1 for n = 0).
    pub fn determinant(&self) -> f64 {
        let n = self.n;
        (0..n).map(|k| self.lu[k * n + k]).product::<f64>() * self.perm_sign
    }

    /// The smallest pivot magnitude `min |u_kk|` and its column (`(inf, 0)` for n = 0).
    pub fn min_pivot(&self) -> (f64, usize) {
        let n = self.n;
        (0..n)
            .map(|k| (self.lu[k * n + k].abs(), k))
            .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a })
    }

    /// `||A||_1`, the largest column sum of the last factored matrix.
    pub fn norm_1(&self) -> f64 {
        self.norm_1
    }

    /// Estimate of the 1-norm condition number `||A||_1 ||A^-1||_1` by Hager's method with
    /// Higham's refinements (at most five iterations plus one extra test vector, each a pair
    /// of triangular solves). The inverse norm estimate is a lower bound, almost always exact.
    /// Allocation-free (uses the factorization's own work space).
    pub fn condition_estimate_1norm(&mut self) -> f64 {
        debug_assert!(self.valid, "Lu::condition_estimate_1norm without a factorization");
        let n = self.n;
        if n == 0 {
            return 1.0;
        }
        if n <= SMALL {
            let inv_norm =
                by_size!(n, inverse_norm_1(n, &self.lu, &self.inv_diag, &self.perm, &mut self.work));
            return if inv_norm.is_finite() { self.norm_1 * inv_norm } else { f64::INFINITY };
        }
        let (lu, inv, perm) = (&self.lu[..], &self.inv_diag[..], &self.perm[..]);
        let est = crate::solver::inverse_norm_1_estimate(
            n,
            &mut self.work,
            |b, scratch| lu_solve::<0>(n, lu, inv, perm, b, scratch),
            |b, scratch| lu_solve_transpose::<0>(n, lu, inv, perm, b, scratch),
        );
        if est.is_finite() {
            self.norm_1 * est
        } else {
            f64::INFINITY
        }
    }

    /// A cheap estimate of the infinity-norm condition number: ||A|| over the smallest
    /// pivot magnitude. Within a modest factor of the truth for the small systems here.
    pub fn condition_estimate(&self) -> f64 {
        let n = self.n;
        let min_pivot = (0..n).map(|k| self.lu[k * n + k].abs()).fold(f64::INFINITY, f64::min);
        if n == 0 {
            1.0
        } else {
            self.norm_inf / min_pivot
        }
    }
}

/// Sizes up to this get their own monomorphized, fully unrolled code path (see [`by_size!`]),
/// and an exact `||A^-1||_1` instead of Hager's estimate.
const SMALL: usize = 6;

/// Calls `f::<N>(args)` with `N` the system size when it is at most [`SMALL`] and `N = 0`
/// (run-time size) otherwise. With `N` known, LLVM unrolls the O(n^3) loops and drops the
/// bounds checks: for n = 3 that halves the cost of a factorization plus solve, which a
/// tracking step makes twice.
macro_rules! by_size {
    ($n:expr, $f:ident($($arg:expr),* $(,)?)) => {
        match $n {
            1 => $f::<1>($($arg),*),
            2 => $f::<2>($($arg),*),
            3 => $f::<3>($($arg),*),
            4 => $f::<4>($($arg),*),
            5 => $f::<5>($($arg),*),
            6 => $f::<6>($($arg),*),
            _ => $f::<0>($($arg),*),
        }
    };
}
pub(crate) use by_size;

/// The size a sized routine works at: `N`, or the run-time `n` when `N = 0`.
#[inline(always)]
pub(crate) fn size<const N: usize>(n: usize) -> usize {
    if N == 0 {
        n
    } else {
        debug_assert_eq!(n, N);
        N
    }
}

/// What a successful factorization records besides the factors.
struct Factored {
    norm_inf: f64,
    norm_1: f64,
    perm_sign: f64,
}

/// `P A = L U` of the row-major `a` into `lu` and `perm`.
#[inline(always)]
fn factor_sized<const N: usize>(
    n: usize,
    lu: &mut [f64],
    inv: &mut [f64],
    perm: &mut [usize],
    a: &[f64],
    tiny: f64,
) -> Result<Factored, SingularPivot> {
    if N != 0 {
        return factor_fixed::<N>(lu, inv, perm, a, tiny, None);
    }
    let (lu, inv, perm, a) = (&mut lu[..n * n], &mut inv[..n], &mut perm[..n], &a[..n * n]);
    lu.copy_from_slice(a);
    for (i, p) in perm.iter_mut().enumerate() {
        *p = i;
    }
    let mut perm_sign = 1.0;
    let mut norm_inf = 0.0f64;
    let mut norm_1 = 0.0f64;
    for i in 0..n {
        let (mut row, mut col) = (0.0, 0.0);
        for j in 0..n {
            row += a[i * n + j].abs();
            col += a[j * n + i].abs();
        }
        norm_inf = norm_inf.max(row);
        norm_1 = norm_1.max(col);
    }
    let threshold = tiny * norm_inf.max(f64::MIN_POSITIVE);
    for k in 0..n {
        let (mut best, mut best_abs) = (k, lu[k * n + k].abs());
        for i in k + 1..n {
            let v = lu[i * n + k].abs();
            if v > best_abs {
                best = i;
                best_abs = v;
            }
        }
        if !best_abs.is_finite() || best_abs <= threshold {
            return Err(SingularPivot { col: k, pivot: best_abs });
        }
        if best != k {
            for j in 0..n {
                lu.swap(k * n + j, best * n + j);
            }
            perm.swap(k, best);
            perm_sign = -perm_sign;
        }
        let inv_pivot = 1.0 / lu[k * n + k];
        inv[k] = inv_pivot;
        for i in k + 1..n {
            let f = lu[i * n + k] * inv_pivot;
            lu[i * n + k] = f;
            // skipping zero multipliers pays off only in the run-time-sized loops
            if N != 0 || f != 0.0 {
                for j in k + 1..n {
                    lu[i * n + j] -= f * lu[k * n + j];
                }
            }
        }
    }
    Ok(Factored { norm_inf, norm_1, perm_sign })
}

/// [`factor_sized`] at a compile-time size: the matrix lives in a local array, and with every
/// index a constant after unrolling (the row swap is a swap with each candidate row under a
/// condition), LLVM keeps it in registers; `lu`, `inv` and `perm` are written once at the end.
/// With `rhs`, also solves `A x = rhs` in place from the factors still in registers.
// Indexed loops on purpose: rows k and i of `m` are read and written together.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn factor_fixed<const N: usize>(
    lu: &mut [f64],
    inv: &mut [f64],
    perm: &mut [usize],
    a: &[f64],
    tiny: f64,
    rhs: Option<&mut [f64]>,
) -> Result<Factored, SingularPivot> {
    let a = &a[..N * N];
    let mut m = [[0.0f64; N]; N];
    let (mut norm_inf, mut norm_1) = (0.0f64, 0.0f64);
    let mut cols = [0.0f64; N];
    for i in 0..N {
        let mut row = 0.0;
        for j in 0..N {
            let v = a[i * N + j];
            m[i][j] = v;
            row += v.abs();
            cols[j] += v.abs();
        }
        norm_inf = norm_inf.max(row);
    }
    for c in cols {
        norm_1 = norm_1.max(c);
    }
    let threshold = tiny * norm_inf.max(f64::MIN_POSITIVE);
    let mut p: [usize; N] = std::array::from_fn(|i| i);
    let mut d = [0.0f64; N];
    let mut perm_sign = 1.0;
    for k in 0..N {
        let (mut best, mut best_abs) = (k, m[k][k].abs());
        for i in k + 1..N {
            let v = m[i][k].abs();
            if v > best_abs {
                best = i;
                best_abs = v;
            }
        }
        if !best_abs.is_finite() || best_abs <= threshold {
            return Err(SingularPivot { col: k, pivot: best_abs });
        }
        if best != k {
            for i in k + 1..N {
                if i == best {
                    m.swap(k, i);
                    p.swap(k, i);
                }
            }
            perm_sign = -perm_sign;
        }
        let inv_pivot = 1.0 / m[k][k];
        d[k] = inv_pivot;
        for i in k + 1..N {
            let f = m[i][k] * inv_pivot;
            m[i][k] = f;
            for j in k + 1..N {
                m[i][j] -= f * m[k][j];
            }
        }
    }
    for (dst, row) in lu[..N * N].chunks_exact_mut(N.max(1)).zip(&m) {
        dst.copy_from_slice(row);
    }
    inv[..N].copy_from_slice(&d);
    perm[..N].copy_from_slice(&p);
    if let Some(b) = rhs {
        let b = &mut b[..N];
        let mut x: [f64; N] = std::array::from_fn(|i| b[p[i]]);
        for i in 0..N {
            for j in 0..i {
                x[i] -= m[i][j] * x[j];
            }
        }
        for i in (0..N).rev() {
            for j in i + 1..N {
                x[i] -= m[i][j] * x[j];
            }
            x[i] *= d[i];
        }
        b.copy_from_slice(&x);
    }
    Ok(Factored { norm_inf, norm_1, perm_sign })
}

/// Forward and back substitution with `P A = L U` stored compactly in `lu`.
#[inline(always)]
fn lu_solve<const N: usize>(
    n: usize,
    lu: &[f64],
    inv: &[f64],
    perm: &[usize],
    b: &mut [f64],
    scratch: &mut [f64],
) {
    let n = size::<N>(n);
    let (lu, inv, perm, b, x) = (&lu[..n * n], &inv[..n], &perm[..n], &mut b[..n], &mut scratch[..n]);
    for i in 0..n {
        x[i] = b[perm[i]];
    }
    for i in 0..n {
        let mut s = x[i];
        for j in 0..i {
            s -= lu[i * n + j] * x[j];
        }
        x[i] = s;
    }
    for i in (0..n).rev() {
        let mut s = x[i];
        for j in i + 1..n {
            s -= lu[i * n + j] * x[j];
        }
        x[i] = s * inv[i];
    }
    b.copy_from_slice(x);
}

/// `A^T x = b` with `A = P^T L U`: solve `U^T w = b`, then `L^T v = w`, then `x = P^T v`.
#[inline(always)]
fn lu_solve_transpose<const N: usize>(
    n: usize,
    lu: &[f64],
    inv: &[f64],
    perm: &[usize],
    b: &mut [f64],
    scratch: &mut [f64],
) {
    let n = size::<N>(n);
    let (lu, inv, perm, b, x) = (&lu[..n * n], &inv[..n], &perm[..n], &mut b[..n], &mut scratch[..n]);
    for i in 0..n {
        let mut s = b[i];
        for j in 0..i {
            s -= lu[j * n + i] * x[j];
        }
        x[i] = s * inv[i];
    }
    for i in (0..n).rev() {
        let mut s = x[i];
        for j in i + 1..n {
            s -= lu[j * n + i] * x[j];
        }
        x[i] = s;
    }
    for i in 0..n {
        b[perm[i]] = x[i];
    }
}

/// The exact `||A^-1||_1` (largest column sum of the inverse), column by column from the
/// factors: n solves, cheaper than Hager's estimate (at least five) for small n.
#[inline(always)]
fn inverse_norm_1<const N: usize>(
    n: usize,
    lu: &[f64],
    inv: &[f64],
    perm: &[usize],
    work: &mut [f64],
) -> f64 {
    let n = size::<N>(n);
    if N != 0 {
        return inverse_norm_1_fixed::<N>(&lu[..N * N], &inv[..N]);
    }
    let (col, scratch) = work[..2 * n].split_at_mut(n);
    let mut norm = 0.0f64;
    for j in 0..n {
        col.fill(0.0);
        col[j] = 1.0;
        lu_solve::<N>(n, lu, inv, perm, col, scratch);
        let sum: f64 = col.iter().map(|x| x.abs()).sum();
        // NaN (an unusable factorization) must not be dropped by `max`
        if sum > norm || sum.is_nan() {
            norm = sum;
        }
    }
    norm
}

/// [`inverse_norm_1`] at a compile-time size, without the permutation: `A^-1 = U^-1 L^-1 P`,
/// and multiplying by P from the right only reorders the columns, so `||A^-1||_1` is the
/// largest column sum of `U^-1 L^-1`. Column j is `U^-1 L^-1 e_j`, whose forward part is zero
/// above row j: about half the work of n full solves.
#[inline(always)]
fn inverse_norm_1_fixed<const N: usize>(lu: &[f64], inv: &[f64]) -> f64 {
    let (lu, inv) = (&lu[..N * N], &inv[..N]);
    let mut norm = 0.0f64;
    for j in 0..N {
        let mut x = [0.0f64; N];
        x[j] = 1.0;
        for i in j + 1..N {
            let mut s = 0.0;
            for l in j..i {
                s -= lu[i * N + l] * x[l];
            }
            x[i] = s;
        }
        for i in (0..N).rev() {
            let mut s = x[i];
            for l in i + 1..N {
                s -= lu[i * N + l] * x[l];
            }
            x[i] = s * inv[i];
        }
        let sum: f64 = x.iter().map(|v| v.abs()).sum();
        // NaN (an unusable factorization) must not be dropped by `max`
        if sum > norm || sum.is_nan() {
            norm = sum;
        }
    }
    norm
}

/// What an SVD says about a (possibly singular) matrix: see [`singular_summary`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingularSummary {
    /// Exact 2-norm condition number `sigma_max / sigma_min` (infinite when `sigma_min = 0`,
    /// NaN when the matrix is not finite or the SVD did not converge).
    pub cond: f64,
    /// Largest singular value.
    pub sigma_max: f64,
    /// Smallest singular value.
    pub sigma_min: f64,
    /// The column (coordinate) with the largest weight in the right singular vector of
    /// `sigma_min`: the direction the matrix loses first.
    pub weakest_column: usize,
}

/// SVD summary of the row-major m x n matrix `a` (nalgebra; allocates, off the hot path).
pub fn singular_summary(a: &[f64], m: usize, n: usize) -> SingularSummary {
    let nan = SingularSummary { cond: f64::NAN, sigma_max: f64::NAN, sigma_min: f64::NAN, weakest_column: 0 };
    if m == 0 || n == 0 || a.len() < m * n || a[..m * n].iter().any(|x| !x.is_finite()) {
        return nan;
    }
    let mat = nalgebra::DMatrix::from_row_slice(m, n, &a[..m * n]);
    let Some(svd) = mat.try_svd(false, true, f64::EPSILON, 10_000) else {
        return nan;
    };
    let s = &svd.singular_values;
    let (mut imin, mut imax) = (0, 0);
    for i in 0..s.len() {
        if s[i] < s[imin] {
            imin = i;
        }
        if s[i] > s[imax] {
            imax = i;
        }
    }
    let (sigma_min, sigma_max) = if m < n { (0.0, s[imax]) } else { (s[imin], s[imax]) };
    let weakest_column = match &svd.v_t {
        Some(vt) if m >= n => {
            (0..n).max_by(|&i, &j| vt[(imin, i)].abs().total_cmp(&vt[(imin, j)].abs())).unwrap_or(0)
        }
        _ => 0,
    };
    SingularSummary {
        cond: if sigma_min > 0.0 { sigma_max / sigma_min } else { f64::INFINITY },
        sigma_max,
        sigma_min,
        weakest_column,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_pivoting_system() {
        // needs a row swap at the first column
        let a = [0.0, 2.0, 1.0, 1.0, 1.0, 1.0, 2.0, 1.0, 3.0];
        let x = [1.0, -2.0, 0.5];
        let mut b = [0.0; 3];
        for i in 0..3 {
            b[i] = (0..3).map(|j| a[i * 3 + j] * x[j]).sum();
        }
        let mut lu = Lu::new(3);
        lu.factor(&a, 1e-14).unwrap();
        let mut scratch = [0.0; 3];
        lu.solve_in_place(&mut b, &mut scratch);
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-14, "{b:?}");
        }
    }

    /// 1-norm of the inverse by explicit inversion (columns solved one by one).
    fn inverse_norm_1(lu: &Lu) -> f64 {
        let n = lu.n;
        let mut scratch = vec![0.0; n];
        (0..n)
            .map(|j| {
                let mut e = vec![0.0; n];
                e[j] = 1.0;
                lu.solve_in_place(&mut e, &mut scratch);
                e.iter().map(|x| x.abs()).sum::<f64>()
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn transpose_solve_determinant_and_condition() {
        let a = [
            0.0, 2.0, 1.0, 4.0, //
            1.0, 1.0, 1.0, -1.0, //
            2.0, 1.0, 3.0, 0.5, //
            -1.0, 0.3, 0.0, 2.0,
        ];
        let n = 4;
        let mut lu = Lu::new(n);
        lu.factor(&a, 1e-14).unwrap();
        assert!(lu.is_factored());
        // A^T x = b
        let x = [0.5, -1.0, 2.0, 0.25];
        let mut b: Vec<f64> = (0..n).map(|i| (0..n).map(|j| a[j * n + i] * x[j]).sum()).collect();
        let mut scratch = [0.0; 4];
        lu.solve_transpose_in_place(&mut b, &mut scratch);
        for i in 0..n {
            assert!((b[i] - x[i]).abs() < 1e-13, "{b:?}");
        }
        // determinant against cofactor expansion (computed independently with nalgebra)
        let det = nalgebra::DMatrix::from_row_slice(n, n, &a).determinant();
        assert!((lu.determinant() - det).abs() < 1e-12 * det.abs(), "{} {det}", lu.determinant());
        // the 1-norm estimate is a lower bound, exact here
        let exact = lu.norm_1() * inverse_norm_1(&lu);
        let est = lu.condition_estimate_1norm();
        assert!(est <= exact * (1.0 + 1e-12) && est >= 0.3 * exact, "{est} {exact}");
        // 2-norm condition brackets: kappa_2 within a factor n of kappa_1
        let s = singular_summary(&a, n, n);
        assert!(s.cond <= exact * n as f64 && s.cond >= exact / n as f64, "{s:?}");
    }

    /// Every size through both code paths (unrolled up to `SMALL`, run-time sized above),
    /// against nalgebra: solves, transpose solves, determinants and the 1-norm condition
    /// number (exact up to `SMALL`, Hager's lower bound above).
    #[test]
    fn sized_and_general_paths_agree_with_nalgebra() {
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut rand = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for n in 1..=12 {
            for _ in 0..20 {
                let a: Vec<f64> = (0..n * n).map(|_| rand()).collect();
                let x: Vec<f64> = (0..n).map(|_| rand()).collect();
                let mat = nalgebra::DMatrix::from_row_slice(n, n, &a);
                let mut lu = Lu::new(n);
                lu.factor(&a, 1e-14).unwrap();
                let mut scratch = vec![0.0; n];
                let mut b: Vec<f64> =
                    (&mat * nalgebra::DVector::from_column_slice(&x)).iter().copied().collect();
                lu.solve_in_place(&mut b, &mut scratch);
                // the fused factor + solve gives the same bits and the same factorization
                let mut fused = Lu::new(n);
                let mut bf: Vec<f64> =
                    (&mat * nalgebra::DVector::from_column_slice(&x)).iter().copied().collect();
                fused.factor_solve_in_place(&a, 1e-14, &mut bf, &mut scratch).unwrap();
                assert_eq!(bf, b, "n = {n}");
                assert_eq!(fused.determinant(), lu.determinant(), "n = {n}");
                let mut bt: Vec<f64> =
                    (mat.transpose() * nalgebra::DVector::from_column_slice(&x)).iter().copied().collect();
                lu.solve_transpose_in_place(&mut bt, &mut scratch);
                let inv = mat.clone().try_inverse().unwrap();
                let inv_norm =
                    (0..n).map(|j| inv.column(j).iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max);
                let kappa = lu.norm_1() * inv_norm;
                for i in 0..n {
                    assert!((b[i] - x[i]).abs() < 1e-9 * kappa, "n = {n}: {b:?} {x:?}");
                    assert!((bt[i] - x[i]).abs() < 1e-9 * kappa, "n = {n}: {bt:?} {x:?}");
                }
                let det = mat.determinant();
                assert!((lu.determinant() - det).abs() < 1e-12 * kappa * det.abs().max(1e-300), "n = {n}");
                let est = lu.condition_estimate_1norm();
                if n <= SMALL {
                    assert!((est - kappa).abs() < 1e-9 * kappa, "n = {n}: {est} {kappa}");
                } else {
                    assert!(est <= kappa * (1.0 + 1e-9) && est >= 0.3 * kappa, "n = {n}: {est} {kappa}");
                }
            }
        }
    }

    #[test]
    fn condition_estimate_tracks_near_singularity() {
        for eps in [1e-2, 1e-5, 1e-9] {
            // rows nearly dependent: kappa ~ 1 / eps
            let a = [1.0, 2.0, 1.0 + eps, 2.0];
            let mut lu = Lu::new(2);
            lu.factor(&a, 1e-15).unwrap();
            let exact = lu.norm_1() * inverse_norm_1(&lu);
            let est = lu.condition_estimate_1norm();
            assert!((est - exact).abs() <= 1e-9 * exact, "{eps}: {est} {exact}");
            let s = singular_summary(&a, 2, 2);
            assert!(s.cond > 0.5 / eps && s.cond < 50.0 / eps, "{s:?}");
        }
    }

    #[test]
    fn svd_names_the_weakest_column() {
        // column 1 is twice column 0 plus a tiny bit: the null vector is ~ (2, -1) / sqrt 5
        let a = [1.0, 2.0, 3.0, 6.0 + 1e-10];
        let s = singular_summary(&a, 2, 2);
        assert_eq!(s.weakest_column, 0);
        assert!(s.cond > 1e10);
        let exact_singular = singular_summary(&[1.0, 0.0, 0.0, 0.0], 2, 2);
        assert!(exact_singular.cond.is_infinite());
        assert_eq!(exact_singular.weakest_column, 1);
        assert!(singular_summary(&[f64::NAN, 0.0, 0.0, 1.0], 2, 2).cond.is_nan());
    }

    #[test]
    fn failed_factorization_is_not_usable() {
        let mut lu = Lu::new(2);
        lu.factor(&[1.0, 0.0, 0.0, 1.0], 1e-14).unwrap();
        assert!(lu.is_factored());
        assert!(lu.factor(&[1.0, 2.0, 2.0, 4.0], 1e-12).is_err());
        assert!(!lu.is_factored());
    }

    #[test]
    fn reports_a_singular_column() {
        let a = [1.0, 2.0, 2.0, 4.0];
        let err = Lu::new(2).factor(&a, 1e-12).unwrap_err();
        assert_eq!(err.col, 1);
        // the fused factor + solve reports the same pivot and leaves b alone
        let mut lu = Lu::new(2);
        let mut b = [1.0, 2.0];
        assert_eq!(lu.factor_solve_in_place(&a, 1e-12, &mut b, &mut [0.0; 2]), Err(err));
        assert!(!lu.is_factored());
        assert_eq!(b, [1.0, 2.0]);
        // a NaN is never a usable pivot, wherever it is
        for k in 0..9 {
            let mut a = [2.0, 1.0, 0.5, 1.0, 3.0, 1.0, 0.5, 1.0, 4.0];
            a[k] = f64::NAN;
            assert!(Lu::new(3).factor(&a, 1e-14).is_err(), "NaN at {k}");
        }
    }
}
