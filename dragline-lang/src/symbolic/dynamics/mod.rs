//! Dynamics: the bodies, gravity, forces, torques and ropes of a checked model, and the
//! quantities of its equations of motion as graph roots.
//!
//! A model with a `body` is solved in its *dynamic view* ([`promote_inputs`]): every input
//! becomes a coordinate after the model's own (file order), held by a drive row
//! `q_input - u(t) = 0` named after it, so the generalized coordinates x are all the
//! positions the motion has. On x ([`derive()`]):
//!
//! ```text
//! M  = sum m J_C^T J_C + I J_th^T J_th                  (planar; spatial: J_w^T I_w J_w)
//! h  = sum m J_C^T D2(C) + I J_th^T D2(th)              (spatial: J_w^T (I_w a0 + w x I_w w))
//! Q  = sum m J_C^T g + sum J_P^T F + sum J_th^T tau
//! T  = sum m |v_C|^2 / 2 + I th'^2 / 2                  V = -sum m g . C
//! ```
//!
//! with `D` the total time derivative at constant velocities (the operator the constraints'
//! gamma uses), so `D2(C) = a_C - J_C qdd` is the acceleration's velocity-product part.
//! Ropes ([`rope`]) give their length l(x), gradient dl/dx and rate D(l).

pub mod rope;

use crate::semantics::model::{self, InputKind, Model};
use crate::symbolic::derive::Lowering;
use crate::symbolic::diff::{Differ, Wrt};
use crate::symbolic::graph::{Graph, Id, Node};
use crate::symbolic::subst::substitute;
use crate::syntax::span::Span;
use std::collections::HashMap;

/// How a body's orientation is given.
#[derive(Clone, Debug)]
pub enum Orientation {
    /// Planar: its angle (about the plane's normal) and the moment of inertia about C.
    Planar {
        /// The angle.
        angle: Id,
        /// Moment of inertia about the centre of mass, normal to the plane.
        inertia: Id,
    },
    /// Spatial: its frame's rotation (world from body, row-major) and the inertia tensor about
    /// C in the frame's axes (`Ixx, Iyy, Izz, Ixy, Ixz, Iyz`).
    Spatial {
        /// Rotation matrix, row-major.
        rotation: [[Id; 3]; 3],
        /// The tensor's six entries.
        inertia: [Id; 6],
    },
}

/// A rigid body.
#[derive(Clone, Debug)]
pub struct Body {
    /// Name.
    pub name: String,
    /// Mass.
    pub mass: Id,
    /// Centre of mass, world coordinates.
    pub centre: [Id; 3],
    /// Orientation and inertia.
    pub orientation: Orientation,
    /// The statement.
    pub span: Span,
}

/// A force at a point, or a torque on a body.
#[derive(Clone, Debug)]
pub struct Load {
    /// Name (its power is the column `<name>_power`).
    pub name: String,
    /// What it acts on.
    pub kind: LoadKind,
    /// The statement.
    pub span: Span,
}

/// What a [`Load`] acts on.
#[derive(Clone, Debug)]
pub enum LoadKind {
    /// A force `F` (world components) at a point with world position `at`.
    Force {
        /// The point's world position.
        at: [Id; 3],
        /// The force.
        force: [Id; 3],
    },
    /// A torque on body `body` (planar: about the normal, the third component; spatial: the
    /// world vector).
    Torque {
        /// Body index.
        body: usize,
        /// The torque, world components.
        torque: [Id; 3],
    },
    /// A generalized force on coordinate `coord` (a force-driven input).
    Generalized {
        /// Coordinate index in the dynamic view.
        coord: usize,
        /// The force.
        force: Id,
    },
}

/// How a rope's length is held.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Hold {
    /// By input `i`'s drive row (the input is the rope's length, total or free).
    Input(usize),
    /// Locked: a row `l(x) - l(x0) = 0`, x0 the start guesses at t = 0.
    Locked,
}

/// A rope element.
#[derive(Clone, Debug)]
pub struct Rope {
    /// Name (`<name>_tension`, `<name>_power`).
    pub name: String,
    /// Its geometry.
    pub geometry: rope::Geometry,
    /// How its length is held.
    pub hold: Hold,
    /// The constraint row that holds it (set by [`promote_inputs`]).
    pub row: usize,
    /// The statement.
    pub span: Span,
}

/// What a reaction bound bounds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reaction {
    /// Rope `k`'s tension.
    Tension(usize),
    /// The force of constraint row `i` (its multiplier).
    Row(usize),
    /// The drive force of input `i`.
    Drive(usize),
}

