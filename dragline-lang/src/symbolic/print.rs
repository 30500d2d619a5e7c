//! Printing expressions as plain math (`a + b*c`, `-(a + b)`, `a^2`, `sin(q4 + 1.5)`).
//!
//! [`to_math`] prints one expression inline, with the fewest parentheses that keep its
//! structure: `+ - * /` associate to the left (`a - (b - c)` keeps its parentheses), `^` to the
//! right, unary minus binds tighter than `*` and looser than `^` (`-x^2` is `-(x^2)`), and a
//! negative operand on the right of a binary operator is parenthesized (`a*(-b)`, `x^(-1)`).
//! A sum with a negative constant term, `x + (-1.5)`, prints as `x - 1.5` (the same value).
//!
//! Shared subexpressions are printed at every use, so the inline form of a derivative graph
//! can be much longer than the graph; [`to_lets`] prints any graph in linear size, one
//! numbered `let` per operation. Both printers use an explicit stack, never recursion, so
//! expressions thousands of levels deep print fine.

use std::collections::HashSet;
use std::fmt::Write;

use crate::symbolic::graph::{Graph, Id, Node};
use crate::symbolic::order::reachable;

/// How leaves are spelled.
pub trait Names {
    /// Coordinate `q[i]`.
    fn coord(&self, i: usize) -> String;
    /// Velocity `qd[i]`.
    fn vel(&self, i: usize) -> String;
    /// Parameter `p[i]`.
    fn param(&self, i: usize) -> String;
    /// Input `i`'s `order`-th time derivative (e.g. `q7`, `q7'`, `q7''`).
    fn input(&self, i: usize, order: u8) -> String;
    /// Time.
    fn time(&self) -> String {
        "t".to_string()
    }
}

/// Index-based names: `q0`, `qd0`, `p0`, `u0`, `u0'`, `u0''`, `t`.
#[derive(Clone, Copy, Debug, Default)]
pub struct DefaultNames;

impl Names for DefaultNames {
    fn coord(&self, i: usize) -> String {
        format!("q{i}")
    }
    fn vel(&self, i: usize) -> String {
        format!("qd{i}")
    }
    fn param(&self, i: usize) -> String {
        format!("p{i}")
    }
    fn input(&self, i: usize, order: u8) -> String {
        format!("u{i}{}", primes(order))
    }
}

/// `order` primes: `""`, `"'"`, `"''"`, ...
pub fn primes(order: u8) -> String {
    "'".repeat(order as usize)
}

/// A constant in the shortest form that reads back to the same `f64`: `pi` for exactly
/// [`std::f64::consts::PI`], positional notation (`0.001`, `1.5`, `2`) unless the exponent
/// form is markedly shorter (`1e-7`, `1e300`), and `inf`, `-inf`, `NaN`.
pub fn format_const(x: f64) -> String {
    use std::f64::consts::PI;
    if x == PI {
        return "pi".into();
    }
    if x == -PI {
        return "-pi".into();
    }
    if x.is_nan() {
        return "NaN".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf" } else { "-inf" }.into();
    }
    let plain = format!("{x}");
    let sci = format!("{x:e}");
    if sci.len() + 3 < plain.len() {
        sci
    } else {
        plain
    }
}

// Precedence levels.
const SUM: u8 = 1;
const PRODUCT: u8 = 2;
const UNARY: u8 = 3;
const POWER: u8 = 4;
const ATOM: u8 = 5;

/// Where a subexpression sits: the least precedence it may have without parentheses, and
/// whether it is the right operand of a binary operator.
#[derive(Clone, Copy)]
struct Ctx {
    min: u8,
    right: bool,
}

const TOP: Ctx = Ctx { min: 0, right: false };

fn left(min: u8) -> Ctx {
    Ctx { min, right: false }
}

fn right(min: u8) -> Ctx {
    Ctx { min, right: true }
}

enum Item {
    /// A node to print; `expand` prints its operation even if it is bound to a name.
    Node(Id, Ctx, bool),
    Text(&'static str),
    Owned(String),
}

struct Printer<'a> {
    g: &'a Graph,
    names: &'a dyn Names,
    /// Nodes printed by name (`e12`) instead of expanded.
    bound: Option<&'a HashSet<Id>>,
}

/// Negative constants print with a leading minus, so they parenthesize like unary minus.
fn negative_const(x: f64) -> bool {
    x < 0.0
}

