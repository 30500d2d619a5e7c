//! The linear solver of the square Jacobian, one API over three backends.
//!
//! | backend | what | when ([`BackendChoice::Auto`]) |
//! | --- | --- | --- |
//! | [`Backend::SmallDense`] | a hand-written LU: unblocked, allocation-free | n <= [`SMALL_DENSE_MAX_N`] |
//! | [`Backend::FaerDense`] | faer's blocked SIMD LU with partial pivoting | larger, J dense (no pattern, or a pattern denser than [`SPARSE_MAX_DENSITY`]) |
//! | [`Backend::FaerSparse`] | faer's sparse LU, COLAMD order, symbolic analysis once | larger, J patterned and sparse |
//!
//! The thresholds come from `benches/solvers.rs` (see `docs/solvers.md`): on full matrices the
//! small LU is faster up to n = 16 and faer's blocked LU from about n = 24 on (2x at 64 and
//! 128); for the chain and ladder Jacobians of mechanisms (a handful of entries per row) the
//! sparse LU beats both dense ones already at n = 64 (2.2x on a Newton step) and by two orders
//! of magnitude at n = 1024.
//! [`BackendChoice::Force`] picks one regardless (tests, benchmarks, odd matrices).
//!
//! Every backend takes J as the mechanism writes it: dense row-major m x n when
//! [`crate::Mechanism::jacobian_pattern`] is `None`, or the pattern's values otherwise
//! ([`LinearSolver::values_len`] entries). Mismatches are bridged in `factor`: a patterned J
//! for a dense backend is scattered into a dense buffer, a dense J for the sparse backend uses
//! the full pattern. The solvers thus evaluate `jacobian_values` and never form a dense J for
//! a patterned model in the hot path.
//!
//! The backends are private to the crate (so the API is not tied to faer's); the handle is
//! [`LinearSolver`]: factor (a [`SingularPivot`] when singular), solve and
//! transpose-solve in place with a caller's scratch of length n (`&self`, allocation-free),
//! determinant and its sign, min pivot, `||A||_1`, the cheap `||A||_inf / min |u_kk|`, and the
//! Hager-Higham 1-norm condition estimate. The small backend is allocation-free throughout; the
//! faer backends allocate only if the sparse factors grow (dense: never after construction).

#[cfg(feature = "large")]
use crate::dense::DenseLu;
use crate::linalg::{Lu, SingularPivot};
use crate::sparse::{scatter_dense, PatternError};
#[cfg(feature = "large")]
use crate::sparse::{CscPattern, SparseLu};
use crate::Mechanism;

/// Largest n that [`BackendChoice::Auto`] gives to the small dense LU.
pub const SMALL_DENSE_MAX_N: usize = 24;

/// A pattern with at most this fraction of nonzeros (nnz / n^2) goes to the sparse LU
/// (above [`SMALL_DENSE_MAX_N`]).
pub const SPARSE_MAX_DENSITY: f64 = 0.25;

/// Up to this many unknowns, singular-Jacobian errors and tracking's singularity location run
/// an SVD of the dense J (exact 2-norm condition number, weakest singular direction); above it,
/// they use the factorization's 1-norm estimate and smallest pivot instead (an SVD of a large
/// J costs seconds, and bisection may need dozens).
pub const SVD_MAX_N: usize = 64;

/// Which linear solver factors J.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Backend {
    /// The hand-written dense LU (small systems; allocation-free).
    SmallDense,
    /// faer's dense LU with partial pivoting.
    FaerDense,
    /// faer's sparse LU with a fill-reducing column order.
    FaerSparse,
}

/// How to choose the [`Backend`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum BackendChoice {
    /// By size and pattern: see [`choose_backend`].
    #[default]
    Auto,
    /// This one, whatever the size or pattern.
    Force(Backend),
}

/// The backend [`BackendChoice::Auto`] takes for an n x n J with this pattern (always the small
/// dense LU without the `large` feature).
pub fn choose_backend(n: usize, pattern: Option<&[(u32, u32)]>) -> Backend {
    if n <= SMALL_DENSE_MAX_N || cfg!(not(feature = "large")) {
        return Backend::SmallDense;
    }
    match pattern {
        Some(p) if (p.len() as f64) <= SPARSE_MAX_DENSITY * (n as f64) * (n as f64) => Backend::FaerSparse,
        _ => Backend::FaerDense,
    }
}

