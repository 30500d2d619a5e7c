//! The derivative stage: from a checked [`Model`], every quantity the solvers need, as graph
//! roots ready for a back end.
//!
//! - `J = dG/dq`, `G_t`, `G_tt`, `J_t` by partial differentiation ([`Wrt::Coord`], [`Wrt::Time`];
//!   the time derivative goes through the inputs: `d/dt u_i = u_i'`).
//! - `gamma = -D(D(G))`, where `D = sum_k qd_k d/dq_k + d/dt` is the total time derivative with
//!   `qd` held constant: `D(G) = J qd + G_t` and `D(D(G)) = (J qd)_q qd + 2 J_t qd + G_tt`, so
//!   one operator applied twice gives the acceleration right-hand side.
//! - Point velocities are `D(position)`.
//!
//! Finally every root is *lowered*: a symbolic input's `Input{i, k}` leaf is replaced by the
//! k-th time derivative of its definition, so back ends only ever see supplied inputs.

use crate::semantics::model::{InputKind, Model};
use crate::symbolic::diff::{reverse_gradient, Differ, Wrt, REVERSE_MIN_WIDTH};
use crate::symbolic::graph::{Graph, Id, Node};
use crate::symbolic::subst::substitute;
use std::collections::HashMap;

/// Every generated quantity, as (lowered) roots of the model's graph.
#[derive(Clone, Debug, Default)]
pub struct Derived {
    /// G, length m.
    pub residual: Vec<Id>,
    /// J, m x n row-major.
    pub jacobian: Vec<Id>,
    /// G_t, length m.
    pub g_t: Vec<Id>,
    /// G_tt, length m.
    pub g_tt: Vec<Id>,
    /// J_t, m x n row-major.
    pub j_t: Vec<Id>,
    /// gamma, length m (depends on `Vel` leaves).
    pub gamma: Vec<Id>,
    /// `[value, d1, d2]` of every input (supplied ones are their own `Input` leaves).
    pub inputs: Vec<[Id; 3]>,
    /// World positions, 3 per point.
    pub points: Vec<Id>,
    /// World velocities, 3 per point.
    pub point_velocities: Vec<Id>,
    /// Outputs.
    pub outputs: Vec<Id>,
    /// Bounded expressions.
    pub bounds: Vec<Id>,
    /// G, J, G_t, G_tt, J_t and gamma before lowering: inputs appear as `Input{i, k}` leaves
    /// (`q7`, `q7'`, `q7''`), the form to read next to hand derivations.
    pub with_inputs: WithInputs,
}

/// The constraint derivatives with inputs kept symbolic (see [`Derived::with_inputs`]).
#[derive(Clone, Debug, Default)]
pub struct WithInputs {
    /// G.
    pub residual: Vec<Id>,
    /// J, row-major.
    pub jacobian: Vec<Id>,
    /// G_t.
    pub g_t: Vec<Id>,
    /// G_tt.
    pub g_tt: Vec<Id>,
    /// J_t, row-major.
    pub j_t: Vec<Id>,
    /// gamma.
    pub gamma: Vec<Id>,
}

/// Graph sizes of the derived quantities (distinct non-leaf nodes), to watch for swell.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Sizes {
    /// G alone.
    pub residual: usize,
    /// J alone.
    pub jacobian: usize,
    /// G and J together (what Newton evaluates).
    pub residual_jacobian: usize,
    /// G_t.
    pub g_t: usize,
    /// G_tt.
    pub g_tt: usize,
    /// J_t.
    pub j_t: usize,
    /// gamma.
    pub gamma: usize,
}

