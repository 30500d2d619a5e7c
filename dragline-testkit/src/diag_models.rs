//! Hand-written test mechanisms for the diagnostics, least-squares Newton and Baumgarte tests,
//! with hand-derived G, J, G_t, G_tt, J_t and gamma (checked against central finite differences
//! in `diag_models_fd.rs`), plus the finite-difference checker itself.

use dragline_core::{Describe, Dims, Mechanism};

/// How the crank angle theta2 enters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Crank {
    /// theta2 = omega t, an input; the unknowns are theta3, theta4.
    Driven {
        /// Crank rate (rad/s).
        omega: f64,
    },
    /// theta2 is an unknown too: q = (theta2, theta3, theta4).
    Free,
}

/// What is added to the two loop-closure equations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Extra {
    /// Nothing: the plain four-bar.
    None,
    /// A third constraint `k * loop.x` (named `loop.x2`): dependent at every configuration.
    ScaledX(f64),
    /// A third constraint `closure`: the law of cosines for |A - B|^2 - b^2 (crank pin A,
    /// rocker pin B), the distance the loop implies. Dependent only on the manifold.
    LawOfCosines,
    /// A further coordinate `s` that appears in no equation.
    UnusedCoord,
}

/// The planar four-bar: ground pivots O2 = (0, 0), O4 = (d, 0); crank a (angle theta2), coupler
/// b (theta3), rocker c (theta4). Loop closure a e2 + b e3 - c e4 - (d, 0) = 0.
#[derive(Clone, Debug)]
pub struct FourBar {
    /// Crank length.
    pub a: f64,
    /// Coupler length.
    pub b: f64,
    /// Rocker length.
    pub c: f64,
    /// Ground length.
    pub d: f64,
    /// Driven or free crank.
    pub crank: Crank,
    /// The added constraint or coordinate.
    pub extra: Extra,
    /// What `initial_guess` returns.
    pub guess: Vec<f64>,
}

/// The Baumgarte test four-bar: a = 0.05, b = 0.20, c = 0.15, d = 0.18, theta2 = 2 pi t.
pub fn paper_fourbar() -> FourBar {
    let mut m = FourBar {
        a: 0.05,
        b: 0.20,
        c: 0.15,
        d: 0.18,
        crank: Crank::Driven { omega: 2.0 * std::f64::consts::PI },
        extra: Extra::None,
        guess: vec![],
    };
    let [t3, t4] = m.closed_form(0.0);
    // a rough guess near the elbow-up branch at t = 0
    m.guess = vec![t3 + 0.1, t4 - 0.1];
    m
}

impl FourBar {
    /// Closed-form position analysis (elbow-up branch: B above the line A-O4): the (theta3,
    /// theta4) closing the loop at crank angle theta2, by intersecting the circles of radius b
    /// about A and c about O4.
    pub fn closed_form(&self, theta2: f64) -> [f64; 2] {
        let (ax, ay) = (self.a * theta2.cos(), self.a * theta2.sin());
        let (dx, dy) = (self.d - ax, -ay);
        let e = (dx * dx + dy * dy).sqrt();
        let l = (self.b * self.b - self.c * self.c + e * e) / (2.0 * e);
        let h = (self.b * self.b - l * l).sqrt();
        let bx = ax + l * dx / e - h * dy / e;
        let by = ay + l * dy / e + h * dx / e;
        [(by - ay).atan2(bx - ax), by.atan2(bx - self.d)]
    }

    fn driven(&self) -> Option<f64> {
        match self.crank {
            Crank::Driven { omega } => Some(omega),
            Crank::Free => None,
        }
    }

    /// The angle index (0 = theta2, 1 = theta3, 2 = theta4) of coordinate `col`, or None for
    /// the unused coordinate.
    fn angle_of(&self, col: usize) -> Option<usize> {
        let k = if self.driven().is_some() { col + 1 } else { col };
        (k < 3).then_some(k)
    }

    fn n_angles(&self) -> usize {
        if self.driven().is_some() {
            2
        } else {
            3
        }
    }

