//! Sparse LU for large Jacobians with a constant sparsity pattern
//! ([`crate::Mechanism::jacobian_pattern`]).
//!
//! - **Symbolic analysis, once per pattern** ([`SparseLu::from_pattern`]): the pattern's `(row, col)`
//!   list becomes a compressed-column (CSC) structure with, for each value, its slot there
//!   (duplicated entries are summed); COLAMD (faer's `colamd::order`) chooses a fill-reducing
//!   column order.
//! - **Numeric factorization, per Jacobian** ([`SparseLu::factor`]): the values are scattered
//!   into the CSC array and factored by faer's simplicial left-looking LU (Gilbert-Peierls:
//!   sparse triangular solve per column, partial pivoting by the largest magnitude),
//!   `P A Q = L U`. Its storage is reused: once L and U have reached their size, a
//!   refactorization allocates nothing (unless pivoting changes the fill).
//!
//! Why simplicial and not faer's supernodal variant: mechanism Jacobians are a few entries per
//! row with little fill (chains, ladders, banded), the case where supernodes stay tiny and a
//! left-looking LU (as in KLU, the circuit-simulation solver) is fastest; it also exposes U's
//! diagonal, which the singularity test, `min_pivot` and the determinant's sign need.
//!
//! Singularity: faer carries on through a zero pivot, so U's diagonal is checked afterwards, in
//! elimination order. The first pivot below `tiny * ||A||_inf` (or non-finite) is reported as a
//! [`SingularPivot`](crate::linalg::SingularPivot) whose `col` is the *original* column (coordinate) eliminated at that step:
//! the one that depends on the columns eliminated before it.
//!
//! Solves apply the permutations by hand in the caller's `scratch` and run faer's sparse
//! triangular solves in place, so they take `&self` and allocate nothing.

#[cfg(feature = "large")]
mod faer_lu;
#[cfg(feature = "large")]
pub use faer_lu::SparseLu;

/// A Jacobian pattern that cannot be used.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum PatternError {
    /// An entry lies outside the matrix.
    #[error("Jacobian pattern entry {index} is ({row}, {col}), outside the {nrows} x {ncols} matrix")]
    OutOfRange {
        /// Position of the entry in the pattern (= in the values).
        index: usize,
        /// Its row.
        row: u32,
        /// Its column.
        col: u32,
        /// Rows of J.
        nrows: usize,
        /// Columns of J.
        ncols: usize,
    },
    /// The values slice does not match the pattern.
    #[error("{got} Jacobian values for a pattern of {expected} entries")]
    Length {
        /// Entries of the pattern.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// The backend is not compiled in: faer's dense and sparse LU need the `large` feature.
    #[error("the {backend:?} linear solver needs dragline-core's `large` feature")]
    BackendUnavailable {
        /// The backend asked for.
        backend: crate::solver::Backend,
    },
    /// faer's ordering failed (it reports only running out of memory).
    #[error("sparse LU analysis failed: {0}")]
    Analysis(String),
}

/// A square pattern in compressed-column form, with the slot of every value (the sparse LU's;
/// only with the `large` feature).
#[cfg(feature = "large")]
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CscPattern {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// `slot[k]`: where value `k` goes in the CSC value array.
    slot: Vec<usize>,
    /// Two values share a slot (summed).
    duplicates: bool,
}

#[cfg(feature = "large")]
impl CscPattern {
    /// The n x n pattern of the `(row, col)` list (value order), sorted by column then row.
    pub fn new(n: usize, pattern: &[(u32, u32)]) -> Result<Self, PatternError> {
        if let Some((index, &(row, col))) =
            pattern.iter().enumerate().find(|(_, &(r, c))| r as usize >= n || c as usize >= n)
        {
            return Err(PatternError::OutOfRange { index, row, col, nrows: n, ncols: n });
        }
        let mut order: Vec<usize> = (0..pattern.len()).collect();
        order.sort_unstable_by_key(|&k| (pattern[k].1, pattern[k].0));
        let mut col_ptr = vec![0; n + 1];
        let mut row_idx = Vec::with_capacity(pattern.len());
        let mut slot = vec![0; pattern.len()];
        let mut duplicates = false;
        let mut last: Option<(u32, u32)> = None;
        for &k in &order {
            let (r, c) = pattern[k];
            if last == Some((r, c)) {
                duplicates = true;
            } else {
                row_idx.push(r as usize);
                col_ptr[c as usize + 1] += 1;
                last = Some((r, c));
            }
            slot[k] = row_idx.len() - 1;
        }
        for j in 0..n {
            col_ptr[j + 1] += col_ptr[j];
        }
        Ok(CscPattern { n, col_ptr, row_idx, slot, duplicates })
    }

    /// The full n x n pattern in row-major value order (a dense J through the sparse path).
    pub fn dense(n: usize) -> Self {
        let all: Vec<(u32, u32)> = (0..n as u32).flat_map(|i| (0..n as u32).map(move |j| (i, j))).collect();
        match CscPattern::new(n, &all) {
            Ok(p) => p,
            Err(_) => unreachable!("the full pattern is in range"),
        }
    }

    /// Structural nonzeros (distinct entries).
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Values expected by [`CscPattern::scatter`] (the pattern's length).
    pub fn values_len(&self) -> usize {
        self.slot.len()
    }

    /// Writes `values` (pattern order) into the CSC value array `csc` (length [`CscPattern::nnz`]).
    pub fn scatter(&self, values: &[f64], csc: &mut [f64]) {
        if self.duplicates {
            csc.fill(0.0);
            for (&s, &v) in self.slot.iter().zip(values) {
                csc[s] += v;
            }
        } else {
            for (&s, &v) in self.slot.iter().zip(values) {
                csc[s] = v;
            }
        }
    }
}

/// Writes the m x n row-major dense matrix of `values` given in the order of `pattern`
/// (duplicates summed) into `out`. For diagnostics and error paths, which work on a dense J.
pub fn scatter_dense(pattern: &[(u32, u32)], values: &[f64], ncols: usize, out: &mut [f64]) {
    out.fill(0.0);
    for (&(r, c), &v) in pattern.iter().zip(values) {
        out[r as usize * ncols + c as usize] += v;
    }
}
