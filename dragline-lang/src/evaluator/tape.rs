//! The run-time evaluator: a graph compiled to a straight-line program over registers.
//!
//! # The per-node operation contract
//!
//! [`op_of`] gives the one `f64` operation each node stands for. The [`Tape`] performs
//! exactly that operation per node, in `Id` order, and generated Rust code must do the same
//! (one `let` per node, or an inlined expression with the same operations), so both paths
//! give bit-identical numbers:
//!
//! | [`Op`]                  | Rust                                   |
//! |-------------------------|----------------------------------------|
//! | `Const(c)`              | the literal `c` (`{:?}` of the `f64`)  |
//! | `Time`                  | `t`                                    |
//! | `Coord(i)`, `Vel(i)`    | `q[i]`, `qd[i]`                        |
//! | `Param(i)`              | `params[i]`                            |
//! | `Input{index, order}`   | `inputs[index][order]` (order <= 2)    |
//! | `Add(a, b)`, `Sub`      | `a + b`, `a - b`                       |
//! | `Mul(a, b)`, `Div`      | `a * b`, `a / b`                       |
//! | `Neg(a)`                | `-a`                                   |
//! | `Powi(a, n)`            | `a.powi(n)` (`n: i32`)                 |
//! | `Powf(a, b)`            | `a.powf(b)`                            |
//! | `Func(f, a)`            | `a.sin()`, ... : method [`Func::name`] (`ln` is `f64::ln`) |
//! | `Atan2(y, x)`           | `y.atan2(x)`                           |
//! | `Hypot(a, b)`           | `a.hypot(b)`                           |
//!
//! `Pow(a, c)` with a constant integer `c` in `i32` range is `Powi`, every other power is
//! `Powf`. No fused multiply-add, no reassociation: the emitter writes these operations as
//! they are. [`Op::apply`] is the reference implementation.

use std::fmt;

use crate::symbolic::graph::{Func, Graph, Id, Node};
use crate::symbolic::order::reachable;

/// Where the leaves' values come from.
#[derive(Clone, Copy, Debug)]
pub struct Env<'a> {
    /// Coordinates `q`.
    pub q: &'a [f64],
    /// Velocities `qd`.
    pub qd: &'a [f64],
    /// Time.
    pub t: f64,
    /// Parameters.
    pub params: &'a [f64],
    /// Every input by index: `[value, first derivative, second derivative]`.
    pub inputs: &'a [[f64; 3]],
}

/// The `f64` operation of one node, with operands `R` (node `Id`s from [`op_of`], register
/// numbers in a [`Tape`]). See the [module documentation](self) for the Rust each stands for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Op<R = Id> {
    /// A literal.
    Const(f64),
    /// `t`
    Time,
    /// `q[i]`
    Coord(usize),
    /// `qd[i]`
    Vel(usize),
    /// `params[i]`
    Param(usize),
    /// `inputs[index][order]`
    Input {
        /// Input index.
        index: usize,
        /// Derivative order (0, 1 or 2 on a tape).
        order: u8,
    },
    /// `a + b`
    Add(R, R),
    /// `a - b`
    Sub(R, R),
    /// `a * b`
    Mul(R, R),
    /// `a / b`
    Div(R, R),
    /// `-a`
    Neg(R),
    /// `a.powi(n)`
    Powi(R, i32),
    /// `a.powf(b)`
    Powf(R, R),
    /// `a.sin()`, `a.cos()`, ..., `a.ln()`
    Func(Func, R),
    /// `y.atan2(x)`
    Atan2(R, R),
    /// `a.hypot(b)`
    Hypot(R, R),
}