    /// The angles (theta2, theta3, theta4) and their rates.
    fn angles(&self, q: &[f64], qd: &[f64], t: f64) -> ([f64; 3], [f64; 3]) {
        match self.driven() {
            Some(w) => ([w * t, q[0], q[1]], [w, qd[0], qd[1]]),
            None => ([q[0], q[1], q[2]], [qd[0], qd[1], qd[2]]),
        }
    }

    /// Each constraint's value, gradient and Hessian with respect to (theta2, theta3, theta4).
    fn parts(&self, phi: [f64; 3]) -> Parts {
        let (a, b, c, d) = (self.a, self.b, self.c, self.d);
        let (s2, c2) = phi[0].sin_cos();
        let (s3, c3) = phi[1].sin_cos();
        let (s4, c4) = phi[2].sin_cos();
        let mut g = [0.0; 3];
        let mut grad = [[0.0; 3]; 3];
        let mut hess = [[[0.0; 3]; 3]; 3];
        g[0] = a * c2 + b * c3 - c * c4 - d;
        grad[0] = [-a * s2, -b * s3, c * s4];
        hess[0] = [[-a * c2, 0.0, 0.0], [0.0, -b * c3, 0.0], [0.0, 0.0, c * c4]];
        g[1] = a * s2 + b * s3 - c * s4;
        grad[1] = [a * c2, b * c3, -c * c4];
        hess[1] = [[-a * s2, 0.0, 0.0], [0.0, -b * s3, 0.0], [0.0, 0.0, c * s4]];
        let m = match self.extra {
            Extra::None | Extra::UnusedCoord => 2,
            Extra::ScaledX(k) => {
                g[2] = k * g[0];
                grad[2] = grad[0].map(|x| k * x);
                hess[2] = hess[0].map(|r| r.map(|x| k * x));
                3
            }
            Extra::LawOfCosines => {
                let (sm, cm) = (phi[0] - phi[2]).sin_cos();
                g[2] = a * a + c * c + d * d - b * b + 2.0 * c * d * c4 - 2.0 * a * d * c2 - 2.0 * a * c * cm;
                grad[2] = [2.0 * a * d * s2 + 2.0 * a * c * sm, 0.0, -2.0 * c * d * s4 - 2.0 * a * c * sm];
                let h22 = 2.0 * a * d * c2 + 2.0 * a * c * cm;
                let h24 = -2.0 * a * c * cm;
                let h44 = -2.0 * c * d * c4 + 2.0 * a * c * cm;
                hess[2] = [[h22, 0.0, h24], [0.0, 0.0, 0.0], [h24, 0.0, h44]];
                3
            }
        };
        Parts { m, g, grad, hess }
    }
}

/// The constraints as functions of the three angles.
struct Parts {
    /// Number of constraints.
    m: usize,
    /// Values.
    g: [f64; 3],
    /// Gradients.
    grad: [[f64; 3]; 3],
    /// Hessians.
    hess: [[[f64; 3]; 3]; 3],
}

const FOURBAR_COORDS: [&str; 3] = ["theta2", "theta3", "theta4"];

impl Describe for FourBar {
    fn name(&self) -> &str {
        "fourbar"
    }
    fn coord_name(&self, i: usize) -> &str {
        match self.angle_of(i) {
            Some(k) => FOURBAR_COORDS[k],
            None => "s",
        }
    }
    fn constraint_name(&self, i: usize) -> &str {
        match (i, self.extra) {
            (0, _) => "loop.x",
            (1, _) => "loop.y",
            (2, Extra::ScaledX(_)) => "loop.x2",
            (2, Extra::LawOfCosines) => "closure",
            _ => unreachable!(),
        }
    }
    fn input_name(&self, _i: usize) -> &str {
        "theta2"
    }
    fn initial_guess(&self, q: &mut [f64]) {
        q.copy_from_slice(&self.guess);
    }
}

