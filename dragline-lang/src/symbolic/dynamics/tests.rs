//! The derived dynamic quantities against finite differences of the model's own positions and
//! energies, and section 7's dragline against an independent Newton-Euler balance.

use crate::evaluator::tape::{Env, Tape};
use crate::quantity::Quantity;
use crate::symbolic::graph::Id;
use crate::Compiled;

/// A compiled model with tapes for what the checks read.
pub(crate) struct Eval {
    pub c: Compiled,
    params: Vec<f64>,
}

impl Eval {
    pub fn new(src: &str) -> Eval {
        let c = crate::compile(src).unwrap_or_else(|d| panic!("{d:?}"));
        let params = c.model.params.iter().map(|p| p.default).collect();
        Eval { c, params }
    }

    pub fn n(&self) -> usize {
        self.c.model.n()
    }

    pub fn eval(&self, roots: &[Id], q: &[f64], qd: &[f64], t: f64) -> Vec<f64> {
        let g = &self.c.model.graph;
        let inputs: Vec<[f64; 3]> = {
            let roots: Vec<Id> = self.c.derived.inputs.iter().flatten().copied().collect();
            let tape = Tape::compile(g, &roots).unwrap();
            let mut out = vec![0.0; roots.len()];
            let env = Env { q, qd, t, params: &self.params, inputs: &[] };
            tape.eval(&env, &mut Vec::new(), &mut out);
            out.chunks(3).map(|c| [c[0], c[1], c[2]]).collect()
        };
        let tape = Tape::compile(g, roots).unwrap();
        let mut out = vec![0.0; roots.len()];
        let env = Env { q, qd, t, params: &self.params, inputs: &inputs };
        tape.eval(&env, &mut Vec::new(), &mut out);
        out
    }

    fn dy(&self) -> &super::Derived {
        self.c.dynamics.as_ref().expect("a dynamic model")
    }

    pub fn mass(&self, q: &[f64], t: f64) -> Vec<f64> {
        self.eval(&self.dy().mass_matrix, q, &vec![0.0; q.len()], t)
    }
    pub fn h(&self, q: &[f64], qd: &[f64], t: f64) -> Vec<f64> {
        self.eval(&self.dy().velocity_terms, q, qd, t)
    }
    pub fn q_applied(&self, q: &[f64], qd: &[f64], t: f64) -> Vec<f64> {
        self.eval(&self.dy().applied_forces, q, qd, t)
    }
    pub fn kinetic(&self, q: &[f64], qd: &[f64], t: f64) -> f64 {
        self.eval(&[self.dy().kinetic_energy], q, qd, t)[0]
    }
    pub fn potential(&self, q: &[f64], t: f64) -> f64 {
        self.eval(&[self.dy().potential_energy], q, &vec![0.0; q.len()], t)[0]
    }
    pub fn residual(&self, q: &[f64], t: f64) -> Vec<f64> {
        self.eval(&self.c.derived[Quantity::Residual], q, &vec![0.0; q.len()], t)
    }
    pub fn jacobian(&self, q: &[f64], t: f64) -> Vec<f64> {
        self.eval(&self.c.derived[Quantity::Jacobian], q, &vec![0.0; q.len()], t)
    }
    pub fn g_t(&self, q: &[f64], t: f64) -> Vec<f64> {
        self.eval(&self.c.derived[Quantity::GT], q, &vec![0.0; q.len()], t)
    }
    pub fn gamma(&self, q: &[f64], qd: &[f64], t: f64) -> Vec<f64> {
        self.eval(&self.c.derived[Quantity::Gamma], q, qd, t)
    }

    /// Newton on G from `q`, then velocities and accelerations from the constraints (square
    /// models only).
    pub fn consistent(&self, q: &mut [f64], t: f64) -> (Vec<f64>, Vec<f64>) {
        let n = self.n();
        for _ in 0..30 {
            let g = self.residual(q, t);
            let j = self.jacobian(q, t);
            let dx = solve(j, g.iter().map(|x| -x).collect(), n);
            q.iter_mut().zip(&dx).for_each(|(a, d)| *a += d);
            if dx.iter().all(|d| d.abs() < 1e-14) {
                break;
            }
        }
        let j = self.jacobian(q, t);
        let qd = solve(j.clone(), self.g_t(q, t).iter().map(|x| -x).collect(), n);
        let qdd = solve(j, self.gamma(q, &qd, t), n);
        (qd, qdd)
    }
}