impl Printer<'_> {
    fn is_bound(&self, id: Id) -> bool {
        self.bound.is_some_and(|b| b.contains(&id))
    }

    fn prec(&self, id: Id, expand: bool) -> u8 {
        if !expand && self.is_bound(id) {
            return ATOM;
        }
        match self.g.node(id) {
            Node::Add(..) | Node::Sub(..) => SUM,
            Node::Mul(..) | Node::Div(..) => PRODUCT,
            Node::Neg(_) => UNARY,
            Node::Pow(..) => POWER,
            Node::Const(b) if negative_const(f64::from_bits(b)) => UNARY,
            _ => ATOM,
        }
    }

    fn leaf(&self, node: Node) -> String {
        let n = self.names;
        match node {
            Node::Const(b) => format_const(f64::from_bits(b)),
            Node::Time => n.time(),
            Node::Coord(i) => n.coord(i as usize),
            Node::Vel(i) => n.vel(i as usize),
            Node::Param(i) => n.param(i as usize),
            Node::Input { index, order } => n.input(index as usize, order),
            _ => unreachable!("not a leaf"),
        }
    }

    /// The pieces of `id`'s operation, in print order.
    fn pieces(&self, id: Id) -> Vec<Item> {
        use Item::{Node as N, Owned, Text};
        let node = self.g.node(id);
        match node {
            Node::Add(a, b) => match self.g.as_const(b) {
                Some(c) if negative_const(c) => {
                    vec![N(a, left(SUM), false), Text(" - "), Owned(format_const(-c))]
                }
                _ => vec![N(a, left(SUM), false), Text(" + "), N(b, right(SUM + 1), false)],
            },
            Node::Sub(a, b) => vec![N(a, left(SUM), false), Text(" - "), N(b, right(SUM + 1), false)],
            Node::Mul(a, b) => vec![N(a, left(PRODUCT), false), Text("*"), N(b, right(PRODUCT + 1), false)],
            Node::Div(a, b) => vec![N(a, left(PRODUCT), false), Text("/"), N(b, right(PRODUCT + 1), false)],
            Node::Neg(a) => vec![Text("-"), N(a, left(POWER), false)],
            Node::Pow(a, b) => vec![N(a, left(ATOM), false), Text("^"), N(b, right(POWER), false)],
            Node::Func(f, a) => vec![Text(f.name()), Text("("), N(a, TOP, false), Text(")")],
            Node::Atan2(y, x) => {
                vec![Text("atan2("), N(y, TOP, false), Text(", "), N(x, TOP, false), Text(")")]
            }
            Node::Hypot(a, b) => {
                vec![Text("hypot("), N(a, TOP, false), Text(", "), N(b, TOP, false), Text(")")]
            }
            leaf => vec![Owned(self.leaf(leaf))],
        }
    }

    fn write(&self, root: Id, expand: bool, out: &mut String) {
        let mut stack = vec![Item::Node(root, TOP, expand)];
        while let Some(item) = stack.pop() {
            match item {
                Item::Text(s) => out.push_str(s),
                Item::Owned(s) => out.push_str(&s),
                Item::Node(id, ctx, expand) => {
                    if !expand && self.is_bound(id) {
                        let _ = write!(out, "e{}", id.0);
                        continue;
                    }
                    let p = self.prec(id, expand);
                    let parens = p < ctx.min || (ctx.right && p == UNARY);
                    if parens {
                        stack.push(Item::Text(")"));
                    }
                    stack.extend(self.pieces(id).into_iter().rev());
                    if parens {
                        stack.push(Item::Text("("));
                    }
                }
            }
        }
    }
}

/// `id` as one line of plain math.
pub fn to_math(g: &Graph, id: Id, names: &dyn Names) -> String {
    let mut out = String::new();
    Printer { g, names, bound: None }.write(id, true, &mut out);
    out
}

/// The expressions `roots` as numbered `let` bindings, one per operation in `Id` order
/// (`let e7 = sin(e5);`), leaves inline, then one line per root (`r0 = e7;`).
pub fn to_lets(g: &Graph, roots: &[Id], names: &dyn Names) -> String {
    let ops: Vec<Id> = reachable(g, roots).into_iter().filter(|&id| !g.node(id).is_leaf()).collect();
    let bound: HashSet<Id> = ops.iter().copied().collect();
    let printer = Printer { g, names, bound: Some(&bound) };
    let mut out = String::new();
    for &id in &ops {
        let _ = write!(out, "let e{} = ", id.0);
        printer.write(id, true, &mut out);
        out.push_str(";\n");
    }
    for (i, &r) in roots.iter().enumerate() {
        let _ = write!(out, "r{i} = ");
        printer.write(r, false, &mut out);
        out.push_str(";\n");
    }
    out
}

