//! Hand-written solvers, the performance issue's baselines: what a careful engineer writes for
//! one model without dragline. Everything is closed form and fixed size: G, J, G_t and gamma by
//! hand (the paper's Eqs. (1)-(3) and the four-bar), Newton with nalgebra's fixed-size LU, and
//! RK4 on the Baumgarte-stabilized equations `J qdd = gamma - alpha (J qd + G_t) - beta G`.
//!
//! `tests/bench_references.rs` checks G_t and gamma against the generated code, the Newton root
//! and the integrated motion against dragline's solvers.

use super::{fourbar, paper, FourbarHand, PaperHand};
use nalgebra::{Const, DimMin, SMatrix, SVector};

/// One model, by hand, at fixed size `N`.
pub trait HandModel<const N: usize> {
    /// G and J (row-major rows).
    fn gj(q: &[f64; N], t: f64) -> ([f64; N], [[f64; N]; N]);
    /// G_t at fixed q.
    fn g_t(q: &[f64; N], t: f64) -> [f64; N];
    /// gamma = -(d(J qd)/dq) qd - 2 J_t qd - G_tt.
    fn gamma(q: &[f64; N], qd: &[f64; N], t: f64) -> [f64; N];
}

/// The paper's Eqs. (1)-(3) by hand (drivers q7' = -1.32, q8' = 2.54, no second derivatives).
pub struct PaperByHand;

/// q7' and q8'.
const Q7_DOT: f64 = -1.32;
const Q8_DOT: f64 = 2.54;

impl HandModel<3> for PaperByHand {
    #[inline(always)]
    fn gj(q: &[f64; 3], t: f64) -> ([f64; 3], [[f64; 3]; 3]) {
        let (g, j) = PaperHand::eval(q, t);
        (g, [[j[0], j[1], j[2]], [j[3], j[4], j[5]], [j[6], j[7], j[8]]])
    }

    #[inline(always)]
    fn g_t(q: &[f64; 3], t: f64) -> [f64; 3] {
        use paper::*;
        let (q7, q8) = ropes(t);
        let (s4, c4) = q[0].sin_cos();
        let (s6, c6) = q[2].sin_cos();
        let cl6 = (q[2] + LAMBDA).cos();
        let c45 = (q[0] + q[1] + PHASE).cos();
        let root = (2.94 + q8 * q8).sqrt();
        let root_t = q8 * Q8_DOT / root;
        [
            -Q8_DOT * s4 - Q7_DOT * c6,
            Q8_DOT * c4 + Q7_DOT * s6,
            220.0 * Q7_DOT * cl6 - 2.0 * q7 * Q7_DOT + 2.0 * q8 * Q8_DOT - 21.0 * root_t * c45,
        ]
    }

    #[inline(always)]
    fn gamma(q: &[f64; 3], qd: &[f64; 3], t: f64) -> [f64; 3] {
        use paper::*;
        let (q7, q8) = ropes(t);
        let (s4, c4) = q[0].sin_cos();
        let (s5, c5) = q[1].sin_cos();
        let (s6, c6) = q[2].sin_cos();
        let (sl6, cl6) = (q[2] + LAMBDA).sin_cos();
        let (s45, c45) = (q[0] + q[1] + PHASE).sin_cos();
        let root = (2.94 + q8 * q8).sqrt();
        let root_t = q8 * Q8_DOT / root;
        let root_tt = 2.94 * Q8_DOT * Q8_DOT / (root * root * root);
        let [w4, w5, w6] = *qd;
        let w45 = w4 + w5;
        let g_tt3 = -2.0 * Q7_DOT * Q7_DOT + 2.0 * Q8_DOT * Q8_DOT - 21.0 * root_tt * c45;
        [
            -((-L8 * c4 + q8 * s4) * w4 * w4 + DUMP * c5 * w5 * w5 + q7 * c6 * w6 * w6)
                - 2.0 * (-Q8_DOT * c4 * w4 + Q7_DOT * s6 * w6),
            -((L8 * s4 - q8 * c4) * w4 * w4 + DUMP * s5 * w5 * w5 - q7 * s6 * w6 * w6)
                - 2.0 * (-Q8_DOT * s4 * w4 + Q7_DOT * c6 * w6),
            -(21.0 * root * c45 * w45 * w45 - 220.0 * q7 * cl6 * w6 * w6)
                - 2.0 * (21.0 * root_t * s45 * w45 - 220.0 * Q7_DOT * sl6 * w6)
                - g_tt3,
        ]
    }
}

/// The four-bar by hand (crank angle 2 pi t).
pub struct FourbarByHand;

impl HandModel<2> for FourbarByHand {
    #[inline(always)]
    fn gj(q: &[f64; 2], t: f64) -> ([f64; 2], [[f64; 2]; 2]) {
        FourbarHand::eval(q, t)
    }