/// Gaussian elimination with partial pivoting of the n x n row-major `a`.
pub(crate) fn solve(mut a: Vec<f64>, mut b: Vec<f64>, n: usize) -> Vec<f64> {
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| a[i * n + c].abs().total_cmp(&a[j * n + c].abs())).unwrap();
        for k in 0..n {
            a.swap(c * n + k, p * n + k);
        }
        b.swap(c, p);
        for r in c + 1..n {
            let f = a[r * n + c] / a[c * n + c];
            for k in c..n {
                a[r * n + k] -= f * a[c * n + k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|k| a[r * n + k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r * n + r];
    }
    x
}

fn dig() -> Eval {
    Eval::new(include_str!("../../../../models/dragline_dynamics.loop"))
}

fn release() -> Eval {
    Eval::new(include_str!("../../../../models/dragline_release.loop"))
}

fn start(e: &Eval) -> Vec<f64> {
    let mut q: Vec<f64> = vec![0.011524578720238118, 0.3083286238299465, -0.3282839930445667, 75.0, 75.0];
    q.truncate(e.n());
    q
}

/// A state off the constraints with every velocity non-zero, to exercise every term.
fn state(e: &Eval) -> (Vec<f64>, Vec<f64>) {
    let q = start(e).iter().enumerate().map(|(k, x)| x + 0.01 * (k as f64 + 1.0)).collect();
    let qd = (0..e.n()).map(|k| 0.3 - 0.17 * k as f64).collect();
    (q, qd)
}

fn max_abs(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// M against the Hessian of T in qd (T is quadratic in qd: central differences are exact up
/// to rounding), and T = qd^T M qd / 2.
fn mass_is_hessian_of_kinetic_energy(e: &Eval) {
    let (q, qd) = state(e);
    let n = e.n();
    let m = e.mass(&q, 0.3);
    let s = 1e-2;
    for j in 0..n {
        for k in 0..n {
            let t = |dj: f64, dk: f64| {
                let mut v = qd.clone();
                v[j] += dj;
                v[k] += dk;
                e.kinetic(&q, &v, 0.3)
            };
            let fd = (t(s, s) - t(s, -s) - t(-s, s) + t(-s, -s)) / (4.0 * s * s);
            assert!(
                (fd - m[j * n + k]).abs() <= 1e-7 * max_abs(m.iter().copied()),
                "M[{j}][{k}] {} vs {fd}",
                m[j * n + k]
            );
        }
    }
    let quad: f64 = (0..n).map(|j| (0..n).map(|k| qd[j] * m[j * n + k] * qd[k]).sum::<f64>()).sum();
    assert!((0.5 * quad - e.kinetic(&q, &qd, 0.3)).abs() <= 1e-10 * quad.abs());
}

/// h against the Lagrangian form `d/dt(dT/dqd) - dT/dq` at qdd = 0:
/// `(dM/dt) qd - dT/dq`, both by central differences.
fn velocity_terms_are_lagrangian(e: &Eval) {
    let (q, qd) = state(e);
    let n = e.n();
    let t = 0.3;
    let eps = 1e-6;
    let shifted = |s: f64| -> Vec<f64> { q.iter().zip(&qd).map(|(a, v)| a + s * v).collect() };
    let (mp, mm) = (e.mass(&shifted(eps), t + eps), e.mass(&shifted(-eps), t - eps));
    let h = e.h(&q, &qd, t);
    let scale = max_abs(h.iter().copied()).max(1.0);
    for j in 0..n {
        let mdot: f64 = (0..n).map(|k| (mp[j * n + k] - mm[j * n + k]) / (2.0 * eps) * qd[k]).sum();
        let mut a = q.clone();
        a[j] += eps;
        let mut b = q.clone();
        b[j] -= eps;
        let dtdq = (e.kinetic(&a, &qd, t) - e.kinetic(&b, &qd, t)) / (2.0 * eps);
        let fd = mdot - dtdq;
        assert!((fd - h[j]).abs() <= 1e-6 * scale, "h[{j}] {} vs {fd}", h[j]);
    }
}

/// Q against virtual work: gravity's -dV/dq plus each force's F . dP/dq (by differences of
/// the point's position).
fn applied_forces_are_virtual_work(e: &Eval, forces: &[(&str, [f64; 2])]) {
    let (q, qd) = state(e);
    let n = e.n();
    let t = 0.3;
    let eps = 1e-6;
    let qa = e.q_applied(&q, &qd, t);
    let points: Vec<Id> = forces
        .iter()
        .flat_map(|(name, _)| {
            let p = e.c.model.points.iter().position(|p| p.name == *name).unwrap();
            e.c.derived[Quantity::Points][3 * p..3 * p + 2].to_vec()
        })
        .collect();
    let scale = max_abs(qa.iter().copied());
    for j in 0..n {
        let mut a = q.clone();
        a[j] += eps;
        let mut b = q.clone();
        b[j] -= eps;
        let mut w = -(e.potential(&a, t) - e.potential(&b, t)) / (2.0 * eps);
        let (pa, pb) = (e.eval(&points, &a, &qd, t), e.eval(&points, &b, &qd, t));
        for (k, (_, f)) in forces.iter().enumerate() {
            for c in 0..2 {
                w += f[c] * (pa[2 * k + c] - pb[2 * k + c]) / (2.0 * eps);
            }
        }
        assert!((w - qa[j]).abs() <= 1e-7 * scale, "Q[{j}] {} vs {w}", qa[j]);
    }
}

/// Rope gradients against differences of the lengths, rates against gradient . qd.
fn ropes_are_consistent(e: &Eval) {
    let (q, qd) = state(e);
    let n = e.n();
    let d = e.c.dynamics.as_ref().unwrap();
    let grads = e.eval(&d.rope_gradients, &q, &qd, 0.3);
    let rates = e.eval(&d.rope_rates, &q, &qd, 0.3);
    let eps = 1e-6;
    for r in 0..d.rope_lengths.len() {
        let mut rate = 0.0;
        for j in 0..n {
            let mut a = q.clone();
            a[j] += eps;
            let mut b = q.clone();
            b[j] -= eps;
            let l = |x: &[f64]| e.eval(&d.rope_lengths[r..r + 1], x, &qd, 0.3)[0];
            let fd = (l(&a) - l(&b)) / (2.0 * eps);
            assert!(
                (fd - grads[r * n + j]).abs() <= 1e-7,
                "rope {r} gradient {j}: {} vs {fd}",
                grads[r * n + j]
            );
            rate += grads[r * n + j] * qd[j];
        }
        assert!((rate - rates[r]).abs() <= 1e-12 * rate.abs().max(1.0));
    }
}

#[test]
fn dig_quantities_agree_with_finite_differences() {
    let e = dig();
    mass_is_hessian_of_kinetic_energy(&e);
    velocity_terms_are_lagrangian(&e);
    let gamma = 30f64.to_radians();
    applied_forces_are_virtual_work(&e, &[("H1", [250e3 * gamma.cos(), 250e3 * gamma.sin()])]);
    ropes_are_consistent(&e);
}

#[test]
fn release_quantities_agree_with_finite_differences() {
    let e = release();
    mass_is_hessian_of_kinetic_energy(&e);
    velocity_terms_are_lagrangian(&e);
    applied_forces_are_virtual_work(&e, &[]);
    ropes_are_consistent(&e);
}

/// The hoist rope's derived length is section 7's `q8 - Rs q4 + const`, the drag rope's q7.
#[test]
fn rope_lengths_follow_the_sheave_wrap() {
    let e = dig();
    let d = e.c.dynamics.as_ref().unwrap();
    let (q, qd) = state(&e);
    let l = e.eval(&d.rope_lengths, &q, &qd, 0.0);
    let (q2, rs, l0) = (32f64.to_radians(), 1.715, 7.0);
    let c1 = [(91.4) * q2.cos(), l0 + 91.4 * q2.sin()];
    let boom = (c1[0].powi(2) + (c1[1] - l0).powi(2)).sqrt();
    let hoist = boom + rs * (q2 + std::f64::consts::FRAC_PI_2 - q[0]) + q[4];
    assert!((l[0] - hoist).abs() < 1e-9, "{} vs {hoist}", l[0]);
    assert!((l[1] - q[3]).abs() < 1e-12);
}

/// The reactions at a consistent state: solves `D^T mu = M qdd + h - Q`, D being J with the
/// ropes' rows replaced by their gradients. Returns (tensions, every row's mu).
pub(crate) fn reactions(e: &Eval, q: &[f64], qd: &[f64], qdd: &[f64], t: f64) -> (Vec<f64>, Vec<f64>) {
    let n = e.n();
    let spec = e.c.model.dynamics.as_ref().unwrap();
    let d = e.c.dynamics.as_ref().unwrap();
    let mut dm = e.jacobian(q, t);
    let grads = e.eval(&d.rope_gradients, q, qd, t);
    for (k, r) in spec.ropes.iter().enumerate() {
        dm[r.row * n..(r.row + 1) * n].copy_from_slice(&grads[k * n..(k + 1) * n]);
    }
    let m = e.mass(q, t);
    let h = e.h(q, qd, t);
    let f = e.q_applied(q, qd, t);
    let rhs: Vec<f64> =
        (0..n).map(|j| (0..n).map(|k| m[j * n + k] * qdd[k]).sum::<f64>() + h[j] - f[j]).collect();
    let mut dt = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            dt[j * n + i] = dm[i * n + j];
        }
    }
    let mu = solve(dt, rhs, n);
    let tensions = spec.ropes.iter().map(|r| -mu[r.row]).collect();
    (tensions, mu)
}