/// A small parser for test strings (the real `.loop` parser lives elsewhere): the printed
/// syntax of [`to_math`] with [`DefaultNames`], built through the simplifying constructors.
#[cfg(test)]
pub(crate) mod test_parse {
    use crate::symbolic::graph::{Func, Graph, Id};

    struct P<'s> {
        s: &'s [u8],
        i: usize,
    }

    /// Parses `src`; panics on malformed input.
    pub(crate) fn parse(g: &mut Graph, src: &str) -> Id {
        let mut p = P { s: src.as_bytes(), i: 0 };
        let e = p.expr(g);
        p.ws();
        assert_eq!(p.i, p.s.len(), "trailing input in {src:?}");
        e
    }

    impl P<'_> {
        fn ws(&mut self) {
            while self.i < self.s.len() && self.s[self.i] == b' ' {
                self.i += 1;
            }
        }
        fn eat(&mut self, c: u8) -> bool {
            self.ws();
            if self.s.get(self.i) == Some(&c) {
                self.i += 1;
                true
            } else {
                false
            }
        }
        fn expr(&mut self, g: &mut Graph) -> Id {
            let mut a = self.term(g);
            loop {
                if self.eat(b'+') {
                    let b = self.term(g);
                    a = g.add(a, b);
                } else if self.eat(b'-') {
                    let b = self.term(g);
                    a = g.sub(a, b);
                } else {
                    return a;
                }
            }
        }
        fn term(&mut self, g: &mut Graph) -> Id {
            let mut a = self.unary(g);
            loop {
                if self.eat(b'*') {
                    let b = self.unary(g);
                    a = g.mul(a, b);
                } else if self.eat(b'/') {
                    let b = self.unary(g);
                    a = g.div(a, b);
                } else {
                    return a;
                }
            }
        }
        fn unary(&mut self, g: &mut Graph) -> Id {
            if self.eat(b'-') {
                let a = self.unary(g);
                g.neg(a)
            } else {
                self.power(g)
            }
        }
        fn power(&mut self, g: &mut Graph) -> Id {
            let a = self.atom(g);
            if self.eat(b'^') {
                let b = self.unary(g);
                g.pow(a, b)
            } else {
                a
            }
        }
        fn word(&mut self) -> &str {
            let start = self.i;
            while self.i < self.s.len() && (self.s[self.i].is_ascii_alphanumeric() || self.s[self.i] == b'.')
            {
                self.i += 1;
            }
            std::str::from_utf8(&self.s[start..self.i]).unwrap()
        }
        fn atom(&mut self, g: &mut Graph) -> Id {
            self.ws();
            if self.eat(b'(') {
                let e = self.expr(g);
                assert!(self.eat(b')'), "expected )");
                return e;
            }
            let w = self.word().to_string();
            assert!(!w.is_empty(), "expected an atom at {}", self.i);
            if let Ok(x) = w.parse::<f64>() {
                return g.constant(x);
            }
            let index = |prefix: &str| w.strip_prefix(prefix).and_then(|r| r.parse().ok());
            if self.eat(b'(') {
                let a = self.expr(g);
                let e = if self.eat(b',') {
                    let b = self.expr(g);
                    match w.as_str() {
                        "atan2" => g.atan2(a, b),
                        "hypot" => g.hypot(a, b),
                        _ => panic!("unknown binary function {w}"),
                    }
                } else {
                    let f = Func::from_name(&w).unwrap_or_else(|| panic!("unknown function {w}"));
                    g.func(f, a)
                };
                assert!(self.eat(b')'), "expected )");
                return e;
            }
            match w.as_str() {
                "t" => g.time(),
                "pi" => g.constant(std::f64::consts::PI),
                "inf" => g.constant(f64::INFINITY),
                _ => {
                    if let Some(i) = index("qd") {
                        g.vel(i)
                    } else if let Some(i) = index("q") {
                        g.coord(i)
                    } else if let Some(i) = index("p") {
                        g.param(i)
                    } else if let Some(i) = index("u") {
                        let mut order = 0;
                        while self.s.get(self.i) == Some(&b'\'') {
                            self.i += 1;
                            order += 1;
                        }
                        g.input(i, order)
                    } else {
                        panic!("unknown name {w}")
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::test_parse::parse;
    use super::*;
    use crate::symbolic::graph::Func;

    fn show(g: &Graph, id: Id) -> String {
        to_math(g, id, &DefaultNames)
    }

    /// Builds raw (unsimplified) nodes so the printer sees every shape.
    #[test]
    fn parentheses_follow_precedence() {
        let mut g = Graph::new();
        let a = g.coord(0);
        let b = g.coord(1);
        let c = g.coord(2);
        let m = g.intern(Node::Mul(b, c));
        let s = g.intern(Node::Add(a, m));
        assert_eq!(show(&g, s), "q0 + q1*q2");
        let ab = g.intern(Node::Add(a, b));
        let n = g.intern(Node::Neg(ab));
        assert_eq!(show(&g, n), "-(q0 + q1)");
        let two = g.constant(2.0);
        let p = g.intern(Node::Pow(a, two));
        assert_eq!(show(&g, p), "q0^2");
        let np = g.intern(Node::Neg(p));
        assert_eq!(show(&g, np), "-q0^2");
        let na = g.intern(Node::Neg(a));
        let pn = g.intern(Node::Pow(na, two));
        assert_eq!(show(&g, pn), "(-q0)^2");
        let k = g.constant(1.5);
        let q4 = g.coord(4);
        let arg = g.intern(Node::Add(q4, k));
        let sn = g.intern(Node::Func(Func::Sin, arg));
        assert_eq!(show(&g, sn), "sin(q4 + 1.5)");
        let bc = g.intern(Node::Sub(b, c));
        let d = g.intern(Node::Sub(a, bc));
        assert_eq!(show(&g, d), "q0 - (q1 - q2)");
        let d2 = g.intern(Node::Sub(ab, c));
        assert_eq!(show(&g, d2), "q0 + q1 - q2");
        let q = g.intern(Node::Div(a, m));
        assert_eq!(show(&g, q), "q0/(q1*q2)");
        let am = g.intern(Node::Mul(na, b));
        assert_eq!(show(&g, am), "-q0*q1");
        let ma = g.intern(Node::Mul(b, na));
        assert_eq!(show(&g, ma), "q1*(-q0)");
        let nn = g.intern(Node::Neg(na));
        assert_eq!(show(&g, nn), "-(-q0)");
        let m1 = g.constant(-1.0);
        let inv = g.intern(Node::Pow(a, m1));
        assert_eq!(show(&g, inv), "q0^(-1)");
        let pp = g.intern(Node::Pow(a, p));
        assert_eq!(show(&g, pp), "q0^q0^2");
        let pp2 = g.intern(Node::Pow(p, a));
        assert_eq!(show(&g, pp2), "(q0^2)^q0");
        let neg_k = g.constant(-1.5);
        let off = g.intern(Node::Add(a, neg_k));
        assert_eq!(show(&g, off), "q0 - 1.5");
        let t = g.time();
        let u = g.input(7, 2);
        let at = g.intern(Node::Atan2(t, u));
        assert_eq!(show(&g, at), "atan2(t, u7'')");
        let v = g.vel(3);
        let w = g.param(2);
        let h = g.intern(Node::Hypot(v, w));
        assert_eq!(show(&g, h), "hypot(qd3, p2)");
    }

    #[test]
    fn constants_round_trip() {
        for (x, s) in [
            (std::f64::consts::PI, "pi"),
            (-std::f64::consts::PI, "-pi"),
            (2.0, "2"),
            (0.1, "0.1"),
            (1.5e-7, "1.5e-7"),
            (1e300, "1e300"),
            (123456.0, "123456"),
            (0.001, "0.001"),
            (f64::INFINITY, "inf"),
        ] {
            assert_eq!(format_const(x), s);
            if x.is_finite() && s != "pi" && s != "-pi" {
                assert_eq!(s.parse::<f64>().unwrap(), x);
            }
        }
        let x = 0.1 + 0.2;
        assert_eq!(format_const(x).parse::<f64>().unwrap(), x);
    }

    #[test]
    fn printed_math_parses_back_to_the_same_node() {
        let mut g = Graph::new();
        for src in [
            "q0 + q1*q2",
            "-(q0 + q1)",
            "sin(q4 + 1.5)*p0 - u0'^2/t",
            "atan2(q0, q1 - 2) + hypot(qd0, p1)^3",
            "q0^(-1) + exp(-q1)",
            "sqrt(1 - q0^2)*acos(q0)",
            "2*q0*q1 - pi",
        ] {
            let e = parse(&mut g, src);
            let printed = show(&g, e);
            assert_eq!(parse(&mut g, &printed), e, "{src} printed as {printed}");
        }
    }

    #[test]
    fn lets_bind_each_operation_once() {
        let mut g = Graph::new();
        let e = parse(&mut g, "sin(q0 + 1)*cos(q0 + 1)");
        let x = g.coord(0);
        let text = to_lets(&g, &[e, x], &DefaultNames);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 6, "{text}");
        assert!(lines[0].ends_with("= q0 + 1;"), "{text}");
        assert!(lines[1].contains("sin(e"), "{text}");
        assert_eq!(lines[5], "r1 = q0;");
    }
}
