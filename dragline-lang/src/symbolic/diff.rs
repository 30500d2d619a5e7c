//! Forward-mode symbolic differentiation.
//!
//! A [`Differ`] maps each node to the node of its derivative, memoized: every node is
//! differentiated once, from its children's derivatives, through the simplifying
//! constructors of [`Graph`]. Each rule adds a bounded number of nodes, so a derivative graph
//! is at most a constant factor larger than the graph it differentiates (and shares its
//! subexpressions with it: `d sin(x) = cos(x) x'` reuses `x`, `d tan(x) = (1 + tan(x)^2) x'`
//! reuses `tan(x)`), never exponentially larger.
//!
//! Nodes are processed in increasing `Id` order over the set reachable from the root
//! ([`crate::symbolic::order::pending`]), children before parents, with no recursion: graphs thousands
//! of levels deep differentiate in constant stack.
//!
//! The model stage builds every derivative the solvers need from three seeds:
//! `J = dG/dq` ([`jacobian`]), `G_t`, `G_tt`, `J_t` ([`Wrt::Time`]), and
//! `gamma = -(d/dt)^2 G` along `qd` with `qdd = 0` ([`Wrt::Total`] twice).

use std::collections::HashMap;

use crate::symbolic::graph::{Func, Graph, Id, Node};

/// What to differentiate with respect to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Wrt {
    /// The partial derivative in coordinate `q[k]`: `d q[k] = 1`, every other leaf 0.
    Coord(usize),
    /// The partial derivative in time at fixed `q` (and `qd`), through the inputs:
    /// `d t = 1`, `d Input{i, k} = Input{i, k+1}`, `d q = d qd = d p = 0`.
    Time,
    /// The total time derivative along the velocities, with `qd` held constant (`qdd = 0`):
    /// `d q[k] = qd[k]`, `d t = 1`, `d Input{i, k} = Input{i, k+1}`, `d qd = d p = 0`.
    Total,
}

/// A memoized differentiator for one [`Wrt`]. Reuse it across many roots of the same graph
/// (the rows of G, the entries of J) so shared subexpressions are differentiated once.
///
/// Nodes that cannot depend on the variable ([`Graph::deps`]) are never visited: their
/// derivative is 0. So differentiating every row of a sparse model in every coordinate costs
/// about what the nonzero entries cost, and a row that does not involve the variable at all is
/// answered in constant time, without a traversal.
#[derive(Clone, Debug)]
pub struct Differ {
    wrt: Wrt,
    memo: HashMap<Id, Id>,
    /// Traversal scratch, kept between calls so a call allocates nothing once warm.
    stack: Vec<Id>,
    order: Vec<Id>,
    seen: std::collections::HashSet<Id>,
}

impl Differ {
    /// A differentiator with an empty memo.
    pub fn new(wrt: Wrt) -> Self {
        Differ { wrt, memo: HashMap::new(), stack: Vec::new(), order: Vec::new(), seen: Default::default() }
    }

    /// What this differentiator differentiates with respect to.
    pub fn wrt(&self) -> Wrt {
        self.wrt
    }

    /// The derivative of `root`, as a node of `g`. The memo stays valid as `g` grows, so the
    /// same `Differ` must only be used with the same graph.
    pub fn diff(&mut self, g: &mut Graph, root: Id) -> Id {
        if let Some(&d) = self.memo.get(&root) {
            return d;
        }
        if !self.may_depend(g, root) {
            return g.constant(0.0);
        }
        self.collect(g, root);
        let zero = g.constant(0.0);
        let order = std::mem::take(&mut self.order);
        for &id in &order {
            let first = g.len();
            let d = self.rule(g, id, zero);
            g.inherit_origin(first, id);
            self.memo.insert(id, d);
        }
        self.order = order;
        self.memo[&root]
    }

    /// False if `id`'s derivative is certainly 0 (it depends on nothing this variable moves).
    fn may_depend(&self, g: &Graph, id: Id) -> bool {
        let deps = g.deps(id);
        match self.wrt {
            Wrt::Coord(k) => deps.may_use_coord(k),
            Wrt::Time => deps.may_use_time(),
            Wrt::Total => deps.may_use_time() || deps.uses_coords(),
        }
    }

