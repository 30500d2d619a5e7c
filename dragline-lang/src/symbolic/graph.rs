//! The hash-consed expression graph.
//!
//! Every expression lives in one flat arena; a node's children always come before it (their
//! `Id`s are smaller), so the arena is already in topological order. Building a node that exists
//! returns the existing `Id`: equal subexpressions are shared, which is the common-subexpression
//! elimination every back end inherits. The constructors simplify locally (constant folding,
//! neutral elements, canonical operand order), so a derivative never carries `0 * x` or `x + 0`.
//!
//! # Simplification rules
//!
//! Each rule is a few lines in its constructor, with a comment. All are local (they look at
//! most two levels down) and predictable:
//! - constants fold when the result is finite; `sqrt(-1)`, `ln(0)`, `1/0` stay symbolic so the
//!   evaluator can report them;
//! - neutral and absorbing elements: `x + 0`, `x - 0`, `0 - x = -x`, `1 * x`, `-1 * x = -x`,
//!   `0 * x = 0`, `0 / x = 0`, `x / 1`, `x / -1`, `x ^ 0 = 1`, `x ^ 1`, `1 ^ x = 1`,
//!   `x - x = 0`, `x / x = 1`;
//! - signs move outward or vanish: `--x = x`, `-(a - b) = b - a`, `a + (-b) = a - b`,
//!   `a - (-b) = a + b`, `(-a) b = -(a b)`, `(-a) / b = -(a / b)`, `(-x)^n` for integer `n`,
//!   `sin(-x) = -sin(x)` (odd functions), `cos(-x) = cos(x)`, `hypot(-a, b) = hypot(a, b)`,
//!   `-(c x) = (-c) x`, `a + (-c) x = a - c x`;
//! - sums keep at most one constant term, last: `c + x = x + c`, `x - c = x + (-c)`,
//!   `(x + c1) + c2 = x + (c1 + c2)`, `(x + c) + y = (x + y) + c`, `c1 - (x + c2) = (c1 - c2) - x`,
//!   ..., so `sin(1.57 + q4 + q5)` is `sin((q4 + q5) + 1.57)`;
//! - products keep at most one constant factor, first: `x c = c x`, `c1 (c2 x) = (c1 c2) x`,
//!   `(c x) y = c (x y)`, `x / c = (1/c) x` when that is exact (`c` a power of two);
//! - like terms and powers: `k1 x + k2 x = (k1 + k2) x` (so `x + x = 2 x`), likewise `-`;
//!   `x^n x^m = x^(n + m)` and `(x^n)^m = x^(n m)` for integers (so `x x = x^2`);
//! - commutative operands are ordered by `Id`.
//!
//! Soundness: where the original expression is defined (finite), a rule never changes its
//! value beyond rounding. Exact rules only move signs or reorder commutative operands;
//! those that reassociate (`c1 (c2 x)`, constants collected in sums, `x^n x^m`) may change the
//! last bits. Two accepted exceptions: `0 * x = 0`, `x - x = 0` and `x / x = 1` also where `x`
//! is infinite or NaN (or 0 for the quotient); and the sign of a zero is not kept
//! (`-0.0` is stored as `0.0`), which matters only to `atan2(±0, x < 0)` and `1 / ±0`. Not
//! simplified on purpose: `sqrt(x^2)` (it is `|x|`), `(x^0.5)^2` (undefined for `x < 0`),
//! `x^0.5` to `sqrt(x)` (a different rounding), cancellation such as `(x + y) - y`.

use crate::syntax::span::Span;
use std::collections::HashMap;

/// A node's index in its [`Graph`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Id(pub u32);

impl Id {
    /// The index as `usize`.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Unary functions of the language.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Func {
    /// sine
    Sin,
    /// cosine
    Cos,
    /// tangent
    Tan,
    /// arc sine
    Asin,
    /// arc cosine
    Acos,
    /// arc tangent
    Atan,
    /// square root
    Sqrt,
    /// e^x
    Exp,
    /// natural logarithm
    Ln,
}

impl Func {
    /// Every function, for tables and tests.
    pub const ALL: [Func; 9] = [
        Func::Sin,
        Func::Cos,
        Func::Tan,
        Func::Asin,
        Func::Acos,
        Func::Atan,
        Func::Sqrt,
        Func::Exp,
        Func::Ln,
    ];

    /// The function's name in `.loop` syntax, which is also the name of Rust's `f64` method.
    pub fn name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Asin => "asin",
            Func::Acos => "acos",
            Func::Atan => "atan",
            Func::Sqrt => "sqrt",
            Func::Exp => "exp",
            Func::Ln => "ln",
        }
    }

    /// Looks a function up by its `.loop` name.
    pub fn from_name(name: &str) -> Option<Func> {
        Func::ALL.into_iter().find(|f| f.name() == name)
    }

    /// Evaluates the function.
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Func::Sin => x.sin(),
            Func::Cos => x.cos(),
            Func::Tan => x.tan(),
            Func::Asin => x.asin(),
            Func::Acos => x.acos(),
            Func::Atan => x.atan(),
            Func::Sqrt => x.sqrt(),
            Func::Exp => x.exp(),
            Func::Ln => x.ln(),
        }
    }
}

