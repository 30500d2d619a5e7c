//! Hand-written mechanisms with hand-derived G, J, G_t, G_tt, J_t and gamma, and the
//! closed-form solutions the solvers are tested against. `solve_models.rs` proves the hand
//! derivatives against central finite differences and the closed forms against their own
//! finite differences, so every other test compares with an independently checked truth.

use dragline_core::{BoundInfo, Describe, Dims, Mechanism};

/// One driving input `p(t) = p0 + v t + a t^2 / 2`, either computed by the mechanism or
/// supplied at run time (then read from `u[0]`).
#[derive(Clone, Copy, Debug)]
pub struct Drive {
    pub p0: f64,
    pub v: f64,
    pub a: f64,
    pub supplied: bool,
}

impl Drive {
    pub fn linear(p0: f64, v: f64) -> Self {
        Drive { p0, v, a: 0.0, supplied: false }
    }

    pub fn quadratic(p0: f64, v: f64, a: f64) -> Self {
        Drive { p0, v, a, supplied: false }
    }

    pub fn supplied(self) -> Self {
        Drive { supplied: true, ..self }
    }

    /// `[p, p', p'']` of the polynomial (what an input source supplies).
    pub fn poly(&self, t: f64) -> [f64; 3] {
        [self.p0 + self.v * t + 0.5 * self.a * t * t, self.v + self.a * t, self.a]
    }

    /// The value the mechanism uses.
    pub fn at(&self, t: f64, u: &[[f64; 3]]) -> [f64; 3] {
        if self.supplied {
            u[0]
        } else {
            self.poly(t)
        }
    }
}

/// The math of a one-input planar model; `Hand` turns it into a `Mechanism`.
/// `p` is the drive's `[value, first, second derivative]`.
pub trait Model {
    fn name(&self) -> &'static str;
    fn coords(&self) -> &'static [&'static str];
    fn rows(&self) -> &'static [&'static str];
    fn input(&self) -> &'static str;
    fn drive(&self) -> Drive;
    fn g(&self, q: &[f64], p: [f64; 3], g: &mut [f64]);
    fn jac(&self, q: &[f64], p: [f64; 3], j: &mut [f64]);
    fn g_t(&self, q: &[f64], p: [f64; 3], out: &mut [f64]);
    fn g_tt(&self, q: &[f64], p: [f64; 3], out: &mut [f64]);
    /// J_t: zero unless time multiplies q somewhere in G (only `FourBar3` here).
    fn j_t(&self, _q: &[f64], _p: [f64; 3], out: &mut [f64]) {
        out.fill(0.0);
    }
    fn gamma(&self, q: &[f64], qd: &[f64], p: [f64; 3], out: &mut [f64]);
}

/// What a test bound constrains.
#[derive(Clone, Copy, Debug)]
pub enum Quantity {
    Coord(usize),
    Input,
}

#[derive(Clone, Copy, Debug)]
pub struct HandBound {
    pub name: &'static str,
    pub expr: &'static str,
    pub of: Quantity,
    pub lower: Option<f64>,
    pub upper: Option<f64>,
}

/// A `Model` as a `Mechanism`, with optional bounds and a guess.
#[derive(Clone, Debug)]
pub struct Hand<M> {
    pub model: M,
    pub bounds: Vec<HandBound>,
    pub guess: Vec<f64>,
}

impl<M: Model> Hand<M> {
    pub fn new(model: M) -> Self {
        let n = model.coords().len();
        Hand { model, bounds: Vec::new(), guess: vec![0.0; n] }
    }

    pub fn with_bound(mut self, b: HandBound) -> Self {
        self.bounds.push(b);
        self
    }
}

impl<M: Model> Describe for Hand<M> {
    fn name(&self) -> &str {
        self.model.name()
    }
    fn coord_name(&self, i: usize) -> &str {
        self.model.coords()[i]
    }
    fn constraint_name(&self, i: usize) -> &str {
        self.model.rows()[i]
    }
    fn input_name(&self, _i: usize) -> &str {
        self.model.input()
    }
    fn point_name(&self, _i: usize) -> &str {
        unreachable!("no points")
    }
    fn output_name(&self, _i: usize) -> &str {
        unreachable!("no outputs")
    }
    fn bound_info(&self, i: usize) -> BoundInfo<'_> {
        let b = &self.bounds[i];
        BoundInfo { name: b.name, expr: b.expr, lower: b.lower, upper: b.upper }
    }
    fn initial_guess(&self, q: &mut [f64]) {
        q.copy_from_slice(&self.guess);
    }
    fn coord_range(&self, _i: usize) -> Option<(f64, f64)> {
        None
    }
}

