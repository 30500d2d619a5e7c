//! A planar model built from chains and bodies ([`super::planar`]): rows, ropes, applied
//! forces and reaction bounds, as a `Mechanism` and a `Dynamics`.

use super::planar::{conv, jac, pos, vel, Body, Term};
use crate::hand::Drive;
use dragline_core::dynamics::{DriveRow, DynDims, Dynamics, ReactionBoundInfo, RopeInfo};
use dragline_core::{Describe, Dims, Mechanism};

/// A constraint row.
#[derive(Clone, Debug)]
pub enum Row {
    /// x of a chain.
    X(Vec<Term>),
    /// y of a chain.
    Y(Vec<Term>),
    /// `normal . chain - offset`.
    Along { normal: [f64; 2], chain: Vec<Term>, offset: f64 },
    /// `sum a_i q_i + offset - u(t)`, with `u` a driven input when `drive` is given.
    Linear { coefs: Vec<(usize, f64)>, offset: f64, drive: Option<Drive> },
}

/// A rope whose total length is linear in q: `sum a_i q_i + offset`, held by row `row`.
#[derive(Clone, Debug)]
pub struct Rope {
    pub name: &'static str,
    pub row: usize,
    pub coefs: Vec<(usize, f64)>,
    pub offset: f64,
}

/// A constant applied force at a chain point, reported with its power.
#[derive(Clone, Debug)]
pub struct Force {
    pub name: &'static str,
    pub at: Vec<Term>,
    pub force: [f64; 2],
}