/// One node. Leaves name the quantities a model is evaluated at.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A constant, stored as `f64` bits so nodes hash (`-0.0` is stored as `0.0`). The
    /// simplifying constructors never fold to a non-finite value; only an explicit
    /// [`Graph::constant`] call can intern one.
    Const(u64),
    /// Time `t`.
    Time,
    /// Unknown coordinate `q[i]`.
    Coord(u32),
    /// Coordinate velocity `qd[i]` (a constant as far as partial derivatives go).
    Vel(u32),
    /// Parameter `p[i]`.
    Param(u32),
    /// Input `i`'s `order`-th time derivative (`order` 0 is the value).
    Input {
        /// Input index (all inputs, file order).
        index: u32,
        /// Derivative order.
        order: u8,
    },
    /// `a + b`
    Add(Id, Id),
    /// `a - b`
    Sub(Id, Id),
    /// `a * b`
    Mul(Id, Id),
    /// `a / b`
    Div(Id, Id),
    /// `-a`
    Neg(Id),
    /// `a ^ b`
    Pow(Id, Id),
    /// `f(a)`
    Func(Func, Id),
    /// `atan2(y, x)`
    Atan2(Id, Id),
    /// `hypot(a, b) = sqrt(a^2 + b^2)`
    Hypot(Id, Id),
}

impl Node {
    /// The children of this node, in order.
    pub fn children(&self) -> impl Iterator<Item = Id> {
        let (a, b) = match *self {
            Node::Add(a, b)
            | Node::Sub(a, b)
            | Node::Mul(a, b)
            | Node::Div(a, b)
            | Node::Pow(a, b)
            | Node::Atan2(a, b)
            | Node::Hypot(a, b) => (Some(a), Some(b)),
            Node::Neg(a) | Node::Func(_, a) => (Some(a), None),
            _ => (None, None),
        };
        a.into_iter().chain(b)
    }

    /// True for leaves (constants, time, coordinates, velocities, parameters, inputs).
    pub fn is_leaf(&self) -> bool {
        self.children().next().is_none()
    }

    /// The same node with each child replaced by `f(child)` (leaves are returned unchanged).
    pub fn map_children(self, mut f: impl FnMut(Id) -> Id) -> Node {
        match self {
            Node::Add(a, b) => Node::Add(f(a), f(b)),
            Node::Sub(a, b) => Node::Sub(f(a), f(b)),
            Node::Mul(a, b) => Node::Mul(f(a), f(b)),
            Node::Div(a, b) => Node::Div(f(a), f(b)),
            Node::Pow(a, b) => Node::Pow(f(a), f(b)),
            Node::Atan2(a, b) => Node::Atan2(f(a), f(b)),
            Node::Hypot(a, b) => Node::Hypot(f(a), f(b)),
            Node::Neg(a) => Node::Neg(f(a)),
            Node::Func(g, a) => Node::Func(g, f(a)),
            leaf => leaf,
        }
    }
}

/// What a node can depend on, summarized when it is built: the range of coordinate indices
/// below it, a 64-bit mask of those indices modulo 64, and whether time (or an input) is below
/// it. The summary may over-approximate (the mask and the range are a superset of the true
/// set) but never misses a dependency, so a derivative pass can skip, as identically zero,
/// every node that cannot depend on its variable: the Jacobian of a sparse model costs
/// what its nonzeros cost, not m x n traversals.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Deps {
    lo: u32,
    hi: u32,
    mask: u64,
    time: bool,
}

impl Deps {
    /// Depends on nothing (constants, parameters, velocities).
    pub const NONE: Deps = Deps { lo: u32::MAX, hi: 0, mask: 0, time: false };

    fn coord(i: u32) -> Deps {
        Deps { lo: i, hi: i, mask: 1 << (i % 64), time: false }
    }

    fn union(self, other: Deps) -> Deps {
        Deps {
            lo: self.lo.min(other.lo),
            hi: self.hi.max(other.hi),
            mask: self.mask | other.mask,
            time: self.time || other.time,
        }
    }

    /// False if the node certainly does not depend on coordinate `k`.
    pub fn may_use_coord(self, k: usize) -> bool {
        let k32 = k as u32;
        k <= u32::MAX as usize && self.lo <= k32 && k32 <= self.hi && self.mask & (1 << (k % 64)) != 0
    }

    /// How many coordinate indices the node's range spans (0 if it uses none).
    pub fn width(self) -> usize {
        if self.uses_coords() {
            (self.hi - self.lo) as usize + 1
        } else {
            0
        }
    }

    /// False if the node depends on no coordinate at all.
    pub fn uses_coords(self) -> bool {
        self.mask != 0
    }

    /// False if the node certainly depends on neither time nor any input.
    pub fn may_use_time(self) -> bool {
        self.time
    }
}

/// The arena of hash-consed nodes.
#[derive(Clone, Debug, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    /// What each node may depend on (see [`Deps`]), parallel to `nodes`.
    deps: Vec<Deps>,
    index: HashMap<Node, Id>,
    /// Where in the `.loop` source each node comes from (the first expression that built it;
    /// derived nodes inherit the span of the node they were derived from), for run-time
    /// domain errors that point at the file.
    origins: Vec<Option<Span>>,
}

