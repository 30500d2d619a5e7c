//! Property tests of the symbolic engine on random expression trees (depth <= 8, every node
//! kind: the nine functions of the language, `+ - * /`, powers with integer, real and
//! expression exponents, `atan2`, `hypot`, negation; random constants):
//! - simplification never changes a value: the graph built through the simplifying
//!   constructors, evaluated by the tape, equals a naive recursive evaluation of the
//!   unsimplified tree wherever that is finite and well conditioned;
//! - symbolic derivatives (in each coordinate, in time, total) match central finite
//!   differences where the expression is smooth, both on the simplified graph and on the raw
//!   (unsimplified) one;
//! - substituting leaf values into the raw graph, through the constructors, keeps the value.
//!
//! Trees come from `prop_recursive` and shrink: first proptest's own shrinking (subtrees to
//! leaves, constants toward zero), then [`Hoisting`] (a node replaced by one of its children,
//! a constant by 0, 1 or its rounding), so a failure is reported as a minimal expression
//! (`shrinking_finds_minimal_expressions` checks this).

use std::collections::{HashMap, HashSet};
use std::f64::consts::PI;

use dragline_lang::evaluator::tape::{Env, Tape};
use dragline_lang::symbolic::diff::{Differ, Wrt};
use dragline_lang::symbolic::graph::{Func, Graph, Id, Node};
use dragline_lang::symbolic::print::{to_math, DefaultNames};
use dragline_lang::symbolic::subst::substitute;
use proptest::prelude::*;
use proptest::sample::select;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, TestRunner};

#[derive(Clone, Copy, Debug, PartialEq)]
enum Bin {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Atan2,
    Hypot,
}

const BINS: [Bin; 7] = [Bin::Add, Bin::Sub, Bin::Mul, Bin::Div, Bin::Pow, Bin::Atan2, Bin::Hypot];

/// An unsimplified expression tree.
#[derive(Clone, Debug)]
enum T {
    Const(f64),
    Time,
    Coord(u32),
    Vel(u32),
    Param(u32),
    Input(u32, u8),
    Neg(Box<T>),
    Func(Func, Box<T>),
    Bin(Bin, Box<T>, Box<T>),
}

fn leaf() -> impl Strategy<Value = T> {
    let constant = prop_oneof![
        Just(0.0),
        Just(1.0),
        Just(-1.0),
        Just(2.0),
        Just(0.5),
        Just(3.0),
        Just(PI),
        -3.0f64..3.0,
        // wider, both signs
        1e-3f64..1e2,
        -1e2f64..-1e-3,
    ];
    prop_oneof![
        3 => constant.prop_map(T::Const),
        5 => (0..3u32).prop_map(T::Coord),
        1 => (0..3u32).prop_map(T::Vel),
        1 => (0..2u32).prop_map(T::Param),
        2 => (0..2u32, 0..2u8).prop_map(|(i, k)| T::Input(i, k)),
        1 => Just(T::Time),
    ]
}

/// Exponents of `x ^ c` with a real constant `c` (the `powf` path): halves, thirds, random.
fn real_exponent() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.5), Just(-0.5), Just(1.5), Just(2.5), Just(1.0 / 3.0), Just(-1.0 / 3.0), -3.0f64..3.0,]
}

/// Trees of depth at most 8 (`prop_recursive`: each level is a leaf or a node over the level
/// below), shrinking to minimal expressions through [`Hoisting`].
fn tree() -> impl Strategy<Value = T> {
    // prop_recursive's branch probability decays geometrically with depth: one strategy
    // for moderate trees (mean ~9 nodes, rarely deeper than 6), one for deep ones (mean ~40
    // nodes, often depth 8)
    let nodes = prop_oneof![
        3 => leaf().prop_recursive(8, 48, 2, node),
        1 => leaf().prop_recursive(8, 64, 1, node),
    ];
    Hoisting(nodes)
}

/// One node over subtrees from `inner`.
fn node(inner: BoxedStrategy<T>) -> impl Strategy<Value = T> {
    prop_oneof![
        6 => (select(BINS.to_vec()), inner.clone(), inner.clone())
            .prop_map(|(op, a, b)| T::Bin(op, Box::new(a), Box::new(b))),
        1 => inner.clone().prop_map(|a| T::Neg(Box::new(a))),
        // powers with a constant integer exponent (the `powi` path)
        1 => (inner.clone(), -3i32..=4).prop_map(|(a, n)| {
            T::Bin(Bin::Pow, Box::new(a), Box::new(T::Const(n as f64)))
        }),
        // and with a constant real one
        1 => (inner.clone(), real_exponent()).prop_map(|(a, c)| {
            T::Bin(Bin::Pow, Box::new(a), Box::new(T::Const(c)))
        }),
        3 => (select(Func::ALL.to_vec()), inner)
            .prop_map(|(f, a)| T::Func(f, Box::new(a))),
    ]
}