impl<M: Model> Mechanism for Hand<M> {
    fn dims(&self) -> Dims {
        Dims {
            n: self.model.coords().len(),
            m: self.model.rows().len(),
            inputs: 1,
            supplied: usize::from(self.model.drive().supplied),
            points: 0,
            outputs: 0,
            bounds: self.bounds.len(),
        }
    }
    fn supplied_input(&self, _k: usize) -> usize {
        0
    }
    fn inputs(&self, t: f64, u: &[[f64; 3]], out: &mut [[f64; 3]]) {
        out[0] = self.model.drive().at(t, u);
    }
    fn residual(&self, q: &[f64], t: f64, u: &[[f64; 3]], g: &mut [f64]) {
        self.model.g(q, self.model.drive().at(t, u), g)
    }
    fn jacobian(&self, q: &[f64], t: f64, u: &[[f64; 3]], j: &mut [f64]) {
        self.model.jac(q, self.model.drive().at(t, u), j)
    }
    fn g_t(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        self.model.g_t(q, self.model.drive().at(t, u), out)
    }
    fn g_tt(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        self.model.g_tt(q, self.model.drive().at(t, u), out)
    }
    fn j_t(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        self.model.j_t(q, self.model.drive().at(t, u), out)
    }
    fn gamma(&self, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        self.model.gamma(q, qd, self.model.drive().at(t, u), out)
    }
    fn points(&self, _q: &[f64], _t: f64, _u: &[[f64; 3]], _out: &mut [[f64; 3]]) {}
    fn point_velocities(&self, _q: &[f64], _qd: &[f64], _t: f64, _u: &[[f64; 3]], _out: &mut [[f64; 3]]) {}
    fn outputs(&self, _q: &[f64], _t: f64, _u: &[[f64; 3]], _out: &mut [f64]) {}
    fn bound_values(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        for (o, b) in out.iter_mut().zip(&self.bounds) {
            *o = match b.of {
                Quantity::Coord(i) => q[i],
                Quantity::Input => self.model.drive().at(t, u)[0],
            };
        }
    }
}

// ---------------------------------------------------------------------------------------
// Four-bar, crank driven: a e^{i th2} + b e^{i th3} = d + c e^{i th4}, q = (th3, th4).
// ---------------------------------------------------------------------------------------

#[derive(Clone, Copy, Debug)]
pub struct FourBar {
    pub a: f64,
    pub b: f64,
    pub c: f64,
    pub d: f64,
    pub drive: Drive,
}

/// The Grashof crank-rocker of the task: a = 0.05, b = 0.20, c = 0.15, d = 0.18.
pub fn crank_rocker(drive: Drive) -> FourBar {
    FourBar { a: 0.05, b: 0.20, c: 0.15, d: 0.18, drive }
}

impl Model for FourBar {
    fn name(&self) -> &'static str {
        "fourbar"
    }
    fn coords(&self) -> &'static [&'static str] {
        &["theta3", "theta4"]
    }
    fn rows(&self) -> &'static [&'static str] {
        &["closure.x", "closure.y"]
    }
    fn input(&self) -> &'static str {
        "theta2"
    }
    fn drive(&self) -> Drive {
        self.drive
    }
    fn g(&self, q: &[f64], p: [f64; 3], g: &mut [f64]) {
        let (a, b, c, d) = (self.a, self.b, self.c, self.d);
        g[0] = a * p[0].cos() + b * q[0].cos() - d - c * q[1].cos();
        g[1] = a * p[0].sin() + b * q[0].sin() - c * q[1].sin();
    }
    fn jac(&self, q: &[f64], _p: [f64; 3], j: &mut [f64]) {
        let (b, c) = (self.b, self.c);
        j.copy_from_slice(&[-b * q[0].sin(), c * q[1].sin(), b * q[0].cos(), -c * q[1].cos()]);
    }
    fn g_t(&self, _q: &[f64], p: [f64; 3], out: &mut [f64]) {
        let a = self.a;
        out[0] = -a * p[0].sin() * p[1];
        out[1] = a * p[0].cos() * p[1];
    }
    fn g_tt(&self, _q: &[f64], p: [f64; 3], out: &mut [f64]) {
        let a = self.a;
        let (s, c) = p[0].sin_cos();
        out[0] = -a * c * p[1] * p[1] - a * s * p[2];
        out[1] = -a * s * p[1] * p[1] + a * c * p[2];
    }
    fn gamma(&self, q: &[f64], qd: &[f64], p: [f64; 3], out: &mut [f64]) {
        let (b, c) = (self.b, self.c);
        let mut gtt = [0.0; 2];
        self.g_tt(q, p, &mut gtt);
        out[0] = b * q[0].cos() * qd[0] * qd[0] - c * q[1].cos() * qd[1] * qd[1] - gtt[0];
        out[1] = b * q[0].sin() * qd[0] * qd[0] - c * q[1].sin() * qd[1] * qd[1] - gtt[1];
    }
}