/// Section 7's sanity values: T_h, T_d and N at both ends of the dig, and the same numbers
/// from an independent Newton-Euler balance of the bucket (forces along the ropes' free
/// segments, gravity at C, the face reaction along n and the cutting force at H1).
#[test]
fn dig_reactions_match_newton_euler() {
    let e = dig();
    let face = e.c.model.constraints.iter().position(|c| c.name == "face").unwrap();
    for (t, expect) in [(0.0, [618e3, 336e3, -246e3]), (10.0, [97e3, 185e3, 266e3])] {
        let mut q = start(&e);
        if t > 0.0 {
            q = vec![0.0, 0.5, -0.4, 75.0 - 13.2, 75.0 + 25.4];
            // continue from the start in small steps
            let mut s = start(&e);
            for k in 1..=100 {
                e.consistent(&mut s, t * k as f64 / 100.0);
            }
            q.copy_from_slice(&s);
        }
        let (qd, qdd) = e.consistent(&mut q, t);
        let (tension, mu) = reactions(&e, &q, &qd, &qdd, t);
        let n_face = mu[face];
        eprintln!(
            "t = {t}: T_h = {:.1} kN, T_d = {:.1} kN, N = {:.1} kN",
            tension[0] / 1e3,
            tension[1] / 1e3,
            n_face / 1e3
        );
        for (got, want) in [tension[0], tension[1], n_face].iter().zip(expect) {
            assert!((got - want).abs() < 1e3, "{got} vs about {want}");
        }
        newton_euler(&e, &q, &qd, &qdd, t, [tension[0], tension[1], n_face]);
    }
}