/// Completes proptest's shrinking of a tree (which replaces subtrees by leaves but never
/// lifts a subtree into its parent's place, so a failing `sin(x / 0)` deep inside a big
/// tree stays wrapped in its ancestors) by shrinking on values: once the inner value tree
/// can shrink no further, every one-step reduction of the failing tree is tried (a node
/// replaced by one of its children, or a constant by 0, 1 or its rounding), most drastic
/// first, and kept whenever the test still fails, until none fails.
#[derive(Clone, Debug)]
struct Hoisting<S>(S);

impl<S: Strategy<Value = T>> Strategy for Hoisting<S> {
    type Tree = HoistingTree<S::Tree>;
    type Value = T;

    fn new_tree(&self, runner: &mut TestRunner) -> proptest::strategy::NewTree<Self> {
        let inner = self.0.new_tree(runner)?;
        let last_fail = inner.current();
        Ok(HoistingTree { inner, inner_done: false, last_fail, trial: None, candidates: Vec::new() })
    }
}

struct HoistingTree<V> {
    inner: V,
    /// The inner tree is exhausted; shrinking goes on by value.
    inner_done: bool,
    /// The smallest tree known to fail.
    last_fail: T,
    /// The reduction being tried.
    trial: Option<T>,
    /// Reductions of `last_fail` not yet tried, the most drastic last.
    candidates: Vec<T>,
}

impl<V> HoistingTree<V> {
    fn hoist_from(&mut self, failing: T) -> bool {
        self.inner_done = true;
        self.candidates = reductions(&failing);
        self.candidates.reverse();
        self.last_fail = failing;
        self.next_trial()
    }

    fn next_trial(&mut self) -> bool {
        self.trial = self.candidates.pop();
        self.trial.is_some()
    }
}

impl<V: ValueTree<Value = T>> ValueTree for HoistingTree<V> {
    type Value = T;

    fn current(&self) -> T {
        if !self.inner_done {
            return self.inner.current();
        }
        self.trial.clone().unwrap_or_else(|| self.last_fail.clone())
    }

    // The runner calls `simplify` only while `current()` fails, `complicate` once it passed.
    fn simplify(&mut self) -> bool {
        let failing = self.current();
        if !self.inner_done {
            self.last_fail = failing.clone();
            if self.inner.simplify() {
                return true;
            }
        }
        self.hoist_from(failing)
    }

    fn complicate(&mut self) -> bool {
        if !self.inner_done {
            if self.inner.complicate() {
                return true;
            }
            return self.hoist_from(self.last_fail.clone());
        }
        self.next_trial()
    }
}

/// Every tree one step simpler than `t`, the most drastic first: `t`'s children in its
/// place, then the reductions inside each child.
fn reductions(t: &T) -> Vec<T> {
    let mut out = Vec::new();
    match t {
        T::Const(c) => {
            for s in [0.0, 1.0, c.round()] {
                if s != *c && !out.iter().any(|o| matches!(o, T::Const(v) if *v == s)) {
                    out.push(T::Const(s));
                }
            }
        }
        T::Neg(a) => {
            out.push((**a).clone());
            out.extend(reductions(a).into_iter().map(|r| T::Neg(Box::new(r))));
        }
        T::Func(f, a) => {
            out.push((**a).clone());
            out.extend(reductions(a).into_iter().map(|r| T::Func(*f, Box::new(r))));
        }
        T::Bin(op, a, b) => {
            out.push((**a).clone());
            out.push((**b).clone());
            out.extend(reductions(a).into_iter().map(|r| T::Bin(*op, Box::new(r), b.clone())));
            out.extend(reductions(b).into_iter().map(|r| T::Bin(*op, a.clone(), Box::new(r))));
        }
        _ => {}
    }
    out
}

/// Where an expression is evaluated. Inputs are functions of time with known derivatives:
/// `u0 = sin(1.3 t) + 0.5 t`, `u1 = exp(0.4 t)`.
#[derive(Clone, Copy, Debug)]
struct Point {
    q: [f64; 3],
    qd: [f64; 3],
    t: f64,
    p: [f64; 2],
}