/// Closed-form four-bar state for a crank angle: `[th3, th4]`, `[w3, w4]`, `[al3, al4]`.
pub struct FourBarState {
    pub q: [f64; 2],
    pub qd: [f64; 2],
    pub qdd: [f64; 2],
}

impl FourBar {
    /// Position by the law of cosines in triangle O4-A-B (the Freudenstein solution):
    /// with P = A - O4 = (a cos th2 - d, a sin th2), |c e^{i th4} - P| = b gives
    /// |P| cos(th4 - psi) = (c^2 + |P|^2 - b^2) / (2c), psi = arg P, so
    /// th4 = psi - acos(...) on the branch used here; th3 = arg(B - A).
    /// Velocities and accelerations solve the differentiated loop equations analytically
    /// (project the complex loop on e^{-i th4} and e^{-i th3}).
    pub fn closed_form(&self, th2: [f64; 3]) -> FourBarState {
        let (a, b, c, d) = (self.a, self.b, self.c, self.d);
        let [t2, w2, al2] = th2;
        let (px, py) = (a * t2.cos() - d, a * t2.sin());
        let rho = px.hypot(py);
        let psi = py.atan2(px);
        let r = (c * c + rho * rho - b * b) / (2.0 * c);
        let t4 = psi - (r / rho).acos();
        let t3 = (c * t4.sin() - a * t2.sin()).atan2(d + c * t4.cos() - a * t2.cos());
        let w3 = a * w2 * (t4 - t2).sin() / (b * (t3 - t4).sin());
        let w4 = a * w2 * (t2 - t3).sin() / (c * (t4 - t3).sin());
        let al3 =
            (-a * al2 * (t2 - t4).sin() - a * w2 * w2 * (t2 - t4).cos() - b * w3 * w3 * (t3 - t4).cos()
                + c * w4 * w4)
                / (b * (t3 - t4).sin());
        let al4 = (a * al2 * (t2 - t3).sin() + a * w2 * w2 * (t2 - t3).cos() + b * w3 * w3
            - c * w4 * w4 * (t4 - t3).cos())
            / (c * (t4 - t3).sin());
        FourBarState { q: [t3, t4], qd: [w3, w4], qdd: [al3, al4] }
    }

    /// Freudenstein's equation K1 cos th4 - K2 cos th2 + K3 - cos(th2 - th4) (zero on
    /// every assembly): K1 = d/a, K2 = d/c, K3 = (a^2 - b^2 + c^2 + d^2) / (2ac).
    pub fn freudenstein(&self, th2: f64, th4: f64) -> f64 {
        let (a, b, c, d) = (self.a, self.b, self.c, self.d);
        let k3 = (a * a - b * b + c * c + d * d) / (2.0 * a * c);
        d / a * th4.cos() - d / c * th2.cos() + k3 - (th2 - th4).cos()
    }
}

// ---------------------------------------------------------------------------------------
// Slider-crank, crank driven: r e^{i th} + l e^{i phi} = x, q = (phi, x).
// ---------------------------------------------------------------------------------------

#[derive(Clone, Copy, Debug)]
pub struct SliderCrank {
    pub r: f64,
    pub l: f64,
    pub drive: Drive,
}