impl Mechanism for FourBar {
    fn dims(&self) -> Dims {
        let n = self.n_angles() + usize::from(self.extra == Extra::UnusedCoord);
        let m = match self.extra {
            Extra::ScaledX(_) | Extra::LawOfCosines => 3,
            _ => 2,
        };
        Dims { n, m, inputs: usize::from(self.driven().is_some()), ..Dims::default() }
    }
    fn inputs(&self, t: f64, _u: &[[f64; 3]], out: &mut [[f64; 3]]) {
        if let Some(w) = self.driven() {
            out[0] = [w * t, w, 0.0];
        }
    }
    fn residual(&self, q: &[f64], t: f64, _u: &[[f64; 3]], g: &mut [f64]) {
        let (phi, _) = self.angles(q, q, t);
        let Parts { m, g: gv, .. } = self.parts(phi);
        g.copy_from_slice(&gv[..m]);
    }
    fn jacobian(&self, q: &[f64], t: f64, _u: &[[f64; 3]], j: &mut [f64]) {
        let (phi, _) = self.angles(q, q, t);
        let Parts { m, grad, .. } = self.parts(phi);
        let n = self.dims().n;
        for i in 0..m {
            for col in 0..n {
                j[i * n + col] = self.angle_of(col).map_or(0.0, |k| grad[i][k]);
            }
        }
    }
    fn g_t(&self, q: &[f64], t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        let (phi, _) = self.angles(q, q, t);
        let Parts { m, grad, .. } = self.parts(phi);
        let w = self.driven().unwrap_or(0.0);
        for i in 0..m {
            out[i] = grad[i][0] * w;
        }
    }
    fn g_tt(&self, q: &[f64], t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        let (phi, _) = self.angles(q, q, t);
        let Parts { m, hess, .. } = self.parts(phi);
        let w = self.driven().unwrap_or(0.0);
        for i in 0..m {
            out[i] = hess[i][0][0] * w * w;
        }
    }
    fn j_t(&self, q: &[f64], t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        let (phi, _) = self.angles(q, q, t);
        let Parts { m, hess, .. } = self.parts(phi);
        let n = self.dims().n;
        let w = self.driven().unwrap_or(0.0);
        for i in 0..m {
            for col in 0..n {
                out[i * n + col] = self.angle_of(col).map_or(0.0, |k| hess[i][k][0] * w);
            }
        }
    }
    fn gamma(&self, q: &[f64], qd: &[f64], t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        // gamma = -phid^T H phid over the full angle rates (theta2' = omega, theta2'' = 0)
        let (phi, phid) = self.angles(q, qd, t);
        let Parts { m, hess, .. } = self.parts(phi);
        for i in 0..m {
            let mut s = 0.0;
            for r in 0..3 {
                for k in 0..3 {
                    s += phid[r] * hess[i][r][k] * phid[k];
                }
            }
            out[i] = -s;
        }
    }
}

/// The unit circle x^2 + y^2 - r^2 = 0: one equation, two unknowns (x, y).
#[derive(Clone, Debug)]
pub struct Circle {
    /// Radius.
    pub r: f64,
}

impl Describe for Circle {
    fn name(&self) -> &str {
        "circle"
    }
    fn coord_name(&self, i: usize) -> &str {
        ["x", "y"][i]
    }
    fn constraint_name(&self, _i: usize) -> &str {
        "radius"
    }
    fn input_name(&self, _i: usize) -> &str {
        unreachable!("no inputs")
    }
    fn initial_guess(&self, q: &mut [f64]) {
        q.copy_from_slice(&[self.r, 0.0]);
    }
}

impl Mechanism for Circle {
    fn dims(&self) -> Dims {
        Dims { n: 2, m: 1, ..Dims::default() }
    }
    fn inputs(&self, _t: f64, _u: &[[f64; 3]], _out: &mut [[f64; 3]]) {}
    fn residual(&self, q: &[f64], _t: f64, _u: &[[f64; 3]], g: &mut [f64]) {
        g[0] = q[0] * q[0] + q[1] * q[1] - self.r * self.r;
    }
    fn jacobian(&self, q: &[f64], _t: f64, _u: &[[f64; 3]], j: &mut [f64]) {
        j[0] = 2.0 * q[0];
        j[1] = 2.0 * q[1];
    }
    fn g_t(&self, _q: &[f64], _t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        out[0] = 0.0;
    }
    fn g_tt(&self, _q: &[f64], _t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        out[0] = 0.0;
    }
    fn j_t(&self, _q: &[f64], _t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        out[..2].fill(0.0);
    }
    fn gamma(&self, _q: &[f64], qd: &[f64], _t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        out[0] = -2.0 * (qd[0] * qd[0] + qd[1] * qd[1]);
    }
}