    /// Fills `self.order` with the nodes below `root` (not memoized, possibly depending on the
    /// variable), ascending: children first. Like [`crate::symbolic::order::pending`], without descending into nodes
    /// whose derivative is known to be 0.
    fn collect(&mut self, g: &Graph, root: Id) {
        self.order.clear();
        self.seen.clear();
        self.stack.clear();
        self.stack.push(root);
        self.seen.insert(root);
        while let Some(id) = self.stack.pop() {
            self.order.push(id);
            for c in g.node(id).children() {
                if !self.memo.contains_key(&c) && self.may_depend(g, c) && self.seen.insert(c) {
                    self.stack.push(c);
                }
            }
        }
        self.order.sort_unstable();
    }

    /// The derivatives of many roots, sharing the memo.
    pub fn diff_all(&mut self, g: &mut Graph, roots: &[Id]) -> Vec<Id> {
        roots.iter().map(|&r| self.diff(g, r)).collect()
    }

    /// The derivative of a leaf (the seed).
    fn seed(&self, g: &mut Graph, node: Node) -> Id {
        let one = |g: &mut Graph| g.constant(1.0);
        match (self.wrt, node) {
            (Wrt::Coord(k), Node::Coord(i)) if i as usize == k => one(g),
            (Wrt::Total, Node::Coord(i)) => g.vel(i as usize),
            (Wrt::Time | Wrt::Total, Node::Time) => one(g),
            (Wrt::Time | Wrt::Total, Node::Input { index, order }) => {
                let order = order.checked_add(1).expect("input derivative order overflows u8");
                g.input(index as usize, order)
            }
            _ => g.constant(0.0),
        }
    }

    /// The derivative of node `id`, its children's derivatives being memoized.
    fn rule(&self, g: &mut Graph, id: Id, zero: Id) -> Id {
        let node = g.node(id);
        if node.is_leaf() {
            return self.seed(g, node);
        }
        // a child that was not visited cannot depend on the variable
        let d = |c: Id| self.memo.get(&c).copied().unwrap_or(zero);
        let mut children = node.children();
        let da = children.next().map_or(zero, d);
        let db = children.next().map_or(zero, d);
        chain(g, id, da, db)
    }
}

/// The derivative of the non-leaf node `id` given its children's derivatives `da` and `db`
/// (`db` unused for one child). Linear in `(da, db)`: forward mode passes the children's
/// derivatives, reverse mode ([`reverse_gradient`]) the adjoint in one slot and 0 in the other.
fn chain(g: &mut Graph, id: Id, da: Id, db: Id) -> Id {
    let node = g.node(id);
    {
        match node {
            Node::Add(..) => g.add(da, db),
            Node::Sub(..) => g.sub(da, db),
            Node::Neg(_) => g.neg(da),
            // (a b)' = a' b + a b'
            Node::Mul(a, b) => {
                let l = g.mul(da, b);
                let r = g.mul(a, db);
                g.add(l, r)
            }
            // (a / b)' = (a' - (a / b) b') / b, reusing the quotient itself
            Node::Div(_, b) => {
                let t = g.mul(id, db);
                let n = g.sub(da, t);
                g.div(n, b)
            }
            Node::Pow(a, b) => power_rule(g, id, a, b, da, db),
            Node::Func(f, a) => {
                if g.is_const(da, 0.0) {
                    return da;
                }
                func_rule(g, f, id, a, da)
            }
            // atan2(y, x)' = (x y' - y x') / (x^2 + y^2)
            Node::Atan2(y, x) => {
                let (dy, dx) = (da, db);
                if g.is_const(dy, 0.0) && g.is_const(dx, 0.0) {
                    return dy;
                }
                let l = g.mul(x, dy);
                let r = g.mul(y, dx);
                let n = g.sub(l, r);
                let two = g.constant(2.0);
                let x2 = g.pow(x, two);
                let y2 = g.pow(y, two);
                let den = g.add(x2, y2);
                g.div(n, den)
            }
            // hypot(a, b)' = (a a' + b b') / hypot(a, b)
            Node::Hypot(a, b) => {
                if g.is_const(da, 0.0) && g.is_const(db, 0.0) {
                    return da;
                }
                let l = g.mul(a, da);
                let r = g.mul(b, db);
                let n = g.add(l, r);
                g.div(n, id)
            }
            // leaves are seeded by the caller
            _ => da,
        }
    }
}