impl Model for SliderCrank {
    fn name(&self) -> &'static str {
        "slider_crank"
    }
    fn coords(&self) -> &'static [&'static str] {
        &["phi", "x"]
    }
    fn rows(&self) -> &'static [&'static str] {
        &["closure.x", "closure.y"]
    }
    fn input(&self) -> &'static str {
        "theta"
    }
    fn drive(&self) -> Drive {
        self.drive
    }
    fn g(&self, q: &[f64], p: [f64; 3], g: &mut [f64]) {
        let (r, l) = (self.r, self.l);
        g[0] = r * p[0].cos() + l * q[0].cos() - q[1];
        g[1] = r * p[0].sin() + l * q[0].sin();
    }
    fn jac(&self, q: &[f64], _p: [f64; 3], j: &mut [f64]) {
        let l = self.l;
        j.copy_from_slice(&[-l * q[0].sin(), -1.0, l * q[0].cos(), 0.0]);
    }
    fn g_t(&self, _q: &[f64], p: [f64; 3], out: &mut [f64]) {
        let r = self.r;
        out[0] = -r * p[0].sin() * p[1];
        out[1] = r * p[0].cos() * p[1];
    }
    fn g_tt(&self, _q: &[f64], p: [f64; 3], out: &mut [f64]) {
        let r = self.r;
        let (s, c) = p[0].sin_cos();
        out[0] = -r * c * p[1] * p[1] - r * s * p[2];
        out[1] = -r * s * p[1] * p[1] + r * c * p[2];
    }
    fn gamma(&self, q: &[f64], qd: &[f64], p: [f64; 3], out: &mut [f64]) {
        let l = self.l;
        let mut gtt = [0.0; 2];
        self.g_tt(q, p, &mut gtt);
        out[0] = l * q[0].cos() * qd[0] * qd[0] - gtt[0];
        out[1] = l * q[0].sin() * qd[0] * qd[0] - gtt[1];
    }
}

impl SliderCrank {
    /// x = r cos th + sqrt(l^2 - r^2 sin^2 th), phi = -asin(r sin th / l), and their time
    /// derivatives by the chain rule.
    pub fn closed_form(&self, th: [f64; 3]) -> ([f64; 2], [f64; 2], [f64; 2]) {
        let (r, l) = (self.r, self.l);
        let [t, w, al] = th;
        let (s, c) = t.sin_cos();
        let x = r * c + (l * l - r * r * s * s).sqrt();
        let phi = -(r * s / l).asin();
        let (sp, cp) = phi.sin_cos();
        // r sin th + l sin phi = 0, differentiated once and twice
        let phid = -r * c * w / (l * cp);
        let phidd = (r * s * w * w + l * sp * phid * phid - r * c * al) / (l * cp);
        // x = r cos th + l cos phi
        let xd = -r * s * w - l * sp * phid;
        let xdd = -r * c * w * w - r * s * al - l * cp * phid * phid - l * sp * phidd;
        ([phi, x], [phid, xd], [phidd, xdd])
    }
}

// ---------------------------------------------------------------------------------------
// Slider-crank driven by the slider: r e^{i th} + l e^{i phi} = x(t), q = (th, phi).
// ---------------------------------------------------------------------------------------

#[derive(Clone, Copy, Debug)]
pub struct SliderDriven {
    pub r: f64,
    pub l: f64,
    pub drive: Drive,
}

impl Model for SliderDriven {
    fn name(&self) -> &'static str {
        "slider_driven"
    }
    fn coords(&self) -> &'static [&'static str] {
        &["theta", "phi"]
    }
    fn rows(&self) -> &'static [&'static str] {
        &["closure.x", "closure.y"]
    }
    fn input(&self) -> &'static str {
        "x"
    }
    fn drive(&self) -> Drive {
        self.drive
    }
    fn g(&self, q: &[f64], p: [f64; 3], g: &mut [f64]) {
        let (r, l) = (self.r, self.l);
        g[0] = r * q[0].cos() + l * q[1].cos() - p[0];
        g[1] = r * q[0].sin() + l * q[1].sin();
    }
    fn jac(&self, q: &[f64], _p: [f64; 3], j: &mut [f64]) {
        let (r, l) = (self.r, self.l);
        j.copy_from_slice(&[-r * q[0].sin(), -l * q[1].sin(), r * q[0].cos(), l * q[1].cos()]);
    }
    fn g_t(&self, _q: &[f64], p: [f64; 3], out: &mut [f64]) {
        out[0] = -p[1];
        out[1] = 0.0;
    }
    fn g_tt(&self, _q: &[f64], p: [f64; 3], out: &mut [f64]) {
        out[0] = -p[2];
        out[1] = 0.0;
    }
    fn gamma(&self, q: &[f64], qd: &[f64], p: [f64; 3], out: &mut [f64]) {
        let (r, l) = (self.r, self.l);
        let (w0, w1) = (qd[0] * qd[0], qd[1] * qd[1]);
        out[0] = r * q[0].cos() * w0 + l * q[1].cos() * w1 + p[2];
        out[1] = r * q[0].sin() * w0 + l * q[1].sin() * w1;
    }
}

