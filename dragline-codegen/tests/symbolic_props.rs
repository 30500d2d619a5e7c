//! Property tests of the symbolic engine on random expression trees (depth <= 6, every node
//! kind):
//! - simplification never changes a value: the graph built through the simplifying
//!   constructors, evaluated by the tape, equals a naive recursive evaluation of the
//!   unsimplified tree wherever that is finite and well conditioned;
//! - symbolic derivatives (in each coordinate, in time, total) match central finite
//!   differences where the expression is smooth, both on the simplified graph and on the raw
//!   (unsimplified) one;
//! - substituting leaf values into the raw graph, through the constructors, keeps the value.

use std::collections::HashMap;
use std::f64::consts::PI;

use dragline_codegen::diff::{Differ, Wrt};
use dragline_codegen::graph::{Func, Graph, Id, Node};
use dragline_codegen::print::{to_math, DefaultNames};
use dragline_codegen::subst::substitute;
use dragline_codegen::tape::{Env, Tape};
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

/// Trees of depth at most 6; below the root each position is a leaf with probability 1/6.
fn tree() -> impl Strategy<Value = T> {
    let mut level = leaf().boxed();
    for _ in 0..6 {
        let inner = prop_oneof![1 => leaf(), 5 => level].boxed();
        level = prop_oneof![
            6 => (select(BINS.to_vec()), inner.clone(), inner.clone())
                .prop_map(|(op, a, b)| T::Bin(op, Box::new(a), Box::new(b))),
            1 => inner.clone().prop_map(|a| T::Neg(Box::new(a))),
            // powers with a constant integer exponent (the `powi` path)
            1 => (inner.clone(), -3i32..=4).prop_map(|(a, n)| {
                T::Bin(Bin::Pow, Box::new(a), Box::new(T::Const(n as f64)))
            }),
            3 => (select(Func::ALL.to_vec()), inner)
                .prop_map(|(f, a)| T::Func(f, Box::new(a))),
        ]
        .boxed();
    }
    prop_oneof![1 => leaf(), 9 => level]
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
    /// Every operation's result is scaled by `1 ± eps`, the signs pseudo-random from `seed`:
    /// a probe of how much rounding could move the value.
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
    #![proptest_config(Config { cases: 2048, failure_persistence: None, ..Config::default() })]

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
    for _ in 0..400 {
        let (t, w, pts) = strategy.new_tree(&mut runner).unwrap().current();
        nodes += count(&t);
        deep = deep.max(depth(&t));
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