fn bits(x: f64) -> u64 {
    if x == 0.0 {
        0.0f64.to_bits()
    } else {
        x.to_bits()
    }
}

/// Largest integer exponent the power rules produce (keeps `powi`'s `i32` in range).
const MAX_INT_EXPONENT: f64 = i32::MAX as f64;

/// True if `x` is an integer usable as a `powi` exponent.
fn is_int_exponent(x: f64) -> bool {
    x.fract() == 0.0 && x.abs() <= MAX_INT_EXPONENT
}

/// `1 / c` if dividing by `c` is exactly multiplying by it (`c` a power of two with an exactly
/// representable reciprocal).
fn exact_reciprocal(c: f64) -> Option<f64> {
    const MANTISSA: u64 = (1 << 52) - 1;
    let r = 1.0 / c;
    (c.is_normal() && c.to_bits() & MANTISSA == 0 && r.is_finite() && r != 0.0 && 1.0 / r == c).then_some(r)
}

impl Graph {
    /// An empty graph.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// True if there are no nodes.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The node behind `id`.
    pub fn node(&self, id: Id) -> Node {
        self.nodes[id.index()]
    }

    /// Every node, in topological order (children first).
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// What node `id` may depend on (a cheap over-approximation, see [`Deps`]).
    pub fn deps(&self, id: Id) -> Deps {
        self.deps[id.index()]
    }

    /// The node's value if it is a constant.
    pub fn as_const(&self, id: Id) -> Option<f64> {
        match self.node(id) {
            Node::Const(b) => Some(f64::from_bits(b)),
            _ => None,
        }
    }

    /// True if `id` is the constant `value`.
    pub fn is_const(&self, id: Id, value: f64) -> bool {
        self.as_const(id) == Some(value)
    }

    /// Interns `node` as it is (no simplification). Children must already exist.
    pub fn intern(&mut self, node: Node) -> Id {
        if let Some(&id) = self.index.get(&node) {
            return id;
        }
        debug_assert!(node.children().all(|c| c.index() < self.nodes.len()));
        let id = Id(self.nodes.len() as u32);
        let deps = match node {
            Node::Coord(i) => Deps::coord(i),
            Node::Time | Node::Input { .. } => Deps { time: true, ..Deps::NONE },
            _ => node.children().fold(Deps::NONE, |d, c| d.union(self.deps[c.index()])),
        };
        self.deps.push(deps);
        self.nodes.push(node);
        self.origins.push(None);
        self.index.insert(node, id);
        id
    }

    /// The source span node `id` was first built from, if known.
    pub fn origin(&self, id: Id) -> Option<Span> {
        self.origins.get(id.index()).copied().flatten()
    }

    /// Gives every node from index `first` on that has no origin yet the span `span`.
    pub fn mark_origin(&mut self, first: usize, span: Span) {
        for o in self.origins.iter_mut().skip(first) {
            o.get_or_insert(span);
        }
    }

    /// Gives every node from index `first` on that has no origin the origin of `from`.
    pub fn inherit_origin(&mut self, first: usize, from: Id) {
        if let Some(span) = self.origin(from) {
            self.mark_origin(first, span);
        }
    }

    /// Builds `node` through the simplifying constructor of its kind (leaves are interned).
    pub fn build(&mut self, node: Node) -> Id {
        match node {
            Node::Const(b) => self.constant(f64::from_bits(b)),
            Node::Add(a, b) => self.add(a, b),
            Node::Sub(a, b) => self.sub(a, b),
            Node::Mul(a, b) => self.mul(a, b),
            Node::Div(a, b) => self.div(a, b),
            Node::Neg(a) => self.neg(a),
            Node::Pow(a, b) => self.pow(a, b),
            Node::Func(f, a) => self.func(f, a),
            Node::Atan2(y, x) => self.atan2(y, x),
            Node::Hypot(a, b) => self.hypot(a, b),
            leaf => self.intern(leaf),
        }
    }

    /// A constant. A non-finite value is kept (the caller reports it); NaN is interned as-is.
    pub fn constant(&mut self, x: f64) -> Id {
        self.intern(Node::Const(bits(x)))
    }

    /// Time.
    pub fn time(&mut self) -> Id {
        self.intern(Node::Time)
    }

    /// Coordinate `i`.
    pub fn coord(&mut self, i: usize) -> Id {
        self.intern(Node::Coord(i as u32))
    }

    /// Velocity of coordinate `i`.
    pub fn vel(&mut self, i: usize) -> Id {
        self.intern(Node::Vel(i as u32))
    }

    /// Parameter `i`.
    pub fn param(&mut self, i: usize) -> Id {
        self.intern(Node::Param(i as u32))
    }

    /// Input `i`, derivative `order`.
    pub fn input(&mut self, i: usize, order: u8) -> Id {
        self.intern(Node::Input { index: i as u32, order })
    }

    /// Folds a finite constant result; `None` keeps the symbolic node (so a domain error such
    /// as `sqrt(-1)` is not folded away into a NaN constant).
    fn folded(&mut self, value: f64) -> Option<Id> {
        value.is_finite().then(|| self.constant(value))
    }

