//! Finite-difference checks of a [`Dynamics`] model's quantities, for hand-written and
//! generated models alike:
//!
//! - M against the Hessian of the kinetic energy in qd;
//! - h against the Lagrangian form `(dM/dt) qd - dT/dq` (dM/dt along the motion);
//! - Q against virtual work: `-dV/dq + d(P)/d(qd)`, P the sum of the reported forces' powers
//!   (exact when every non-conservative force is reported and does not depend on qd);
//! - rope gradients against the lengths, rope rates against gradient . qd + dl/dt.
//!
//! Each error is relative to the size of the quantity checked (max-norm, at least 1).

use dragline_core::dynamics::Dynamics;

/// The largest relative errors found.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DynErrors {
    pub mass: f64,
    pub velocity_terms: f64,
    pub applied_forces: f64,
    pub rope_gradients: f64,
    pub rope_rates: f64,
}

impl DynErrors {
    pub fn max(&self) -> f64 {
        [self.mass, self.velocity_terms, self.applied_forces, self.rope_gradients, self.rope_rates]
            .into_iter()
            .fold(0.0, f64::max)
    }
}

fn rel(err: f64, scale: f64) -> f64 {
    err / scale.max(1.0)
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a: f64, x| a.max(x.abs()))
}

/// Checks `mech` at `(q, qd, t)` with supplied inputs `u`, steps `h` relative to each entry's
/// size (1e-5 is a good choice).
pub fn dyn_check<M: Dynamics + ?Sized>(
    mech: &M,
    q: &[f64],
    qd: &[f64],
    t: f64,
    u: &[[f64; 3]],
    h: f64,
) -> DynErrors {
    let n = mech.dims().n;
    let ropes = mech.dynamic_dims().ropes;
    let forces = mech.dynamic_dims().forces;
    let step = |x: f64| h * x.abs().max(1.0);
    let mut e = DynErrors::default();
    // M: T is quadratic in qd, so central second differences are exact but for rounding, and
    // large steps keep the rounding small
    let big = |x: f64| 0.1 * x.abs().max(1.0);
    let mut mm = vec![0.0; n * n];
    mech.mass_matrix(q, t, u, &mut mm);
    let tk = |v: &[f64]| mech.kinetic_energy(q, v, t, u);
    let mut err = 0.0f64;
    for i in 0..n {
        for j in 0..n {
            let (hi, hj) = (big(qd[i]), big(qd[j]));
            let at = |si: f64, sj: f64| {
                let mut v = qd.to_vec();
                v[i] += si * hi;
                v[j] += sj * hj;
                tk(&v)
            };
            let fd = (at(1.0, 1.0) - at(1.0, -1.0) - at(-1.0, 1.0) + at(-1.0, -1.0)) / (4.0 * hi * hj);
            err = err.max((fd - mm[i * n + j]).abs());
        }
    }
    e.mass = rel(err, max_abs(&mm));
    // h = (dM/dt) qd - dT/dq
    let mut hv = vec![0.0; n];
    mech.velocity_terms(q, qd, t, u, &mut hv);
    let eps = h;
    let mut mp = vec![0.0; n * n];
    let mut mmn = vec![0.0; n * n];
    let qp: Vec<f64> = q.iter().zip(qd).map(|(a, b)| a + eps * b).collect();
    let qm: Vec<f64> = q.iter().zip(qd).map(|(a, b)| a - eps * b).collect();
    mech.mass_matrix(&qp, t + eps, u, &mut mp);
    mech.mass_matrix(&qm, t - eps, u, &mut mmn);
    let mut err = 0.0f64;
    let mut scale = max_abs(&hv);
    for i in 0..n {
        let mdot_qd: f64 = (0..n).map(|j| (mp[i * n + j] - mmn[i * n + j]) / (2.0 * eps) * qd[j]).sum();
        let hi = step(q[i]);
        let tq = |s: f64| {
            let mut x = q.to_vec();
            x[i] += s * hi;
            mech.kinetic_energy(&x, qd, t, u)
        };
        let dtdq = (tq(1.0) - tq(-1.0)) / (2.0 * hi);
        let lag = mdot_qd - dtdq;
        scale = scale.max(mdot_qd.abs()).max(dtdq.abs());
        err = err.max((lag - hv[i]).abs());
    }
    e.velocity_terms = rel(err, scale);
    // Q = -dV/dq + dP/dqd
    let mut f = vec![0.0; n];
    mech.applied_forces(q, qd, t, u, &mut f);
    let mut pw = vec![0.0; forces];
    let mut power = |v: &[f64]| {
        mech.force_powers(q, v, t, u, &mut pw);
        pw.iter().sum::<f64>()
    };
    let mut err = 0.0f64;
    for i in 0..n {
        let hi = step(q[i]);
        let vq = |s: f64| {
            let mut x = q.to_vec();
            x[i] += s * hi;
            mech.potential_energy(&x, t, u)
        };
        let dv = (vq(1.0) - vq(-1.0)) / (2.0 * hi);
        let hv = step(qd[i]);
        let mut v = qd.to_vec();
        v[i] += hv;
        let pp = power(&v);
        v[i] -= 2.0 * hv;
        let pm = power(&v);
        let fd = -dv + (pp - pm) / (2.0 * hv);
        err = err.max((fd - f[i]).abs());
    }
    e.applied_forces = rel(err, max_abs(&f));
    if ropes > 0 {
        let mut grad = vec![0.0; ropes * n];
        mech.rope_gradients(q, t, u, &mut grad);
        let mut lp = vec![0.0; ropes];
        let mut lm = vec![0.0; ropes];
        let mut err = 0.0f64;
        for i in 0..n {
            let hi = step(q[i]);
            let mut x = q.to_vec();
            x[i] += hi;
            mech.rope_lengths(&x, t, u, &mut lp);
            x[i] -= 2.0 * hi;
            mech.rope_lengths(&x, t, u, &mut lm);
            for k in 0..ropes {
                err = err.max(((lp[k] - lm[k]) / (2.0 * hi) - grad[k * n + i]).abs());
            }
        }
        e.rope_gradients = rel(err, max_abs(&grad));
        // rates: d/dt l(q + s qd, t + s) at s = 0
        let mut rates = vec![0.0; ropes];
        mech.rope_rates(q, qd, t, u, &mut rates);
        mech.rope_lengths(&qp, t + eps, u, &mut lp);
        mech.rope_lengths(&qm, t - eps, u, &mut lm);
        let err = (0..ropes).map(|k| ((lp[k] - lm[k]) / (2.0 * eps) - rates[k]).abs()).fold(0.0, f64::max);
        e.rope_rates = rel(err, max_abs(&rates));
    }
    e
}
