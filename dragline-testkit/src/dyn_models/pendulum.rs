//! A point mass on a rope of fixed length in Cartesian coordinates: the simple pendulum
//! (D = 2, coordinates x, y) and the spherical pendulum (D = 3, x, y, z), the last axis up.
//! One row, the rope `|p| - L = 0`, whose multiplier is minus the tension.

use dragline_core::dynamics::{DynDims, Dynamics, Reaction, ReactionBoundInfo, RopeInfo};
use dragline_core::{Describe, Dims, Mechanism};

/// A pendulum of mass `mass` on a rope of length `len` under gravity `g`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointPendulum<const D: usize> {
    pub mass: f64,
    pub len: f64,
    pub g: f64,
}

impl<const D: usize> PointPendulum<D> {
    fn norm(q: &[f64]) -> f64 {
        q[..D].iter().map(|x| x * x).sum::<f64>().sqrt()
    }
}

impl<const D: usize> Describe for PointPendulum<D> {
    fn name(&self) -> &str {
        if D == 2 {
            "pendulum"
        } else {
            "spherical_pendulum"
        }
    }
    fn coord_name(&self, i: usize) -> &str {
        ["x", "y", "z"][i]
    }
    fn constraint_name(&self, _i: usize) -> &str {
        "rope"
    }
}

impl<const D: usize> Mechanism for PointPendulum<D> {
    fn dims(&self) -> Dims {
        Dims { n: D, m: 1, ..Dims::default() }
    }
    fn residual(&self, q: &[f64], _t: f64, _u: &[[f64; 3]], g: &mut [f64]) {
        g[0] = Self::norm(q) - self.len;
    }
    fn jacobian(&self, q: &[f64], _t: f64, _u: &[[f64; 3]], j: &mut [f64]) {
        let r = Self::norm(q);
        for i in 0..D {
            j[i] = q[i] / r;
        }
    }
    fn g_t(&self, _q: &[f64], _t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        out[0] = 0.0;
    }
    fn g_tt(&self, _q: &[f64], _t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        out[0] = 0.0;
    }
    fn j_t(&self, _q: &[f64], _t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        out[..D].fill(0.0);
    }
    fn gamma(&self, q: &[f64], qd: &[f64], _t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        // d2|p|/dt2 at qdd = 0: (|v|^2 - (p.v / |p|)^2) / |p|
        let r = Self::norm(q);
        let v2: f64 = qd[..D].iter().map(|v| v * v).sum();
        let pv: f64 = q[..D].iter().zip(qd).map(|(p, v)| p * v).sum::<f64>() / r;
        out[0] = -(v2 - pv * pv) / r;
    }
}

impl<const D: usize> Dynamics for PointPendulum<D> {
    fn dynamic_dims(&self) -> DynDims {
        DynDims::new().with_ropes(1).with_reaction_bounds(1)
    }
    fn mass_matrix(&self, _q: &[f64], _t: f64, _u: &[[f64; 3]], m: &mut [f64]) {
        m.fill(0.0);
        for i in 0..D {
            m[i * D + i] = self.mass;
        }
    }
    fn velocity_terms(&self, _q: &[f64], _qd: &[f64], _t: f64, _u: &[[f64; 3]], h: &mut [f64]) {
        h.fill(0.0);
    }
    fn applied_forces(&self, _q: &[f64], _qd: &[f64], _t: f64, _u: &[[f64; 3]], f: &mut [f64]) {
        f.fill(0.0);
        f[D - 1] = -self.mass * self.g;
    }
    fn kinetic_energy(&self, _q: &[f64], qd: &[f64], _t: f64, _u: &[[f64; 3]]) -> f64 {
        0.5 * self.mass * qd[..D].iter().map(|v| v * v).sum::<f64>()
    }
    fn potential_energy(&self, q: &[f64], _t: f64, _u: &[[f64; 3]]) -> f64 {
        self.mass * self.g * q[D - 1]
    }
    fn rope(&self, _k: usize) -> RopeInfo<'_> {
        RopeInfo { name: "rope", row: 0 }
    }
    fn rope_lengths(&self, q: &[f64], _t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        out[0] = Self::norm(q);
    }
    fn rope_gradients(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        self.jacobian(q, t, u, out);
    }
    fn rope_rates(&self, q: &[f64], qd: &[f64], _t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        out[0] = q[..D].iter().zip(qd).map(|(p, v)| p * v).sum::<f64>() / Self::norm(q);
    }
    fn reaction_bound(&self, _k: usize) -> ReactionBoundInfo<'_> {
        ReactionBoundInfo { name: "taut", reaction: Reaction::Tension(0), lower: Some(0.0), upper: None }
    }
}