    /// `e` as `x + c` (`Add(x, Const c)`, returns `(x, false, c)`) or `c - x`
    /// (`Sub(Const c, x)`, returns `(x, true, c)`): the constant offset of a sum.
    fn offset_split(&self, e: Id) -> Option<(Id, bool, Id)> {
        match self.node(e) {
            Node::Add(x, c) if self.as_const(c).is_some() && self.as_const(x).is_none() => {
                Some((x, false, c))
            }
            Node::Sub(c, x) if self.as_const(c).is_some() && self.as_const(x).is_none() => Some((x, true, c)),
            _ => None,
        }
    }

    /// `e` as `k * x` with a constant `k` (`k = 1` when `e` has no constant factor).
    fn coef_split(&self, e: Id) -> (f64, Id) {
        match self.node(e) {
            Node::Mul(c, x) => match self.as_const(c) {
                Some(k) => (k, x),
                None => (1.0, e),
            },
            _ => (1.0, e),
        }
    }

    /// `e` as `x ^ n` with a constant integer `n` (`n = 1` when `e` is no such power).
    fn pow_split(&self, e: Id) -> (Id, f64) {
        if let Node::Pow(x, n) = self.node(e) {
            if let Some(n) = self.as_const(n).filter(|&n| is_int_exponent(n)) {
                return (x, n);
            }
        }
        (e, 1.0)
    }

    /// `k * x` for a constant `k < 0`: returns `(-k, x)`.
    fn negative_multiple(&self, e: Id) -> Option<(f64, Id)> {
        match self.coef_split(e) {
            (k, x) if k < 0.0 && x != e => Some((-k, x)),
            _ => None,
        }
    }

    /// `a + b`
    ///
    /// Canonical form: a constant term comes last (`x + c`) and at most one constant term
    /// survives in a sum; otherwise operands are ordered by `Id`.
    pub fn add(&mut self, a: Id, b: Id) -> Id {
        match (self.as_const(a), self.as_const(b)) {
            (Some(x), Some(y)) => {
                // 2 + 3 = 5 (a non-finite result stays symbolic)
                return match self.folded(x + y) {
                    Some(id) => id,
                    None => self.intern(Node::Add(a, b)),
                };
            }
            // 0 + b = b
            (Some(0.0), None) => return b,
            // c + x = x + c
            (Some(_), None) => return self.add(b, a),
            (None, Some(c)) => {
                // x + 0 = x
                if c == 0.0 {
                    return a;
                }
                match self.node(a) {
                    // (x + c1) + c = x + (c1 + c)
                    Node::Add(x, c1) => {
                        if let Some(k) = self.as_const(c1).and_then(|v| self.folded(v + c)) {
                            return self.add(x, k);
                        }
                    }
                    // (c1 - x) + c = (c1 + c) - x
                    Node::Sub(c1, x) => {
                        if let Some(k) = self.as_const(c1).and_then(|v| self.folded(v + c)) {
                            return self.sub(k, x);
                        }
                    }
                    // -x + c = c - x
                    Node::Neg(x) => return self.sub(b, x),
                    _ => {}
                }
                return self.intern(Node::Add(a, b));
            }
            (None, None) => {}
        }
        // constants float out of sums: (x + c) + b = (x + b) + c, (c - x) + b = (b - x) + c
        if let Some((x, negated, c)) = self.offset_split(a) {
            let r = if negated { self.sub(b, x) } else { self.add(x, b) };
            return self.add(r, c);
        }
        if let Some((y, negated, c)) = self.offset_split(b) {
            let r = if negated { self.sub(a, y) } else { self.add(a, y) };
            return self.add(r, c);
        }
        // a + (-b) = a - b; (-a) + b = b - a
        if let Node::Neg(nb) = self.node(b) {
            return self.sub(a, nb);
        }
        if let Node::Neg(na) = self.node(a) {
            return self.sub(b, na);
        }
        // a + (-k) * y = a - k * y (exact: only a sign moves)
        if let Some((k, y)) = self.negative_multiple(b) {
            let kc = self.constant(k);
            let m = self.mul(kc, y);
            return self.sub(a, m);
        }
        if let Some((k, x)) = self.negative_multiple(a) {
            let kc = self.constant(k);
            let m = self.mul(kc, x);
            return self.sub(b, m);
        }
        // like terms: k1 x + k2 x = (k1 + k2) x (includes x + x = 2 x)
        let ((ka, xa), (kb, xb)) = (self.coef_split(a), self.coef_split(b));
        if xa == xb {
            if let Some(k) = self.folded(ka + kb) {
                return self.mul(k, xa);
            }
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Add(a, b))
    }