/// `lower <= reaction <= upper`, limits of parameters only.
#[derive(Clone, Debug)]
pub struct ReactionBound {
    /// Name.
    pub name: String,
    /// What it bounds.
    pub reaction: Reaction,
    /// Lower limit.
    pub lower: Option<Id>,
    /// Upper limit.
    pub upper: Option<Id>,
    /// The statement.
    pub span: Span,
}

/// The dynamic statements of a model, checked.
#[derive(Clone, Debug, Default)]
pub struct Spec {
    /// Gravity, world components (zero if not given).
    pub gravity: Option<[Id; 3]>,
    /// Bodies, file order.
    pub bodies: Vec<Body>,
    /// Forces and torques, file order.
    pub loads: Vec<Load>,
    /// Ropes, file order.
    pub ropes: Vec<Rope>,
    /// Reaction bounds, file order.
    pub reaction_bounds: Vec<ReactionBound>,
    /// Inputs driven by a given force (no drive row): input index and the force.
    pub force_driven: Vec<(usize, Id, Span)>,
    /// Each input's drive row in the dynamic view (none if force driven).
    pub drive_rows: Vec<Option<usize>>,
    /// The number of the model's own coordinates (the inputs follow).
    pub own_coords: usize,
}

/// The dynamic quantities, lowered (inputs replaced by their definitions).
#[derive(Clone, Debug)]
pub struct Derived {
    /// M, N x N row-major.
    pub mass_matrix: Vec<Id>,
    /// h, length N.
    pub velocity_terms: Vec<Id>,
    /// Q, length N.
    pub applied_forces: Vec<Id>,
    /// T.
    pub kinetic_energy: Id,
    /// V.
    pub potential_energy: Id,
    /// Rope lengths.
    pub rope_lengths: Vec<Id>,
    /// Rope gradients, ropes x N row-major.
    pub rope_gradients: Vec<Id>,
    /// Rope rates.
    pub rope_rates: Vec<Id>,
    /// Power of each load (F . v_P, tau . w, f qd).
    pub load_powers: Vec<Id>,
}