/// `(a ^ b)'` for the node `e = a ^ b`.
fn power_rule(g: &mut Graph, e: Id, a: Id, b: Id, da: Id, db: Id) -> Id {
    let a_const = g.is_const(da, 0.0);
    let b_const = g.is_const(db, 0.0);
    if a_const && b_const {
        return da;
    }
    if b_const {
        // power rule, also for a negative base with an integer exponent:
        // (a ^ b)' = b a^(b - 1) a'
        let one = g.constant(1.0);
        let bm1 = g.sub(b, one);
        let p = g.pow(a, bm1);
        let bp = g.mul(b, p);
        return g.mul(bp, da);
    }
    // the exponent varies: (a ^ b)' = a^b (b' ln a + b a' / a)
    let ln_a = g.func(Func::Ln, a);
    let t1 = g.mul(db, ln_a);
    let inner = if a_const {
        t1
    } else {
        let ba = g.mul(b, da);
        let t2 = g.div(ba, a);
        g.add(t1, t2)
    };
    g.mul(e, inner)
}

/// `f(a)'` for the node `e = f(a)`, given `a'` (nonzero).
fn func_rule(g: &mut Graph, f: Func, e: Id, a: Id, da: Id) -> Id {
    let one = g.constant(1.0);
    let two = g.constant(2.0);
    match f {
        // cos(a) a'
        Func::Sin => {
            let c = g.func(Func::Cos, a);
            g.mul(c, da)
        }
        // -(sin(a) a')
        Func::Cos => {
            let s = g.func(Func::Sin, a);
            let m = g.mul(s, da);
            g.neg(m)
        }
        // (tan(a)^2 + 1) a', reusing tan(a)
        Func::Tan => {
            let t2 = g.pow(e, two);
            let s = g.add(t2, one);
            g.mul(s, da)
        }
        // ±a' / sqrt(1 - a^2): asin and acos share the root
        Func::Asin | Func::Acos => {
            let a2 = g.pow(a, two);
            let r = g.sub(one, a2);
            let s = g.func(Func::Sqrt, r);
            let q = g.div(da, s);
            if f == Func::Asin {
                q
            } else {
                g.neg(q)
            }
        }
        // a' / (a^2 + 1)
        Func::Atan => {
            let a2 = g.pow(a, two);
            let den = g.add(a2, one);
            g.div(da, den)
        }
        // a' / (2 sqrt(a)), reusing sqrt(a)
        Func::Sqrt => {
            let den = g.mul(two, e);
            g.div(da, den)
        }
        // exp(a) a', reusing exp(a)
        Func::Exp => g.mul(e, da),
        // a' / a
        Func::Ln => g.div(da, a),
    }
}

