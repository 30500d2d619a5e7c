//! faer's sparse LU behind [`SparseLu`] (the `large` feature).

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::lu::simplicial::{
    factorize_simplicial_numeric_lu, factorize_simplicial_numeric_lu_scratch, SimplicialLu,
};
use faer::sparse::linalg::triangular_solve as tri;
use faer::sparse::linalg::{colamd, LuError};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par};

use super::{CscPattern, PatternError};
use crate::dense::Workspace;
use crate::linalg::SingularPivot;
use crate::solver::inverse_norm_1_estimate;

impl CscPattern {
    fn symbolic(&self) -> SymbolicSparseColMatRef<'_, usize> {
        SymbolicSparseColMatRef::new_checked(self.n, self.n, &self.col_ptr, None, &self.row_idx)
    }
}

/// A sparse LU factorization `P A Q = L U` of matrices with one fixed pattern.
#[derive(Clone, Debug)]
pub struct SparseLu {
    pattern: CscPattern,
    values: Vec<f64>,
    col_perm: Vec<usize>,
    col_perm_inv: Vec<usize>,
    col_perm_sign: f64,
    row_perm: Vec<usize>,
    row_perm_inv: Vec<usize>,
    lu: SimplicialLu<usize, f64>,
    mem: Workspace,
    norm_inf: f64,
    norm_1: f64,
    det_sign: f64,
    valid: bool,
    /// Per-row sums, permutation parity marks and the condition estimator (4 n).
    work: Vec<f64>,
}

impl SparseLu {
    /// Symbolic analysis of a pattern in CSC form: COLAMD column order.
    pub fn from_pattern(pattern: CscPattern) -> Result<Self, PatternError> {
        let n = pattern.n;
        let nnz = pattern.nnz();
        let mut col_perm = vec![0usize; n];
        let mut col_perm_inv = vec![0usize; n];
        {
            let mut mem = MemBuffer::try_new(colamd::order_scratch::<usize>(n, n, nnz))
                .map_err(|e| PatternError::Analysis(format!("{e:?}")))?;
            colamd::order(
                &mut col_perm,
                &mut col_perm_inv,
                pattern.symbolic(),
                colamd::Control::default(),
                MemStack::new(&mut mem),
            )
            .map_err(|e| PatternError::Analysis(format!("{e:?}")))?;
        }
        let mut work = vec![0.0; 4 * n];
        let col_perm_sign = permutation_sign(&col_perm, &mut work);
        Ok(SparseLu {
            values: vec![0.0; nnz],
            col_perm,
            col_perm_inv,
            col_perm_sign,
            row_perm: vec![0; n],
            row_perm_inv: vec![0; n],
            lu: SimplicialLu::new(),
            mem: Workspace::new(factorize_simplicial_numeric_lu_scratch::<usize, f64>(n, n)),
            norm_inf: 0.0,
            norm_1: 0.0,
            det_sign: 1.0,
            valid: false,
            work,
            pattern,
        })
    }

    /// Factors the matrix whose entries are `values`, in the pattern's order. A pivot below
    /// `tiny * ||A||_inf` or a non-finite one is singular (see the module docs for `col`).
    pub fn factor(&mut self, values: &[f64], tiny: f64) -> Result<(), SingularPivot> {
        let n = self.pattern.n;
        assert_eq!(
            values.len(),
            self.pattern.values_len(),
            "SparseLu::factor: values do not match the pattern"
        );
        self.valid = false;
        self.pattern.scatter(values, &mut self.values);
        let row_sums = &mut self.work[..n];
        row_sums.fill(0.0);
        let mut norm_1 = 0.0f64;
        for j in 0..n {
            let range = self.pattern.col_ptr[j]..self.pattern.col_ptr[j + 1];
            let mut col_sum = 0.0;
            for (&i, &v) in self.pattern.row_idx[range.clone()].iter().zip(&self.values[range]) {
                row_sums[i] += v.abs();
                col_sum += v.abs();
            }
            norm_1 = norm_1.max(col_sum);
        }
        self.norm_1 = norm_1;
        self.norm_inf = row_sums.iter().copied().fold(0.0, f64::max);
        let threshold = tiny * self.norm_inf.max(f64::MIN_POSITIVE);
        if n == 0 {
            self.det_sign = 1.0;
            self.valid = true;
            return Ok(());
        }
        // finite values are checked by the callers; NaN would only make pivots NaN, caught below
        let a = SparseColMatRef::new(self.pattern.symbolic(), &self.values);
        let col_perm = faer::perm::PermRef::new_checked(&self.col_perm, &self.col_perm_inv, n);
        let result = factorize_simplicial_numeric_lu(
            &mut self.row_perm,
            &mut self.row_perm_inv,
            &mut self.lu,
            a,
            col_perm,
            self.mem.stack(),
        );
        match result {
            Ok(()) => {}
            Err(LuError::SymbolicSingular { index }) => {
                return Err(SingularPivot { col: self.col_perm[index], pivot: 0.0 });
            }
            Err(LuError::Generic(e)) => panic!("dragline: sparse LU out of memory ({e:?})"),
        }
        let u = self.lu.u_factor_unsorted();
        let mut sign = self.col_perm_sign;
        for j in 0..n {
            let d = u.val_of_col(j).last().copied().unwrap_or(0.0);
            if !d.is_finite() || d.abs() <= threshold {
                let pivot = if d.is_finite() { d.abs() } else { f64::NAN };
                return Err(SingularPivot { col: self.col_perm[j], pivot });
            }
            if d < 0.0 {
                sign = -sign;
            }
        }
        self.det_sign = sign * permutation_sign(&self.row_perm, &mut self.work);
        self.valid = true;
        Ok(())
    }