    #[inline(always)]
    fn g_t(_q: &[f64; 2], t: f64) -> [f64; 2] {
        use fourbar::*;
        let w = std::f64::consts::TAU;
        let (s2, c2) = (w * t).sin_cos();
        [-A * w * s2, A * w * c2]
    }

    #[inline(always)]
    fn gamma(q: &[f64; 2], qd: &[f64; 2], t: f64) -> [f64; 2] {
        use fourbar::*;
        let w = std::f64::consts::TAU;
        let (s2, c2) = (w * t).sin_cos();
        let (s3, c3) = q[0].sin_cos();
        let (s4, c4) = q[1].sin_cos();
        let [w3, w4] = *qd;
        // J_t = 0; G_tt = -A w^2 (c2, s2)
        [
            B * c3 * w3 * w3 - C * c4 * w4 * w4 + A * w * w * c2,
            B * s3 * w3 * w3 - C * s4 * w4 * w4 + A * w * w * s2,
        ]
    }
}

fn max_abs<const N: usize>(v: &[f64; N]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Newton-Raphson with nalgebra's LU until `max|G| <= tol`: no line search, no safeguards
/// beyond an iteration limit. Returns the iterations taken, `None` when J is singular or the
/// limit is reached.
#[inline(never)]
pub fn newton<H: HandModel<N>, const N: usize>(q: &mut [f64; N], t: f64, tol: f64) -> Option<usize>
where
    Const<N>: DimMin<Const<N>, Output = Const<N>>,
{
    for iterations in 0..50 {
        let (g, j) = H::gj(q, t);
        if max_abs(&g) <= tol {
            return Some(iterations);
        }
        let jm = SMatrix::<f64, N, N>::from_fn(|r, c| j[r][c]);
        let dq = jm.lu().solve(&SVector::<f64, N>::from(g))?;
        for (x, d) in q.iter_mut().zip(dq.iter()) {
            *x -= d;
        }
    }
    None
}

/// The Baumgarte-stabilized acceleration `J qdd = gamma - alpha (J qd + G_t) - beta G`.
#[inline(always)]
fn acceleration<H: HandModel<N>, const N: usize>(
    q: &[f64; N],
    qd: &[f64; N],
    t: f64,
    alpha: f64,
    beta: f64,
) -> Option<[f64; N]>
where
    Const<N>: DimMin<Const<N>, Output = Const<N>>,
{
    let (g, j) = H::gj(q, t);
    let g_t = H::g_t(q, t);
    let gamma = H::gamma(q, qd, t);
    let jm = SMatrix::<f64, N, N>::from_fn(|r, c| j[r][c]);
    let qdv = SVector::<f64, N>::from(*qd);
    let jqd = jm * qdv;
    let rhs = SVector::<f64, N>::from_fn(|i, _| gamma[i] - alpha * (jqd[i] + g_t[i]) - beta * g[i]);
    jm.lu().solve(&rhs).map(|x| x.into())
}

/// Fixed-step RK4 of the Baumgarte-stabilized equations from (q0, qd0) at t0 over `steps`
/// steps of `dt`, writing q at every grid point (`steps + 1` of them) into `out` (cleared
/// first). `None` when J becomes singular.
#[allow(clippy::too_many_arguments)]
#[inline(never)]
pub fn baumgarte_rk4<H: HandModel<N>, const N: usize>(
    q0: [f64; N],
    qd0: [f64; N],
    t0: f64,
    dt: f64,
    steps: usize,
    alpha: f64,
    beta: f64,
    out: &mut Vec<[f64; N]>,
) -> Option<()>
where
    Const<N>: DimMin<Const<N>, Output = Const<N>>,
{
    out.clear();
    let (mut q, mut qd) = (q0, qd0);
    out.push(q);
    let axpy = |x: &[f64; N], h: f64, d: &[f64; N]| -> [f64; N] { std::array::from_fn(|i| x[i] + h * d[i]) };
    for k in 0..steps {
        let t = t0 + k as f64 * dt;
        let a1 = acceleration::<H, N>(&q, &qd, t, alpha, beta)?;
        let (q2, qd2) = (axpy(&q, 0.5 * dt, &qd), axpy(&qd, 0.5 * dt, &a1));
        let a2 = acceleration::<H, N>(&q2, &qd2, t + 0.5 * dt, alpha, beta)?;
        let (q3, qd3) = (axpy(&q, 0.5 * dt, &qd2), axpy(&qd, 0.5 * dt, &a2));
        let a3 = acceleration::<H, N>(&q3, &qd3, t + 0.5 * dt, alpha, beta)?;
        let (q4, qd4) = (axpy(&q, dt, &qd3), axpy(&qd, dt, &a3));
        let a4 = acceleration::<H, N>(&q4, &qd4, t + dt, alpha, beta)?;
        for i in 0..N {
            q[i] += dt / 6.0 * (qd[i] + 2.0 * qd2[i] + 2.0 * qd3[i] + qd4[i]);
            qd[i] += dt / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
        }
        out.push(q);
    }
    Some(())
}