/// A dense backend fed with pattern values: where each value goes, and the dense matrix.
#[derive(Clone, Debug)]
struct Scatter {
    index: Vec<usize>,
    dense: Vec<f64>,
}

impl Scatter {
    fn new(n: usize, pattern: &[(u32, u32)]) -> Result<Self, PatternError> {
        let mut index = Vec::with_capacity(pattern.len());
        for (k, &(r, c)) in pattern.iter().enumerate() {
            if r as usize >= n || c as usize >= n {
                return Err(PatternError::OutOfRange { index: k, row: r, col: c, nrows: n, ncols: n });
            }
            index.push(r as usize * n + c as usize);
        }
        Ok(Scatter { index, dense: vec![0.0; n * n] })
    }

    fn fill(&mut self, values: &[f64]) -> &[f64] {
        self.dense.fill(0.0);
        for (&i, &v) in self.index.iter().zip(values) {
            self.dense[i] += v;
        }
        &self.dense
    }
}

#[derive(Clone, Debug)]
enum Kind {
    Small(Lu, Option<Scatter>),
    #[cfg(feature = "large")]
    Dense(Box<DenseLu>, Option<Scatter>),
    #[cfg(feature = "large")]
    Sparse(Box<SparseLu>),
}

/// The factorization of the square Jacobian, by the backend chosen at construction.
#[derive(Clone, Debug)]
pub struct LinearSolver {
    n: usize,
    /// The mechanism's pattern (None: J dense row-major).
    pattern: Option<Vec<(u32, u32)>>,
    kind: Kind,
}

macro_rules! each {
    ($self:expr, $lu:ident => $e:expr) => {
        match &$self.kind {
            Kind::Small($lu, _) => $e,
            #[cfg(feature = "large")]
            Kind::Dense($lu, _) => $e,
            #[cfg(feature = "large")]
            Kind::Sparse($lu) => $e,
        }
    };
    (mut $self:expr, $lu:ident => $e:expr) => {
        match &mut $self.kind {
            Kind::Small($lu, _) => $e,
            #[cfg(feature = "large")]
            Kind::Dense($lu, _) => $e,
            #[cfg(feature = "large")]
            Kind::Sparse($lu) => $e,
        }
    };
}

impl LinearSolver {
    /// A solver for n x n matrices given dense row-major (`pattern` None) or as the values of
    /// `pattern` (`(row, col)` per value). Sparse: the symbolic analysis happens here.
    ///
    /// # Errors
    /// [`PatternError::OutOfRange`] for a pattern entry outside n x n,
    /// [`PatternError::BackendUnavailable`] for a faer backend without the `large` feature,
    /// [`PatternError::Analysis`] when the sparse analysis fails.
    pub fn new(
        n: usize,
        pattern: Option<&[(u32, u32)]>,
        choice: BackendChoice,
    ) -> Result<Self, PatternError> {
        let backend = match choice {
            BackendChoice::Auto => choose_backend(n, pattern),
            BackendChoice::Force(b) => b,
        };
        let scatter = |p: Option<&[(u32, u32)]>| p.map(|p| Scatter::new(n, p)).transpose();
        let kind = match backend {
            Backend::SmallDense => Kind::Small(Lu::new(n), scatter(pattern)?),
            #[cfg(feature = "large")]
            Backend::FaerDense => Kind::Dense(Box::new(DenseLu::new(n)), scatter(pattern)?),
            #[cfg(feature = "large")]
            Backend::FaerSparse => {
                let csc = match pattern {
                    Some(p) => CscPattern::new(n, p)?,
                    None => CscPattern::dense(n),
                };
                Kind::Sparse(Box::new(SparseLu::from_pattern(csc)?))
            }
            #[cfg(not(feature = "large"))]
            backend => return Err(PatternError::BackendUnavailable { backend }),
        };
        Ok(LinearSolver { n, pattern: pattern.map(<[_]>::to_vec), kind })
    }