    /// Whether the last [`SparseLu::factor`] succeeded.
    pub fn is_factored(&self) -> bool {
        self.valid
    }

    /// Solves `A x = b` in place; `scratch` has length n.
    pub fn solve_in_place(&self, b: &mut [f64], scratch: &mut [f64]) {
        debug_assert!(self.valid, "SparseLu::solve_in_place without a successful factorization");
        let n = self.pattern.n;
        if n == 0 {
            return;
        }
        for (s, &p) in scratch[..n].iter_mut().zip(&self.row_perm) {
            *s = b[p];
        }
        {
            let mut x = MatMut::from_column_major_slice_mut(&mut scratch[..n], n, 1);
            tri::solve_unit_lower_triangular_in_place(
                self.lu.l_factor_unsorted(),
                Conj::No,
                x.as_mut(),
                Par::Seq,
            );
            tri::solve_upper_triangular_in_place(self.lu.u_factor_unsorted(), Conj::No, x.as_mut(), Par::Seq);
        }
        for (k, &p) in self.col_perm.iter().enumerate() {
            b[p] = scratch[k];
        }
    }

    /// Solves `A^T x = b` in place; `scratch` has length n.
    pub fn solve_transpose_in_place(&self, b: &mut [f64], scratch: &mut [f64]) {
        debug_assert!(self.valid, "SparseLu::solve_transpose_in_place without a factorization");
        let n = self.pattern.n;
        if n == 0 {
            return;
        }
        for (s, &p) in scratch[..n].iter_mut().zip(&self.col_perm) {
            *s = b[p];
        }
        {
            let mut x = MatMut::from_column_major_slice_mut(&mut scratch[..n], n, 1);
            tri::solve_upper_triangular_transpose_in_place(
                self.lu.u_factor_unsorted(),
                Conj::No,
                x.as_mut(),
                Par::Seq,
            );
            tri::solve_unit_lower_triangular_transpose_in_place(
                self.lu.l_factor_unsorted(),
                Conj::No,
                x.as_mut(),
                Par::Seq,
            );
        }
        for (k, &p) in self.row_perm.iter().enumerate() {
            b[p] = scratch[k];
        }
    }

    /// U's diagonal in elimination order (empty before the first factorization).
    fn pivots(&self) -> impl Iterator<Item = f64> + '_ {
        let u = (self.lu.nrows() > 0).then(|| self.lu.u_factor_unsorted());
        let n = if u.is_some() { self.pattern.n } else { 0 };
        (0..n).filter_map(move |j| u.map(|u| u.val_of_col(j).last().copied().unwrap_or(0.0)))
    }

    /// `det A` as a product of pivots (overflows or underflows for large n: prefer
    /// [`SparseLu::determinant_sign`]).
    pub fn determinant(&self) -> f64 {
        self.pivots().map(f64::abs).product::<f64>() * self.det_sign
    }

    /// The sign of `det A` (+1 or -1): both permutations' signs and the pivots' signs.
    pub fn determinant_sign(&self) -> f64 {
        self.det_sign
    }

    /// `min |u_jj|` and the original column eliminated at that step.
    pub fn min_pivot(&self) -> (f64, usize) {
        self.pivots()
            .enumerate()
            .map(|(j, d)| (d.abs(), self.col_perm[j]))
            .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a })
    }

    /// `||A||_1` of the last factored matrix.
    pub fn norm_1(&self) -> f64 {
        self.norm_1
    }

    /// `||A||_inf / min |u_jj|`.
    pub fn condition_estimate(&self) -> f64 {
        if self.pattern.n == 0 {
            1.0
        } else {
            self.norm_inf / self.min_pivot().0
        }
    }

    /// Hager-Higham estimate of `||A||_1 ||A^-1||_1` (a few pairs of sparse solves).
    pub fn condition_estimate_1norm(&mut self) -> f64 {
        debug_assert!(self.valid, "SparseLu::condition_estimate_1norm without a factorization");
        let mut work = std::mem::take(&mut self.work);
        let inv = inverse_norm_1_estimate(
            self.pattern.n,
            &mut work,
            |b, s| self.solve_in_place(b, s),
            |b, s| self.solve_transpose_in_place(b, s),
        );
        self.work = work;
        if self.pattern.n == 0 {
            1.0
        } else if inv.is_finite() {
            self.norm_1 * inv
        } else {
            f64::INFINITY
        }
    }
}

/// The sign (+1 or -1) of the permutation `p` of `0..n`, from its cycles; `mark` (length at
/// least n) is overwritten.
fn permutation_sign(p: &[usize], mark: &mut [f64]) -> f64 {
    let n = p.len();
    mark[..n].fill(0.0);
    let mut sign = 1.0;
    for start in 0..n {
        if mark[start] != 0.0 {
            continue;
        }
        let mut len = 0usize;
        let mut i = start;
        while mark[i] == 0.0 {
            mark[i] = 1.0;
            i = p[i];
            len += 1;
        }
        if len % 2 == 0 {
            sign = -sign;
        }
    }
    sign
}