/// The gradient of `root` in the coordinates `q[0..n]` by reverse accumulation: adjoints flow
/// from the root to the leaves (nodes in decreasing `Id` order, each after all its parents),
/// through the same rules as forward mode (`chain` with the adjoint in one child's slot). One
/// pass over the nodes that depend on coordinates, whatever n: the right tool for a row that
/// involves many coordinates (a rope's closure, a potential summed over N segments), where
/// forward mode would walk the row once per coordinate.
pub fn reverse_gradient(g: &mut Graph, root: Id, n: usize) -> Vec<Id> {
    let zero = g.constant(0.0);
    let mut grad = vec![zero; n];
    if !g.deps(root).uses_coords() {
        return grad;
    }
    let mut order = Vec::new();
    let mut seen = std::collections::HashSet::new();
    let mut stack = vec![root];
    seen.insert(root);
    while let Some(id) = stack.pop() {
        order.push(id);
        for c in g.node(id).children() {
            if g.deps(c).uses_coords() && seen.insert(c) {
                stack.push(c);
            }
        }
    }
    order.sort_unstable();
    let mut adjoint: HashMap<Id, Id> = HashMap::with_capacity(order.len());
    adjoint.insert(root, g.constant(1.0));
    for &id in order.iter().rev() {
        let Some(&adj) = adjoint.get(&id) else { continue };
        let node = g.node(id);
        if let Node::Coord(k) = node {
            if let Some(slot) = grad.get_mut(k as usize) {
                *slot = adj;
            }
            continue;
        }
        let children: Vec<Id> = node.children().collect();
        for (slot, &c) in children.iter().enumerate() {
            if !g.deps(c).uses_coords() {
                continue;
            }
            let (da, db) = if slot == 0 { (adj, zero) } else { (zero, adj) };
            let first = g.len();
            let part = chain(g, id, da, db);
            let sum = match adjoint.get(&c) {
                Some(&old) => g.add(old, part),
                None => part,
            };
            g.inherit_origin(first, id);
            adjoint.insert(c, sum);
        }
    }
    grad
}

/// Rows wider than this many coordinates (by [`Graph::deps`]'s range) are differentiated in
/// reverse mode by [`jacobian_rows`].
pub const REVERSE_MIN_WIDTH: usize = 16;

/// The Jacobian of `roots` in `q[0..n]`, row by row: a row whose coordinates span more than
/// [`REVERSE_MIN_WIDTH`] indices by reverse accumulation ([`reverse_gradient`], one pass), the
/// others by forward mode with one memo per coordinate shared across those rows (each visits
/// only the rows that may depend on it). Linear in the model's size for banded and for
/// dense-row models alike; small models (n <= 16) get exactly the forward-mode graph.
pub fn jacobian_rows(g: &mut Graph, roots: &[Id], n: usize) -> Vec<Vec<Id>> {
    let zero = g.constant(0.0);
    let mut forward: Vec<Option<Differ>> = (0..n).map(|_| None).collect();
    roots
        .iter()
        .map(|&r| {
            let deps = g.deps(r);
            if !deps.uses_coords() {
                return vec![zero; n];
            }
            if deps.width() > REVERSE_MIN_WIDTH {
                return reverse_gradient(g, r, n);
            }
            (0..n)
                .map(|k| {
                    if !deps.may_use_coord(k) {
                        return zero;
                    }
                    forward[k].get_or_insert_with(|| Differ::new(Wrt::Coord(k))).diff(g, r)
                })
                .collect()
        })
        .collect()
}

/// The gradient of `root` in the coordinates `q[0..n]`.
pub fn gradient(g: &mut Graph, root: Id, n: usize) -> Vec<Id> {
    (0..n).map(|k| Differ::new(Wrt::Coord(k)).diff(g, root)).collect()
}

/// The Jacobian of `roots` in the coordinates `q[0..n]`: `J[i][k] = d roots[i] / d q[k]`
/// (row-major, one row per root). Each column shares one memo across the rows.
pub fn jacobian(g: &mut Graph, roots: &[Id], n: usize) -> Vec<Vec<Id>> {
    let mut rows = vec![Vec::with_capacity(n); roots.len()];
    for k in 0..n {
        let mut differ = Differ::new(Wrt::Coord(k));
        for (row, &r) in rows.iter_mut().zip(roots) {
            row.push(differ.diff(g, r));
        }
    }
    rows
}

