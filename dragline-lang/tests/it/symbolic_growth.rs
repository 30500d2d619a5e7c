//! Derivative graphs grow by a small constant factor over G, never exponentially, and deep
//! graphs differentiate, print, substitute and evaluate without deep recursion.

use std::collections::HashMap;

use dragline_lang::evaluator::tape::{Env, Tape};
use dragline_lang::symbolic::diff::{derivative, jacobian, Differ, Wrt};
use dragline_lang::symbolic::graph::{Func, Graph, Id, Node};
use dragline_lang::symbolic::order::{depth, reachable, size, use_counts};
use dragline_lang::symbolic::print::{to_lets, to_math, DefaultNames};
use dragline_lang::symbolic::subst::substitute;

/// A dragline-like model, 3 coordinates (swing q0, boom-bucket angles q1, q2), parameters
/// (lengths, the boom's foot), inputs u0 (drag rope), u1 (hoist rope): sums of products of
/// sines and cosines of sums of coordinates and constants. Returns the 3 rows of G.
fn dragline(g: &mut Graph) -> Vec<Id> {
    let q: Vec<Id> = (0..3).map(|i| g.coord(i)).collect();
    let p: Vec<Id> = (0..5).map(|i| g.param(i)).collect();
    let (u0, u1) = (g.input(0, 0), g.input(1, 0));
    let boom = g.constant(37f64.to_radians());
    let c = g.constant(1.57);
    let (s0, c0) = (g.func(Func::Sin, q[0]), g.func(Func::Cos, q[0]));
    // bucket in the boom plane: boom tip + hoist rope hanging at q1 + q2 + 1.57
    let a1 = g.add(q[1], c);
    let a12 = g.add(a1, q[2]);
    let (sb, cb) = (g.func(Func::Sin, boom), g.func(Func::Cos, boom));
    let tip_r = g.mul(p[0], cb);
    let tip_z = g.mul(p[0], sb);
    let ca = g.func(Func::Cos, a12);
    let sa = g.func(Func::Sin, a12);
    let hr = g.mul(u1, ca);
    let hz = g.mul(u1, sa);
    let r = g.add(tip_r, hr);
    let z = g.add(tip_z, hz);
    // drag rope from the fairlead (p1 ahead of the swing axis) to the bucket, length u0
    let fr = g.sub(r, p[1]);
    let cq1 = g.func(Func::Cos, q[1]);
    let sq1 = g.func(Func::Sin, q[1]);
    let dr = g.mul(p[2], cq1);
    let dz = g.mul(p[2], sq1);
    let ex = g.sub(fr, dr);
    let ez = g.sub(z, dz);
    let two = g.constant(2.0);
    let ex2 = g.pow(ex, two);
    let ez2 = g.pow(ez, two);
    let d2 = g.add(ex2, ez2);
    let u02 = g.pow(u0, two);
    let g0 = g.sub(d2, u02);
    // the bucket's world position (swing by q0) must stay on the target line
    let x = g.mul(r, c0);
    let y = g.mul(r, s0);
    let px = g.mul(p[3], s0);
    let g1 = g.sub(x, px);
    // the bucket's lip, p4 from the hoist point at 0.64 rad from the rope, lies on the ground
    // slope through the boom foot: z_lip = tan(p5) (x_lip - p1 cos q0) - y_lip sin(q0 - q2)
    let lip_off = g.constant(0.64);
    let la = g.add(a12, lip_off);
    let (cl, sl) = (g.func(Func::Cos, la), g.func(Func::Sin, la));
    let lr = g.mul(p[4], cl);
    let lz = g.mul(p[4], sl);
    let r_lip = g.add(r, lr);
    let z_lip = g.add(z, lz);
    let x_lip = g.mul(r_lip, c0);
    let y_lip = g.mul(r_lip, s0);
    let foot = g.mul(p[1], c0);
    let run = g.sub(x_lip, foot);
    let slope = g.param(5);
    let ts = g.func(Func::Tan, slope);
    let rise = g.mul(ts, run);
    let ang = g.sub(q[0], q[2]);
    let sang = g.func(Func::Sin, ang);
    let w = g.mul(y_lip, sang);
    let rhs = g.sub(rise, w);
    let g2 = g.sub(z_lip, rhs);
    let _ = y;
    vec![g0, g1, g2]
}

/// A planar chain of `links` links whose joint angles cycle through 3 coordinates, closing on
/// a target point: G has 2 rows, its size grows linearly in `links`.
fn chain(g: &mut Graph, links: usize) -> Vec<Id> {
    let mut angle = g.constant(0.0);
    let (mut x, mut y) = (g.constant(0.0), g.constant(0.0));
    for j in 0..links {
        let qj = g.coord(j % 3);
        let offset = g.constant(0.1 * j as f64 + 0.3);
        let a = g.add(angle, qj);
        angle = g.add(a, offset);
        let len = g.param(j);
        let (c, s) = (g.func(Func::Cos, angle), g.func(Func::Sin, angle));
        let dx = g.mul(len, c);
        let dy = g.mul(len, s);
        x = g.add(x, dx);
        y = g.add(y, dy);
    }
    let (u0, u1) = (g.input(0, 0), g.input(1, 0));
    vec![g.sub(x, u0), g.sub(y, u1)]
}

