//! The rank-revealing factorization behind [`crate::diagnose`]: Gaussian elimination of the
//! equilibrated rows of J in file order, each row kept sparse.
//!
//! Row i (scaled to unit 2-norm) is reduced against the independent rows found before it: for
//! each earlier basis row b_j whose pivot column is nonzero in the remainder w, in the order the
//! basis rows were found, w -= (w[p_j] / b_j[p_j]) b_j. A basis row has zeros in the pivot
//! columns of the basis rows before it, so one pass clears every pivot column. A remainder with
//! |w|_2 at or below the rank tolerance makes row i dependent (e_i = sum alpha_j b_j); otherwise
//! w joins the basis, pivoting on its largest entry. Since w - e_i lies in the span of the
//! earlier rows, |w| bounds e_i's distance from that span: a dependency is never invented.
//!
//! The work is one pass over the rows: the multiply-adds are the fill of the reduced rows, so a
//! banded J (a chain of loops) costs O(n * band^2), a dense one O(m n min(m, n)), never the
//! O(n^4) of a rank test per row. [`Echelon::operations`] counts them.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// One sparse row: (column, value), columns ascending.
pub(crate) type SparseRow = Vec<(usize, f64)>;

/// A row found independent: its reduced form and how it was reduced.
pub(crate) struct BasisRow {
    /// The constraint row it came from.
    pub source: usize,
    /// The pivot column (its largest entry).
    pub pivot: usize,
    /// The reduced row b = e_source - sum alpha_k b_k.
    pub row: SparseRow,
    /// (k, alpha_k): the earlier basis rows it was reduced against.
    pub alphas: Vec<(usize, f64)>,
}

/// The factorization of the equilibrated rows.
pub(crate) struct Echelon {
    /// Number of columns.
    pub n: usize,
    /// Independent rows, in the order found.
    pub basis: Vec<BasisRow>,
    /// For each dependent row: (row, the basis rows it equals, e_i = sum alpha_k b_k).
    pub dependent: Vec<(usize, Vec<(usize, f64)>)>,
    /// Multiply-adds done (elimination and back substitution).
    pub operations: u64,
}

/// A dense accumulator for one row: values and the columns touched.
struct Accumulator {
    value: Vec<f64>,
    touched: Vec<usize>,
    mark: Vec<bool>,
}

impl Accumulator {
    fn new(n: usize) -> Self {
        Accumulator { value: vec![0.0; n], touched: Vec::new(), mark: vec![false; n] }
    }

    fn add(&mut self, col: usize, x: f64) {
        if !self.mark[col] {
            self.mark[col] = true;
            self.touched.push(col);
        }
        self.value[col] += x;
    }

    /// The nonzero entries, columns ascending; clears the accumulator.
    fn take(&mut self) -> SparseRow {
        self.touched.sort_unstable();
        let row =
            self.touched.iter().filter(|&&c| self.value[c] != 0.0).map(|&c| (c, self.value[c])).collect();
        for &c in &self.touched {
            self.value[c] = 0.0;
            self.mark[c] = false;
        }
        self.touched.clear();
        row
    }
}