/// A linear system G(q) = A q - b (A m x n, row-major).
#[derive(Clone, Debug)]
pub struct Linear {
    /// Rows.
    pub m: usize,
    /// Columns.
    pub n: usize,
    /// The matrix, row-major.
    pub a: Vec<f64>,
    /// The right-hand side.
    pub b: Vec<f64>,
    coord_names: Vec<String>,
    constraint_names: Vec<String>,
}

impl Linear {
    /// G(q) = A q - b with coordinates `x0..` and constraints `r0..`.
    pub fn new(m: usize, n: usize, a: Vec<f64>, b: Vec<f64>) -> Self {
        assert_eq!(a.len(), m * n);
        assert_eq!(b.len(), m);
        Linear {
            m,
            n,
            a,
            b,
            coord_names: (0..n).map(|j| format!("x{j}")).collect(),
            constraint_names: (0..m).map(|i| format!("r{i}")).collect(),
        }
    }
}

impl Describe for Linear {
    fn name(&self) -> &str {
        "linear"
    }
    fn coord_name(&self, i: usize) -> &str {
        &self.coord_names[i]
    }
    fn constraint_name(&self, i: usize) -> &str {
        &self.constraint_names[i]
    }
    fn input_name(&self, _i: usize) -> &str {
        unreachable!("no inputs")
    }
    fn initial_guess(&self, q: &mut [f64]) {
        q.fill(0.0);
    }
}

impl Mechanism for Linear {
    fn dims(&self) -> Dims {
        Dims { n: self.n, m: self.m, ..Dims::default() }
    }
    fn inputs(&self, _t: f64, _u: &[[f64; 3]], _out: &mut [[f64; 3]]) {}
    fn residual(&self, q: &[f64], _t: f64, _u: &[[f64; 3]], g: &mut [f64]) {
        for (i, (gi, bi)) in g.iter_mut().zip(&self.b).enumerate() {
            let row = &self.a[i * self.n..(i + 1) * self.n];
            *gi = row.iter().zip(q).map(|(a, x)| a * x).sum::<f64>() - bi;
        }
    }
    fn jacobian(&self, _q: &[f64], _t: f64, _u: &[[f64; 3]], j: &mut [f64]) {
        j.copy_from_slice(&self.a);
    }
    fn g_t(&self, _q: &[f64], _t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        out.fill(0.0);
    }
    fn g_tt(&self, _q: &[f64], _t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        out.fill(0.0);
    }
    fn j_t(&self, _q: &[f64], _t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        out.fill(0.0);
    }
    fn gamma(&self, _q: &[f64], _qd: &[f64], _t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        out.fill(0.0);
    }
}

/// Largest errors of a mechanism's derivatives against central finite differences.
#[derive(Clone, Copy, Debug, Default)]
pub struct FdErrors {
    /// J vs dG/dq.
    pub jacobian: f64,
    /// G_t vs dG/dt.
    pub g_t: f64,
    /// G_tt vs dG_t/dt.
    pub g_tt: f64,
    /// J_t vs dJ/dt.
    pub j_t: f64,
    /// gamma vs -(d(J qd)/dq) qd - 2 J_t qd - G_tt, all three by differences.
    pub gamma: f64,
    /// J qdd - gamma vs the second difference of G along q(s) = q + qd s + qdd s^2 / 2.
    pub second_derivative: f64,
}

impl FdErrors {
    /// The largest of all.
    pub fn max(&self) -> f64 {
        [self.jacobian, self.g_t, self.g_tt, self.j_t, self.gamma, self.second_derivative]
            .into_iter()
            .fold(0.0, f64::max)
    }
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0, |acc, (x, y)| acc.max((x - y).abs()))
}

