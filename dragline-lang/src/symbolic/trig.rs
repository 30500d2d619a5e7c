//! Angle addition: `sin` and `cos` of a sum rewritten from the sines and cosines of its terms,
//! so a model needs one `sin_cos` per distinct angle that depends on the state.
//!
//! An argument is split into signed terms through `+`, `-` and unary `-`. Terms that depend on
//! parameters and constants only form the *offset* `c`; the others are *atoms* (a coordinate, a
//! multiple of one, `2 pi t`, ...). Then
//!
//! - `sin(x + c) = sin x cos c + cos x sin c`, `cos(x + c) = cos x cos c - sin x sin c`, where
//!   `sin c` and `cos c` fold to constants or are parameter-only (the emitter hoists those out of
//!   every call);
//! - a sum of several atoms is expanded term by term too, but only when every atom's sine or
//!   cosine is needed anyway (its `sin_cos` is then already computed); otherwise the atoms stay
//!   one angle, so the rewrite never adds a `sin_cos` call.
//!
//! The paper's `cos(37 pi/180 + q6)` and `cos(1.57 + q4 + q5)` become products of the sines and
//! cosines of q4, q5 and q6 that G needs anyway. Each expansion adds a few roundings of
//! magnitude at most about 1 (sines and cosines are bounded), so the result differs from the
//! direct form by a few units in the last place of 1, not of the (possibly small) result.

use crate::quantity::{Quantity, Table};
use crate::symbolic::derive::Derived;
use crate::symbolic::graph::{Func, Graph, Id, Node};
use crate::symbolic::order::{pending, reachable};
use std::collections::{HashMap, HashSet};

/// The rewrite, memoized across all the roots it is applied to.
#[derive(Debug)]
pub struct AngleSums {
    /// Arguments whose sine or cosine the roots need before the rewrite.
    native: HashSet<Id>,
    /// Rewritten node of each visited node.
    memo: HashMap<Id, Id>,
    /// Whether each node depends on parameters and constants only (indexed by `Id`).
    param_only: Vec<bool>,
}

impl AngleSums {
    /// A rewrite for a graph whose roots of interest are `roots` (the sines and cosines they
    /// reach decide which atom sums to expand).
    pub fn new(g: &Graph, roots: &[Id]) -> Self {
        let native = reachable(g, roots)
            .into_iter()
            .filter_map(|id| match g.node(id) {
                Node::Func(Func::Sin | Func::Cos, a) => Some(a),
                _ => None,
            })
            .collect();
        AngleSums { native, memo: HashMap::new(), param_only: Vec::new() }
    }

    /// `root` with every sine and cosine of a sum expanded.
    pub fn rewrite(&mut self, g: &mut Graph, root: Id) -> Id {
        if g.node(root).is_leaf() {
            // a leaf is its own rewrite; J's structural zeros skip the memo look-up
            return root;
        }
        for id in pending(g, root, &self.memo) {
            let first = g.len();
            let node = g.node(id);
            let mapped = node.map_children(|c| self.memo[&c]);
            let new = match mapped {
                Node::Func(f @ (Func::Sin | Func::Cos), a) => match self.expand(g, a) {
                    Some((s, c)) => {
                        if f == Func::Sin {
                            s
                        } else {
                            c
                        }
                    }
                    None if mapped == node => id,
                    None => g.build(mapped),
                },
                _ if mapped == node => id,
                _ => g.build(mapped),
            };
            g.inherit_origin(first, id);
            self.memo.insert(id, new);
        }
        self.memo[&root]
    }

    /// Every root rewritten.
    pub fn rewrite_all(&mut self, g: &mut Graph, roots: &[Id]) -> Vec<Id> {
        // leaves (J's structural zeros) inline: no call per entry of a large J
        roots.iter().map(|&r| if g.node(r).is_leaf() { r } else { self.rewrite(g, r) }).collect()
    }

