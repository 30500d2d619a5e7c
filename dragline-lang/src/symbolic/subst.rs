//! Substitution of leaves.
//!
//! [`substitute`] rebuilds an expression with some leaves replaced, through the simplifying
//! constructors, so substituting constants folds (`p0 * q0` with `p0 = 0` becomes `0`). The
//! model stage uses it to replace a symbolic input `Input{i, k}` by the `k`-th time
//! derivative of the input's definition, and parameters by their values.

use std::collections::HashMap;

use crate::symbolic::graph::{Graph, Id, Node};
use crate::symbolic::order::pending;

/// Rebuilds `root`, replacing each leaf for which `f` returns `Some` by that node.
///
/// `f` is called at most once per distinct leaf reachable from `root` and not in `memo`.
/// `memo` maps an original node to its rebuilt node; pass the same map (and the same `f`) to
/// rebuild many roots with shared work. A node none of whose leaves change keeps its `Id`.
/// Iterative: deep graphs are fine.
pub fn substitute(
    g: &mut Graph,
    root: Id,
    f: &mut dyn FnMut(&mut Graph, Node) -> Option<Id>,
    memo: &mut HashMap<Id, Id>,
) -> Id {
    for id in pending(g, root, memo) {
        let first = g.len();
        let node = g.node(id);
        let new = if node.is_leaf() {
            f(g, node).unwrap_or(id)
        } else {
            let mapped = node.map_children(|c| memo[&c]);
            if mapped == node {
                id
            } else {
                g.build(mapped)
            }
        };
        g.inherit_origin(first, id);
        memo.insert(id, new);
    }
    memo[&root]
}

/// [`substitute`] for many roots with one fresh memo.
pub fn substitute_all(
    g: &mut Graph,
    roots: &[Id],
    f: &mut dyn FnMut(&mut Graph, Node) -> Option<Id>,
) -> Vec<Id> {
    let mut memo = HashMap::new();
    roots.iter().map(|&r| substitute(g, r, f, &mut memo)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::symbolic::diff::{Differ, Wrt};
    use crate::symbolic::print::test_parse::parse;

    #[test]
    fn constants_fold() {
        let mut g = Graph::new();
        let e = parse(&mut g, "p0*sin(q0) + p1");
        let mut values = |g: &mut Graph, n: Node| match n {
            Node::Param(0) => Some(g.constant(0.0)),
            Node::Param(1) => Some(g.constant(2.5)),
            _ => None,
        };
        let r = substitute(&mut g, e, &mut values, &mut HashMap::new());
        assert_eq!(r, g.constant(2.5));
    }

    #[test]
    fn untouched_nodes_keep_their_ids() {
        let mut g = Graph::new();
        let e = parse(&mut g, "sin(q0)*cos(q1) + q2");
        let before = g.len();
        let r = substitute(&mut g, e, &mut |_, _| None, &mut HashMap::new());
        assert_eq!(r, e);
        assert_eq!(g.len(), before);
    }

    /// An input defined as u0(t) = sin(2 t): its k-th derivative replaces Input{0, k}.
    #[test]
    fn inputs_by_the_derivatives_of_their_definition() {
        let mut g = Graph::new();
        let def = parse(&mut g, "sin(2*t)");
        let mut defs = vec![def];
        let mut dt = Differ::new(Wrt::Time);
        for k in 0..2 {
            let d = dt.diff(&mut g, defs[k]);
            defs.push(d);
        }
        let e = parse(&mut g, "q0*u0 + u0'' + u1");
        let mut by_def = |_: &mut Graph, n: Node| match n {
            Node::Input { index: 0, order } => Some(defs[order as usize]),
            _ => None,
        };
        let mut memo = HashMap::new();
        let r = substitute(&mut g, e, &mut by_def, &mut memo);
        let expected = parse(&mut g, "q0*sin(2*t) - 4*sin(2*t) + u1");
        assert_eq!(r, expected);
        // the memo is reused: a second root shares the work
        let e2 = parse(&mut g, "u0*q0");
        let r2 = substitute(&mut g, e2, &mut by_def, &mut memo);
        assert_eq!(r2, parse(&mut g, "q0*sin(2*t)"));
    }

    #[test]
    fn deep_graphs_do_not_recurse() {
        let mut g = Graph::new();
        let mut e = g.coord(0);
        for _ in 0..20_000 {
            let s = g.func(crate::symbolic::graph::Func::Sin, e);
            e = g.add(s, e);
        }
        let one = |g: &mut Graph, n: Node| matches!(n, Node::Coord(0)).then(|| g.constant(0.0));
        let r = std::thread::Builder::new()
            .stack_size(256 * 1024)
            .spawn(move || {
                let mut one = one;
                substitute(&mut g, e, &mut one, &mut HashMap::new()) == g.constant(0.0)
            })
            .unwrap()
            .join()
            .unwrap();
        assert!(r);
    }
}