/// The operation node `id` stands for.
pub fn op_of(g: &Graph, id: Id) -> Op {
    match g.node(id) {
        Node::Const(b) => Op::Const(f64::from_bits(b)),
        Node::Time => Op::Time,
        Node::Coord(i) => Op::Coord(i as usize),
        Node::Vel(i) => Op::Vel(i as usize),
        Node::Param(i) => Op::Param(i as usize),
        Node::Input { index, order } => Op::Input { index: index as usize, order },
        Node::Add(a, b) => Op::Add(a, b),
        Node::Sub(a, b) => Op::Sub(a, b),
        Node::Mul(a, b) => Op::Mul(a, b),
        Node::Div(a, b) => Op::Div(a, b),
        Node::Neg(a) => Op::Neg(a),
        Node::Pow(a, b) => match g.as_const(b) {
            Some(n) if n.fract() == 0.0 && n.abs() <= i32::MAX as f64 => Op::Powi(a, n as i32),
            _ => Op::Powf(a, b),
        },
        Node::Func(f, a) => Op::Func(f, a),
        Node::Atan2(y, x) => Op::Atan2(y, x),
        Node::Hypot(a, b) => Op::Hypot(a, b),
    }
}

impl<R: Copy> Op<R> {
    /// The same operation with operands mapped by `f`.
    pub fn map<S>(self, mut f: impl FnMut(R) -> S) -> Op<S> {
        match self {
            Op::Const(c) => Op::Const(c),
            Op::Time => Op::Time,
            Op::Coord(i) => Op::Coord(i),
            Op::Vel(i) => Op::Vel(i),
            Op::Param(i) => Op::Param(i),
            Op::Input { index, order } => Op::Input { index, order },
            Op::Add(a, b) => Op::Add(f(a), f(b)),
            Op::Sub(a, b) => Op::Sub(f(a), f(b)),
            Op::Mul(a, b) => Op::Mul(f(a), f(b)),
            Op::Div(a, b) => Op::Div(f(a), f(b)),
            Op::Neg(a) => Op::Neg(f(a)),
            Op::Powi(a, n) => Op::Powi(f(a), n),
            Op::Powf(a, b) => Op::Powf(f(a), f(b)),
            Op::Func(g, a) => Op::Func(g, f(a)),
            Op::Atan2(y, x) => Op::Atan2(f(y), f(x)),
            Op::Hypot(a, b) => Op::Hypot(f(a), f(b)),
        }
    }

    /// The operands, in order (none for leaves).
    pub fn operands(&self) -> (Option<R>, Option<R>) {
        match *self {
            Op::Add(a, b)
            | Op::Sub(a, b)
            | Op::Mul(a, b)
            | Op::Div(a, b)
            | Op::Powf(a, b)
            | Op::Atan2(a, b)
            | Op::Hypot(a, b) => (Some(a), Some(b)),
            Op::Neg(a) | Op::Powi(a, _) | Op::Func(_, a) => (Some(a), None),
            _ => (None, None),
        }
    }

    /// A short name for messages: `"add"`, `"powi"`, `"sqrt"`, `"coord"`, ...
    pub fn name(&self) -> &'static str {
        match self {
            Op::Const(_) => "const",
            Op::Time => "time",
            Op::Coord(_) => "coord",
            Op::Vel(_) => "vel",
            Op::Param(_) => "param",
            Op::Input { .. } => "input",
            Op::Add(..) => "add",
            Op::Sub(..) => "sub",
            Op::Mul(..) => "mul",
            Op::Div(..) => "div",
            Op::Neg(_) => "neg",
            Op::Powi(..) => "powi",
            Op::Powf(..) => "powf",
            Op::Func(f, _) => f.name(),
            Op::Atan2(..) => "atan2",
            Op::Hypot(..) => "hypot",
        }
    }

    /// Performs the operation: the reference semantics of the contract. `arg` reads an
    /// operand's value. Panics if an index is out of `env`'s bounds or an input order is > 2.
    #[inline]
    pub fn apply(&self, env: &Env, arg: impl Fn(R) -> f64) -> f64 {
        match *self {
            Op::Const(c) => c,
            Op::Time => env.t,
            Op::Coord(i) => env.q[i],
            Op::Vel(i) => env.qd[i],
            Op::Param(i) => env.params[i],
            Op::Input { index, order } => env.inputs[index][order as usize],
            Op::Add(a, b) => arg(a) + arg(b),
            Op::Sub(a, b) => arg(a) - arg(b),
            Op::Mul(a, b) => arg(a) * arg(b),
            Op::Div(a, b) => arg(a) / arg(b),
            Op::Neg(a) => -arg(a),
            Op::Powi(a, n) => arg(a).powi(n),
            Op::Powf(a, b) => arg(a).powf(arg(b)),
            Op::Func(f, a) => f.apply(arg(a)),
            Op::Atan2(y, x) => arg(y).atan2(arg(x)),
            Op::Hypot(a, b) => arg(a).hypot(arg(b)),
        }
    }
}

