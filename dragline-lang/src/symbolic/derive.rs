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

use crate::quantity::{Quantity, Table};
use crate::semantics::model::{InputKind, Model};
use crate::symbolic::diff::{reverse_gradient, Differ, Wrt, REVERSE_MIN_WIDTH};
use crate::symbolic::graph::{Graph, Id, Node};
use crate::symbolic::subst::substitute;
use std::collections::HashMap;
use std::ops::Index;

/// Every generated quantity, as (lowered) roots of the model's graph: `d[Quantity::Jacobian]`.
#[derive(Clone, Debug, Default)]
pub struct Derived {
    /// Each quantity's roots, laid out as [`Quantity::layout`] says.
    pub roots: Table<Vec<Id>>,
    /// `[value, d1, d2]` of every input (supplied ones are their own `Input` leaves).
    pub inputs: Vec<[Id; 3]>,
    /// Each quantity before lowering: inputs appear as `Input{i, k}` leaves (`q7`, `q7'`,
    /// `q7''`), the form to read next to hand derivations.
    pub with_inputs: Table<Vec<Id>>,
}

impl Index<Quantity> for Derived {
    type Output = [Id];
    fn index(&self, q: Quantity) -> &[Id] {
        &self.roots[q]
    }
}

/// Graph sizes of the derived quantities (distinct non-leaf nodes), to watch for swell.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Sizes {
    /// Each quantity alone.
    pub each: Table<usize>,
    /// G and J together (what Newton evaluates).
    pub residual_jacobian: usize,
}

/// Differentiates and lowers everything. Fills in the symbolic inputs' derivatives in `model`.
pub fn derive(model: &mut Model) -> Derived {
    let mut cx = Derivation::new(model);
    let mut with_inputs: Table<Vec<Id>> = Table::default();
    for q in Quantity::ALL {
        with_inputs[q] = cx.quantity(q, model, &with_inputs);
    }

    // symbolic inputs: value and two time derivatives of their definitions
    let g = &mut model.graph;
    let mut inputs = Vec::with_capacity(model.inputs.len());
    for (i, input) in model.inputs.iter_mut().enumerate() {
        let derivs = match &mut input.kind {
            InputKind::Symbolic(d) => {
                let v = d[0];
                let d1 = cx.by_time.diff(g, v);
                let d2 = cx.by_time.diff(g, d1);
                *d = [v, d1, d2];
                *d
            }
            InputKind::Supplied { .. } => [g.input(i, 0), g.input(i, 1), g.input(i, 2)],
        };
        inputs.push(derivs);
    }

    let mut lower = Lowering::new(model);
    let g = &mut model.graph;
    let roots = with_inputs.map(|_, r| lower.all(g, r));
    Derived { roots, inputs, with_inputs }
}

/// The differentiation state shared by the quantities' derivations (one memo per variable).
struct Derivation {
    zero: Id,
    by_coord: Vec<Differ>,
    by_time: Differ,
    total: Differ,
    /// One flag per node of the graph as it was before differentiation.
    seen: Vec<bool>,
}

impl Derivation {
    fn new(model: &mut Model) -> Self {
        let n = model.n();
        let zero = model.graph.constant(0.0);
        Derivation {
            zero,
            by_coord: (0..n).map(|k| Differ::new(Wrt::Coord(k))).collect(),
            by_time: Differ::new(Wrt::Time),
            total: Differ::new(Wrt::Total),
            seen: vec![false; model.graph.len()],
        }
    }

    /// The roots of `q`, before lowering; `done` holds the quantities before it in
    /// [`Quantity::ALL`]. A new quantity's derivation goes here.
    fn quantity(&mut self, q: Quantity, model: &mut Model, done: &Table<Vec<Id>>) -> Vec<Id> {
        let n = model.n();
        let g = &mut model.graph;
        match q {
            Quantity::Residual => model.constraints.iter().map(|c| c.expr).collect(),
            Quantity::Jacobian => {
                let residual = &done[Quantity::Residual];
                let mut jacobian = vec![self.zero; residual.len() * n];
                for (i, &r) in residual.iter().enumerate() {
                    if g.deps(r).width() > REVERSE_MIN_WIDTH {
                        // a row reaching many coordinates (the rope's closure: a sum down the
                        // whole chain) in one reverse pass; forward mode would walk the chain
                        // once per coordinate
                        jacobian[i * n..(i + 1) * n].copy_from_slice(&reverse_gradient(g, r, n));
                        continue;
                    }
                    // only the coordinates a row reaches: differentiating a row in every
                    // coordinate would walk it n times, O(n^2) work for the chains and ladders
                    // whose rows reach a few
                    for k in coords_reached(g, r, &mut self.seen) {
                        jacobian[i * n + k] = self.by_coord[k].diff(g, r);
                    }
                }
                jacobian
            }
            Quantity::GT => done[Quantity::Residual].iter().map(|&r| self.by_time.diff(g, r)).collect(),
            Quantity::GTt => done[Quantity::GT].iter().map(|&r| self.by_time.diff(g, r)).collect(),
            // the structural zeros (most of a large J) are their own derivative: no memo
            // look-up each
            Quantity::JT => done[Quantity::Jacobian]
                .iter()
                .map(|&r| if r == self.zero { self.zero } else { self.by_time.diff(g, r) })
                .collect(),
            Quantity::Gamma => done[Quantity::Residual]
                .iter()
                .map(|&r| {
                    let d1 = self.total.diff(g, r);
                    let d2 = self.total.diff(g, d1);
                    g.neg(d2)
                })
                .collect(),
            Quantity::Points => model.points.iter().flat_map(|p| p.world).collect(),
            Quantity::PointVelocities => {
                done[Quantity::Points].iter().map(|&p| self.total.diff(g, p)).collect()
            }
            Quantity::Outputs => model.outputs.iter().map(|o| o.expr).collect(),
            Quantity::Bounds => model.bounds.iter().map(|b| b.expr).collect(),
        }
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
        self.roots
            .iter()
            .flat_map(|(_, r)| r)
            .chain(self.inputs.iter().flatten())
            .copied()
            .filter(|&r| !g.node(r).is_leaf())
            .collect()
    }

    /// Graph sizes of each quantity.
    pub fn sizes(&self, g: &Graph) -> Sizes {
        let size = |roots: &[Id]| crate::symbolic::order::size(g, roots);
        let both: Vec<Id> =
            self[Quantity::Residual].iter().chain(&self[Quantity::Jacobian]).copied().collect();
        Sizes { each: self.roots.map(|_, r| size(r)), residual_jacobian: size(&both) }
    }
}
