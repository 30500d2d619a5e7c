//! A mechanism restricted to some of its constraint rows, for `check`: a row that depends on
//! the others is contradictory when it fails at a configuration that satisfies them.

use dragline::{Describe, Dims, Mechanism};
use std::cell::RefCell;

/// The rows `rows` of `inner` (same coordinates, inputs and guesses).
pub struct Rows<'a, M: Mechanism + ?Sized> {
    inner: &'a M,
    rows: Vec<usize>,
    /// Scratch for a full-length evaluation (m, or m x n).
    full: RefCell<Vec<f64>>,
}

impl<'a, M: Mechanism + ?Sized> Rows<'a, M> {
    /// The rows `rows` (indices into `inner`'s, ascending) of `inner`.
    pub fn new(inner: &'a M, rows: Vec<usize>) -> Self {
        let d = inner.dims();
        Rows { inner, rows, full: RefCell::new(vec![0.0; d.m * d.n.max(1)]) }
    }

    /// Evaluates `f` into the full scratch (`per_row` values per row) and copies the kept rows.
    fn pick(&self, per_row: usize, out: &mut [f64], f: impl FnOnce(&mut [f64])) {
        let mut full = self.full.borrow_mut();
        let len = self.inner.dims().m * per_row;
        f(&mut full[..len]);
        for (k, &r) in self.rows.iter().enumerate() {
            out[k * per_row..(k + 1) * per_row].copy_from_slice(&full[r * per_row..(r + 1) * per_row]);
        }
    }
}

impl<M: Mechanism + ?Sized> Describe for Rows<'_, M> {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn coord_name(&self, i: usize) -> &str {
        self.inner.coord_name(i)
    }
    fn constraint_name(&self, i: usize) -> &str {
        self.inner.constraint_name(self.rows[i])
    }
    fn input_name(&self, i: usize) -> &str {
        self.inner.input_name(i)
    }
    fn initial_guess(&self, q: &mut [f64]) {
        self.inner.initial_guess(q)
    }
    fn coord_range(&self, i: usize) -> Option<(f64, f64)> {
        self.inner.coord_range(i)
    }
}

impl<M: Mechanism + ?Sized> Mechanism for Rows<'_, M> {
    fn dims(&self) -> Dims {
        let mut d = self.inner.dims();
        d.m = self.rows.len();
        (d.points, d.outputs, d.bounds) = (0, 0, 0);
        d
    }
    fn supplied_input(&self, k: usize) -> usize {
        self.inner.supplied_input(k)
    }
    fn inputs(&self, t: f64, u: &[[f64; 3]], out: &mut [[f64; 3]]) {
        self.inner.inputs(t, u, out)
    }
    fn residual(&self, q: &[f64], t: f64, u: &[[f64; 3]], g: &mut [f64]) {
        self.pick(1, g, |full| self.inner.residual(q, t, u, full));
    }
    fn jacobian(&self, q: &[f64], t: f64, u: &[[f64; 3]], j: &mut [f64]) {
        self.pick(q.len(), j, |full| self.inner.jacobian(q, t, u, full));
    }
    fn g_t(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        self.pick(1, out, |full| self.inner.g_t(q, t, u, full));
    }
    fn g_tt(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        self.pick(1, out, |full| self.inner.g_tt(q, t, u, full));
    }
    fn j_t(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        self.pick(q.len(), out, |full| self.inner.j_t(q, t, u, full));
    }
    fn gamma(&self, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        self.pick(1, out, |full| self.inner.gamma(q, qd, t, u, full));
    }
}