/// The first operation of a checked evaluation that produced a non-finite value from finite
/// operands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DomainError {
    /// The node whose operation failed.
    pub node: Id,
    /// The operation ([`Op::name`]): `"sqrt"`, `"ln"`, `"asin"`, `"div"`, `"powf"`, ...
    pub op: &'static str,
    /// The offending operand: the divisor of a division, the base of a power, the argument
    /// of a function, the first operand otherwise; a constant's own value.
    pub arg: f64,
}

impl fmt::Display for DomainError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} of {} gives a non-finite value (node {})", self.op, self.arg, self.node.0)
    }
}

impl std::error::Error for DomainError {}

/// A compiled straight-line program: one instruction per node reachable from the roots, in
/// `Id` order, register `k` holding the value of instruction `k`.
#[derive(Clone, Debug)]
pub struct Tape {
    ops: Vec<Op<u32>>,
    nodes: Vec<Id>,
    outputs: Vec<u32>,
}

impl Tape {
    /// Compiles the expressions `roots` (output `k` is `roots[k]`). Errors if an input
    /// derivative of order above 2 is reachable (the environment holds orders 0 to 2).
    pub fn compile(g: &Graph, roots: &[Id]) -> Result<Tape, String> {
        let nodes = reachable(g, roots);
        let mut register = std::collections::HashMap::with_capacity(nodes.len());
        let mut ops = Vec::with_capacity(nodes.len());
        for (k, &id) in nodes.iter().enumerate() {
            let op = op_of(g, id);
            if let Op::Input { index, order } = op {
                if order > 2 {
                    return Err(format!(
                        "input {index}: derivative of order {order} is not available at run \
                         time (orders 0 to 2 are)"
                    ));
                }
            }
            ops.push(op.map(|c| register[&c]));
            register.insert(id, k as u32);
        }
        let outputs = roots.iter().map(|r| register[r]).collect();
        Ok(Tape { ops, nodes, outputs })
    }

    /// Number of outputs (the roots compiled).
    pub fn num_outputs(&self) -> usize {
        self.outputs.len()
    }

    /// Number of registers (instructions).
    pub fn num_registers(&self) -> usize {
        self.ops.len()
    }