impl Echelon {
    /// Factors the rows `rows` (each of unit 2-norm, or empty for a zero row) of an m x n matrix.
    /// `is_zero[i]`: row i counts as a zero row (dependent on nothing, not reduced).
    pub(crate) fn new(rows: &[SparseRow], is_zero: &[bool], n: usize, rank_tol: f64) -> Self {
        let mut basis: Vec<BasisRow> = Vec::new();
        let mut pivot_of = vec![usize::MAX; n]; // column -> basis row with that pivot
        let mut dependent = Vec::new();
        let mut acc = Accumulator::new(n);
        let mut operations = 0u64;
        for (i, row) in rows.iter().enumerate() {
            if is_zero[i] {
                dependent.push((i, Vec::new()));
                continue;
            }
            let mut heap = BinaryHeap::new();
            for &(c, x) in row {
                acc.add(c, x);
                if pivot_of[c] != usize::MAX {
                    heap.push(Reverse(pivot_of[c]));
                }
            }
            let mut alphas = Vec::new();
            let mut last = usize::MAX;
            while let Some(Reverse(k)) = heap.pop() {
                if k == last {
                    continue; // pushed more than once
                }
                last = k;
                let b = &basis[k];
                let w = acc.value[b.pivot];
                if w == 0.0 {
                    continue;
                }
                let pivot_value = b.row.iter().find(|e| e.0 == b.pivot).map_or(1.0, |e| e.1);
                let alpha = w / pivot_value;
                for &(c, x) in &b.row {
                    if c == b.pivot {
                        continue;
                    }
                    let was_zero = !acc.mark[c];
                    acc.add(c, -alpha * x);
                    operations += 1;
                    let p = pivot_of[c];
                    if p != usize::MAX && p > k && (was_zero || acc.value[c] != 0.0) {
                        heap.push(Reverse(p));
                    }
                }
                acc.value[b.pivot] = 0.0;
                alphas.push((k, alpha));
            }
            let w = acc.take();
            let norm = w.iter().map(|e| e.1 * e.1).sum::<f64>().sqrt();
            if norm <= rank_tol {
                dependent.push((i, alphas));
                continue;
            }
            let pivot = w
                .iter()
                .fold(
                    (usize::MAX, 0.0f64),
                    |best, &(c, x)| if x.abs() > best.1 { (c, x.abs()) } else { best },
                )
                .0;
            pivot_of[pivot] = basis.len();
            basis.push(BasisRow { source: i, pivot, row: w, alphas });
        }
        Echelon { n, basis, dependent, operations }
    }

    /// The combination of basis rows `alphas` (sum alpha_k b_k) expanded into the source rows:
    /// (source row, coefficient) for each basis row's source, in basis order.
    pub(crate) fn expand(&mut self, alphas: &[(usize, f64)]) -> Vec<f64> {
        // c_k over the basis; b_j = e_{s_j} - sum alpha_jk b_k, so processing j from the last
        // basis row down moves each c_j onto e_{s_j} and onto the rows b_j was reduced against
        let mut c = vec![0.0; self.basis.len()];
        for &(k, a) in alphas {
            c[k] += a;
        }
        let top = alphas.iter().map(|a| a.0).max().map_or(0, |k| k + 1);
        for j in (0..top).rev() {
            if c[j] == 0.0 {
                continue;
            }
            let cj = c[j];
            for &(k, a) in &self.basis[j].alphas {
                c[k] -= cj * a;
                self.operations += 1;
            }
        }
        c
    }

    /// Pivot columns are determined by the others; the free columns (not a pivot) each give
    /// one null vector: x_f = 1, the other free columns 0, the pivots by back substitution.
    pub(crate) fn null_basis(&mut self) -> Vec<Vec<f64>> {
        let n = self.n;
        let mut is_pivot = vec![false; n];
        for b in &self.basis {
            is_pivot[b.pivot] = true;
        }
        let mut out = Vec::new();
        for f in (0..n).filter(|&j| !is_pivot[j]) {
            let mut x = vec![0.0; n];
            x[f] = 1.0;
            for b in self.basis.iter().rev() {
                let mut s = 0.0;
                let mut pv = 1.0;
                for &(c, v) in &b.row {
                    if c == b.pivot {
                        pv = v;
                    } else {
                        s += v * x[c];
                    }
                }
                self.operations += b.row.len() as u64;
                x[b.pivot] = -s / pv;
            }
            out.push(x);
        }
        out
    }

    /// The smallest and largest |pivot| (of unit rows): their ratio estimates the condition of
    /// the equilibrated J where no SVD is computed.
    pub(crate) fn pivot_range(&self) -> (f64, f64) {
        self.basis.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), b| {
            let p = b.row.iter().find(|e| e.0 == b.pivot).map_or(0.0, |e| e.1.abs());
            (lo.min(p), hi.max(p))
        })
    }
}

/// The 2-norm of `x` without overflow or underflow (scaled by its largest entry).
pub(crate) fn norm2(x: impl Iterator<Item = f64> + Clone) -> f64 {
    let big = x.clone().fold(0.0f64, |a, v| a.max(v.abs()));
    if big == 0.0 || !big.is_finite() {
        return big;
    }
    big * x.map(|v| (v / big) * (v / big)).sum::<f64>().sqrt()
}