/// Turns the inputs into coordinates (after the model's own) and adds their drive rows, then
/// the rows of locked ropes. Every expression of `model` and `spec` that used an input's value
/// now uses its coordinate.
pub fn promote_inputs(model: &mut Model, spec: &mut Spec) {
    let n = model.coords.len();
    spec.own_coords = n;
    let g = &mut model.graph;
    let zero_t = g.constant(0.0);
    let mut memo = HashMap::new();
    let to_coord = |g: &mut Graph, id: Id, memo: &mut HashMap<Id, Id>| {
        substitute(
            g,
            id,
            &mut |g: &mut Graph, node: Node| match node {
                Node::Input { index, order: 0 } => Some(g.coord(n + index as usize)),
                _ => None,
            },
            memo,
        )
    };
    for c in &mut model.constraints {
        c.expr = to_coord(g, c.expr, &mut memo);
    }
    for p in &mut model.points {
        for k in 0..3 {
            p.world[k] = to_coord(g, p.world[k], &mut memo);
        }
    }
    for o in &mut model.outputs {
        o.expr = to_coord(g, o.expr, &mut memo);
    }
    for b in &mut model.bounds {
        b.expr = to_coord(g, b.expr, &mut memo);
    }
    if let Some(e) = &mut model.equilibrium {
        e.potential = to_coord(g, e.potential, &mut memo);
    }
    let vec3 = |g: &mut Graph, v: &mut [Id; 3], memo: &mut HashMap<Id, Id>| {
        for x in v.iter_mut() {
            *x = to_coord(g, *x, memo);
        }
    };
    if let Some(gr) = &mut spec.gravity {
        vec3(g, gr, &mut memo);
    }
    for b in &mut spec.bodies {
        b.mass = to_coord(g, b.mass, &mut memo);
        vec3(g, &mut b.centre, &mut memo);
        match &mut b.orientation {
            Orientation::Planar { angle, inertia } => {
                *angle = to_coord(g, *angle, &mut memo);
                *inertia = to_coord(g, *inertia, &mut memo);
            }
            Orientation::Spatial { rotation, .. } => {
                for row in rotation.iter_mut() {
                    vec3(g, row, &mut memo);
                }
            }
        }
    }
    for l in &mut spec.loads {
        match &mut l.kind {
            LoadKind::Force { at, force } => {
                vec3(g, at, &mut memo);
                vec3(g, force, &mut memo);
            }
            LoadKind::Torque { torque, .. } => vec3(g, torque, &mut memo),
            LoadKind::Generalized { force, .. } => *force = to_coord(g, *force, &mut memo),
        }
    }
    for r in &mut spec.ropes {
        let geo = &mut r.geometry;
        geo.length = to_coord(g, geo.length, &mut memo);
        for x in geo.free.iter_mut().chain(geo.reach.iter_mut()) {
            *x = to_coord(g, *x, &mut memo);
        }
        vec3(g, &mut geo.start_pull, &mut memo);
        vec3(g, &mut geo.end_pull, &mut memo);
    }
    for f in &mut spec.force_driven {
        f.1 = to_coord(g, f.1, &mut memo);
    }
    // the inputs' coordinates, guessed at their values at t = 0
    let mut at_zero = HashMap::new();
    spec.drive_rows = vec![None; model.inputs.len()];
    for (i, input) in model.inputs.iter().enumerate() {
        let guess = match input.kind {
            InputKind::Symbolic(d) => substitute(
                g,
                d[0],
                &mut |g: &mut Graph, node: Node| matches!(node, Node::Time).then(|| g.constant(0.0)),
                &mut at_zero,
            ),
            InputKind::Supplied { .. } => zero_t,
        };
        model.coords.push(model::Coord { name: input.name.clone(), guess, range: None, span: input.span });
        if spec.force_driven.iter().any(|f| f.0 == i) {
            continue;
        }
        let x = g.coord(n + i);
        let u = g.input(i, 0);
        let row = g.sub(x, u);
        spec.drive_rows[i] = Some(model.constraints.len());
        model.constraints.push(model::Constraint { name: input.name.clone(), expr: row, span: input.span });
    }
    for (i, f, span) in spec.force_driven.clone() {
        spec.loads.push(Load {
            name: model.inputs[i].name.clone(),
            kind: LoadKind::Generalized { coord: n + i, force: f },
            span,
        });
    }
    // locked ropes: the length at the start guesses, an expression of parameters
    let guesses: Vec<Id> = model.coords.iter().map(|c| c.guess).collect();
    let mut at_start = HashMap::new();
    for r in &mut spec.ropes {
        match r.hold {
            Hold::Input(i) => r.row = spec.drive_rows[i].unwrap_or(0),
            Hold::Locked => {
                let l0 = substitute(
                    g,
                    r.geometry.length,
                    &mut |g: &mut Graph, node: Node| match node {
                        Node::Coord(k) => guesses.get(k as usize).copied(),
                        Node::Time => Some(g.constant(0.0)),
                        _ => None,
                    },
                    &mut at_start,
                );
                let row = g.sub(r.geometry.length, l0);
                r.row = model.constraints.len();
                model.constraints.push(model::Constraint { name: r.name.clone(), expr: row, span: r.span });
            }
        }
    }
}

/// `v -> I v` for a body's inertia (a scalar planar moment, or the tensor turned to the world).
type InertiaTimes = Box<dyn Fn(&mut Graph, [Id; 3]) -> [Id; 3]>;

fn dot(g: &mut Graph, a: &[Id], b: &[Id]) -> Id {
    let terms: Vec<Id> = a.iter().zip(b).map(|(&x, &y)| g.mul(x, y)).collect();
    g.sum(terms)
}

/// Everything one quantity needs about a vector-valued function of x.
struct Kin {
    /// d/dx_j of each component, `jac[j][c]`.
    jac: Vec<[Id; 3]>,
    /// D(v): the velocity.
    d1: [Id; 3],
    /// D2(v): the acceleration's velocity-product part.
    d2: [Id; 3],
}

fn kin(g: &mut Graph, v: [Id; 3], n: usize, by_coord: &mut [Differ], total: &mut Differ) -> Kin {
    let jac = (0..n).map(|j| std::array::from_fn(|c| by_coord[j].diff(g, v[c]))).collect();
    let d1: [Id; 3] = std::array::from_fn(|c| total.diff(g, v[c]));
    let d2 = std::array::from_fn(|c| total.diff(g, d1[c]));
    Kin { jac, d1, d2 }
}