    /// The instructions, one per node in `Id` order, with their nodes.
    pub fn ops(&self) -> impl Iterator<Item = (Id, Op<u32>)> + '_ {
        self.nodes.iter().copied().zip(self.ops.iter().copied())
    }

    /// Evaluates every output into `out` (`out.len()` must be [`Tape::num_outputs`]). `regs`
    /// is scratch storage; it does not allocate once it has grown to
    /// [`Tape::num_registers`]. Non-finite values propagate (see [`Tape::eval_checked`]).
    pub fn eval(&self, env: &Env, regs: &mut Vec<f64>, out: &mut [f64]) {
        assert_eq!(out.len(), self.outputs.len(), "output slice length");
        regs.clear();
        regs.resize(self.ops.len(), 0.0);
        for (k, op) in self.ops.iter().enumerate() {
            let v = op.apply(env, |r| regs[r as usize]);
            regs[k] = v;
        }
        for (o, &r) in out.iter_mut().zip(&self.outputs) {
            *o = regs[r as usize];
        }
    }

    /// As [`Tape::eval`], but stops at the first operation that produces a non-finite value
    /// from finite operands (square root of a negative, logarithm of a non-positive, `asin`
    /// or `acos` outside `[-1, 1]`, division by zero, overflow) or a non-finite constant.
    /// Non-finite leaf values from `env` are not reported, only propagated. The values are
    /// the same as [`Tape::eval`]'s.
    pub fn eval_checked(&self, env: &Env, regs: &mut Vec<f64>, out: &mut [f64]) -> Result<(), DomainError> {
        assert_eq!(out.len(), self.outputs.len(), "output slice length");
        regs.clear();
        regs.resize(self.ops.len(), 0.0);
        for (k, op) in self.ops.iter().enumerate() {
            let v = op.apply(env, |r| regs[r as usize]);
            if !v.is_finite() {
                if let Some(arg) = self.offending(op, regs) {
                    return Err(DomainError { node: self.nodes[k], op: op.name(), arg });
                }
            }
            regs[k] = v;
        }
        for (o, &r) in out.iter_mut().zip(&self.outputs) {
            *o = regs[r as usize];
        }
        Ok(())
    }

    /// The operand to report for a non-finite result of `op`, or `None` if the result merely
    /// propagates a non-finite operand (or leaf value).
    fn offending(&self, op: &Op<u32>, regs: &[f64]) -> Option<f64> {
        let value = |r: Option<u32>| r.map(|r| regs[r as usize]);
        let (a, b) = op.operands();
        let (a, b) = (value(a), value(b));
        if a.is_some_and(|x| !x.is_finite()) || b.is_some_and(|x| !x.is_finite()) {
            return None;
        }
        match *op {
            Op::Const(c) => Some(c),
            Op::Div(..) => b,
            Op::Add(..)
            | Op::Sub(..)
            | Op::Mul(..)
            | Op::Neg(_)
            | Op::Powi(..)
            | Op::Powf(..)
            | Op::Func(..)
            | Op::Atan2(..)
            | Op::Hypot(..) => a,
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::symbolic::print::test_parse::parse;

    fn env<'a>(q: &'a [f64], inputs: &'a [[f64; 3]]) -> Env<'a> {
        Env { q, qd: &[0.5, -0.25], t: 0.75, params: &[2.0, 3.0], inputs }
    }

    fn eval1(g: &Graph, e: Id, env: &Env) -> f64 {
        let tape = Tape::compile(g, &[e]).unwrap();
        let mut out = [0.0];
        tape.eval(env, &mut Vec::new(), &mut out);
        out[0]
    }

    #[test]
    fn every_leaf_and_operation() {
        use std::hint::black_box;
        let mut g = Graph::new();
        let inputs = [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]];
        let q = [0.3, 0.7];
        let env = env(&q, &inputs);
        let (a, b) = (0.3f64, 0.7f64);
        let cases: &[(&str, f64)] = &[
            ("q0 + q1", a + b),
            ("q0 - q1*p1", a - b * 3.0),
            ("q0/q1", a / b),
            ("-q0^3", -(black_box(a).powi(black_box(3)))),
            ("q0^q1", a.powf(b)),
            ("q0^2.5", a.powf(2.5)),
            ("sin(q0) + cos(q1) + tan(q0)", a.sin() + b.cos() + a.tan()),
            ("asin(q0)*acos(q1) - atan(q0)", a.asin() * b.acos() - a.atan()),
            ("sqrt(q1) + exp(q0) + ln(q1)", b.sqrt() + a.exp() + b.ln()),
            ("atan2(q0, -q1)", a.atan2(-b)),
            ("hypot(q0, q1)", a.hypot(b)),
            ("t*qd0 + qd1 + p0", 0.75 * 0.5 + -0.25 + 2.0),
            ("u0 + u0' + u1''", 1.0 + 2.0 + 6.0),
        ];
        for &(src, want) in cases {
            let e = parse(&mut g, src);
            assert_eq!(eval1(&g, e, &env), want, "{src}");
        }
    }

    #[test]
    fn pow_contract() {
        let mut g = Graph::new();
        let x = g.coord(0);
        let n = g.constant(3.0);
        let p = g.pow(x, n);
        assert_eq!(op_of(&g, p), Op::Powi(x, 3));
        let h = g.constant(0.5);
        let p = g.pow(x, h);
        assert_eq!(op_of(&g, p), Op::Powf(x, h));
        let big = g.constant(1e10);
        let p = g.pow(x, big);
        assert_eq!(op_of(&g, p), Op::Powf(x, big));
    }

    #[test]
    fn outputs_and_no_reallocation() {
        let mut g = Graph::new();
        let e1 = parse(&mut g, "sin(q0)*q1");
        let e2 = parse(&mut g, "q1");
        let tape = Tape::compile(&g, &[e1, e2, e1]).unwrap();
        assert_eq!(tape.num_outputs(), 3);
        let q = [0.3, 0.7];
        let mut regs = Vec::new();
        let mut out = [0.0; 3];
        tape.eval(&env(&q, &[]), &mut regs, &mut out);
        let ptr = regs.as_ptr();
        tape.eval(&env(&q, &[]), &mut regs, &mut out);
        assert_eq!(ptr, regs.as_ptr());
        assert_eq!(out, [0.3f64.sin() * 0.7, 0.7, 0.3f64.sin() * 0.7]);
    }

    /// The contract relies on `powi` giving the same bits with a constant exponent (generated
    /// code) as with a run-time one (the tape).
    #[test]
    fn powi_constant_and_runtime_exponents_agree() {
        use std::hint::black_box;
        let mut x = 0.123456789f64;
        for i in 0..10_000 {
            x = (x * 3.7 + 0.1).fract() * 4.0 - 2.0 + i as f64 * 1e-5;
            let v = black_box(x);
            macro_rules! same {
                ($($n:literal)*) => {$(
                    assert_eq!(v.powi($n).to_bits(), v.powi(black_box($n)).to_bits(), "{v}^{}", $n);
                )*};
            }
            same!(-3 -2 -1 2 3 4 5 6 7 9 12);
        }
    }

    #[test]
    fn high_input_orders_are_rejected() {
        let mut g = Graph::new();
        let e = parse(&mut g, "u0''' + 1");
        assert!(Tape::compile(&g, &[e]).unwrap_err().contains("order 3"));
    }

    #[test]
    fn checked_evaluation_names_the_first_domain_error() {
        let mut g = Graph::new();
        let q = [-0.5, 0.0];
        let cases: &[(&str, &str, f64)] = &[
            ("1 + sqrt(q0)", "sqrt", -0.5),
            ("ln(q1)*2 + 1", "ln", 0.0),
            ("asin(q0 - 1)", "asin", -1.5),
            ("acos(q0*4)", "acos", -2.0),
            ("p0/q1 + ln(q0)", "div", 0.0),
            ("exp(10000*q0*q0)", "exp", 2500.0),
            ("q0^(-1)*q1^(-1)", "powi", 0.0),
            ("(q0 - 1)^p0^(-1)", "powf", -1.5),
        ];
        for &(src, op, arg) in cases {
            let e = parse(&mut g, src);
            let tape = Tape::compile(&g, &[e]).unwrap();
            let mut out = [0.0];
            let err = tape.eval_checked(&env(&q, &[]), &mut Vec::new(), &mut out).expect_err(src);
            assert_eq!((err.op, err.arg), (op, arg), "{src}");
            assert_eq!(op_of(&g, err.node).name(), op);
        }
        // a NaN in the environment propagates silently
        let e = parse(&mut g, "sin(q0)");
        let tape = Tape::compile(&g, &[e]).unwrap();
        let mut out = [0.0];
        let bad = [f64::NAN];
        assert!(tape.eval_checked(&env(&bad, &[]), &mut Vec::new(), &mut out).is_ok());
        assert!(out[0].is_nan());
        // a non-finite constant is reported
        let inf = g.constant(f64::INFINITY);
        let x = g.coord(0);
        let e = g.add(x, inf);
        let tape = Tape::compile(&g, &[e]).unwrap();
        let err = tape.eval_checked(&env(&q, &[]), &mut Vec::new(), &mut out).unwrap_err();
        assert_eq!((err.op, err.arg), ("const", f64::INFINITY));
    }
}
