//! Small dense linear algebra on row-major slices, allocation-free after construction.
//!
//! Why hand-written: the per-step solves are n = 2..6 and must not allocate; nalgebra's dynamic
//! LU allocates on every factorization and its fixed-size one needs n at compile time, which the
//! solvers (generic over any `Mechanism`) do not have.

/// An LU factorization with partial pivoting, `P A = L U`, reusing its storage.
#[derive(Clone, Debug)]
pub struct Lu {
    n: usize,
    lu: Vec<f64>,
    perm: Vec<usize>,
    /// Max-norm of the factored matrix's rows, for the cheap condition estimate.
    norm_inf: f64,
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
        Lu { n, lu: vec![0.0; n * n], perm: (0..n).collect(), norm_inf: 0.0 }
    }

    /// The system size.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Factors the row-major n x n matrix `a`. A pivot below `tiny * ||A||_inf` (or a
    /// non-finite one) counts as singular.
    pub fn factor(&mut self, a: &[f64], tiny: f64) -> Result<(), SingularPivot> {
        let n = self.n;
        debug_assert_eq!(a.len(), n * n);
        self.lu.copy_from_slice(&a[..n * n]);
        for (i, p) in self.perm.iter_mut().enumerate() {
            *p = i;
        }
        self.norm_inf =
            (0..n).map(|i| a[i * n..(i + 1) * n].iter().map(|x| x.abs()).sum::<f64>()).fold(0.0, f64::max);
        let threshold = tiny * self.norm_inf.max(f64::MIN_POSITIVE);
        let lu = &mut self.lu;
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
                self.perm.swap(k, best);
            }
            let pivot = lu[k * n + k];
            for i in k + 1..n {
                let f = lu[i * n + k] / pivot;
                lu[i * n + k] = f;
                if f != 0.0 {
                    for j in k + 1..n {
                        lu[i * n + j] -= f * lu[k * n + j];
                    }
                }
            }
        }
        Ok(())
    }

    /// Solves `A x = b` in place (b becomes x), using the last successful factorization.
    /// `scratch` must have length n.
    pub fn solve_in_place(&self, b: &mut [f64], scratch: &mut [f64]) {
        let n = self.n;
        for i in 0..n {
            scratch[i] = b[self.perm[i]];
        }
        for i in 0..n {
            let mut s = scratch[i];
            for j in 0..i {
                s -= self.lu[i * n + j] * scratch[j];
            }
            scratch[i] = s;
        }
        for i in (0..n).rev() {
            let mut s = scratch[i];
            for j in i + 1..n {
                s -= self.lu[i * n + j] * scratch[j];
            }
            scratch[i] = s / self.lu[i * n + i];
        }
        b[..n].copy_from_slice(&scratch[..n]);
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

    #[test]
    fn reports_a_singular_column() {
        let a = [1.0, 2.0, 2.0, 4.0];
        let err = Lu::new(2).factor(&a, 1e-12).unwrap_err();
        assert_eq!(err.col, 1);
    }
}