/// A planar chain model.
#[derive(Clone, Debug)]
pub struct ChainModel {
    pub name: &'static str,
    pub coords: Vec<&'static str>,
    pub rows: Vec<(&'static str, Row)>,
    pub bodies: Vec<Body>,
    pub gravity: [f64; 2],
    pub ropes: Vec<Rope>,
    pub forces: Vec<Force>,
    pub reaction_bounds: Vec<ReactionBoundInfo<'static>>,
    pub guess: Vec<f64>,
    /// The inputs: (name, row), one per driven linear row, in row order.
    pub inputs: Vec<(&'static str, usize)>,
}

impl ChainModel {
    /// A model with these coordinates and rows (no bodies, gravity, ropes or forces yet). Each
    /// driven linear row becomes an input named `input_names[k]`.
    pub fn new(
        name: &'static str,
        coords: Vec<&'static str>,
        rows: Vec<(&'static str, Row)>,
        input_names: &[&'static str],
    ) -> Self {
        let driven: Vec<usize> = rows
            .iter()
            .enumerate()
            .filter(|(_, (_, r))| matches!(r, Row::Linear { drive: Some(_), .. }))
            .map(|(i, _)| i)
            .collect();
        assert_eq!(driven.len(), input_names.len(), "one name per driven row");
        let n = coords.len();
        assert!(n <= super::planar::MAXN);
        ChainModel {
            name,
            coords,
            rows,
            bodies: Vec::new(),
            gravity: [0.0, 0.0],
            ropes: Vec::new(),
            forces: Vec::new(),
            reaction_bounds: Vec::new(),
            guess: vec![0.0; n],
            inputs: input_names.iter().copied().zip(driven).collect(),
        }
    }

    fn drive_at(&self, row: &Row, t: f64) -> [f64; 3] {
        match row {
            Row::Linear { drive: Some(d), .. } => d.poly(t),
            _ => [0.0; 3],
        }
    }
}

impl Describe for ChainModel {
    fn name(&self) -> &str {
        self.name
    }
    fn coord_name(&self, i: usize) -> &str {
        self.coords[i]
    }
    fn constraint_name(&self, i: usize) -> &str {
        self.rows[i].0
    }
    fn input_name(&self, i: usize) -> &str {
        self.inputs[i].0
    }
    fn initial_guess(&self, q: &mut [f64]) {
        q.copy_from_slice(&self.guess);
    }
}

impl Mechanism for ChainModel {
    fn dims(&self) -> Dims {
        Dims { n: self.coords.len(), m: self.rows.len(), inputs: self.inputs.len(), ..Dims::default() }
    }
    fn inputs(&self, t: f64, _u: &[[f64; 3]], out: &mut [[f64; 3]]) {
        for (o, &(_, row)) in out.iter_mut().zip(&self.inputs) {
            *o = self.drive_at(&self.rows[row].1, t);
        }
    }
    fn residual(&self, q: &[f64], t: f64, _u: &[[f64; 3]], g: &mut [f64]) {
        for (g, (_, row)) in g.iter_mut().zip(&self.rows) {
            *g = match row {
                Row::X(c) => pos(c, q)[0],
                Row::Y(c) => pos(c, q)[1],
                Row::Along { normal, chain, offset } => {
                    let p = pos(chain, q);
                    normal[0] * p[0] + normal[1] * p[1] - offset
                }
                Row::Linear { coefs, offset, .. } => {
                    coefs.iter().map(|&(i, a)| a * q[i]).sum::<f64>() + offset - self.drive_at(row, t)[0]
                }
            };
        }
    }
    fn jacobian(&self, q: &[f64], _t: f64, _u: &[[f64; 3]], j: &mut [f64]) {
        let n = self.coords.len();
        j.fill(0.0);
        for (r, (_, row)) in self.rows.iter().enumerate() {
            let out = &mut j[r * n..(r + 1) * n];
            match row {
                Row::X(c) => out.copy_from_slice(&jac(c, q)[0][..n]),
                Row::Y(c) => out.copy_from_slice(&jac(c, q)[1][..n]),
                Row::Along { normal, chain, .. } => {
                    let jc = jac(chain, q);
                    for (i, o) in out.iter_mut().enumerate() {
                        *o = normal[0] * jc[0][i] + normal[1] * jc[1][i];
                    }
                }
                Row::Linear { coefs, .. } => {
                    for &(i, a) in coefs {
                        out[i] += a;
                    }
                }
            }
        }
    }
    fn g_t(&self, _q: &[f64], t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        for (o, (_, row)) in out.iter_mut().zip(&self.rows) {
            *o = -self.drive_at(row, t)[1];
        }
    }
    fn g_tt(&self, _q: &[f64], t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        for (o, (_, row)) in out.iter_mut().zip(&self.rows) {
            *o = -self.drive_at(row, t)[2];
        }
    }
    fn j_t(&self, _q: &[f64], _t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        out.fill(0.0);
    }
    fn gamma(&self, q: &[f64], qd: &[f64], t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        for (o, (_, row)) in out.iter_mut().zip(&self.rows) {
            *o = match row {
                Row::X(c) => -conv(c, q, qd)[0],
                Row::Y(c) => -conv(c, q, qd)[1],
                Row::Along { normal, chain, .. } => {
                    let a = conv(chain, q, qd);
                    -(normal[0] * a[0] + normal[1] * a[1])
                }
                Row::Linear { .. } => self.drive_at(row, t)[2],
            };
        }
    }
}

impl Dynamics for ChainModel {
    fn dynamic_dims(&self) -> DynDims {
        DynDims::new()
            .with_ropes(self.ropes.len())
            .with_forces(self.forces.len())
            .with_reaction_bounds(self.reaction_bounds.len())
    }
    fn mass_matrix(&self, q: &[f64], _t: f64, _u: &[[f64; 3]], m: &mut [f64]) {
        m.fill(0.0);
        for b in &self.bodies {
            b.add_mass(q, self.coords.len(), m);
        }
    }
    fn velocity_terms(&self, q: &[f64], qd: &[f64], _t: f64, _u: &[[f64; 3]], h: &mut [f64]) {
        h.fill(0.0);
        for b in &self.bodies {
            b.add_velocity_terms(q, qd, h);
        }
    }
    fn applied_forces(&self, q: &[f64], _qd: &[f64], _t: f64, _u: &[[f64; 3]], f: &mut [f64]) {
        f.fill(0.0);
        for b in &self.bodies {
            b.add_gravity(q, self.gravity, f);
        }
        for force in &self.forces {
            let j = jac(&force.at, q);
            for (i, f) in f.iter_mut().enumerate() {
                *f += j[0][i] * force.force[0] + j[1][i] * force.force[1];
            }
        }
    }
    fn kinetic_energy(&self, q: &[f64], qd: &[f64], _t: f64, _u: &[[f64; 3]]) -> f64 {
        self.bodies.iter().map(|b| b.kinetic(q, qd)).sum()
    }
    fn potential_energy(&self, q: &[f64], _t: f64, _u: &[[f64; 3]]) -> f64 {
        self.bodies.iter().map(|b| b.potential(q, self.gravity)).sum()
    }
    fn rope(&self, k: usize) -> RopeInfo<'_> {
        RopeInfo { name: self.ropes[k].name, row: self.ropes[k].row }
    }
    fn rope_lengths(&self, q: &[f64], _t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        for (o, r) in out.iter_mut().zip(&self.ropes) {
            *o = r.coefs.iter().map(|&(i, a)| a * q[i]).sum::<f64>() + r.offset;
        }
    }
    fn rope_gradients(&self, _q: &[f64], _t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        let n = self.coords.len();
        out.fill(0.0);
        for (k, r) in self.ropes.iter().enumerate() {
            for &(i, a) in &r.coefs {
                out[k * n + i] += a;
            }
        }
    }
    fn rope_rates(&self, _q: &[f64], qd: &[f64], _t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        for (o, r) in out.iter_mut().zip(&self.ropes) {
            *o = r.coefs.iter().map(|&(i, a)| a * qd[i]).sum::<f64>();
        }
    }
    fn drive_row(&self, i: usize) -> Option<DriveRow> {
        self.inputs.get(i).map(|&(_, row)| DriveRow { row, du: -1.0 })
    }
    fn force_name(&self, k: usize) -> &str {
        self.forces[k].name
    }
    fn force_powers(&self, q: &[f64], qd: &[f64], _t: f64, _u: &[[f64; 3]], out: &mut [f64]) {
        for (o, f) in out.iter_mut().zip(&self.forces) {
            let v = vel(&f.at, q, qd);
            *o = f.force[0] * v[0] + f.force[1] * v[1];
        }
    }
    fn reaction_bound(&self, k: usize) -> ReactionBoundInfo<'_> {
        self.reaction_bounds[k]
    }
}