/// A deep composition: x_{k+1} = sin(x_k) q_{k mod 3} + cos(x_k), each level using x_k twice
/// (a tree expansion would be exponential), with `t` entering through u0.
fn composition(g: &mut Graph, levels: usize) -> Vec<Id> {
    let u0 = g.input(0, 0);
    let mut x = g.coord(0);
    for k in 0..levels {
        let q = g.coord(k % 3);
        let s = g.func(Func::Sin, x);
        let c = g.func(Func::Cos, x);
        let m = g.mul(s, q);
        x = g.add(m, c);
        if k % 10 == 9 {
            x = g.mul(x, u0);
        }
    }
    vec![x]
}

struct Growth {
    g: usize,
    j: usize,
    gamma: usize,
    g_t: usize,
    g_tt: usize,
    j_t: usize,
}

fn flat(rows: &[Vec<Id>]) -> Vec<Id> {
    rows.iter().flatten().copied().collect()
}

/// Sizes of G and of the derivatives the solvers need, with gamma = -(d/dt)^2 G along qd.
fn growth(g: &mut Graph, rows: &[Id], n: usize) -> Growth {
    let j = jacobian(g, rows, n);
    let g_t = derivative(g, rows, Wrt::Time);
    let g_tt = derivative(g, &g_t, Wrt::Time);
    let j_t = derivative(g, &flat(&j), Wrt::Time);
    let total = derivative(g, rows, Wrt::Total);
    let total2 = derivative(g, &total, Wrt::Total);
    let gamma: Vec<Id> = total2.iter().map(|&e| g.neg(e)).collect();
    Growth {
        g: size(g, rows),
        j: size(g, &flat(&j)),
        gamma: size(g, &gamma),
        g_t: size(g, &g_t),
        g_tt: size(g, &g_tt),
        j_t: size(g, &j_t),
    }
}

fn report(name: &str, n: usize, s: &Growth) {
    eprintln!(
        "{name}: size(G) = {}, size(J) = {} ({:.2} x G, {:.2} x n G), size(gamma) = {} ({:.2} x G), \
         G_t {:.2}, G_tt {:.2}, J_t {:.2} x G",
        s.g,
        s.j,
        s.j as f64 / s.g as f64,
        s.j as f64 / (n * s.g) as f64,
        s.gamma,
        s.gamma as f64 / s.g as f64,
        s.g_t as f64 / s.g as f64,
        s.g_tt as f64 / s.g as f64,
        s.j_t as f64 / s.g as f64,
    );
}

#[test]
fn dragline_model_derivatives_stay_small() {
    let mut g = Graph::new();
    let rows = dragline(&mut g);
    let s = growth(&mut g, &rows, 3);
    report("dragline", 3, &s);
    assert!((40..=70).contains(&s.g), "size(G) = {}", s.g);
    assert!(s.j <= 3 * 3 * s.g);
    assert!(s.gamma <= 8 * s.g);
    assert!(s.g_t <= 3 * s.g && s.g_tt <= 4 * s.g && s.j_t <= 9 * s.g);
}

#[test]
fn chain_derivatives_grow_linearly() {
    let mut ratios = Vec::new();
    for links in [2, 4, 8, 16, 32, 64] {
        let mut g = Graph::new();
        let rows = chain(&mut g, links);
        let s = growth(&mut g, &rows, 3);
        report(&format!("chain of {links}"), 3, &s);
        assert!(s.j <= 3 * 3 * s.g, "links {links}");
        assert!(s.gamma <= 8 * s.g, "links {links}");
        ratios.push(s.gamma as f64 / s.g as f64);
    }
    // the factor does not grow with the model
    let (first, last) = (ratios[1], *ratios.last().unwrap());
    assert!(last <= 1.25 * first, "gamma/G: {ratios:?}");
}

#[test]
fn deep_composition_derivatives_grow_linearly() {
    for levels in [50, 200, 800] {
        let mut g = Graph::new();
        let rows = composition(&mut g, levels);
        let s = growth(&mut g, &rows, 3);
        report(&format!("composition of {levels}"), 3, &s);
        assert!(s.j <= 3 * 3 * s.g, "levels {levels}");
        assert!(s.gamma <= 8 * s.g, "levels {levels}");
    }
}

