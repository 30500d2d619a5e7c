//! The hash-consed expression graph.
//!
//! Every expression lives in one flat arena; a node's children always come before it (their
//! `Id`s are smaller), so the arena is already in topological order. Building a node that exists
//! returns the existing `Id`: equal subexpressions are shared, which is the common-subexpression
//! elimination every back end inherits. The constructors simplify locally (constant folding,
//! neutral elements, canonical operand order), so a derivative never carries `0 * x` or `x + 0`.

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

    /// The function's name in `.loop` syntax (and Rust's `f64` method name, but for `Ln`).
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
    /// A constant, stored as `f64` bits so nodes hash (`-0.0` is stored as `0.0`; never NaN).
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
}

/// The arena of hash-consed nodes.
#[derive(Clone, Debug, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    index: HashMap<Node, Id>,
}

fn bits(x: f64) -> u64 {
    if x == 0.0 {
        0.0f64.to_bits()
    } else {
        x.to_bits()
    }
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

    /// The node's value if it is a constant.
    pub fn as_const(&self, id: Id) -> Option<f64> {
        match self.node(id) {
            Node::Const(b) => Some(f64::from_bits(b)),
            _ => None,
        }
    }

    /// Interns `node` as it is (no simplification). Children must already exist.
    pub fn intern(&mut self, node: Node) -> Id {
        if let Some(&id) = self.index.get(&node) {
            return id;
        }
        debug_assert!(node.children().all(|c| c.index() < self.nodes.len()));
        let id = Id(self.nodes.len() as u32);
        self.nodes.push(node);
        self.index.insert(node, id);
        id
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

    /// `a + b`
    pub fn add(&mut self, a: Id, b: Id) -> Id {
        match (self.as_const(a), self.as_const(b)) {
            (Some(x), Some(y)) => {
                if let Some(id) = self.folded(x + y) {
                    return id;
                }
            }
            (Some(x), None) if x == 0.0 => return b,
            (None, Some(y)) if y == 0.0 => return a,
            _ => {}
        }
        // a + (-b) = a - b; (-a) + b = b - a
        if let Node::Neg(nb) = self.node(b) {
            return self.sub(a, nb);
        }
        if let Node::Neg(na) = self.node(a) {
            return self.sub(b, na);
        }
        if a == b {
            let two = self.constant(2.0);
            return self.mul(two, a);
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Add(a, b))
    }

    /// `a - b`
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        if a == b {
            return self.constant(0.0);
        }
        match (self.as_const(a), self.as_const(b)) {
            (Some(x), Some(y)) => {
                if let Some(id) = self.folded(x - y) {
                    return id;
                }
            }
            (Some(x), None) if x == 0.0 => return self.neg(b),
            (None, Some(y)) if y == 0.0 => return a,
            _ => {}
        }
        if let Node::Neg(nb) = self.node(b) {
            return self.add(a, nb);
        }
        self.intern(Node::Sub(a, b))
    }

    /// `-a`
    pub fn neg(&mut self, a: Id) -> Id {
        if let Some(x) = self.as_const(a) {
            return self.constant(-x);
        }
        match self.node(a) {
            Node::Neg(inner) => inner,
            Node::Sub(x, y) => self.sub(y, x),
            // -(c * x) = (-c) * x keeps constants in one place
            Node::Mul(c, x) if self.as_const(c).is_some() => {
                let nc = self.neg(c);
                self.mul(nc, x)
            }
            _ => self.intern(Node::Neg(a)),
        }
    }

    /// `a * b`
    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        // constants first
        let (a, b) = if self.as_const(b).is_some() && self.as_const(a).is_none() {
            (b, a)
        } else {
            (a, b)
        };
        match (self.as_const(a), self.as_const(b)) {
            (Some(x), Some(y)) => {
                if let Some(id) = self.folded(x * y) {
                    return id;
                }
            }
            (Some(x), None) => {
                if x == 0.0 {
                    return a;
                }
                if x == 1.0 {
                    return b;
                }
                if x == -1.0 {
                    return self.neg(b);
                }
                // c1 * (c2 * y) = (c1 c2) * y
                if let Node::Mul(c2, y) = self.node(b) {
                    if let Some(v2) = self.as_const(c2) {
                        if let Some(c) = self.folded(x * v2) {
                            return self.mul(c, y);
                        }
                    }
                }
                if let Node::Neg(y) = self.node(b) {
                    let nc = self.constant(-x);
                    return self.mul(nc, y);
                }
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
        if a == b {
            let two = self.constant(2.0);
            return self.pow(a, two);
        }
        let (a, b) = if self.as_const(a).is_some() || a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Mul(a, b))
    }

    /// `a / b`
    pub fn div(&mut self, a: Id, b: Id) -> Id {
        match (self.as_const(a), self.as_const(b)) {
            (Some(x), Some(y)) => {
                if let Some(id) = self.folded(x / y) {
                    return id;
                }
            }
            (Some(x), None) if x == 0.0 => return a,
            (None, Some(y)) if y == 1.0 => return a,
            (None, Some(y)) if y == -1.0 => return self.neg(a),
            _ => {}
        }
        if a == b && self.as_const(a).is_none() {
            return self.constant(1.0);
        }
        self.intern(Node::Div(a, b))
    }

    /// `a ^ b`
    pub fn pow(&mut self, a: Id, b: Id) -> Id {
        match (self.as_const(a), self.as_const(b)) {
            (Some(x), Some(y)) => {
                if let Some(id) = self.folded(x.powf(y)) {
                    return id;
                }
            }
            (_, Some(y)) if y == 0.0 => return self.constant(1.0),
            (_, Some(y)) if y == 1.0 => return a,
            _ => {}
        }
        // (x ^ c1) ^ c2 = x ^ (c1 c2) only for integer c1, c2 (always valid then)
        if let (Node::Pow(x, c1), Some(y)) = (self.node(a), self.as_const(b)) {
            if let Some(v1) = self.as_const(c1) {
                if v1.fract() == 0.0 && y.fract() == 0.0 {
                    let c = self.constant(v1 * y);
                    return self.pow(x, c);
                }
            }
        }
        self.intern(Node::Pow(a, b))
    }

    /// `f(a)`
    pub fn func(&mut self, f: Func, a: Id) -> Id {
        if let Some(x) = self.as_const(a) {
            if let Some(id) = self.folded(f.apply(x)) {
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
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Hypot(a, b))
    }

    /// Sum of many terms (0 for none).
    pub fn sum(&mut self, terms: impl IntoIterator<Item = Id>) -> Id {
        let zero = self.constant(0.0);
        terms.into_iter().fold(zero, |acc, t| self.add(acc, t))
    }
}