/// The angular velocity's parts of a rotation R(x): `w = vee(R' R^T)`, its Jacobian
/// `vee(dR/dx_j R^T)` and the velocity-product part of its rate `vee(D2(R) R^T)` (R'R'^T is
/// symmetric, so its skew part vanishes).
fn angular(g: &mut Graph, r: &[[Id; 3]; 3], n: usize, by_coord: &mut [Differ], total: &mut Differ) -> Kin {
    let vee = |g: &mut Graph, a: &[[Id; 3]; 3]| -> [Id; 3] {
        // vee of the skew part of a R^T
        let prod: [[Id; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|k| dot(g, &a[i], &r[k])));
        let half = g.constant(0.5);
        let pairs = [(2, 1, 1, 2), (0, 2, 2, 0), (1, 0, 0, 1)];
        pairs.map(|(a1, b1, a2, b2)| {
            let d = g.sub(prod[a1][b1], prod[a2][b2]);
            g.mul(half, d)
        })
    };
    let jac = (0..n)
        .map(|j| {
            let dr: [[Id; 3]; 3] =
                std::array::from_fn(|i| std::array::from_fn(|k| by_coord[j].diff(g, r[i][k])));
            vee(g, &dr)
        })
        .collect();
    let rd: [[Id; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|k| total.diff(g, r[i][k])));
    let rdd: [[Id; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|k| total.diff(g, rd[i][k])));
    let d1 = vee(g, &rd);
    let d2 = vee(g, &rdd);
    Kin { jac, d1, d2 }
}

/// `I_w v` with `I_w = R I_b R^T`.
fn world_inertia_times(g: &mut Graph, r: &[[Id; 3]; 3], i: &[Id; 6], v: [Id; 3]) -> [Id; 3] {
    let [ixx, iyy, izz, ixy, ixz, iyz] = *i;
    let ib = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]];
    // body components R^T v, then I_b, then back with R
    let vb: [Id; 3] = std::array::from_fn(|k| {
        let col = [r[0][k], r[1][k], r[2][k]];
        dot(g, &col, &v)
    });
    let ivb: [Id; 3] = std::array::from_fn(|k| dot(g, &ib[k], &vb));
    std::array::from_fn(|k| dot(g, &r[k], &ivb))
}

fn cross(g: &mut Graph, a: [Id; 3], b: [Id; 3]) -> [Id; 3] {
    let idx = [(1, 2), (2, 0), (0, 1)];
    idx.map(|(i, j)| {
        let p = g.mul(a[i], b[j]);
        let q = g.mul(a[j], b[i]);
        g.sub(p, q)
    })
}

