//! Dense LU with partial pivoting for large systems: faer's blocked, recursive, SIMD
//! factorization (`faer::linalg::lu::partial_pivoting`), wrapped with the operations of the
//! small [`crate::linalg::Lu`] so that [`crate::solver::LinearSolver`] can offer both behind
//! one API.
//!
//! The matrix arrives row-major (the [`crate::Mechanism`] convention) and is copied into a
//! column-major `faer::Mat` (O(n^2), against the O(n^3) factorization). Factorization uses
//! faer's own work space, allocated once in [`DenseLu::new`]; the solves use only the caller's
//! `scratch` (the row permutation is applied there by hand, the triangular solves of faer run
//! in place), so they take `&self` like [`crate::linalg::Lu::solve_in_place`].
//!
//! Rows are permuted, columns never, so a failing column is a coordinate index. faer carries
//! on through a zero pivot (the trailing values become infinite or NaN); the elimination up to
//! the first pivot below the threshold is exact, so the first such column on U's diagonal is
//! the one [`crate::linalg::Lu::factor`] would report.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::lu::partial_pivoting::factor::{lu_in_place, lu_in_place_scratch};
use faer::linalg::triangular_solve as tri;
use faer::{Mat, MatMut, MatRef, Par};

use crate::linalg::SingularPivot;
use crate::solver::inverse_norm_1_estimate;

/// A dense LU factorization `P A = L U` (faer) reusing its storage.
#[derive(Clone, Debug)]
pub struct DenseLu {
    n: usize,
    lu: Mat<f64>,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    mem: Workspace,
    norm_inf: f64,
    norm_1: f64,
    det_sign: f64,
    valid: bool,
    /// Work space of the condition estimator (4 n).
    work: Vec<f64>,
}

/// faer's work space (a `MemBuffer`), cloneable and printable.
pub(crate) struct Workspace {
    req: StackReq,
    buf: MemBuffer,
}

impl Workspace {
    pub(crate) fn new(req: StackReq) -> Self {
        Workspace { req, buf: MemBuffer::new(req) }
    }

    pub(crate) fn stack(&mut self) -> &mut MemStack {
        MemStack::new(&mut self.buf)
    }
}

impl Clone for Workspace {
    fn clone(&self) -> Self {
        Workspace::new(self.req)
    }
}

impl std::fmt::Debug for Workspace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Workspace({:?})", self.req)
    }
}

/// `||A||_1` (largest column sum) of the row-major n x n `a`, accumulating in `sums`.
pub(crate) fn column_norm_1(a: &[f64], n: usize, sums: &mut [f64]) -> f64 {
    sums.fill(0.0);
    for row in a.chunks_exact(n.max(1)) {
        for (s, x) in sums.iter_mut().zip(row) {
            *s += x.abs();
        }
    }
    sums.iter().copied().fold(0.0, f64::max)
}

fn scratch_req(n: usize) -> StackReq {
    lu_in_place_scratch::<usize, f64>(n, n, Par::Seq, Default::default())
}

impl DenseLu {
    /// Storage for n x n systems.
    pub fn new(n: usize) -> Self {
        DenseLu {
            n,
            lu: Mat::zeros(n, n),
            perm: (0..n).collect(),
            perm_inv: (0..n).collect(),
            mem: Workspace::new(scratch_req(n)),
            norm_inf: 0.0,
            norm_1: 0.0,
            det_sign: 1.0,
            valid: false,
            work: vec![0.0; 4 * n],
        }
    }

    /// Factors the row-major n x n matrix `a`; the singularity rule is that of
    /// [`crate::linalg::Lu::factor`]: a pivot below `tiny * ||A||_inf`, or a non-finite one.
    pub fn factor(&mut self, a: &[f64], tiny: f64) -> Result<(), SingularPivot> {
        let n = self.n;
        assert_eq!(a.len(), n * n, "DenseLu::factor: the matrix must have n * n entries");
        self.valid = false;
        let src = MatRef::from_row_major_slice(a, n, n);
        self.lu.as_mut().copy_from(src);
        self.norm_inf =
            (0..n).map(|i| a[i * n..(i + 1) * n].iter().map(|x| x.abs()).sum::<f64>()).fold(0.0, f64::max);
        self.norm_1 = column_norm_1(a, n, &mut self.work[..n]);
        let threshold = tiny * self.norm_inf.max(f64::MIN_POSITIVE);
        let (info, _) = lu_in_place(
            self.lu.as_mut(),
            &mut self.perm,
            &mut self.perm_inv,
            Par::Seq,
            self.mem.stack(),
            Default::default(),
        );
        let mut sign = if info.transposition_count % 2 == 0 { 1.0 } else { -1.0 };
        for k in 0..n {
            let u = self.lu[(k, k)];
            if !u.is_finite() || u.abs() <= threshold {
                return Err(SingularPivot { col: k, pivot: if u.is_finite() { u.abs() } else { f64::NAN } });
            }
            if u < 0.0 {
                sign = -sign;
            }
        }
        self.det_sign = sign;
        self.valid = true;
        Ok(())
    }