fn inputs_at(t: f64) -> [[f64; 3]; 2] {
    let (s, c) = (1.3 * t).sin_cos();
    let e = (0.4 * t).exp();
    [[s + 0.5 * t, 1.3 * c + 0.5, -1.69 * s], [e, 0.4 * e, 0.16 * e]]
}

fn point() -> impl Strategy<Value = Point> {
    let r = || -2.0f64..2.0;
    ([r(), r(), r()], [-1.5f64..1.5, -1.5f64..1.5, -1.5f64..1.5], r(), [r(), r()])
        .prop_map(|(q, qd, t, p)| Point { q, qd, t, p })
}

/// How [`eval`] perturbs and what it noticed.
#[derive(Default)]
struct Probe {
    /// Every operation's result and every constant that is not a whole number is scaled by
    /// `1 ± eps`, the signs pseudo-random from `seed`: a probe of how much rounding could move
    /// the value.
    eps: f64,
    seed: u64,
    /// Set when the value may depend on the sign of a zero, which the simplifier does not
    /// keep (`0 * x -> 0`, `-0.0` constants): an intermediate infinity (`1/±0`) or
    /// `atan2(±0, x <= 0)`.
    fragile: bool,
}

/// Naive recursive evaluation of the tree.
fn eval(t: &T, pt: &Point, probe: &mut Probe) -> f64 {
    let v = match t {
        // a constant that is not a whole number is a rounding of what was written (`pi`,
        // `0.1`): the probe moves it too, so a value that hangs on it (sqrt(sin(pi)), which
        // the simplifier folds to its exact 0) counts as ill-conditioned
        T::Const(c) if c.fract() != 0.0 => *c,
        T::Const(c) => return *c,
        T::Time => return pt.t,
        T::Coord(i) => return pt.q[*i as usize],
        T::Vel(i) => return pt.qd[*i as usize],
        T::Param(i) => return pt.p[*i as usize],
        T::Input(i, k) => return inputs_at(pt.t)[*i as usize][*k as usize],
        T::Neg(a) => -eval(a, pt, probe),
        T::Func(f, a) => f.apply(eval(a, pt, probe)),
        T::Bin(op, a, b) => {
            let (x, y) = (eval(a, pt, probe), eval(b, pt, probe));
            match op {
                Bin::Add => x + y,
                Bin::Sub => x - y,
                Bin::Mul => x * y,
                Bin::Div => x / y,
                Bin::Pow => x.powf(y),
                Bin::Atan2 => {
                    probe.fragile |= x == 0.0 && y <= 0.0;
                    x.atan2(y)
                }
                Bin::Hypot => x.hypot(y),
            }
        }
    };
    probe.fragile |= v.is_infinite();
    if probe.eps == 0.0 {
        return v;
    }
    probe.seed = probe.seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    let e = if probe.seed >> 63 == 1 { probe.eps } else { -probe.eps };
    v * (1.0 + e)
}

/// An estimate of the rounding error in the tree's value at `pt` (whose naive value is
/// `naive`): the probe's largest move, scaled from the probe's perturbation down to the unit
/// roundoff, plus one roundoff of the value.
fn rounding_noise(tree: &T, pt: &Point, naive: f64) -> f64 {
    let moved = (1..=3)
        .map(|seed| {
            let mut probe = Probe { eps: PROBE, seed, fragile: false };
            (eval(tree, pt, &mut probe) - naive).abs()
        })
        .fold(0.0, f64::max);
    (moved / PROBE + naive.abs()) * f64::EPSILON
}

/// The naive value of the tree at `pt` if it is finite, not huge, independent of the signs
/// of zeros, and well conditioned: it moves little when every operation's result is
/// perturbed (three sign patterns).
fn naive_value(tree: &T, pt: &Point) -> Option<f64> {
    let mut probe = Probe::default();
    let naive = eval(tree, pt, &mut probe);
    let ok = naive.is_finite()
        && naive.abs() < 1e12
        && !probe.fragile
        && (1..=3).all(|seed| {
            let mut probe = Probe { eps: PROBE, seed, fragile: false };
            close(eval(tree, pt, &mut probe), naive, 1e-9)
        });
    ok.then_some(naive)
}

