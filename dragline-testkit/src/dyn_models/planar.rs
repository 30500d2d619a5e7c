//! The planar-body helper: points as chains of `polar(len, angle)` terms whose length and
//! angle are each a constant plus at most one coordinate, with their positions, Jacobians,
//! velocities and convective accelerations in closed form; rigid bodies on such chains.

/// The largest number of coordinates of a chain model (stack buffers).
pub const MAXN: usize = 8;

/// One term `polar(len + q[len_coord], ang + q[ang_coord])` (an absent coordinate adds 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Term {
    pub len: f64,
    pub len_coord: Option<usize>,
    pub ang: f64,
    pub ang_coord: Option<usize>,
}

impl Term {
    /// `polar(len, ang)`, constant.
    pub fn fixed(len: f64, ang: f64) -> Self {
        Term { len, len_coord: None, ang, ang_coord: None }
    }
    /// `polar(len, q[k] + offset)`.
    pub fn rot(len: f64, k: usize, offset: f64) -> Self {
        Term { len, len_coord: None, ang: offset, ang_coord: Some(k) }
    }
    /// `polar(q[l], q[k] + offset)`.
    pub fn ext(l: usize, k: usize, offset: f64) -> Self {
        Term { len: 0.0, len_coord: Some(l), ang: offset, ang_coord: Some(k) }
    }
    /// `polar(q[l], ang)`: a slider along a fixed direction.
    pub fn slide(l: usize, ang: f64) -> Self {
        Term { len: 0.0, len_coord: Some(l), ang, ang_coord: None }
    }
    fn r(&self, q: &[f64]) -> (f64, f64, f64) {
        let r = self.len + self.len_coord.map_or(0.0, |l| q[l]);
        let th = self.ang + self.ang_coord.map_or(0.0, |k| q[k]);
        (r, th.cos(), th.sin())
    }
    fn rates(&self, qd: &[f64]) -> (f64, f64) {
        (self.len_coord.map_or(0.0, |l| qd[l]), self.ang_coord.map_or(0.0, |k| qd[k]))
    }
}

/// Position of a chain.
pub fn pos(chain: &[Term], q: &[f64]) -> [f64; 2] {
    chain.iter().fold([0.0, 0.0], |p, t| {
        let (r, c, s) = t.r(q);
        [p[0] + r * c, p[1] + r * s]
    })
}

/// Jacobian of a chain: `out[axis][coordinate]` (entries beyond n stay zero).
pub fn jac(chain: &[Term], q: &[f64]) -> [[f64; MAXN]; 2] {
    let mut out = [[0.0; MAXN]; 2];
    for t in chain {
        let (r, c, s) = t.r(q);
        if let Some(l) = t.len_coord {
            out[0][l] += c;
            out[1][l] += s;
        }
        if let Some(k) = t.ang_coord {
            out[0][k] -= r * s;
            out[1][k] += r * c;
        }
    }
    out
}

/// Velocity of a chain.
pub fn vel(chain: &[Term], q: &[f64], qd: &[f64]) -> [f64; 2] {
    chain.iter().fold([0.0, 0.0], |p, t| {
        let (r, c, s) = t.r(q);
        let (rd, thd) = t.rates(qd);
        [p[0] + rd * c - r * thd * s, p[1] + rd * s + r * thd * c]
    })
}

/// Convective acceleration of a chain: its second time derivative at qdd = 0,
/// `2 r' th' e_perp - r th'^2 e` per term.
pub fn conv(chain: &[Term], q: &[f64], qd: &[f64]) -> [f64; 2] {
    chain.iter().fold([0.0, 0.0], |p, t| {
        let (r, c, s) = t.r(q);
        let (rd, thd) = t.rates(qd);
        [p[0] - 2.0 * rd * thd * s - r * thd * thd * c, p[1] + 2.0 * rd * thd * c - r * thd * thd * s]
    })
}

/// A rigid planar body: mass, inertia about its centre of mass, the centre of mass as a chain
/// and its orientation `q[k] + offset` (none for a body that does not rotate, or a point mass).
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    pub mass: f64,
    pub inertia: f64,
    pub com: Vec<Term>,
    pub angle: Option<usize>,
}

impl Body {
    /// Adds the body's `m Jc^T Jc + I e_k e_k^T` to the n x n row-major `mm`.
    pub fn add_mass(&self, q: &[f64], n: usize, mm: &mut [f64]) {
        let j = jac(&self.com, q);
        for a in 0..n {
            for b in 0..n {
                mm[a * n + b] += self.mass * (j[0][a] * j[0][b] + j[1][a] * j[1][b]);
            }
        }
        if let Some(k) = self.angle {
            mm[k * n + k] += self.inertia;
        }
    }

    /// Adds `m Jc^T a_conv` (the orientation is affine in q: no rotational term).
    pub fn add_velocity_terms(&self, q: &[f64], qd: &[f64], h: &mut [f64]) {
        let j = jac(&self.com, q);
        let a = conv(&self.com, q, qd);
        for (i, h) in h.iter_mut().enumerate() {
            *h += self.mass * (j[0][i] * a[0] + j[1][i] * a[1]);
        }
    }

    /// Adds gravity's `m Jc^T g`.
    pub fn add_gravity(&self, q: &[f64], g: [f64; 2], f: &mut [f64]) {
        let j = jac(&self.com, q);
        for (i, f) in f.iter_mut().enumerate() {
            *f += self.mass * (j[0][i] * g[0] + j[1][i] * g[1]);
        }
    }

    /// Kinetic energy.
    pub fn kinetic(&self, q: &[f64], qd: &[f64]) -> f64 {
        let v = vel(&self.com, q, qd);
        let w = self.angle.map_or(0.0, |k| qd[k]);
        0.5 * self.mass * (v[0] * v[0] + v[1] * v[1]) + 0.5 * self.inertia * w * w
    }

    /// Potential energy of gravity `g` (datum at the origin).
    pub fn potential(&self, q: &[f64], g: [f64; 2]) -> f64 {
        let c = pos(&self.com, q);
        -self.mass * (g[0] * c[0] + g[1] * c[1])
    }
}