impl SliderDriven {
    /// Crank above the line: cos th = (r^2 + x^2 - l^2) / (2 r x), phi = arg(x - A).
    pub fn closed_form(&self, x: f64) -> [f64; 2] {
        let (r, l) = (self.r, self.l);
        let th = ((r * r + x * x - l * l) / (2.0 * r * x)).acos();
        let phi = (-r * th.sin()).atan2(x - r * th.cos());
        [th, phi]
    }
}

// ---------------------------------------------------------------------------------------
// Four-bar driven by the rocker: q = (th2, th3), input th4.
// ---------------------------------------------------------------------------------------

#[derive(Clone, Copy, Debug)]
pub struct RockerDriven {
    pub a: f64,
    pub b: f64,
    pub c: f64,
    pub d: f64,
    pub drive: Drive,
}

impl Model for RockerDriven {
    fn name(&self) -> &'static str {
        "fourbar_rocker_driven"
    }
    fn coords(&self) -> &'static [&'static str] {
        &["theta2", "theta3"]
    }
    fn rows(&self) -> &'static [&'static str] {
        &["closure.x", "closure.y"]
    }
    fn input(&self) -> &'static str {
        "theta4"
    }
    fn drive(&self) -> Drive {
        self.drive
    }
    fn g(&self, q: &[f64], p: [f64; 3], g: &mut [f64]) {
        let (a, b, c, d) = (self.a, self.b, self.c, self.d);
        g[0] = a * q[0].cos() + b * q[1].cos() - d - c * p[0].cos();
        g[1] = a * q[0].sin() + b * q[1].sin() - c * p[0].sin();
    }
    fn jac(&self, q: &[f64], _p: [f64; 3], j: &mut [f64]) {
        let (a, b) = (self.a, self.b);
        j.copy_from_slice(&[-a * q[0].sin(), -b * q[1].sin(), a * q[0].cos(), b * q[1].cos()]);
    }
    fn g_t(&self, _q: &[f64], p: [f64; 3], out: &mut [f64]) {
        let c = self.c;
        out[0] = c * p[0].sin() * p[1];
        out[1] = -c * p[0].cos() * p[1];
    }
    fn g_tt(&self, _q: &[f64], p: [f64; 3], out: &mut [f64]) {
        let c = self.c;
        let (s, co) = p[0].sin_cos();
        out[0] = c * co * p[1] * p[1] + c * s * p[2];
        out[1] = c * s * p[1] * p[1] - c * co * p[2];
    }
    fn gamma(&self, q: &[f64], qd: &[f64], p: [f64; 3], out: &mut [f64]) {
        let (a, b) = (self.a, self.b);
        let mut gtt = [0.0; 2];
        self.g_tt(q, p, &mut gtt);
        let (w0, w1) = (qd[0] * qd[0], qd[1] * qd[1]);
        out[0] = a * q[0].cos() * w0 + b * q[1].cos() * w1 - gtt[0];
        out[1] = a * q[0].sin() * w0 + b * q[1].sin() * w1 - gtt[1];
    }
}

impl RockerDriven {
    /// Triangle O2-A-B with |O2 B| = rho: th2 = arg B - acos((a^2 + rho^2 - b^2)/(2 a rho)).
    pub fn closed_form(&self, th4: f64) -> [f64; 2] {
        let (a, b, c, d) = (self.a, self.b, self.c, self.d);
        let (bx, by) = (d + c * th4.cos(), c * th4.sin());
        let rho = bx.hypot(by);
        let t2 = by.atan2(bx) - ((a * a + rho * rho - b * b) / (2.0 * a * rho)).acos();
        let t3 = (by - a * t2.sin()).atan2(bx - a * t2.cos());
        [t2, t3]
    }