    /// `a - b`
    ///
    /// Canonical form: `x - c` becomes `x + (-c)`; `c - x` is kept (the constant first).
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        // x - x = 0 (wrong only where x is not finite)
        if a == b {
            return self.constant(0.0);
        }
        match (self.as_const(a), self.as_const(b)) {
            (Some(x), Some(y)) => {
                return match self.folded(x - y) {
                    Some(id) => id,
                    None => self.intern(Node::Sub(a, b)),
                };
            }
            // x - 0 = x
            (None, Some(0.0)) => return a,
            // x - c = x + (-c) (exact)
            (None, Some(c)) => {
                let nc = self.constant(-c);
                return self.add(a, nc);
            }
            // 0 - b = -b
            (Some(0.0), None) => return self.neg(b),
            _ => {}
        }
        // a - (-b) = a + b
        if let Node::Neg(nb) = self.node(b) {
            return self.add(a, nb);
        }
        // a - (-k) * y = a + k * y
        if let Some((k, y)) = self.negative_multiple(b) {
            let kc = self.constant(k);
            let m = self.mul(kc, y);
            return self.add(a, m);
        }
        // constants float out: (x + c) - b = (x - b) + c, (c - x) - b = c - (x + b)
        if let Some((x, negated, c)) = self.offset_split(a) {
            return if negated {
                let s = self.add(x, b);
                self.sub(c, s)
            } else {
                let d = self.sub(x, b);
                self.add(d, c)
            };
        }
        // a - (y + c) = (a - y) + (-c), a - (c - y) = (a + y) + (-c)
        if let Some((y, negated, c)) = self.offset_split(b) {
            let r = if negated { self.add(a, y) } else { self.sub(a, y) };
            let v = self.as_const(c).unwrap_or(0.0);
            let nc = self.constant(-v);
            return self.add(r, nc);
        }
        // like terms: k1 x - k2 x = (k1 - k2) x
        let ((ka, xa), (kb, xb)) = (self.coef_split(a), self.coef_split(b));
        if xa == xb && self.as_const(xa).is_none() {
            if let Some(k) = self.folded(ka - kb) {
                return self.mul(k, xa);
            }
        }
        self.intern(Node::Sub(a, b))
    }

    /// `-a`
    pub fn neg(&mut self, a: Id) -> Id {
        if let Some(x) = self.as_const(a) {
            return self.constant(-x);
        }
        match self.node(a) {
            // --x = x
            Node::Neg(inner) => inner,
            // -(x - y) = y - x (exact)
            Node::Sub(x, y) => self.sub(y, x),
            // -(x + c) = (-c) - x (exact)
            Node::Add(x, c) if self.as_const(c).is_some() => {
                let nc = self.neg(c);
                self.sub(nc, x)
            }
            // -(c * x) = (-c) * x keeps constants in one place
            Node::Mul(c, x) if self.as_const(c).is_some() => {
                let nc = self.neg(c);
                self.mul(nc, x)
            }
            // -(c / x) = (-c) / x
            Node::Div(c, x) if self.as_const(c).is_some() => {
                let nc = self.neg(c);
                self.div(nc, x)
            }
            _ => self.intern(Node::Neg(a)),
        }
    }

    /// `a * b`
    ///
    /// Canonical form: a constant factor comes first (`c * x`) and at most one survives in a
    /// product; signs are pulled out (`-(x * y)`); otherwise operands are ordered by `Id`.
    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        // constants first
        if self.as_const(b).is_some() && self.as_const(a).is_none() {
            return self.mul(b, a);
        }
        match (self.as_const(a), self.as_const(b)) {
            (Some(x), Some(y)) => {
                return match self.folded(x * y) {
                    Some(id) => id,
                    None => self.intern(Node::Mul(a, b)),
                };
            }
            (Some(x), None) => {
                // 0 * x = 0 (accepted: wrong only where x is not finite)
                if x == 0.0 {
                    return a;
                }
                // 1 * x = x
                if x == 1.0 {
                    return b;
                }
                // -1 * x = -x
                if x == -1.0 {
                    return self.neg(b);
                }
                match self.node(b) {
                    // c1 * (c2 * y) = (c1 c2) * y
                    Node::Mul(c2, y) => {
                        if let Some(c) = self.as_const(c2).and_then(|v| self.folded(x * v)) {
                            return self.mul(c, y);
                        }
                    }
                    // c * (-y) = (-c) * y
                    Node::Neg(y) => {
                        let nc = self.constant(-x);
                        return self.mul(nc, y);
                    }
                    _ => {}
                }
                return self.intern(Node::Mul(a, b));
            }
            _ => {}
        }
        // (-x) * (-y) = x * y; (-x) * y = -(x * y)
        match (self.node(a), self.node(b)) {
            (Node::Neg(x), Node::Neg(y)) => return self.mul(x, y),
            (Node::Neg(x), _) => {
                let p = self.mul(x, b);
                return self.neg(p);
            }
            (_, Node::Neg(y)) => {
                let p = self.mul(a, y);
                return self.neg(p);
            }
            _ => {}
        }
        // constant factors float out: (c x) b = c (x b)
        let (c, x) = self.coef_split(a);
        if x != a {
            let p = self.mul(x, b);
            let c = self.constant(c);
            return self.mul(c, p);
        }
        let (c, y) = self.coef_split(b);
        if y != b {
            let p = self.mul(a, y);
            let c = self.constant(c);
            return self.mul(c, p);
        }
        // x^n * x^m = x^(n + m) for integers n, m (includes x * x = x^2)
        let ((xa, na), (xb, nb)) = (self.pow_split(a), self.pow_split(b));
        if xa == xb && is_int_exponent(na + nb) {
            let n = self.constant(na + nb);
            return self.pow(xa, n);
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Mul(a, b))
    }

    /// `a / b`
    pub fn div(&mut self, a: Id, b: Id) -> Id {
        match (self.as_const(a), self.as_const(b)) {
            (Some(x), Some(y)) => {
                return match self.folded(x / y) {
                    Some(id) => id,
                    None => self.intern(Node::Div(a, b)),
                };
            }
            // 0 / b = 0
            (Some(0.0), None) => return a,
            // a / 1 = a
            (None, Some(1.0)) => return a,
            // a / -1 = -a
            (None, Some(-1.0)) => return self.neg(a),
            // a / c = (1/c) * a when that is exact (c a power of two)
            (None, Some(c)) => {
                if let Some(r) = exact_reciprocal(c) {
                    let r = self.constant(r);
                    return self.mul(r, a);
                }
            }
            _ => {}
        }
        // a / a = 1 (wrong only where a is 0 or not finite)
        if a == b && self.as_const(a).is_none() {
            return self.constant(1.0);
        }
        // (-x) / y = -(x / y); x / (-y) = -(x / y) (exact)
        if let Node::Neg(x) = self.node(a) {
            let q = self.div(x, b);
            return self.neg(q);
        }
        if let Node::Neg(y) = self.node(b) {
            let q = self.div(a, y);
            return self.neg(q);
        }
        // (c x) / y = c (x / y), and x / (c y) = (1/c) (x / y) for exact reciprocals: the
        // constant factors meet and cancel (d sqrt(u) = 2 x x' / (2 sqrt(u)) loses its 2s)
        if let Node::Mul(c, x) = self.node(a) {
            if self.as_const(c).is_some() {
                let q = self.div(x, b);
                return self.mul(c, q);
            }
        }
        if let Node::Mul(c, y) = self.node(b) {
            if let Some(r) = self.as_const(c).and_then(exact_reciprocal) {
                let q = self.div(a, y);
                let r = self.constant(r);
                return self.mul(r, q);
            }
        }
        self.intern(Node::Div(a, b))
    }

    /// `a ^ b`
    pub fn pow(&mut self, a: Id, b: Id) -> Id {
        match (self.as_const(a), self.as_const(b)) {
            (Some(x), Some(y)) => {
                return match self.folded(x.powf(y)) {
                    Some(id) => id,
                    None => self.intern(Node::Pow(a, b)),
                };
            }
            // x^0 = 1 (as `powf` has it, for every x)
            (_, Some(0.0)) => return self.constant(1.0),
            // x^1 = x
            (_, Some(1.0)) => return a,
            // 1^b = 1 (as `powf` has it, for every b)
            (Some(1.0), _) => return a,
            _ => {}
        }
        if let Some(y) = self.as_const(b).filter(|&y| is_int_exponent(y)) {
            match self.node(a) {
                // (x ^ n) ^ m = x ^ (n m) for integers n, m (always valid then)
                Node::Pow(x, c1) => {
                    if let Some(v1) = self.as_const(c1).filter(|&v| is_int_exponent(v * y)) {
                        if v1.fract() == 0.0 {
                            let c = self.constant(v1 * y);
                            return self.pow(x, c);
                        }
                    }
                }
                // (-x)^n = x^n for even n, -(x^n) for odd n (exact)
                Node::Neg(x) => {
                    let p = self.pow(x, b);
                    return if y % 2.0 == 0.0 { p } else { self.neg(p) };
                }
                _ => {}
            }
        }
        self.intern(Node::Pow(a, b))
    }

    /// `f(a)`
    pub fn func(&mut self, f: Func, a: Id) -> Id {
        if let Some(x) = self.as_const(a) {
            if let Some(id) = self.folded(quarter_turn(f, x).unwrap_or_else(|| f.apply(x))) {
                return id;
            }
        }
        match (f, self.node(a)) {
            // odd and even symmetry keep one node for sin(-x) and sin(x)
            (Func::Sin | Func::Tan | Func::Asin | Func::Atan, Node::Neg(x)) => {
                let v = self.func(f, x);
                self.neg(v)
            }
            (Func::Cos, Node::Neg(x)) => self.func(f, x),
            _ => self.intern(Node::Func(f, a)),
        }
    }

    /// `atan2(y, x)`
    pub fn atan2(&mut self, y: Id, x: Id) -> Id {
        if let (Some(a), Some(b)) = (self.as_const(y), self.as_const(x)) {
            if let Some(id) = self.folded(a.atan2(b)) {
                return id;
            }
        }
        self.intern(Node::Atan2(y, x))
    }

    /// `hypot(a, b)`
    pub fn hypot(&mut self, a: Id, b: Id) -> Id {
        if let (Some(x), Some(y)) = (self.as_const(a), self.as_const(b)) {
            if let Some(id) = self.folded(x.hypot(y)) {
                return id;
            }
        }
        // hypot(-a, b) = hypot(a, b) (it takes absolute values)
        if let Node::Neg(x) = self.node(a) {
            return self.hypot(x, b);
        }
        if let Node::Neg(y) = self.node(b) {
            return self.hypot(a, y);
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Hypot(a, b))
    }

    /// Sum of many terms (0 for none).
    pub fn sum(&mut self, terms: impl IntoIterator<Item = Id>) -> Id {
        let zero = self.constant(0.0);
        terms.into_iter().fold(zero, |acc, t| self.add(acc, t))
    }
}