/// gamma computed as the paper writes it, -(J qd)_q qd - 2 J_t qd - G_tt, equals the second
/// total derivative along qd (negated).
#[test]
fn gamma_two_ways() {
    let mut g = Graph::new();
    let rows = dragline(&mut g);
    let n = 3;
    let j = jacobian(&mut g, &rows, n);
    let qd: Vec<Id> = (0..n).map(|k| g.vel(k)).collect();
    let mut by_formula = Vec::new();
    for (i, &row) in rows.iter().enumerate() {
        let terms: Vec<Id> = (0..n).map(|k| g.mul(j[i][k], qd[k])).collect();
        let jqd = g.sum(terms);
        let mut acc = Vec::new();
        for (k, &v) in qd.iter().enumerate() {
            let d = Differ::new(Wrt::Coord(k)).diff(&mut g, jqd);
            acc.push(g.mul(d, v));
        }
        let quad = g.sum(acc);
        let jt: Vec<Id> = (0..n)
            .map(|k| {
                let d = Differ::new(Wrt::Time).diff(&mut g, j[i][k]);
                g.mul(d, qd[k])
            })
            .collect();
        let jtqd = g.sum(jt);
        let gt = Differ::new(Wrt::Time).diff(&mut g, row);
        let gtt = Differ::new(Wrt::Time).diff(&mut g, gt);
        let two = g.constant(2.0);
        let m = g.mul(two, jtqd);
        let a = g.add(quad, m);
        let b = g.add(a, gtt);
        by_formula.push(g.neg(b));
    }
    let total = derivative(&mut g, &rows, Wrt::Total);
    let total2 = derivative(&mut g, &total, Wrt::Total);
    let gamma: Vec<Id> = total2.iter().map(|&e| g.neg(e)).collect();
    let mut roots = by_formula.clone();
    roots.extend(&gamma);
    let tape = Tape::compile(&g, &roots).unwrap();
    let inputs = [[1.7, -0.3, 0.2], [0.9, 0.4, -0.1]];
    let env = Env {
        q: &[0.4, -0.6, 1.1],
        qd: &[0.3, -0.8, 0.5],
        t: 0.5,
        params: &[3.0, 0.7, 1.2, 0.4, 0.9, 0.2],
        inputs: &inputs,
    };
    let mut out = vec![0.0; roots.len()];
    tape.eval(&env, &mut Vec::new(), &mut out);
    for i in 0..rows.len() {
        let (a, b) = (out[i], out[rows.len() + i]);
        assert!((a - b).abs() <= 1e-12 * (1.0 + a.abs()), "row {i}: {a} vs {b}");
    }
}

/// 10,000 nested levels: differentiate (partial and twice total), print, substitute, order
/// and evaluate on a thread with a small stack, so any depth-proportional recursion fails.
#[test]
fn ten_thousand_deep_composition_without_recursion() {
    let worker = std::thread::Builder::new()
        .stack_size(256 * 1024)
        .spawn(|| {
            let levels = 10_000;
            let mut g = Graph::new();
            let mut x = g.coord(0);
            let k = g.constant(0.001);
            for i in 0..levels {
                let s = g.func(Func::Sin, x);
                let q = g.coord(1 + i % 2);
                let m = g.mul(k, q);
                x = g.add(s, m);
            }
            assert_eq!(depth(&g, &[x]), [2 * levels]);
            let dq = Differ::new(Wrt::Coord(0)).diff(&mut g, x);
            let mut total = Differ::new(Wrt::Total);
            let d1 = total.diff(&mut g, x);
            let d2 = Differ::new(Wrt::Total).diff(&mut g, d1);
            let (sg, sd2) = (size(&g, &[x]), size(&g, &[d2]));
            assert!(sd2 <= 8 * sg, "size(G) = {sg}, size(d2) = {sd2}");

            let math = to_math(&g, x, &DefaultNames);
            assert_eq!(math.matches("sin(").count(), levels);
            let lets = to_lets(&g, &[dq, d2], &DefaultNames);
            assert_eq!(lets.lines().count(), size(&g, &[dq, d2]) + 2);

            let zero = |g: &mut Graph, n: Node| matches!(n, Node::Coord(1 | 2)).then(|| g.constant(0.0));
            let mut zero = zero;
            let r = substitute(&mut g, x, &mut zero, &mut HashMap::new());
            assert_eq!(depth(&g, &[r]), [levels]);

            let roots = [x, dq, d1, d2, r];
            assert_eq!(use_counts(&g, &roots)[&x], 1);
            assert!(reachable(&g, &roots).windows(2).all(|w| w[0] < w[1]));
            let tape = Tape::compile(&g, &roots).unwrap();
            let env = Env { q: &[0.5, 0.2, -0.3], qd: &[0.1, 0.2, 0.3], t: 0.0, params: &[], inputs: &[] };
            let mut out = [0.0; 5];
            tape.eval_checked(&env, &mut Vec::new(), &mut out).unwrap();
            // sin iterated 10,000 times decays slowly towards 0; its derivative is small and
            // positive
            assert!(out.iter().all(|v| v.is_finite()));
            assert!(out[1] > 0.0 && out[1] < 1.0, "{out:?}");
            drop(g);
        })
        .unwrap();
    worker.join().unwrap();
}