    /// `(sin a, cos a)` by angle addition, or `None` if `a` is a single atom (nothing to do).
    fn expand(&mut self, g: &mut Graph, a: Id) -> Option<(Id, Id)> {
        let mut terms = Vec::new();
        self.split(g, a, false, &mut terms);
        let mut offset: Option<Id> = None;
        let mut atoms: Vec<(bool, Id)> = Vec::new();
        for (neg, t) in terms {
            if self.is_param_only(g, t) {
                offset = Some(match (offset, neg) {
                    (None, false) => t,
                    (None, true) => g.neg(t),
                    (Some(o), false) => g.add(o, t),
                    (Some(o), true) => g.sub(o, t),
                });
            } else {
                atoms.push((neg, t));
            }
        }
        let offset = offset.filter(|&o| !g.is_const(o, 0.0));
        if atoms.is_empty() || (atoms.len() == 1 && offset.is_none() && !atoms[0].0) {
            return None;
        }
        if atoms.len() > 1 && !atoms.iter().all(|(_, x)| self.native.contains(x)) {
            // not all sines known: the atoms stay one angle (only the offset comes off)
            let sum = atoms.iter().fold(None, |acc: Option<Id>, &(neg, x)| {
                Some(match (acc, neg) {
                    (None, false) => x,
                    (None, true) => g.neg(x),
                    (Some(s), false) => g.add(s, x),
                    (Some(s), true) => g.sub(s, x),
                })
            });
            atoms = vec![(false, sum.expect("at least one atom"))];
            offset?;
        }
        let (mut s, mut c) = (None::<Id>, None::<Id>);
        for (neg, x) in atoms {
            let sx = g.func(Func::Sin, x);
            let cx = g.func(Func::Cos, x);
            let sx = if neg { g.neg(sx) } else { sx };
            (s, c) = match (s, c) {
                (Some(s0), Some(c0)) => {
                    let (ss, cc) = add_angle(g, (s0, c0), (sx, cx));
                    (Some(ss), Some(cc))
                }
                _ => (Some(sx), Some(cx)),
            };
        }
        let (mut s, mut c) = (s?, c?);
        if let Some(o) = offset {
            let so = g.func(Func::Sin, o);
            let co = g.func(Func::Cos, o);
            (s, c) = add_angle(g, (s, c), (so, co));
        }
        Some((s, c))
    }

    /// Appends the signed terms of the sum `e` (parameter-only subsums stay whole).
    fn split(&mut self, g: &Graph, e: Id, neg: bool, out: &mut Vec<(bool, Id)>) {
        // explicit stack: sums can be long
        let mut stack = vec![(e, neg)];
        while let Some((e, neg)) = stack.pop() {
            if self.is_param_only(g, e) {
                out.push((neg, e));
                continue;
            }
            match g.node(e) {
                Node::Add(a, b) => stack.extend([(b, neg), (a, neg)]),
                Node::Sub(a, b) => stack.extend([(b, !neg), (a, neg)]),
                Node::Neg(a) => stack.push((a, !neg)),
                _ => out.push((neg, e)),
            }
        }
    }

    /// True if `id` depends on parameters and constants only.
    fn is_param_only(&mut self, g: &Graph, id: Id) -> bool {
        let known = self.param_only.len();
        if id.index() >= known {
            let nodes = &g.nodes()[known..];
            for node in nodes {
                let v = match node {
                    Node::Const(_) | Node::Param(_) => true,
                    n if n.is_leaf() => false,
                    n => n.children().all(|c| self.param_only[c.index()]),
                };
                self.param_only.push(v);
            }
        }
        self.param_only[id.index()]
    }
}

/// Every generated quantity of `d` with its sines and cosines of sums expanded (the forms
/// with symbolic inputs, [`Derived::with_inputs`], are kept as they are).
pub fn expand_derived(g: &mut Graph, d: &Derived) -> Derived {
    let mut r = AngleSums::new(g, &d.operation_roots(g));
    let mut each = |roots: &[Id]| r.rewrite_all(g, roots);
    // G and its derivatives, the inputs, then the rest: the rewrite order numbers the new
    // nodes, and so fixes the order of the generated code's `let`s
    let mut roots: Table<Vec<Id>> = Table::default();
    for q in Quantity::ALL.into_iter().filter(|q| q.layout().per_constraint()) {
        roots[q] = each(&d[q]);
    }
    let inputs = d
        .inputs
        .iter()
        .map(|i| {
            let v = each(i);
            [v[0], v[1], v[2]]
        })
        .collect();
    for q in Quantity::ALL.into_iter().filter(|q| !q.layout().per_constraint()) {
        roots[q] = each(&d[q]);
    }
    Derived { roots, inputs, with_inputs: d.with_inputs.clone() }
}