    /// A solver for `mech`'s Jacobian (its dims and pattern). `mech` must be square (the
    /// solvers check that first); n is its number of coordinates.
    ///
    /// # Errors
    /// [`PatternError::Length`] for a non-square mechanism without a pattern, and those of
    /// [`LinearSolver::new`].
    pub fn for_mechanism<M: Mechanism + ?Sized>(
        mech: &M,
        choice: BackendChoice,
    ) -> Result<Self, PatternError> {
        let d = mech.dims();
        let pattern = mech.jacobian_pattern();
        if pattern.is_none() && d.m != d.n {
            return Err(PatternError::Length { expected: d.n * d.n, got: d.m * d.n });
        }
        LinearSolver::new(d.n, pattern, choice)
    }

    /// The backend in use.
    #[inline]
    pub fn backend(&self) -> Backend {
        match self.kind {
            Kind::Small(..) => Backend::SmallDense,
            #[cfg(feature = "large")]
            Kind::Dense(..) => Backend::FaerDense,
            #[cfg(feature = "large")]
            Kind::Sparse(_) => Backend::FaerSparse,
        }
    }

    /// The system size.
    pub fn n(&self) -> usize {
        self.n
    }

    /// The number of J values `factor` takes: the pattern's length, or n * n.
    #[inline]
    pub fn values_len(&self) -> usize {
        self.pattern.as_ref().map_or(self.n * self.n, Vec::len)
    }

    /// The pattern of the values (None: dense row-major).
    #[inline]
    pub fn pattern(&self) -> Option<&[(u32, u32)]> {
        self.pattern.as_deref()
    }

    /// Writes J (row-major n x n) from `values` in this solver's layout into `out`. Allocation
    /// free, O(n^2): for diagnostics and error paths.
    pub fn to_dense(&self, values: &[f64], out: &mut [f64]) {
        match &self.pattern {
            Some(p) => scatter_dense(p, values, self.n, out),
            None => out[..self.n * self.n].copy_from_slice(&values[..self.n * self.n]),
        }
    }

    /// J as a new dense row-major vector (allocates; error paths and diagnostics).
    pub fn dense_matrix(&self, values: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.n * self.n];
        self.to_dense(values, &mut out);
        out
    }

    /// Factors J given by `values` ([`LinearSolver::values_len`] of them). A pivot below
    /// `tiny * ||J||_inf`, or a non-finite one, is singular: the error names the column
    /// (coordinate) where elimination failed.
    ///
    /// # Errors
    /// The [`SingularPivot`] where elimination failed.
    #[inline]
    pub fn factor(&mut self, values: &[f64], tiny: f64) -> Result<(), SingularPivot> {
        match &mut self.kind {
            Kind::Small(lu, None) => lu.factor(values, tiny),
            Kind::Small(lu, Some(s)) => lu.factor(s.fill(values), tiny),
            #[cfg(feature = "large")]
            Kind::Dense(lu, None) => lu.factor(values, tiny),
            #[cfg(feature = "large")]
            Kind::Dense(lu, Some(s)) => lu.factor(s.fill(values), tiny),
            #[cfg(feature = "large")]
            Kind::Sparse(lu) => lu.factor(values, tiny),
        }
    }

    /// `factor`, then `solve_in_place` on `b` (when the factorization succeeded): one call,
    /// and for the small backend at n <= 6 the solve works on the factors in registers.
    ///
    /// # Errors
    /// As [`LinearSolver::factor`].
    #[inline]
    pub fn factor_solve_in_place(
        &mut self,
        values: &[f64],
        tiny: f64,
        b: &mut [f64],
        scratch: &mut [f64],
    ) -> Result<(), SingularPivot> {
        match &mut self.kind {
            Kind::Small(lu, None) => lu.factor_solve_in_place(values, tiny, b, scratch),
            Kind::Small(lu, Some(s)) => lu.factor_solve_in_place(s.fill(values), tiny, b, scratch),
            #[cfg(feature = "large")]
            _ => {
                self.factor(values, tiny)?;
                self.solve_in_place(b, scratch);
                Ok(())
            }
        }
    }

    /// Whether the last `factor` succeeded.
    #[inline]
    pub fn is_factored(&self) -> bool {
        each!(self, lu => lu.is_factored())
    }

    /// Solves `J x = b` in place (b becomes x); `scratch` has length n.
    #[inline]
    pub fn solve_in_place(&self, b: &mut [f64], scratch: &mut [f64]) {
        each!(self, lu => lu.solve_in_place(b, scratch))
    }

    /// Solves `J^T x = b` in place; `scratch` has length n.
    #[inline]
    pub fn solve_transpose_in_place(&self, b: &mut [f64], scratch: &mut [f64]) {
        each!(self, lu => lu.solve_transpose_in_place(b, scratch))
    }

    /// `det J` (a product of n pivots: it overflows or underflows for large n; the sign is
    /// [`LinearSolver::determinant_sign`]).
    #[inline]
    pub fn determinant(&self) -> f64 {
        each!(self, lu => lu.determinant())
    }

    /// The sign of `det J`, +1 or -1, valid at any size (the det monitor of tracking).
    #[inline]
    pub fn determinant_sign(&self) -> f64 {
        match &self.kind {
            Kind::Small(lu, _) => {
                if lu.determinant() < 0.0 {
                    -1.0
                } else {
                    1.0
                }
            }
            #[cfg(feature = "large")]
            Kind::Dense(lu, _) => lu.determinant_sign(),
            #[cfg(feature = "large")]
            Kind::Sparse(lu) => lu.determinant_sign(),
        }
    }

    /// The smallest pivot magnitude and its column (coordinate).
    #[inline]
    pub fn min_pivot(&self) -> (f64, usize) {
        each!(self, lu => lu.min_pivot())
    }

    /// `||J||_1` of the last factored matrix.
    #[inline]
    pub fn norm_1(&self) -> f64 {
        each!(self, lu => lu.norm_1())
    }

    /// `||J||_inf / min |u_kk|`.
    #[inline]
    pub fn condition_estimate(&self) -> f64 {
        each!(self, lu => lu.condition_estimate())
    }

    /// Hager-Higham estimate of the 1-norm condition number (a few pairs of solves).
    #[inline]
    pub fn condition_estimate_1norm(&mut self) -> f64 {
        each!(mut self, lu => lu.condition_estimate_1norm())
    }
}

