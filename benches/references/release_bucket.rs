//! The released bucket of section 7 of the model document, by hand: closed-form M, h, Q, J
//! and gamma of the five coordinates (q4, q5, q6, q7, q8) and four rows (the loop closure,
//! the locked drag rope, the locked hoist rope), the same index-1 formulation with
//! Baumgarte's terms as `dragline_core::dynamics::simulate`,
//!
//! ```text
//! [ M  -J^T ] [ qdd ]   [ Q - h                            ]
//! [ J   0   ] [ mu  ] = [ gamma - alpha J qd - beta G      ]
//! ```
//!
//! solved by nalgebra's fixed-size LU, and integrated by fixed-step RK4. Both ropes' rows are
//! their length rows here, so D = J. Depends on nalgebra only.

use nalgebra::{SMatrix, SVector};

const L0: f64 = 7.0;
const L56: f64 = 91.4;
const L7: f64 = 1.715;
const RS: f64 = 1.715;
const LD: f64 = 10.5;
const MASS: f64 = 60_000.0;
const INERTIA: f64 = 4.0e5;
const G: f64 = 9.81;
const A: f64 = 9.25;
const B: f64 = -3.0;
/// The digging start (q4, q5, q6, q7, q8).
pub const START: [f64; 5] = [0.011524578720238118, 0.3083286238299465, -0.3282839930445667, 75.0, 75.0];

/// The accelerations and multipliers at (q, qd) with gains alpha and beta.
pub fn accel(q: &[f64; 5], qd: &[f64; 5], alpha: f64, beta: f64) -> ([f64; 5], [f64; 4]) {
    let q2 = 32f64.to_radians();
    let (cx, cy) = (L56 * q2.cos() + L7 * q2.sin(), L0 + L56 * q2.sin() - L7 * q2.cos());
    let [q4, q5, q6, q7, q8] = *q;
    let [w4, w5, w6, v7, v8] = *qd;
    let (s4, c4) = q4.sin_cos();
    let (s5, c5) = q5.sin_cos();
    let (s6, c6) = q6.sin_cos();
    let g = [
        cx + RS * c4 + q8 * s4 - LD * c5 - q7 * c6,
        cy + RS * s4 - q8 * c4 - LD * s5 - q7 * s6,
        q7 - 75.0,
        q8 - RS * q4 - (75.0 - RS * START[0]),
    ];
    let j = SMatrix::<f64, 4, 5>::from_row_slice(&[
        -RS * s4 + q8 * c4,
        LD * s5,
        q7 * s6,
        -c6,
        s4, //
        RS * c4 + q8 * s4,
        -LD * c5,
        -q7 * c6,
        -s6,
        -c4, //
        0.0,
        0.0,
        0.0,
        1.0,
        0.0, //
        -RS,
        0.0,
        0.0,
        0.0,
        1.0,
    ]);
    let conv_x = -RS * c4 * w4 * w4 + 2.0 * v8 * w4 * c4 - q8 * s4 * w4 * w4
        + LD * c5 * w5 * w5
        + 2.0 * v7 * w6 * s6
        + q7 * c6 * w6 * w6;
    let conv_y = -RS * s4 * w4 * w4 + 2.0 * v8 * w4 * s4 + q8 * c4 * w4 * w4 + LD * s5 * w5 * w5
        - 2.0 * v7 * w6 * c6
        + q7 * s6 * w6 * w6;
    let gamma = [-conv_x, -conv_y, 0.0, 0.0];
    // the centre of mass C = F1 + A f1 + B f2
    let jc = SMatrix::<f64, 2, 5>::from_row_slice(&[
        0.0,
        -A * s5 - B * c5,
        -q7 * s6,
        c6,
        0.0, //
        0.0,
        A * c5 - B * s5,
        q7 * c6,
        s6,
        0.0,
    ]);
    let ac = SVector::<f64, 2>::new(
        -(A * c5 - B * s5) * w5 * w5 - 2.0 * v7 * w6 * s6 - q7 * c6 * w6 * w6,
        -(A * s5 + B * c5) * w5 * w5 + 2.0 * v7 * w6 * c6 - q7 * s6 * w6 * w6,
    );
    let mut m = jc.transpose() * jc * MASS;
    m[(1, 1)] += INERTIA;
    let h = jc.transpose() * ac * MASS;
    let qf = jc.transpose() * SVector::<f64, 2>::new(0.0, -MASS * G);
    let qdv = SVector::<f64, 5>::from_row_slice(qd);
    let jqd = j * qdv;
    let mut a = SMatrix::<f64, 9, 9>::zeros();
    let mut b = SVector::<f64, 9>::zeros();
    a.fixed_view_mut::<5, 5>(0, 0).copy_from(&m);
    a.fixed_view_mut::<5, 4>(0, 5).copy_from(&(-j.transpose()));
    a.fixed_view_mut::<4, 5>(5, 0).copy_from(&j);
    for i in 0..5 {
        b[i] = qf[i] - h[i];
    }
    for r in 0..4 {
        b[5 + r] = gamma[r] - alpha * jqd[r] - beta * g[r];
    }
    let x = a.lu().solve(&b).expect("regular augmented matrix");
    let mut qdd = [0.0; 5];
    let mut mu = [0.0; 4];
    qdd.copy_from_slice(&x.as_slice()[..5]);
    mu.copy_from_slice(&x.as_slice()[5..]);
    (qdd, mu)
}

/// `steps` RK4 steps of `dt` from the digging start at rest: the final (q, qd).
pub fn rk4(steps: usize, dt: f64, alpha: f64, beta: f64) -> ([f64; 5], [f64; 5]) {
    let f = |y: &[f64; 10]| -> [f64; 10] {
        let (q, qd) = (y[..5].try_into().unwrap(), y[5..].try_into().unwrap());
        let (qdd, _) = accel(q, qd, alpha, beta);
        let mut d = [0.0; 10];
        d[..5].copy_from_slice(qd);
        d[5..].copy_from_slice(&qdd);
        d
    };
    let add =
        |y: &[f64; 10], k: &[f64; 10], s: f64| -> [f64; 10] { std::array::from_fn(|i| y[i] + s * k[i]) };
    let mut y = [0.0; 10];
    y[..5].copy_from_slice(&START);
    for _ in 0..steps {
        let k1 = f(&y);
        let k2 = f(&add(&y, &k1, 0.5 * dt));
        let k3 = f(&add(&y, &k2, 0.5 * dt));
        let k4 = f(&add(&y, &k3, dt));
        y = std::array::from_fn(|i| y[i] + dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]));
    }
    (y[..5].try_into().unwrap(), y[5..].try_into().unwrap())
}