/// The derivatives of `roots` with respect to `wrt`, sharing one memo.
pub fn derivative(g: &mut Graph, roots: &[Id], wrt: Wrt) -> Vec<Id> {
    Differ::new(wrt).diff_all(g, roots)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluator::tape::{Env, Tape};
    use crate::symbolic::print::test_parse::parse;
    use crate::symbolic::print::{to_math, DefaultNames};

    const Q0: Wrt = Wrt::Coord(0);
    const Q1: Wrt = Wrt::Coord(1);
    const T: Wrt = Wrt::Time;
    const TOTAL: Wrt = Wrt::Total;

    /// Differentiates `expr` in each of `wrts` in turn.
    fn differentiate(g: &mut Graph, expr: &str, wrts: &[Wrt]) -> Id {
        let mut e = parse(g, expr);
        for &w in wrts {
            e = Differ::new(w).diff(g, e);
        }
        e
    }

    /// The derivative must be the very node the expected expression builds to.
    fn check_exact(expr: &str, wrts: &[Wrt], expected: &str) {
        let mut g = Graph::new();
        let d = differentiate(&mut g, expr, wrts);
        let want = parse(&mut g, expected);
        assert_eq!(d, want, "d/{wrts:?} {expr} = {}, expected {expected}", to_math(&g, d, &DefaultNames));
    }

    /// The derivative must equal the expected expression at several points.
    fn check_numeric(expr: &str, wrts: &[Wrt], expected: &str) {
        let mut g = Graph::new();
        let d = differentiate(&mut g, expr, wrts);
        let want = parse(&mut g, expected);
        assert_ne!(d, want, "{expr}: structurally equal, make the row exact");
        let tape = Tape::compile(&g, &[d, want]).unwrap();
        let points: [[f64; 3]; 4] =
            [[0.31, 0.47, 0.23], [0.12, -0.4, 0.6], [-0.55, 0.83, 1.7], [0.9, 0.05, -0.3]];
        let inputs = [[0.4, -0.2, 0.9], [1.1, 0.3, -0.6]];
        for (k, q) in points.iter().enumerate() {
            let env = Env {
                q,
                qd: &[0.3, -0.7, 1.1],
                t: 0.2 + 0.37 * k as f64,
                params: &[1.3, 0.7],
                inputs: &inputs,
            };
            let mut out = [0.0; 2];
            tape.eval(&env, &mut Vec::new(), &mut out);
            let [got, exp] = out;
            assert!(
                (got - exp).abs() <= 1e-12 * (1.0 + exp.abs()),
                "d/{wrts:?} {expr} at {q:?}: {got} ({}) vs {exp} ({expected})",
                to_math(&g, d, &DefaultNames)
            );
        }
    }

    /// Table rows `name: expression, [wrt, ...] => expected derivative;`.
    macro_rules! derivatives {
        ($check:ident: $($name:ident: $e:literal, [$($w:expr),+] => $want:literal;)*) => {$(
            #[test]
            fn $name() {
                $check($e, &[$($w),+], $want);
            }
        )*};
    }

    // Leaves and seeds.
    derivatives! { check_exact:
        constant: "3.5", [Q0] => "0";
        coord_self: "q0", [Q0] => "1";
        coord_other: "q1", [Q0] => "0";
        coord_in_time: "q2", [T] => "0";
        coord_total: "q2", [TOTAL] => "qd2";
        vel_partial: "qd0", [Q0] => "0";
        vel_time: "qd0", [T] => "0";
        vel_total_is_constant: "qd0", [TOTAL] => "0";
        param: "p0", [T] => "0";
        time_partial: "t", [T] => "1";
        time_total: "t", [TOTAL] => "1";
        time_in_coord: "t", [Q0] => "0";
        input_in_coord: "u0", [Q0] => "0";
        input_time: "u0", [T] => "u0'";
        input_time_bumps_order: "u0'", [T] => "u0''";
        input_total: "u1", [TOTAL] => "u1'";
        input_twice: "u3", [T, T] => "u3''";
    }

    // Operations.
    derivatives! { check_exact:
        add: "q0 + q1", [Q0] => "1";
        add_const: "q0 + 2", [Q0] => "1";
        sub: "q1 - q0", [Q0] => "-1";
        neg: "-q0", [Q0] => "-1";
        neg_of_function: "-sin(q0)", [Q0] => "-cos(q0)";
        mul: "q0*q1", [Q0] => "q1";
        mul_param: "p0*q0", [Q0] => "p0";
        product_rule: "q0*sin(q0)", [Q0] => "sin(q0) + q0*cos(q0)";
        scaled_square: "3*q0^2", [Q0] => "6*q0";
        div_numerator: "q0/q1", [Q0] => "1/q1";
        div_by_const: "q0/3", [Q0] => "1/3";
        div_by_two: "q0/2", [Q0] => "0.5";
        div_reciprocal: "1/q0", [Q0] => "-1/q0/q0";
        div_quotient: "q1/q0", [Q0] => "-(q1/q0/q0)";
        powi: "q0^3", [Q0] => "3*q0^2";
        powi_negative: "q0^(-2)", [Q0] => "-2*q0^(-3)";
        powi_chain: "sin(q0)^2", [Q0] => "2*sin(q0)*cos(q0)";
        pow_fractional: "q0^0.5", [Q0] => "0.5*q0^(-0.5)";
        pow_param_exponent: "q0^p0", [Q0] => "p0*q0^(p0 - 1)";
        pow_const_base: "2^q0", [Q0] => "2^q0*ln(2)";
        pow_general: "q0^q0", [Q0] => "q0^q0*(ln(q0) + 1)";
        pow_general_both: "q1^q0", [Q0] => "q1^q0*ln(q1)";
        sin: "sin(q0)", [Q0] => "cos(q0)";
        cos: "cos(q0)", [Q0] => "-sin(q0)";
        tan: "tan(q0)", [Q0] => "1 + tan(q0)^2";
        asin: "asin(q0)", [Q0] => "1/sqrt(1 - q0^2)";
        acos: "acos(q0)", [Q0] => "-1/sqrt(1 - q0^2)";
        atan: "atan(q0)", [Q0] => "1/(1 + q0^2)";
        sqrt: "sqrt(q0)", [Q0] => "1/(2*sqrt(q0))";
        exp: "exp(q0)", [Q0] => "exp(q0)";
        ln: "ln(q0)", [Q0] => "1/q0";
        atan2_y: "atan2(q0, q1)", [Q0] => "q1/(q0^2 + q1^2)";
        atan2_x: "atan2(q0, q1)", [Q1] => "-q0/(q0^2 + q1^2)";
        hypot: "hypot(q0, q1)", [Q0] => "q0/hypot(q0, q1)";
        hypot_both: "hypot(q0, q0^2)", [Q0] => "(q0 + 2*q0^3)/hypot(q0, q0^2)";
    }

    // Chain rule, time through the inputs, total derivatives.
    derivatives! { check_exact:
        chain_linear: "sin(2*q0 + 1)", [Q0] => "2*cos(2*q0 + 1)";
        chain_nested: "exp(sin(q0))", [Q0] => "exp(sin(q0))*cos(q0)";
        chain_ln: "ln(q0^2 + 1)", [Q0] => "2*q0/(q0^2 + 1)";
        chain_sqrt: "sqrt(q0^2 + q1^2)", [Q1] => "2*q1/(2*sqrt(q0^2 + q1^2))";
        chain_atan: "atan(3*q0)", [Q0] => "3/(1 + (3*q0)^2)";
        chain_tan: "tan(q0^2)", [Q0] => "(1 + tan(q0^2)^2)*(2*q0)";
        independent_subtree: "sin(q1)*cos(q1) + q0", [Q0] => "1";
        time_through_input: "sin(u0)", [T] => "cos(u0)*u0'";
        time_product: "u0*t", [T] => "u0 + t*u0'";
        time_fixed_q: "q0*t", [T] => "q0";
        time_fixed_qd: "qd0*t", [T] => "qd0";
        time_second: "u0^2", [T, T] => "2*(u0'^2 + u0*u0'')";
        time_then_coord: "q0*sin(u0)", [T, Q0] => "cos(u0)*u0'";
        total_chain: "sin(q0)*u0", [TOTAL] => "cos(q0)*qd0*u0 + sin(q0)*u0'";
        total_twice: "q0^2", [TOTAL, TOTAL] => "2*qd0^2";
        total_twice_vel_constant: "qd0*q0", [TOTAL, TOTAL] => "0";
        total_of_time: "t^3 + q1", [TOTAL] => "3*t^2 + qd1";
        exp_of_input: "exp(u0*q0)", [T] => "q0*u0'*exp(u0*q0)";
        hypot_chain: "hypot(sin(q0), 2*q1)", [Q0] => "sin(q0)*cos(q0)/hypot(sin(q0), 2*q1)";
        ln_second: "ln(q0^2 + 1)", [Q0, Q1] => "0";
        pow_general_chain: "(q0 + 2)^(q1*q0)", [Q0]
            => "(q0 + 2)^(q1*q0)*(q1*ln(q0 + 2) + q1*q0/(q0 + 2))";
        tan_second: "tan(q0)", [Q0, Q0] => "2*tan(q0)*(1 + tan(q0)^2)";
        acos_chain: "acos(q0^2)", [Q0] => "-2*q0/sqrt(1 - q0^4)";
    }

    // Rows whose simplified form differs from the written one: compared by value.
    derivatives! { check_numeric:
        num_asin_chain: "asin(q0*q1)", [Q1] => "q0/sqrt(1 - q0^2*q1^2)";
        num_atan2_functions: "atan2(sin(q0), q1 + cos(q0))", [Q0]
            => "(1 + q1*cos(q0))/(1 + q1^2 + 2*q1*cos(q0))";
        num_quotient_rule: "sin(q0)/(q0 + 2)", [Q0]
            => "(cos(q0)*(q0 + 2) - sin(q0))/(q0 + 2)^2";
        num_total_gamma: "cos(q0 + q1)*u0", [TOTAL, TOTAL]
            => "-cos(q0 + q1)*(qd0 + qd1)^2*u0 - 2*sin(q0 + q1)*(qd0 + qd1)*u0' + cos(q0 + q1)*u0''";
        num_sqrt_second: "sqrt(q0 + 2)", [Q0, Q0] => "-1/(4*(q0 + 2)^1.5)";
    }

    #[test]
    fn memo_is_shared_across_roots() {
        let mut g = Graph::new();
        let a = parse(&mut g, "sin(q0)*cos(q1)");
        let b = parse(&mut g, "sin(q0)*cos(q1) + q0");
        let mut d = Differ::new(Q0);
        let da = d.diff(&mut g, a);
        let before = g.len();
        let db = d.diff(&mut g, b);
        assert_eq!(g.len(), before + 1, "d(a + q0) = da + 1 is new only by one node");
        let _ = db;
        let da2 = d.diff(&mut g, a);
        assert_eq!(da, da2);
    }

    #[test]
    fn jacobian_and_gradient_agree() {
        let mut g = Graph::new();
        let r0 = parse(&mut g, "q0*cos(q1) - p0");
        let r1 = parse(&mut g, "q0*sin(q1) + q2^2");
        let j = jacobian(&mut g, &[r0, r1], 3);
        assert_eq!(j.len(), 2);
        assert_eq!(j[0], gradient(&mut g, r0, 3));
        assert_eq!(j[1], gradient(&mut g, r1, 3));
        assert_eq!(j[0][2], g.constant(0.0));
        assert_eq!(j[1][2], parse(&mut g, "2*q2"));
        assert_eq!(derivative(&mut g, &[r0], Wrt::Total)[0], {
            parse(&mut g, "qd0*cos(q1) - q0*(sin(q1)*qd1)")
        });
    }

    /// A row that does not involve the variable is answered without a traversal or new
    /// nodes; one that does is differentiated without visiting its unrelated parts.
    #[test]
    fn unrelated_parts_are_not_visited() {
        let mut g = Graph::new();
        // a long chain in q1 (100 levels) beside a short term in q0
        let mut chain = g.coord(1);
        for _ in 0..100 {
            let s = g.func(Func::Sin, chain);
            chain = g.add(s, chain);
        }
        let q0 = g.coord(0);
        let c = g.func(Func::Cos, q0);
        let row = g.mul(c, chain);
        let zero = g.constant(0.0);
        let before = g.len();
        let mut d2 = Differ::new(Wrt::Coord(2));
        assert_eq!(d2.diff(&mut g, row), zero);
        assert_eq!(g.len(), before);
        assert!(d2.memo.is_empty());
        let mut d0 = Differ::new(Wrt::Coord(0));
        let d = d0.diff(&mut g, row);
        // visited: the row, cos(q0) and q0 (the chain is independent of q0)
        assert_eq!(d0.memo.len(), 3);
        let s = g.func(Func::Sin, q0);
        let expected = g.mul(s, chain);
        assert_eq!(d, g.neg(expected));
        // time: nothing here depends on it
        assert_eq!(Differ::new(Wrt::Time).diff(&mut g, row), zero);
    }

    /// Reverse accumulation gives the same gradient as forward mode, numerically, for every
    /// kind of node, including a child used in both slots (`hypot(x, x)`, `x ^ x`).
    #[test]
    fn reverse_and_forward_gradients_agree() {
        let mut g = Graph::new();
        let exprs = [
            "sin(q0*q1) + q2/(1 + q0^2) - atan2(q1, q2) + hypot(q0, q0)",
            "exp(q0 - q2)*ln(q1) + sqrt(q0 + 2)*tan(q2) + q0^q1 + q1^q1 + asin(q2/3) - acos(q0/3) + atan(q1)",
            "-(q0*q1*q2) + 2*q0 + p0*q1 + u0*q2",
        ];
        for src in exprs {
            let e = parse(&mut g, src);
            let rev = reverse_gradient(&mut g, e, 3);
            let fwd = gradient(&mut g, e, 3);
            let mut roots = rev.clone();
            roots.extend(&fwd);
            let tape = Tape::compile(&g, &roots).unwrap();
            let mut out = [0.0; 6];
            let inputs = [[0.4, -0.2, 0.9]];
            let env = Env { q: &[0.31, 0.47, 0.23], qd: &[], t: 0.0, params: &[1.3], inputs: &inputs };
            tape.eval(&env, &mut Vec::new(), &mut out);
            for k in 0..3 {
                let (r, f) = (out[k], out[3 + k]);
                assert!((r - f).abs() <= 1e-14 * (1.0 + f.abs()), "{src}: d/dq{k} reverse {r}, forward {f}");
            }
        }
        // nothing to differentiate: zeros, no traversal
        let p = parse(&mut g, "p0*t");
        let zero = g.constant(0.0);
        assert_eq!(reverse_gradient(&mut g, p, 2), vec![zero; 2]);
    }

    /// The rows of a chain: a wide row goes in reverse (one pass), a narrow one forward; both
    /// give what forward mode gives for every column.
    #[test]
    fn jacobian_rows_match_forward_mode() {
        let mut g = Graph::new();
        let n = 40;
        let mut x = g.constant(0.0);
        for k in 0..n {
            let q = g.coord(k);
            let c = g.func(Func::Cos, q);
            x = g.add(x, c);
        }
        let narrow = parse(&mut g, "q3*sin(q4)");
        let rows = jacobian_rows(&mut g, &[x, narrow], n);
        let fwd = jacobian(&mut g, &[x, narrow], n);
        let flat: Vec<Id> = rows.iter().chain(&fwd).flatten().copied().collect();
        let tape = Tape::compile(&g, &flat).unwrap();
        let q: Vec<f64> = (0..n).map(|k| 0.1 * k as f64 - 1.0).collect();
        let mut out = vec![0.0; flat.len()];
        tape.eval(&Env { q: &q, qd: &[], t: 0.0, params: &[], inputs: &[] }, &mut Vec::new(), &mut out);
        let (a, b) = out.split_at(2 * n);
        assert_eq!(a, b);
        assert_eq!(a[7], -q[7].sin());
    }
}