/// Builds the tree through the simplifying constructors (`raw = false`) or as it is.
fn build(g: &mut Graph, t: &T, raw: bool) -> Id {
    let node = match t {
        T::Const(c) => return g.constant(*c),
        T::Time => Node::Time,
        T::Coord(i) => Node::Coord(*i),
        T::Vel(i) => Node::Vel(*i),
        T::Param(i) => Node::Param(*i),
        T::Input(i, k) => Node::Input { index: *i, order: *k },
        T::Neg(a) => Node::Neg(build(g, a, raw)),
        T::Func(f, a) => Node::Func(*f, build(g, a, raw)),
        T::Bin(op, a, b) => {
            let (x, y) = (build(g, a, raw), build(g, b, raw));
            match op {
                Bin::Add => Node::Add(x, y),
                Bin::Sub => Node::Sub(x, y),
                Bin::Mul => Node::Mul(x, y),
                Bin::Div => Node::Div(x, y),
                Bin::Pow => Node::Pow(x, y),
                Bin::Atan2 => Node::Atan2(x, y),
                Bin::Hypot => Node::Hypot(x, y),
            }
        }
    };
    if raw {
        g.intern(node)
    } else {
        g.build(node)
    }
}

fn eval_tape(tape: &Tape, pt: &Point, out: &mut [f64]) {
    let inputs = inputs_at(pt.t);
    let env = Env { q: &pt.q, qd: &pt.qd, t: pt.t, params: &pt.p, inputs: &inputs };
    tape.eval(&env, &mut Vec::new(), out);
}

#[derive(Default, Debug)]
struct Stats {
    checked: usize,
    skipped: usize,
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * (1.0 + a.abs().max(b.abs()))
}

/// The relative perturbation of the conditioning probe: a value it moves by less than 1e-9
/// is moved by rounding (1e-16 per operation) by far less than the 1e-8 the checks allow.
const PROBE: f64 = 1e-13;

/// Simplified graph vs naive evaluation of the tree.
fn check_values(tree: &T, pts: &[Point], stats: &mut Stats) -> Result<(), TestCaseError> {
    let mut g = Graph::new();
    let root = build(&mut g, tree, false);
    let tape = Tape::compile(&g, &[root]).unwrap();
    for pt in pts {
        let Some(naive) = naive_value(tree, pt) else {
            stats.skipped += 1;
            continue;
        };
        let mut out = [0.0];
        eval_tape(&tape, pt, &mut out);
        prop_assert!(
            close(out[0], naive, 1e-8),
            "{tree:?}\nsimplified to {}\nat {pt:?}: {} vs naive {naive}",
            to_math(&g, root, &DefaultNames),
            out[0]
        );
        stats.checked += 1;
    }
    Ok(())
}

/// Moves `pt` by `h` along `wrt` (for `Total`, along the velocities).
fn shifted(pt: &Point, wrt: Wrt, h: f64) -> Point {
    let mut p = *pt;
    match wrt {
        Wrt::Coord(k) => p.q[k] += h,
        Wrt::Time => p.t += h,
        Wrt::Total => {
            p.t += h;
            for k in 0..3 {
                p.q[k] += h * pt.qd[k];
            }
        }
    }
    p
}

/// Symbolic derivative vs central differences, on the simplified or the raw graph.
fn check_derivative(
    tree: &T,
    wrt: Wrt,
    raw: bool,
    pts: &[Point],
    stats: &mut Stats,
) -> Result<(), TestCaseError> {
    let mut g = Graph::new();
    let root = build(&mut g, tree, raw);
    let d = Differ::new(wrt).diff(&mut g, root);
    let tape = Tape::compile(&g, &[root, d]).unwrap();
    for pt in pts {
        let x = match wrt {
            Wrt::Coord(k) => pt.q[k],
            _ => pt.t,
        };
        let h = 1e-6 * x.abs().max(1.0);
        let mut out = [0.0; 2];
        eval_tape(&tape, pt, &mut out);
        let [f, df] = out;
        let at = |s: f64| {
            let mut o = [0.0; 2];
            eval_tape(&tape, &shifted(pt, wrt, s), &mut o);
            o[0]
        };
        let (f1p, f1m, f2p, f2m) = (at(h), at(-h), at(2.0 * h), at(-2.0 * h));
        let fd1 = (f1p - f1m) / (2.0 * h);
        let fd2 = (f2p - f2m) / (4.0 * h);
        let finite = [f, df, f1p, f1m, f2p, f2m].iter().all(|v| v.is_finite());
        // skip where values are huge, the value is ill-conditioned, rounding in f would show
        // in the difference quotient (noise / h), or the function is not smooth at the scale
        // of the step
        let resolved = naive_value(tree, pt)
            .is_some_and(|v| rounding_noise(tree, pt, v) / h <= 1e-7 * (1.0 + fd1.abs()));
        let smooth = finite && f.abs() < 1e4 && df.abs() < 1e6 && close(fd1, fd2, 1e-6) && resolved;
        if !smooth {
            stats.skipped += 1;
            continue;
        }
        prop_assert!(
            close(df, fd1, 1e-5),
            "d/{wrt:?} of {} (raw: {raw})\n= {}\nat {pt:?}: {df} vs finite difference {fd1}",
            to_math(&g, root, &DefaultNames),
            to_math(&g, d, &DefaultNames)
        );
        stats.checked += 1;
    }
    Ok(())
}