/// The dynamic quantities of `spec` on `model`'s dynamic view, lowered. Call after
/// [`crate::symbolic::derive::derive`] (which fills the inputs' derivatives in).
pub fn derive(model: &mut Model, spec: &Spec) -> Derived {
    let n = model.coords.len();
    let g = &mut model.graph;
    let zero = g.constant(0.0);
    let mut by_coord: Vec<Differ> = (0..n).map(|k| Differ::new(Wrt::Coord(k))).collect();
    let mut total = Differ::new(Wrt::Total);
    let gravity = spec.gravity.unwrap_or([zero; 3]);

    let mut m_terms: Vec<Vec<Id>> = vec![Vec::new(); n * n];
    let mut h_terms: Vec<Vec<Id>> = vec![Vec::new(); n];
    let mut q_terms: Vec<Vec<Id>> = vec![Vec::new(); n];
    let mut t_terms = Vec::new();
    let mut v_terms = Vec::new();
    let mut angles: Vec<Kin> = Vec::new();
    let half = g.constant(0.5);
    for body in &spec.bodies {
        let c = kin(g, body.centre, n, &mut by_coord, &mut total);
        let m = body.mass;
        for j in 0..n {
            for k in j..n {
                let p = dot(g, &c.jac[j], &c.jac[k]);
                if !g.is_const(p, 0.0) {
                    m_terms[j * n + k].push(g.mul(m, p));
                }
            }
            let hp = dot(g, &c.jac[j], &c.d2);
            if !g.is_const(hp, 0.0) {
                h_terms[j].push(g.mul(m, hp));
            }
            let qp = dot(g, &c.jac[j], &gravity);
            if !g.is_const(qp, 0.0) {
                q_terms[j].push(g.mul(m, qp));
            }
        }
        let v2 = dot(g, &c.d1, &c.d1);
        let mv2 = g.mul(m, v2);
        t_terms.push(g.mul(half, mv2));
        let gc = dot(g, &gravity, &body.centre);
        let mgc = g.mul(m, gc);
        v_terms.push(g.neg(mgc));
        // rotation
        let (w, inertia_times): (Kin, InertiaTimes) = match &body.orientation {
            Orientation::Planar { angle, inertia } => {
                let z = kin(g, [zero, zero, *angle], n, &mut by_coord, &mut total);
                let i = *inertia;
                (z, Box::new(move |g: &mut Graph, v: [Id; 3]| v.map(|x| g.mul(i, x))))
            }
            Orientation::Spatial { rotation, inertia } => {
                let w = angular(g, rotation, n, &mut by_coord, &mut total);
                let (r, i) = (*rotation, *inertia);
                (w, Box::new(move |g: &mut Graph, v: [Id; 3]| world_inertia_times(g, &r, &i, v)))
            }
        };
        let iw = inertia_times(g, w.d1);
        let iw_jac: Vec<[Id; 3]> = (0..n).map(|k| inertia_times(g, w.jac[k])).collect();
        let ia0 = inertia_times(g, w.d2);
        let gyro = cross(g, w.d1, iw);
        let rot_h: [Id; 3] = std::array::from_fn(|c| g.add(ia0[c], gyro[c]));
        for j in 0..n {
            for k in j..n {
                let p = dot(g, &w.jac[j], &iw_jac[k]);
                if !g.is_const(p, 0.0) {
                    m_terms[j * n + k].push(p);
                }
            }
            let hp = dot(g, &w.jac[j], &rot_h);
            if !g.is_const(hp, 0.0) {
                h_terms[j].push(hp);
            }
        }
        let wiw = dot(g, &w.d1, &iw);
        t_terms.push(g.mul(half, wiw));
        angles.push(w);
    }
    let mut powers = Vec::new();
    for load in &spec.loads {
        match &load.kind {
            LoadKind::Force { at, force } => {
                let p = kin(g, *at, n, &mut by_coord, &mut total);
                for (terms, jac) in q_terms.iter_mut().zip(&p.jac) {
                    let qp = dot(g, jac, force);
                    if !g.is_const(qp, 0.0) {
                        terms.push(qp);
                    }
                }
                powers.push(dot(g, force, &p.d1));
            }
            LoadKind::Torque { body, torque } => {
                // the checker resolved `body` to one of the bodies
                let w = &angles[*body];
                for (terms, jac) in q_terms.iter_mut().zip(&w.jac) {
                    let qp = dot(g, jac, torque);
                    if !g.is_const(qp, 0.0) {
                        terms.push(qp);
                    }
                }
                powers.push(dot(g, torque, &w.d1));
            }
            LoadKind::Generalized { coord, force } => {
                q_terms[*coord].push(*force);
                let v = g.vel(*coord);
                powers.push(g.mul(*force, v));
            }
        }
    }
    let mut mass_matrix = vec![zero; n * n];
    for j in 0..n {
        for k in j..n {
            let s = g.sum(m_terms[j * n + k].clone());
            mass_matrix[j * n + k] = s;
            mass_matrix[k * n + j] = s;
        }
    }
    let velocity_terms: Vec<Id> = h_terms.into_iter().map(|t| g.sum(t)).collect();
    let applied_forces: Vec<Id> = q_terms.into_iter().map(|t| g.sum(t)).collect();
    let kinetic_energy = g.sum(t_terms);
    let potential_energy = g.sum(v_terms);
    let rope_lengths: Vec<Id> = spec.ropes.iter().map(|r| r.geometry.length).collect();
    let mut rope_gradients = Vec::with_capacity(rope_lengths.len() * n);
    for &l in &rope_lengths {
        for d in by_coord.iter_mut() {
            rope_gradients.push(d.diff(g, l));
        }
    }
    let rope_rates: Vec<Id> = rope_lengths.iter().map(|&l| total.diff(g, l)).collect();

    let mut lower = Lowering::new(model);
    let g = &mut model.graph;
    Derived {
        mass_matrix: lower.all(g, &mass_matrix),
        velocity_terms: lower.all(g, &velocity_terms),
        applied_forces: lower.all(g, &applied_forces),
        kinetic_energy: lower.all(g, &[kinetic_energy])[0],
        potential_energy: lower.all(g, &[potential_energy])[0],
        rope_lengths: lower.all(g, &rope_lengths),
        rope_gradients: lower.all(g, &rope_gradients),
        rope_rates: lower.all(g, &rope_rates),
        load_powers: lower.all(g, &powers),
    }
}

#[cfg(test)]
pub(crate) mod tests;