    /// Whether the last [`DenseLu::factor`] succeeded.
    pub fn is_factored(&self) -> bool {
        self.valid
    }

    /// Solves `A x = b` in place; `scratch` has length n.
    pub fn solve_in_place(&self, b: &mut [f64], scratch: &mut [f64]) {
        debug_assert!(self.valid, "DenseLu::solve_in_place without a successful factorization");
        let n = self.n;
        for (s, &p) in scratch[..n].iter_mut().zip(&self.perm) {
            *s = b[p];
        }
        let lu = self.lu.as_ref();
        let mut x = MatMut::from_column_major_slice_mut(&mut scratch[..n], n, 1);
        tri::solve_unit_lower_triangular_in_place(lu, x.as_mut(), Par::Seq);
        tri::solve_upper_triangular_in_place(lu, x.as_mut(), Par::Seq);
        b[..n].copy_from_slice(&scratch[..n]);
    }

    /// Solves `A^T x = b` in place (`A^T = U^T L^T P`); `scratch` has length n.
    pub fn solve_transpose_in_place(&self, b: &mut [f64], scratch: &mut [f64]) {
        debug_assert!(self.valid, "DenseLu::solve_transpose_in_place without a factorization");
        let n = self.n;
        let lu = self.lu.as_ref();
        {
            let mut x = MatMut::from_column_major_slice_mut(&mut b[..n], n, 1);
            tri::solve_lower_triangular_in_place(lu.transpose(), x.as_mut(), Par::Seq);
            tri::solve_unit_upper_triangular_in_place(lu.transpose(), x.as_mut(), Par::Seq);
        }
        scratch[..n].copy_from_slice(&b[..n]);
        for (i, &p) in self.perm.iter().enumerate() {
            b[p] = scratch[i];
        }
    }

    /// `det A = sign(P) prod u_kk` (overflows or underflows for large n: prefer
    /// [`DenseLu::determinant_sign`]).
    pub fn determinant(&self) -> f64 {
        (0..self.n).map(|k| self.lu[(k, k)].abs()).product::<f64>() * self.det_sign
    }

    /// The sign of `det A` (+1 or -1), exact whatever the size.
    pub fn determinant_sign(&self) -> f64 {
        self.det_sign
    }

    /// `min |u_kk|` and its column (`(inf, 0)` for n = 0).
    pub fn min_pivot(&self) -> (f64, usize) {
        (0..self.n).map(|k| (self.lu[(k, k)].abs(), k)).fold((f64::INFINITY, 0), |a, b| {
            if b.0 < a.0 {
                b
            } else {
                a
            }
        })
    }

    /// `||A||_1` of the last factored matrix.
    pub fn norm_1(&self) -> f64 {
        self.norm_1
    }

    /// `||A||_inf / min |u_kk|`, the cheap estimate of [`crate::linalg::Lu::condition_estimate`].
    pub fn condition_estimate(&self) -> f64 {
        if self.n == 0 {
            1.0
        } else {
            self.norm_inf / self.min_pivot().0
        }
    }

    /// Hager-Higham estimate of `||A||_1 ||A^-1||_1` (a few pairs of solves).
    pub fn condition_estimate_1norm(&mut self) -> f64 {
        debug_assert!(self.valid, "DenseLu::condition_estimate_1norm without a factorization");
        let mut work = std::mem::take(&mut self.work);
        let inv = inverse_norm_1_estimate(
            self.n,
            &mut work,
            |b, s| self.solve_in_place(b, s),
            |b, s| self.solve_transpose_in_place(b, s),
        );
        self.work = work;
        if self.n == 0 {
            1.0
        } else if inv.is_finite() {
            self.norm_1 * inv
        } else {
            f64::INFINITY
        }
    }
}