/// Substituting the values of every leaf but the coordinates into the raw graph (rebuilding
/// through the constructors, which then meet unsimplified children) gives the same value.
fn check_substitution(tree: &T, pts: &[Point]) -> Result<(), TestCaseError> {
    let mut g = Graph::new();
    let root = build(&mut g, tree, true);
    for pt in pts {
        let Some(naive) = naive_value(tree, pt) else {
            continue;
        };
        let inputs = inputs_at(pt.t);
        let mut values = |g: &mut Graph, n: Node| {
            let v = match n {
                Node::Time => pt.t,
                Node::Vel(i) => pt.qd[i as usize],
                Node::Param(i) => pt.p[i as usize],
                Node::Input { index, order } => inputs[index as usize][order as usize],
                _ => return None,
            };
            Some(g.constant(v))
        };
        let r = substitute(&mut g, root, &mut values, &mut HashMap::new());
        let tape = Tape::compile(&g, &[r]).unwrap();
        let mut out = [0.0];
        eval_tape(&tape, pt, &mut out);
        prop_assert!(
            close(out[0], naive, 1e-8),
            "{tree:?}\nsubstituted: {}\nat {pt:?}: {} vs naive {naive}",
            to_math(&g, r, &DefaultNames),
            out[0]
        );
    }
    Ok(())
}

fn wrt() -> impl Strategy<Value = Wrt> {
    select(vec![Wrt::Coord(0), Wrt::Coord(1), Wrt::Coord(2), Wrt::Time, Wrt::Total])
}

proptest! {
    #![proptest_config(Config {
        cases: 2048,
        // the default (4 x cases) can run out inside the constants before hoisting starts
        max_shrink_iters: 50_000,
        failure_persistence: None,
        ..Config::default()
    })]

    #[test]
    fn simplification_never_changes_a_value(t in tree(), pts in prop::collection::vec(point(), 4)) {
        check_values(&t, &pts, &mut Stats::default())?;
    }

    #[test]
    fn derivatives_match_finite_differences(
        t in tree(),
        w in wrt(),
        pts in prop::collection::vec(point(), 3),
    ) {
        check_derivative(&t, w, false, &pts, &mut Stats::default())?;
        check_derivative(&t, w, true, &pts, &mut Stats::default())?;
    }

    #[test]
    fn substitution_matches_evaluation(t in tree(), pts in prop::collection::vec(point(), 2)) {
        check_substitution(&t, &pts)?;
    }
}

/// The properties skip ill-conditioned or non-smooth points; make sure most are checked.
#[test]
fn most_points_are_checked() {
    let mut runner = TestRunner::deterministic();
    let strategy = (tree(), wrt(), prop::collection::vec(point(), 4));
    let (mut values, mut derivs) = (Stats::default(), Stats::default());
    let (mut nodes, mut deep) = (0, 0);
    let mut kinds = HashSet::new();
    for _ in 0..400 {
        let (t, w, pts) = strategy.new_tree(&mut runner).unwrap().current();
        nodes += count(&t);
        deep = deep.max(depth(&t));
        collect_kinds(&t, &mut kinds);
        check_values(&t, &pts, &mut values).unwrap();
        check_derivative(&t, w, false, &pts, &mut derivs).unwrap();
    }
    let share = |s: &Stats| s.checked as f64 / (s.checked + s.skipped) as f64;
    eprintln!(
        "values {values:?}, derivatives {derivs:?}, mean size {}, max depth {deep}",
        nodes as f64 / 400.0
    );
    assert!(share(&values) > 0.35, "values: {values:?}");
    assert!(share(&derivs) > 0.35, "derivatives: {derivs:?}");
    assert!((7..=8).contains(&deep), "max depth {deep}");
    let mut all: Vec<String> = Func::ALL.iter().map(|f| f.name().to_string()).collect();
    all.extend(BINS.iter().map(|b| format!("{b:?}")));
    all.extend(["Neg", "powi", "powf"].map(String::from));
    let missing: Vec<&String> = all.iter().filter(|k| !kinds.contains(*k)).collect();
    assert!(missing.is_empty(), "node kinds never generated: {missing:?}");
}

