//! Traversals of the graph: reachable sets, use counts and the size measure.
//!
//! A child's `Id` is always smaller than its parent's, so sorting a set of nodes by `Id` puts
//! it in topological order (children first). Every traversal here is iterative (an explicit
//! stack), so graphs thousands of levels deep are fine.

use std::collections::HashMap;

use crate::symbolic::graph::{Graph, Id};

/// Every node reachable from `roots` (the roots included), ascending: a topological order.
pub fn reachable(g: &Graph, roots: &[Id]) -> Vec<Id> {
    let mut seen = vec![false; g.len()];
    let mut stack = Vec::new();
    let mut out = Vec::new();
    for &r in roots {
        if !seen[r.index()] {
            seen[r.index()] = true;
            stack.push(r);
        }
    }
    while let Some(id) = stack.pop() {
        out.push(id);
        for c in g.node(id).children() {
            if !seen[c.index()] {
                seen[c.index()] = true;
                stack.push(c);
            }
        }
    }
    out.sort_unstable();
    out
}

/// The nodes reachable from `root` that `known` does not hold yet, ascending; the traversal
/// does not descend below a known node. This is the work list of every memoized pass
/// ([`crate::symbolic::diff::Differ`], [`crate::symbolic::subst::substitute`]): the memo of a node is always
/// filled after the memos of its children, so a known node's children are known too.
pub fn pending<V>(g: &Graph, root: Id, known: &HashMap<Id, V>) -> Vec<Id> {
    let mut out = Vec::new();
    if known.contains_key(&root) {
        return out;
    }
    let mut seen = std::collections::HashSet::new();
    let mut stack = vec![root];
    seen.insert(root);
    while let Some(id) = stack.pop() {
        out.push(id);
        for c in g.node(id).children() {
            if !known.contains_key(&c) && seen.insert(c) {
                stack.push(c);
            }
        }
    }
    out.sort_unstable();
    out
}

/// How often each node reachable from `roots` is referenced: once per child slot of a
/// reachable node that names it, plus once per occurrence in `roots`. A back end binds a node
/// used more than once to a variable and may inline one used once.
pub fn use_counts(g: &Graph, roots: &[Id]) -> HashMap<Id, usize> {
    let mut counts: HashMap<Id, usize> = HashMap::new();
    for id in reachable(g, roots) {
        counts.entry(id).or_default();
        for c in g.node(id).children() {
            *counts.entry(c).or_default() += 1;
        }
    }
    for &r in roots {
        *counts.entry(r).or_default() += 1;
    }
    counts
}

/// The size measure of the expressions `roots`: the number of distinct non-leaf nodes
/// reachable from them (each is one floating-point operation when evaluated).
pub fn size(g: &Graph, roots: &[Id]) -> usize {
    reachable(g, roots).into_iter().filter(|&id| !g.node(id).is_leaf()).count()
}

/// The depth of each of `roots`: leaves have depth 0, a node one more than its deepest child.
pub fn depth(g: &Graph, roots: &[Id]) -> Vec<usize> {
    let order = reachable(g, roots);
    let mut depth: HashMap<Id, usize> = HashMap::with_capacity(order.len());
    for id in order {
        let d = g.node(id).children().map(|c| depth[&c] + 1).max().unwrap_or(0);
        depth.insert(id, d);
    }
    roots.iter().map(|r| depth[r]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::symbolic::graph::Func;

    #[test]
    fn reachable_is_sorted_and_shared() {
        let mut g = Graph::new();
        let x = g.coord(0);
        let y = g.coord(1);
        let s = g.add(x, y);
        let f = g.func(Func::Sin, s);
        let h = g.mul(f, s);
        let _unrelated = g.param(3);
        let r = reachable(&g, &[h, s]);
        assert_eq!(r, vec![x, y, s, f, h]);
        assert_eq!(size(&g, &[h]), 3);
        let counts = use_counts(&g, &[h, s]);
        assert_eq!(counts[&s], 3); // by sin, by the product, and as a root
        assert_eq!(counts[&h], 1);
        assert_eq!(counts[&x], 1);
        assert_eq!(depth(&g, &[h, x]), vec![3, 0]);
    }

    #[test]
    fn pending_stops_at_known_nodes() {
        let mut g = Graph::new();
        let x = g.coord(0);
        let s = g.func(Func::Sin, x);
        let c = g.func(Func::Cos, s);
        let mut known = HashMap::new();
        assert_eq!(pending(&g, c, &known), vec![x, s, c]);
        known.insert(s, ());
        assert_eq!(pending(&g, c, &known), vec![c]);
        known.insert(c, ());
        assert!(pending(&g, c, &known).is_empty());
    }
}
