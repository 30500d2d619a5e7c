//! Starting values for the Lagrange multipliers `lambda.*` of an `equilibrium` with several
//! free degrees of freedom. The file gives no guesses for them (they start at 0), and at 0 the
//! stationarity rows can be singular (a linear potential: dV/dq is constant and every
//! multiplier column of J is all that balances it). The rows are linear in the multipliers,
//! G(q, lambda) = G(q, lambda0) + A (lambda - lambda0) with A = dG/dlambda, so the
//! least-squares multipliers for the coordinates' guesses follow from one evaluation of G and J.

use dragline_core::lsq::min_norm_solve;
use dragline_core::{Describe, Mechanism};

/// The coordinates named `lambda.*` (the compiler adds them; a user's name has no dot).
fn multiplier_columns<M: Describe + Mechanism + ?Sized>(mech: &M) -> Vec<usize> {
    (0..mech.dims().n).filter(|&j| mech.coord_name(j).starts_with("lambda.")).collect()
}

/// Overwrites the multipliers in `q` with the least-squares (minimum-norm) solution of
/// min |G(q, lambda)| over lambda at t = 0, the other coordinates as given. Leaves `q` as it is
/// without multipliers, with supplied inputs (their values are not known here), or where G or
/// J is not finite.
pub(crate) fn least_squares_start<M: Describe + Mechanism + ?Sized>(mech: &M, q: &mut [f64]) {
    let cols = multiplier_columns(mech);
    let d = mech.dims();
    if cols.is_empty() || d.supplied > 0 || q.iter().any(|x| !x.is_finite()) {
        return;
    }
    let (m, k) = (d.m, cols.len());
    let mut slot = vec![usize::MAX; d.n];
    for (c, &j) in cols.iter().enumerate() {
        slot[j] = c;
    }
    // A = the multiplier columns of J (m x k, row-major), from the pattern where there is one
    let mut g = vec![0.0; m];
    let mut a = vec![0.0; m * k];
    match mech.jacobian_pattern() {
        Some(pattern) => {
            let mut values = vec![0.0; pattern.len()];
            mech.residual_jacobian_values(q, 0.0, &[], &mut g, &mut values);
            for (&(r, c), v) in pattern.iter().zip(&values) {
                if slot[c as usize] != usize::MAX {
                    a[r as usize * k + slot[c as usize]] = *v;
                }
            }
        }
        None => {
            let mut jac = vec![0.0; m * d.n];
            mech.residual_jacobian(q, 0.0, &[], &mut g, &mut jac);
            for r in 0..m {
                for (c, &j) in cols.iter().enumerate() {
                    a[r * k + c] = jac[r * d.n + j];
                }
            }
        }
    }
    if g.iter().chain(&a).any(|x| !x.is_finite()) {
        return;
    }
    let rhs: Vec<f64> = g.iter().map(|x| -x).collect();
    let Some((step, _rank)) = min_norm_solve(&a, m, k, &rhs, 1e-12) else { return };
    if step.iter().all(|x| x.is_finite()) {
        for (&j, s) in cols.iter().zip(step) {
            q[j] += s;
        }
    }
}