    /// The rocker angle where crank and coupler align (|O2 B| = a + b), by the law of
    /// cosines: (a + b)^2 = d^2 + c^2 + 2 d c cos th4.
    pub fn aligned_rocker_angle(&self) -> f64 {
        let (a, b, c, d) = (self.a, self.b, self.c, self.d);
        (((a + b) * (a + b) - d * d - c * c) / (2.0 * d * c)).acos()
    }
}

// ---------------------------------------------------------------------------------------
// Four-bar with the crank as a coordinate driven by a constraint: q = (th2, th3, th4),
// rows closure.x, closure.y, drive: sin(th2 - p(t)) = 0 (periodic in th2, so th2 may be
// wrapped; it has a nonzero J_t). The crank turns, so th2 wraps.
// ---------------------------------------------------------------------------------------

#[derive(Clone, Copy, Debug)]
pub struct FourBar3 {
    pub bar: FourBar,
}

impl Model for FourBar3 {
    fn name(&self) -> &'static str {
        "fourbar3"
    }
    fn coords(&self) -> &'static [&'static str] {
        &["theta2", "theta3", "theta4"]
    }
    fn rows(&self) -> &'static [&'static str] {
        &["closure.x", "closure.y", "drive"]
    }
    fn input(&self) -> &'static str {
        "crank"
    }
    fn drive(&self) -> Drive {
        self.bar.drive
    }
    fn g(&self, q: &[f64], p: [f64; 3], g: &mut [f64]) {
        self.bar.g(&q[1..], [q[0], 0.0, 0.0], &mut g[..2]);
        g[2] = (q[0] - p[0]).sin();
    }
    fn jac(&self, q: &[f64], p: [f64; 3], j: &mut [f64]) {
        let (a, b, c) = (self.bar.a, self.bar.b, self.bar.c);
        j.copy_from_slice(&[
            -a * q[0].sin(),
            -b * q[1].sin(),
            c * q[2].sin(),
            a * q[0].cos(),
            b * q[1].cos(),
            -c * q[2].cos(),
            (q[0] - p[0]).cos(),
            0.0,
            0.0,
        ]);
    }
    fn g_t(&self, q: &[f64], p: [f64; 3], out: &mut [f64]) {
        out[0] = 0.0;
        out[1] = 0.0;
        out[2] = -(q[0] - p[0]).cos() * p[1];
    }
    fn g_tt(&self, q: &[f64], p: [f64; 3], out: &mut [f64]) {
        let (s, c) = (q[0] - p[0]).sin_cos();
        out[0] = 0.0;
        out[1] = 0.0;
        out[2] = -s * p[1] * p[1] - c * p[2];
    }
    fn j_t(&self, q: &[f64], p: [f64; 3], out: &mut [f64]) {
        out.fill(0.0);
        out[6] = (q[0] - p[0]).sin() * p[1];
    }
    fn gamma(&self, q: &[f64], qd: &[f64], p: [f64; 3], out: &mut [f64]) {
        let (a, b, c) = (self.bar.a, self.bar.b, self.bar.c);
        let w = [qd[0] * qd[0], qd[1] * qd[1], qd[2] * qd[2]];
        out[0] = a * q[0].cos() * w[0] + b * q[1].cos() * w[1] - c * q[2].cos() * w[2];
        out[1] = a * q[0].sin() * w[0] + b * q[1].sin() * w[1] - c * q[2].sin() * w[2];
        // -(d(J qd)/dq) qd - 2 J_t qd - G_tt for sin(th2 - p)
        let (s, co) = (q[0] - p[0]).sin_cos();
        let rel = qd[0] - p[1];
        out[2] = s * rel * rel + co * p[2];
    }
}

// ---------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------

/// The difference of two angles, in (-pi, pi].
pub fn angle_diff(x: f64, y: f64) -> f64 {
    (x - y).sin().atan2((x - y).cos())
}

/// u(t) for a supplied drive, as an `InputSource` closure would write it.
pub fn drive_source(drive: Drive) -> impl FnMut(f64, &mut [[f64; 3]]) {
    move |t, u| u[0] = drive.poly(t)
}

/// The supplied-input slice for `mech` at t (empty unless its drive is supplied).
pub fn u_at(drive: Drive, t: f64) -> Vec<[f64; 3]> {
    if drive.supplied {
        vec![drive.poly(t)]
    } else {
        Vec::new()
    }
}