/// `(sin(a + b), cos(a + b))` from `(sin a, cos a)` and `(sin b, cos b)`.
fn add_angle(g: &mut Graph, (sa, ca): (Id, Id), (sb, cb): (Id, Id)) -> (Id, Id) {
    let p = g.mul(sa, cb);
    let q = g.mul(ca, sb);
    let s = g.add(p, q);
    let r = g.mul(ca, cb);
    let w = g.mul(sa, sb);
    let c = g.sub(r, w);
    (s, c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluator::tape::{Env, Tape};
    use crate::symbolic::print::test_parse::parse;

    /// Number of sin and cos nodes reachable from `roots`, by argument.
    fn angles(g: &Graph, roots: &[Id]) -> HashSet<Id> {
        reachable(g, roots)
            .into_iter()
            .filter_map(|id| match g.node(id) {
                Node::Func(Func::Sin | Func::Cos, a) => Some(a),
                _ => None,
            })
            .collect()
    }

    fn rewritten(src: &[&str]) -> (Graph, Vec<Id>, Vec<Id>) {
        let mut g = Graph::new();
        let roots: Vec<Id> = src.iter().map(|s| parse(&mut g, s)).collect();
        let mut r = AngleSums::new(&g, &roots);
        let new = r.rewrite_all(&mut g, &roots);
        (g, roots, new)
    }

    #[test]
    fn offsets_come_off_and_known_sums_expand() {
        let (g, _, new) = rewritten(&["cos(0.6 + q2)", "cos(1.57 + q0 + q1) + sin(q0) + cos(q1)"]);
        let args = angles(&g, &new);
        let coord = |i: u32| Id(g.nodes().iter().position(|n| *n == Node::Coord(i)).unwrap() as u32);
        let expected: HashSet<Id> = (0..3).map(coord).collect();
        assert_eq!(args, expected, "{:?}", new);
    }

    #[test]
    fn unknown_sums_stay_one_angle() {
        // sin(q0) and sin(q1) are not needed: q0 + q1 stays one angle, 2 comes off
        let (g, _, new) = rewritten(&["sin(q0 + q1 + 2)"]);
        let args = angles(&g, &new);
        assert_eq!(args.len(), 1);
        let a = *args.iter().next().unwrap();
        assert!(matches!(g.node(a), Node::Add(_, _)));
    }

    #[test]
    fn parameter_offsets_and_signs() {
        let (g, _, new) = rewritten(&["sin(p0 - q0) + cos(q0)", "cos(q1 - q0 - p1) + sin(q1)"]);
        let args = angles(&g, &new);
        // q0, q1, p0, p1 (the parameter angles are hoisted by the emitter)
        assert_eq!(args.len(), 4);
    }

    #[test]
    fn values_agree_with_the_direct_form() {
        let src = [
            "cos(37*pi/180 + q2) * q0",
            "cos(1.57 + q0 + q1) + sin(q0) + cos(q1)",
            "sin(p0 - q0 + 3*t) + cos(q0) + sin(3*t)",
            "cos(q1 - q0 - p1) + sin(q1) * sin(-q0 + 2*q1 - 0.3)",
            // (a large offset would measure the direct form's rounding of the argument, not this)
            "sin(q0 + q1 + q2 + 10) + cos(q0) + cos(q1) + cos(q2)",
        ];
        let (g, old, new) = rewritten(&src);
        let before = Tape::compile(&g, &old).unwrap();
        let after = Tape::compile(&g, &new).unwrap();
        let mut regs = Vec::new();
        let mut eval = |tape: &Tape, q: &[f64], p: &[f64], t: f64| {
            let env = Env { q, qd: &[], t, params: p, inputs: &[] };
            let mut out = vec![0.0; tape.num_outputs()];
            tape.eval(&env, &mut regs, &mut out);
            out
        };
        let mut rng = 0x2545f4914f6cdd1du64;
        let mut uniform = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 11) as f64 / (1u64 << 53) as f64 * 8.0 - 4.0
        };
        for _ in 0..500 {
            let q = [uniform(), uniform(), uniform()];
            let p = [uniform(), uniform()];
            let t = uniform();
            let a = eval(&before, &q, &p, t);
            let b = eval(&after, &q, &p, t);
            for (x, y) in a.iter().zip(&b) {
                // terms of magnitude up to |q0| ~ 4: a few ulps of that
                assert!((x - y).abs() <= 1e-14 * (1.0 + x.abs()), "{x} vs {y}");
            }
        }
    }
}