/// sin and cos of a whole number of quarter turns, as written (`pi/2`, `90 deg`: the constant
/// within rounding of k pi/2): exactly 0 or +-1. libm gives cos(pi/2) = 6.1e-17, a term that
/// angle addition would otherwise carry into the generated code.
fn quarter_turn(f: Func, x: f64) -> Option<f64> {
    use std::f64::consts::FRAC_PI_2;
    if !matches!(f, Func::Sin | Func::Cos) {
        return None;
    }
    let k = (x / FRAC_PI_2).round();
    let near = (x - k * FRAC_PI_2).abs() <= 4.0 * f64::EPSILON * x.abs().max(1.0);
    if !near || k.abs() > 1e6 {
        return None;
    }
    let quarter = (k as i64).rem_euclid(4) as usize;
    let (sin, cos) = ([0.0, 1.0, 0.0, -1.0][quarter], [1.0, 0.0, -1.0, 0.0][quarter]);
    Some(if f == Func::Sin { sin } else { cos })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quarter_turns_fold_exactly() {
        use std::f64::consts::{FRAC_PI_2, PI};
        let mut g = Graph::default();
        for (k, x) in [(0, 0.0), (1, FRAC_PI_2), (2, PI), (3, 1.5 * PI), (-1, -FRAC_PI_2), (5, 2.5 * PI)] {
            let c = g.constant(x);
            let (s, co) = (g.func(Func::Sin, c), g.func(Func::Cos, c));
            let want = (f64::from(k) * FRAC_PI_2).sin_cos();
            // exact zeros and units where libm leaves rounding (cos(pi/2) = 6.1e-17)
            assert_eq!(g.as_const(s), Some(want.0.round()), "sin({k} pi/2)");
            assert_eq!(g.as_const(co), Some(want.1.round()), "cos({k} pi/2)");
        }
        // other constants fold as libm has them
        let c = g.constant(1.0);
        let s = g.func(Func::Sin, c);
        assert_eq!(g.as_const(s), Some(1f64.sin()));
        let near = g.constant(FRAC_PI_2 + 1e-9);
        let cn = g.func(Func::Cos, near);
        assert_eq!(g.as_const(cn), Some((FRAC_PI_2 + 1e-9).cos()));
    }
    use crate::symbolic::print::test_parse::parse;
    use crate::symbolic::print::{to_math, DefaultNames};

    #[test]
    fn dependencies_are_summarized_and_never_missed() {
        let mut g = Graph::new();
        let e = parse(&mut g, "sin(q3)*q70 + p0*u0");
        let d = g.deps(e);
        for k in [3, 70] {
            assert!(d.may_use_coord(k));
        }
        // outside the range [3, 70], or off the mask (k mod 64 in {3, 6})
        for k in [0, 2, 4, 5, 66, 71, 1000] {
            assert!(!d.may_use_coord(k), "{k}");
        }
        // an over-approximation: 67 = 3 mod 64 lies in the range
        assert!(d.may_use_coord(67));
        assert!(d.uses_coords() && d.may_use_time());
        let p = parse(&mut g, "p0*p1 + 2");
        assert_eq!(g.deps(p), Deps::NONE);
        let v = parse(&mut g, "qd0*t");
        assert!(!g.deps(v).uses_coords() && g.deps(v).may_use_time());
    }

    /// `name: "input" => "printed form", ...;` builds each input through the constructors
    /// and checks how it prints; every failing row is reported at once.
    macro_rules! simplifies {
        ($($name:ident: $($input:literal => $want:literal),+ $(,)?;)*) => {$(
            #[test]
            fn $name() {
                let mut g = Graph::new();
                let mut failures = Vec::new();
                $(
                    let e = parse(&mut g, $input);
                    let got = to_math(&g, e, &DefaultNames);
                    if got != $want {
                        failures.push(format!("{} -> {got}, expected {}", $input, $want));
                    }
                )+
                assert!(failures.is_empty(), "\n{}", failures.join("\n"));
            }
        )*};
    }

    simplifies! {
        neutral_elements:
            "q0 + 0" => "q0",
            "0 + q0" => "q0",
            "q0 - 0" => "q0",
            "0 - q0" => "-q0",
            "q0*1" => "q0",
            "1*q0" => "q0",
            "q0*(-1)" => "-q0",
            "q0/1" => "q0",
            "q0/(-1)" => "-q0",
            "q0^1" => "q0",
            "q0^0" => "1",
            "1^q0" => "1",
            "0*q0" => "0",
            "q0*0" => "0",
            "0/q0" => "0";
        constant_folding:
            "2 + 3" => "5",
            "2*3 - 1" => "5",
            "2^0.5" => "1.4142135623730951",
            "sin(0)" => "0",
            "atan2(1, 1)*4" => "pi",
            "hypot(3, 4)" => "5";
        domain_errors_stay_symbolic:
            "sqrt(-1)" => "sqrt(-1)",
            "ln(0)" => "ln(0)",
            "1/0" => "1/0",
            "asin(2)" => "asin(2)",
            "(-8)^(1/3)" => "(-8)^0.3333333333333333",
            "sqrt(q0^2)" => "sqrt(q0^2)";
        signs:
            "--q0" => "q0",
            "-(q0 - q1)" => "q1 - q0",
            "-(q0 + q1)" => "-(q0 + q1)",
            "q0 - -q1" => "q0 + q1",
            "q0 + -q1" => "q0 - q1",
            "-q0 + q1" => "q1 - q0",
            "-q0*-q1" => "q0*q1",
            "q0*(-q1)" => "-(q0*q1)",
            "-q0/q1" => "-(q0/q1)",
            "q0/(-q1)" => "-(q0/q1)",
            "-(2/q0)" => "-2/q0",
            "-(3*q0)" => "-3*q0",
            "q0 + -2*q1" => "q0 - 2*q1",
            "q0 - -2*q1" => "q0 + 2*q1",
            "sin(-q0)" => "-sin(q0)",
            "cos(-q0)" => "cos(q0)",
            "hypot(-q0, q1)" => "hypot(q0, q1)",
            "(-q0)^2" => "q0^2",
            "(-q0)^3" => "-q0^3";
        sums_collect_constants:
            "1 + q0" => "q0 + 1",
            "q0 + 1 + 2" => "q0 + 3",
            "q0 - 2" => "q0 - 2",
            "q0 + 1 - 1" => "q0",
            "(q0 + 1.5) + q1" => "q0 + q1 + 1.5",
            "q0 + (q1 + 2) + 3" => "q0 + q1 + 5",
            "2 - (q0 + 3)" => "-1 - q0",
            "5 - (2 - q0)" => "q0 + 3",
            "(1 - q0) + 2" => "3 - q0",
            "-(q0 + 2)" => "-2 - q0",
            "-(2 - q0)" => "q0 - 2",
            "sin(1.57 + q4 + q5)" => "sin(q4 + q5 + 1.57)";
        like_terms:
            "q0 - q0" => "0",
            "q0 + q0" => "2*q0",
            "2*q0 + q0" => "3*q0",
            "2*q0 + 3*q0" => "5*q0",
            "3*q0 - q0" => "2*q0",
            "q0 - 3*q0" => "-2*q0",
            "q0 + q1 - q1" => "q0 + q1 - q1";
        products:
            "q0*3" => "3*q0",
            "2*(3*q0)" => "6*q0",
            "2*t*3" => "6*t",
            "(2*q0)*(3*q1)" => "6*(q0*q1)",
            "q0*p0*2" => "2*(q0*p0)",
            "q0/4" => "0.25*q0",
            "q0/0.5" => "2*q0",
            "q0/3" => "q0/3",
            "q0/q0" => "1",
            "q0*q0" => "q0^2",
            "q0^2*q0" => "q0^3",
            "q0^2*q0^(-2)" => "1",
            "(q0^2)^3" => "q0^6",
            "(q0^0.5)^2" => "(q0^0.5)^2";
    }

    #[test]
    fn commutative_operands_are_canonical() {
        let mut g = Graph::new();
        for (a, b) in [
            ("q0 + q1", "q1 + q0"),
            ("q0*q1", "q1*q0"),
            ("hypot(q0, q1)", "hypot(q1, q0)"),
            ("3 + q0", "q0 + 3"),
            ("q0*2", "2*q0"),
            ("q0 + q1 + 1", "1 + q1 + q0"),
        ] {
            assert_eq!(parse(&mut g, a), parse(&mut g, b), "{a} vs {b}");
        }
        assert_ne!(parse(&mut g, "q0 - q1"), parse(&mut g, "q1 - q0"));
        assert_ne!(parse(&mut g, "atan2(q0, q1)"), parse(&mut g, "atan2(q1, q0)"));
    }

    #[test]
    fn build_rebuilds_through_the_constructors() {
        let mut g = Graph::new();
        let x = g.coord(0);
        let zero = g.constant(0.0);
        assert_eq!(g.build(Node::Add(x, zero)), x);
        let raw = g.intern(Node::Add(x, zero));
        assert_ne!(raw, x);
        let mapped = g.node(raw).map_children(|c| if c == x { zero } else { c });
        assert_eq!(mapped, Node::Add(zero, zero));
        assert_eq!(g.build(mapped), zero);
        assert_eq!(g.build(Node::Const((-0.0f64).to_bits())), zero);
    }

    #[test]
    fn exact_reciprocals_only() {
        assert_eq!(exact_reciprocal(4.0), Some(0.25));
        assert_eq!(exact_reciprocal(-0.5), Some(-2.0));
        assert_eq!(exact_reciprocal(3.0), None);
        assert_eq!(exact_reciprocal(f64::MIN_POSITIVE / 4.0), None);
        assert_eq!(exact_reciprocal(2f64.powi(1023)), Some(2f64.powi(-1023)));
        for k in -1022..=1023 {
            let c = 2f64.powi(k);
            if let Some(r) = exact_reciprocal(c) {
                for x in [1.0, 3.7, -1e-300, 1e300, 5e-324] {
                    assert_eq!(x / c, x * r, "{x} / 2^{k}");
                }
            }
        }
    }
}