/// Differentiates and lowers everything. Fills in the symbolic inputs' derivatives in `model`.
pub fn derive(model: &mut Model) -> Derived {
    let n = model.n();
    let g = &mut model.graph;
    let residual: Vec<Id> = model.constraints.iter().map(|c| c.expr).collect();

    let zero = g.constant(0.0);
    let mut jacobian = vec![zero; residual.len() * n];
    let mut by_coord: Vec<Differ> = (0..n).map(|k| Differ::new(Wrt::Coord(k))).collect();
    let mut seen = vec![false; g.len()];
    for (i, &r) in residual.iter().enumerate() {
        if g.deps(r).width() > REVERSE_MIN_WIDTH {
            // a row reaching many coordinates (the rope's closure: a sum down the whole chain)
            // in one reverse pass; forward mode would walk the chain once per coordinate
            jacobian[i * n..(i + 1) * n].copy_from_slice(&reverse_gradient(g, r, n));
            continue;
        }
        // only the coordinates a row reaches: differentiating a row in every coordinate would
        // walk it n times, O(n^2) work for the chains and ladders whose rows reach a few
        for k in coords_reached(g, r, &mut seen) {
            jacobian[i * n + k] = by_coord[k].diff(g, r);
        }
    }
    let mut by_time = Differ::new(Wrt::Time);
    let g_t: Vec<Id> = residual.iter().map(|&r| by_time.diff(g, r)).collect();
    let g_tt: Vec<Id> = g_t.iter().map(|&r| by_time.diff(g, r)).collect();
    // the structural zeros (most of a large J) are their own derivative: no memo look-up each
    let j_t: Vec<Id> = jacobian.iter().map(|&r| if r == zero { zero } else { by_time.diff(g, r) }).collect();
    let mut total = Differ::new(Wrt::Total);
    let gamma: Vec<Id> = residual
        .iter()
        .map(|&r| {
            let d1 = total.diff(g, r);
            let d2 = total.diff(g, d1);
            g.neg(d2)
        })
        .collect();

    let points: Vec<Id> = model.points.iter().flat_map(|p| p.world).collect();
    let point_velocities: Vec<Id> = points.iter().map(|&p| total.diff(g, p)).collect();
    let outputs: Vec<Id> = model.outputs.iter().map(|o| o.expr).collect();
    let bounds: Vec<Id> = model.bounds.iter().map(|b| b.expr).collect();

    // symbolic inputs: value and two time derivatives of their definitions
    let mut inputs = Vec::with_capacity(model.inputs.len());
    for (i, input) in model.inputs.iter_mut().enumerate() {
        let derivs = match &mut input.kind {
            InputKind::Symbolic(d) => {
                let v = d[0];
                let d1 = by_time.diff(g, v);
                let d2 = by_time.diff(g, d1);
                *d = [v, d1, d2];
                *d
            }
            InputKind::Supplied { .. } => [g.input(i, 0), g.input(i, 1), g.input(i, 2)],
        };
        inputs.push(derivs);
    }

    let mut lower = Lowering::new(model);
    let g = &mut model.graph;
    Derived {
        residual: lower.all(g, &residual),
        jacobian: lower.all(g, &jacobian),
        g_t: lower.all(g, &g_t),
        g_tt: lower.all(g, &g_tt),
        j_t: lower.all(g, &j_t),
        gamma: lower.all(g, &gamma),
        inputs,
        points: lower.all(g, &points),
        point_velocities: lower.all(g, &point_velocities),
        outputs: lower.all(g, &outputs),
        bounds: lower.all(g, &bounds),
        with_inputs: WithInputs { residual, jacobian, g_t, g_tt, j_t, gamma },
    }
}

/// The coordinates `root` reaches, ascending (`seen`, one flag per node, is left all false
/// again: the walk costs the size of `root`'s graph, not of the whole graph or of n).
fn coords_reached(g: &Graph, root: Id, seen: &mut [bool]) -> Vec<usize> {
    let mut stack = vec![root];
    let mut visited = Vec::new();
    let mut coords = Vec::new();
    seen[root.index()] = true;
    while let Some(id) = stack.pop() {
        visited.push(id);
        let node = g.node(id);
        if let Node::Coord(k) = node {
            coords.push(k as usize);
        }
        for c in node.children() {
            if !std::mem::replace(&mut seen[c.index()], true) {
                stack.push(c);
            }
        }
    }
    for id in visited {
        seen[id.index()] = false;
    }
    coords.sort_unstable();
    coords
}

/// Replaces symbolic inputs' leaves by their definitions (memoized across all roots).
pub(crate) struct Lowering {
    symbolic: Vec<Option<[Id; 3]>>,
    memo: HashMap<Id, Id>,
}

impl Lowering {
    pub(crate) fn new(model: &Model) -> Self {
        let symbolic = model
            .inputs
            .iter()
            .map(|i| match i.kind {
                InputKind::Symbolic(d) => Some(d),
                InputKind::Supplied { .. } => None,
            })
            .collect();
        Lowering { symbolic, memo: HashMap::new() }
    }

    pub(crate) fn all(&mut self, g: &mut Graph, roots: &[Id]) -> Vec<Id> {
        let symbolic = &self.symbolic;
        roots
            .iter()
            .map(|&r| {
                if let Node::Const(_) = g.node(r) {
                    // J's structural zeros: skip the memo look-up (a constant lowers to itself)
                    return r;
                }
                substitute(
                    g,
                    r,
                    &mut |_g: &mut Graph, node: Node| match node {
                        Node::Input { index, order } => symbolic
                            .get(index as usize)
                            .copied()
                            .flatten()
                            .map(|d| d[usize::from(order).min(2)]),
                        _ => None,
                    },
                    &mut self.memo,
                )
            })
            .collect()
    }
}

impl Derived {
    /// Every lowered root (all the quantities but [`Derived::with_inputs`]) that is not a leaf.
    /// The leaves are left out because a large J is mostly the constant 0 (one entry per row
    /// and coordinate), and the passes over all roots care about the operations below them.
    pub fn operation_roots(&self, g: &Graph) -> Vec<Id> {
        let lists: [&[Id]; 10] = [
            &self.residual,
            &self.jacobian,
            &self.g_t,
            &self.g_tt,
            &self.j_t,
            &self.gamma,
            &self.points,
            &self.point_velocities,
            &self.outputs,
            &self.bounds,
        ];
        lists
            .into_iter()
            .flatten()
            .chain(self.inputs.iter().flatten())
            .copied()
            .filter(|&r| !g.node(r).is_leaf())
            .collect()
    }

    /// Graph sizes of each quantity.
    pub fn sizes(&self, g: &Graph) -> Sizes {
        let size = |roots: &[Id]| crate::symbolic::order::size(g, roots);
        let both: Vec<Id> = self.residual.iter().chain(&self.jacobian).copied().collect();
        Sizes {
            residual: size(&self.residual),
            jacobian: size(&self.jacobian),
            residual_jacobian: size(&both),
            g_t: size(&self.g_t),
            g_tt: size(&self.g_tt),
            j_t: size(&self.j_t),
            gamma: size(&self.gamma),
        }
    }
}