/// The kinds of node in `t`: function names, binary operators, `Neg`, and `powi` / `powf` for
/// powers with integer / real constant exponents.
fn collect_kinds(t: &T, kinds: &mut HashSet<String>) {
    match t {
        T::Neg(a) => {
            kinds.insert("Neg".into());
            collect_kinds(a, kinds);
        }
        T::Func(f, a) => {
            kinds.insert(f.name().into());
            collect_kinds(a, kinds);
        }
        T::Bin(op, a, b) => {
            kinds.insert(format!("{op:?}"));
            if let (Bin::Pow, T::Const(c)) = (op, &**b) {
                kinds.insert(if c.fract() == 0.0 { "powi" } else { "powf" }.into());
            }
            collect_kinds(a, kinds);
            collect_kinds(b, kinds);
        }
        _ => {}
    }
}

/// A failure shrinks to a minimal expression: for "contains a node of this kind", the node
/// alone over leaves, whatever tree first showed it.
#[test]
fn shrinking_finds_minimal_expressions() {
    fn has(t: &T, pred: &dyn Fn(&T) -> bool) -> bool {
        pred(t)
            || match t {
                T::Neg(a) | T::Func(_, a) => has(a, pred),
                T::Bin(_, a, b) => has(a, pred) || has(b, pred),
                _ => false,
            }
    }
    type Pred = Box<dyn Fn(&T) -> bool>;
    let cases: [(&str, Pred, usize); 3] = [
        ("a division", Box::new(|t| matches!(t, T::Bin(Bin::Div, ..))), 3),
        ("an asin", Box::new(|t| matches!(t, T::Func(Func::Asin, _))), 2),
        (
            "ln under sqrt",
            Box::new(
                |t| matches!(t, T::Func(Func::Sqrt, a) if has(a, &|u| matches!(u, T::Func(Func::Ln, _)))),
            ),
            3,
        ),
    ];
    for (what, pred, size) in cases {
        let mut runner = TestRunner::new_with_rng(
            Config { cases: 1000, max_shrink_iters: 50_000, failure_persistence: None, ..Config::default() },
            proptest::test_runner::TestRng::deterministic_rng(proptest::test_runner::RngAlgorithm::ChaCha),
        );
        let result = runner.run(&tree(), |t| {
            prop_assert!(!has(&t, &pred), "contains {what}");
            Ok(())
        });
        match result {
            Err(proptest::test_runner::TestError::Fail(_, minimal)) => {
                assert_eq!(count(&minimal), size, "{what}: shrank only to {minimal:?}");
            }
            other => panic!("{what}: expected a failure, got {other:?}"),
        }
    }
}

fn count(t: &T) -> usize {
    match t {
        T::Neg(a) | T::Func(_, a) => 1 + count(a),
        T::Bin(_, a, b) => 1 + count(a) + count(b),
        _ => 1,
    }
}
fn depth(t: &T) -> usize {
    match t {
        T::Neg(a) | T::Func(_, a) => 1 + depth(a),
        T::Bin(_, a, b) => 1 + depth(a).max(depth(b)),
        _ => 0,
    }
}

/// Found by CI: `sqrt(sin(pi))` is sqrt(1.2e-16) = 1.1e-8 naively and exactly 0 after the
/// simplifier folds sin(pi); the value hangs on the rounding of the constant pi, so it is
/// skipped as ill-conditioned, while `sin(pi) * q0` (folded to 0, naively 1e-16 q0) is checked.
#[test]
fn a_value_hanging_on_a_rounded_constant_is_skipped() {
    let sin_pi = || T::Func(Func::Sin, Box::new(T::Const(PI)));
    let pts = [Point { q: [0.7, 1.6, -0.6], qd: [1.4, 0.0, -0.7], t: -1.2, p: [0.3, 0.8] }; 2];
    let mut stats = Stats::default();
    check_values(&T::Func(Func::Sqrt, Box::new(sin_pi())), &pts, &mut stats).unwrap();
    assert_eq!((stats.checked, stats.skipped), (0, 2));
    let scaled = T::Bin(Bin::Mul, Box::new(sin_pi()), Box::new(T::Coord(0)));
    check_values(&scaled, &pts, &mut stats).unwrap();
    assert_eq!((stats.checked, stats.skipped), (2, 2));
}