/// m a_C = sum F and I q5'' = sum of moments about C, with the accelerations from the
/// kinematics (differences of the point velocities along the motion).
fn newton_euler(e: &Eval, q: &[f64], qd: &[f64], qdd: &[f64], t: f64, [th, td, nf]: [f64; 3]) {
    let pt = |name: &str| e.c.model.points.iter().position(|p| p.name == name).unwrap();
    let at = |name: &str, q: &[f64]| {
        let p = pt(name);
        let v = e.eval(&e.c.derived[Quantity::Points][3 * p..3 * p + 2], q, qd, t);
        [v[0], v[1]]
    };
    let (m, i, g, fc, gamma) = (60000.0, 4.0e5, 9.81, 250e3, 30f64.to_radians());
    // a_C = J_C qdd + (J_C qd)_q qd... by second differences of C along the motion
    let h = 1e-4;
    let step =
        |s: f64| -> Vec<f64> { (0..q.len()).map(|k| q[k] + s * qd[k] + 0.5 * s * s * qdd[k]).collect() };
    let (cp, c0, cm) = (at("C", &step(h)), at("C", q), at("C", &step(-h)));
    let a = [(cp[0] - 2.0 * c0[0] + cm[0]) / (h * h), (cp[1] - 2.0 * c0[1] + cm[1]) / (h * h)];
    let (e1, f1, h1, d1) = (at("E1", q), at("F1", q), at("H1", q), at("D1", q));
    let unit = |from: [f64; 2], to: [f64; 2]| {
        let d = [to[0] - from[0], to[1] - from[1]];
        let l = d[0].hypot(d[1]);
        [d[0] / l, d[1] / l]
    };
    let uh = unit(e1, d1);
    let ud = unit(f1, [0.0, 0.0]);
    let nn = [-gamma.sin(), gamma.cos()];
    let cut = [fc * gamma.cos(), fc * gamma.sin()];
    let forces = [
        (e1, [th * uh[0], th * uh[1]]),
        (f1, [td * ud[0], td * ud[1]]),
        (h1, [nf * nn[0] + cut[0], nf * nn[1] + cut[1]]),
        (c0, [0.0, -m * g]),
    ];
    let sum = forces.iter().fold([0.0, 0.0], |s, (_, f)| [s[0] + f[0], s[1] + f[1]]);
    let moment: f64 = forces.iter().map(|(p, f)| (p[0] - c0[0]) * f[1] - (p[1] - c0[1]) * f[0]).sum();
    let scale = m * g;
    assert!(
        (sum[0] - m * a[0]).abs() < 1e-3 * scale && (sum[1] - m * a[1]).abs() < 1e-3 * scale,
        "{sum:?} vs {:?}",
        [m * a[0], m * a[1]]
    );
    assert!((moment - i * qdd[1]).abs() < 1e-3 * scale * 10.0, "{moment} vs {}", i * qdd[1]);
}