/// Hager's estimate of `||A^-1||_1` with Higham's refinements (LAPACK's `xLACON`), as in
/// [`Lu::condition_estimate_1norm`], for any factorization given by its solves
/// (`solve(b, scratch)`: `A x = b` in place; `solve_t`: `A^T x = b`). `work` has length 4 n.
/// A lower bound, almost always exact; at most five iterations plus Higham's extra vector.
pub(crate) fn inverse_norm_1_estimate(
    n: usize,
    work: &mut [f64],
    solve: impl Fn(&mut [f64], &mut [f64]),
    solve_t: impl Fn(&mut [f64], &mut [f64]),
) -> f64 {
    if n == 0 {
        return 0.0;
    }
    let (x, rest) = work.split_at_mut(n);
    let (y, rest) = rest.split_at_mut(n);
    let (z, rest) = rest.split_at_mut(n);
    let scratch = &mut rest[..n];
    let norm1 = |v: &[f64]| v.iter().map(|a| a.abs()).sum::<f64>();
    x.fill(1.0 / n as f64);
    let mut est = 0.0_f64;
    let mut last_j = usize::MAX;
    for iter in 0..5 {
        y.copy_from_slice(x);
        solve(y, scratch);
        let ny = norm1(y);
        if iter > 0 && ny <= est {
            break;
        }
        est = ny;
        for (zi, yi) in z.iter_mut().zip(y.iter()) {
            *zi = if *yi >= 0.0 { 1.0 } else { -1.0 };
        }
        solve_t(z, scratch);
        let (mut j, mut zmax) = (0, z[0].abs());
        for (i, zi) in z.iter().enumerate().skip(1) {
            if zi.abs() > zmax {
                j = i;
                zmax = zi.abs();
            }
        }
        let ztx: f64 = z.iter().zip(x.iter()).map(|(a, b)| a * b).sum();
        if iter > 0 && (zmax <= ztx || j == last_j) {
            break;
        }
        last_j = j;
        x.fill(0.0);
        x[j] = 1.0;
    }
    if n > 1 {
        for (i, xi) in x.iter_mut().enumerate() {
            let s = if i % 2 == 0 { 1.0 } else { -1.0 };
            *xi = s * (1.0 + i as f64 / (n - 1) as f64);
        }
        solve(x, scratch);
        est = est.max(2.0 * norm1(x) / (3.0 * n as f64));
    }
    est
}

#[cfg(test)]
#[path = "solver_tests.rs"]
mod tests;