/// Compares every hand-derived derivative of `mech` at (q, qd, qdd, t) with central finite
/// differences (step h for first differences, `h2` for the second difference).
pub fn fd_check<M: Mechanism>(
    mech: &M,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    t: f64,
    u: &[[f64; 3]],
) -> FdErrors {
    let Dims { m, n, .. } = mech.dims();
    let h = 1e-6;
    let h2 = 1e-4;
    let g_at = |q: &[f64], t: f64| {
        let mut g = vec![0.0; m];
        mech.residual(q, t, u, &mut g);
        g
    };
    let j_at = |q: &[f64], t: f64| {
        let mut j = vec![0.0; m * n];
        mech.jacobian(q, t, u, &mut j);
        j
    };
    let gt_at = |q: &[f64], t: f64| {
        let mut g = vec![0.0; m];
        mech.g_t(q, t, u, &mut g);
        g
    };
    let shifted = |dir: &[f64], s: f64| -> Vec<f64> { q.iter().zip(dir).map(|(x, d)| x + s * d).collect() };
    let mut e = FdErrors::default();

    // J
    let jac = j_at(q, t);
    let mut jac_fd = vec![0.0; m * n];
    for col in 0..n {
        let mut unit = vec![0.0; n];
        unit[col] = 1.0;
        let (gp, gm) = (g_at(&shifted(&unit, h), t), g_at(&shifted(&unit, -h), t));
        for i in 0..m {
            jac_fd[i * n + col] = (gp[i] - gm[i]) / (2.0 * h);
        }
    }
    e.jacobian = max_diff(&jac, &jac_fd);

    // G_t, G_tt, J_t
    let (gp, gm) = (g_at(q, t + h), g_at(q, t - h));
    let gt_fd: Vec<f64> = (0..m).map(|i| (gp[i] - gm[i]) / (2.0 * h)).collect();
    e.g_t = max_diff(&gt_at(q, t), &gt_fd);
    let (tp, tm) = (gt_at(q, t + h), gt_at(q, t - h));
    let gtt_fd: Vec<f64> = (0..m).map(|i| (tp[i] - tm[i]) / (2.0 * h)).collect();
    let mut gtt = vec![0.0; m];
    mech.g_tt(q, t, u, &mut gtt);
    e.g_tt = max_diff(&gtt, &gtt_fd);
    let (jp, jm) = (j_at(q, t + h), j_at(q, t - h));
    let jt_fd: Vec<f64> = (0..m * n).map(|k| (jp[k] - jm[k]) / (2.0 * h)).collect();
    let mut jt = vec![0.0; m * n];
    mech.j_t(q, t, u, &mut jt);
    e.j_t = max_diff(&jt, &jt_fd);

    // gamma from its definition, every piece by differences
    let mut gamma = vec![0.0; m];
    mech.gamma(q, qd, t, u, &mut gamma);
    let (jqp, jqm) = (j_at(&shifted(qd, h), t), j_at(&shifted(qd, -h), t));
    let gamma_fd: Vec<f64> = (0..m)
        .map(|i| {
            let mut s = -gtt_fd[i];
            for j in 0..n {
                let djqd = (jqp[i * n + j] - jqm[i * n + j]) / (2.0 * h);
                s -= djqd * qd[j] + 2.0 * jt_fd[i * n + j] * qd[j];
            }
            s
        })
        .collect();
    e.gamma = max_diff(&gamma, &gamma_fd);

    // the whole acceleration equation along a path
    let path = |s: f64| -> Vec<f64> { (0..n).map(|j| q[j] + qd[j] * s + 0.5 * qdd[j] * s * s).collect() };
    let (gp, g0, gm) = (g_at(&path(h2), t + h2), g_at(q, t), g_at(&path(-h2), t - h2));
    let second: Vec<f64> = (0..m).map(|i| (gp[i] - 2.0 * g0[i] + gm[i]) / (h2 * h2)).collect();
    let predicted: Vec<f64> =
        (0..m).map(|i| (0..n).map(|j| jac[i * n + j] * qdd[j]).sum::<f64>() - gamma[i]).collect();
    e.second_derivative = max_diff(&second, &predicted);
    e
}