/// A spatial body turned by two angles and driven along a third coordinate: M, h and Q of the
/// rotation (angular velocity from the frame, the gyroscopic term) against the same finite
/// differences.
#[test]
fn spatial_body_quantities_agree_with_finite_differences() {
    let e = Eval::new(
        "mechanism top
param L = 1.5
coord a = 0.2
coord b = 0.4
coord s = 0.1
frame f = shift(s, 0, 0) * rotate(y, a) * rotate(x, b)
point P in f = (0.3, -L, 0.2)
point Q in f = (0, 0, 1)
gravity (0, -9.81, 0)
body top: mass = 2, centre = P, inertia = (1, 2, 3, 0.1, 0.2, 0.3), frame = f
force push: at Q = (0.5, 1, -2)
torque twist: on top = (0, 0.7, 0.1)
",
    );
    mass_is_hessian_of_kinetic_energy(&e);
    velocity_terms_are_lagrangian(&e);
    // Q's gravity and force parts, on the same body without the torque
    let free = Eval::new(&e_source_without_torque());
    applied_forces_are_virtual_work(&free, &[("Q", [0.5, 1.0])]);
}

fn e_source_without_torque() -> String {
    // the same body with a planar force (the check reads x and y of the point), no torque
    "mechanism top
param L = 1.5
coord a = 0.2
coord b = 0.4
coord s = 0.1
frame f = shift(s, 0, 0) * rotate(y, a) * rotate(x, b)
point P in f = (0.3, -L, 0.2)
point Q in f = (0, 0, 1)
gravity (0, -9.81, 0)
body top: mass = 2, centre = P, inertia = (1, 2, 3, 0.1, 0.2, 0.3), frame = f
force push: at Q = (0.5, 1, 0)
"
    .to_string()
}

/// A force-driven input is a coordinate with no drive row, its force in Q at its coordinate,
/// its power the force times its rate; a driven input gets a drive row named after it.
#[test]
fn force_driven_inputs_are_free_coordinates_with_their_force() {
    let e = Eval::new(
        "mechanism winch
param m = 3
input s(t) force = 10 - 2*s
input u(t) = 0.5*t
coord y = 0.1
point P = (s, y)
point Q = (u, 0)
body load: mass = m, centre = P, inertia = 1, angle = y
constraint hang: y - 2*u = 0
",
    );
    let names: Vec<&str> = e.c.model.coords.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["y", "s", "u"]);
    let rows: Vec<&str> = e.c.model.constraints.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(rows, ["hang", "u"]);
    let spec = e.c.model.dynamics.as_ref().unwrap();
    assert_eq!(spec.drive_rows, [None, Some(1)]);
    let (q, qd) = ([0.2, 1.5, 0.3], [0.4, -0.7, 0.5]);
    let f = e.q_applied(&q, &qd, 0.0);
    assert_eq!(f, vec![0.0, 10.0 - 2.0 * 1.5, 0.0]);
    let powers = e.eval(&e.c.dynamics.as_ref().unwrap().load_powers, &q, &qd, 0.0);
    assert_eq!(powers, vec![(10.0 - 2.0 * 1.5) * -0.7]);
    mass_is_hessian_of_kinetic_energy(&e);
    velocity_terms_are_lagrangian(&e);
}
