//! Frames on the two sides of a loop (issue 12, item 1) through `dragline::mechanism!`: the
//! generated rows, points and outputs against world coordinates computed by hand, the
//! generated code against `dragline::Model` (the run-time evaluator), and the issue's models
//! solved (the solution puts the two points at one place in the world). Both sides in one
//! frame give rows in that frame's coordinates; otherwise the rows are in the world.
//!
//! Self-contained: no shared test helpers, so this file also works as a module of a combined
//! test binary.

use dragline::{Mechanism, Model, Newton, NewtonOptions};

mod gen {
    dragline::mechanism!("tests/models/frames_planar.loop");
    dragline::mechanism!("tests/models/frames_spatial.loop");
    dragline::mechanism!(
        source = r#"
mechanism framed "issue 12: a point in a shifted frame meets a world point"
frame f = shift(5, 0)
coord r = 0.8
coord th = 0.1 in -pi .. pi
point A in f = polar(r, th)
point B = (1, 0)
loop c: A == B
"#
    );
    dragline::mechanism!(
        source = r#"
mechanism framed_house "issue 12: a point in a swung frame meets a world point"
coord psi = -0.4
coord r = 2
coord th = -1.4
frame house = rotate(y, psi) * shift(1, 2, 0)
point A in house = polar(r, th)
point B = (1, 0, 0.5)
loop c: A == B
"#
    );
}

// ---- world coordinates by hand ----

type V3 = [f64; 3];

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Rotation by `a` about x.
fn rx(a: f64, p: V3) -> V3 {
    let (s, c) = a.sin_cos();
    [p[0], c * p[1] - s * p[2], s * p[1] + c * p[2]]
}

/// Rotation by `a` about y.
fn ry(a: f64, p: V3) -> V3 {
    let (s, c) = a.sin_cos();
    [c * p[0] + s * p[2], p[1], -s * p[0] + c * p[2]]
}

/// Rotation by `a` about z.
fn rz(a: f64, p: V3) -> V3 {
    let (s, c) = a.sin_cos();
    [c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]]
}

fn polar(r: f64, a: f64) -> V3 {
    [r * a.cos(), r * a.sin(), 0.0]
}

fn norm(a: V3) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

#[track_caller]
fn assert_close(what: &str, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{what}: {got:?} vs {want:?}");
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= 1e-12 * (1.0 + w.abs()),
            "{what}[{k}]: {g} (expected {w}); all: {got:?} vs {want:?}"
        );
    }
}

// ---- evaluation through the Mechanism trait ----

fn residual(m: &dyn Mechanism, q: &[f64]) -> Vec<f64> {
    let mut g = vec![0.0; m.dims().m];
    m.residual(q, 0.0, &[], &mut g);
    g
}

/// The rows of loop `name`.
fn rows(m: &dyn Mechanism, g: &[f64], name: &str) -> Vec<f64> {
    let rows: Vec<f64> = (0..g.len())
        .filter(|&i| m.constraint_name(i).split('.').next() == Some(name))
        .map(|i| g[i])
        .collect();
    assert!(!rows.is_empty(), "{}: no loop `{name}`", m.name());
    rows
}

fn point(m: &dyn Mechanism, q: &[f64], name: &str) -> V3 {
    let mut pts = vec![[0.0; 3]; m.dims().points];
    m.points(q, 0.0, &[], &mut pts);
    let i = (0..pts.len()).find(|&i| m.point_name(i) == name).unwrap_or_else(|| panic!("no point {name}"));
    pts[i]
}

fn output(m: &dyn Mechanism, q: &[f64], name: &str) -> f64 {
    let mut out = vec![0.0; m.dims().outputs];
    m.outputs(q, 0.0, &[], &mut out);
    out[(0..out.len()).find(|&i| m.output_name(i) == name).unwrap_or_else(|| panic!("no output {name}"))]
}

/// The generated code and the run-time evaluator agree on everything at a few states.
fn agree(a: &dyn Mechanism, b: &dyn Mechanism, q0: &[f64]) {
    let d = a.dims();
    assert_eq!(d, b.dims());
    for s in 0..4 {
        let q: Vec<f64> = q0.iter().enumerate().map(|(k, x)| x + 0.1 * ((s * 3 + k) % 5) as f64).collect();
        let qd: Vec<f64> = (0..d.n).map(|k| 0.2 * k as f64 - 0.3).collect();
        type Eval = Box<dyn Fn(&dyn Mechanism, &mut [f64])>;
        let (q1, q2, qd1) = (q.clone(), q.clone(), qd.clone());
        let (q3, q4, q5, q6) = (q.clone(), q.clone(), q.clone(), q.clone());
        let cases: Vec<(&str, usize, Eval)> = vec![
            ("G", d.m, Box::new(move |m, o| m.residual(&q1, 0.0, &[], o))),
            ("J", d.m * d.n, Box::new(move |m, o| m.jacobian(&q2, 0.0, &[], o))),
            ("gamma", d.m, Box::new(move |m, o| m.gamma(&q3, &qd1, 0.0, &[], o))),
            ("outputs", d.outputs, Box::new(move |m, o| m.outputs(&q4, 0.0, &[], o))),
            ("bounds", d.bounds, Box::new(move |m, o| m.bound_values(&q5, 0.0, &[], o))),
            (
                "points",
                3 * d.points,
                Box::new(move |m, o| {
                    let mut p = vec![[0.0; 3]; o.len() / 3];
                    m.points(&q6, 0.0, &[], &mut p);
                    o.copy_from_slice(p.as_flattened());
                }),
            ),
        ];
        for (what, len, f) in cases {
            let (mut x, mut y) = (vec![0.0; len], vec![0.0; len]);
            f(a, &mut x);
            f(b, &mut y);
            for k in 0..len {
                assert!(
                    (x[k] - y[k]).abs() <= 1e-12 * (1.0 + y[k].abs()),
                    "{} {what}[{k}]: generated {} vs evaluator {}",
                    a.name(),
                    x[k],
                    y[k]
                );
            }
        }
    }
}

fn load(path: &str) -> Model {
    Model::load(path).unwrap_or_else(|e| panic!("{e}"))
}

// ---- planar ----

const PLANAR_Q: [f64; 4] = [0.8, 0.1, 0.3, -0.4];

#[test]
fn planar_generated_rows_are_in_the_frame_or_the_world() {
    let m = gen::FramesPlanar::default();
    let [r, th, u, v] = PLANAR_Q;
    let g = |p: V3| add([1.0, 2.0, 0.0], rz(0.7, p));
    let h = |p: V3| g(rz(0.4, add([0.5, 0.0, 0.0], p)));
    let (b, w) = ([1.0, 0.0, 0.0], [u, v, 0.0]);
    let a = add([5.0, 0.0, 0.0], polar(r, th));
    let (p_l, q_l, c_l, c2_l) = (polar(r, th), [u, v, 0.0], [u, v, 0.0], polar(r, th));
    let (p, q, c) = (g(p_l), g(q_l), h(c_l));
    let c3 = h(add(c_l, polar(0.2, th)));
    let mid = add(p, sub(b, w));
    let expected: [(&str, V3); 8] = [
        ("ww", sub(w, b)),
        ("fw", sub(a, b)),
        ("wf", sub(b, a)),
        ("gg", sub(p_l, q_l)),
        ("fg", sub(a, p)),
        ("hg", sub(c, q)),
        ("hh", sub(c_l, c2_l)),
        ("vv", sub(sub(p, q), sub(w, b))),
    ];
    let res = residual(&m, &PLANAR_Q);
    for (name, want) in expected {
        assert_close(name, &rows(&m, &res, name), &want[..2]);
    }
    for (name, want) in [("B", b), ("W", w), ("A", a), ("P", p), ("Q", q), ("C", c), ("C3", c3), ("M", mid)] {
        assert_close(name, &point(&m, &PLANAR_Q, name), &want);
    }
    assert_close("dx", &[output(&m, &PLANAR_Q, "dx")], &[p[0] - q[0]]);
    assert_close("len", &[output(&m, &PLANAR_Q, "len")], &[norm(sub(p, q))]);
    assert_close("mx", &[output(&m, &PLANAR_Q, "mx")], &[mid[0]]);
    let mut bounds = [0.0];
    Mechanism::bound_values(&m, &PLANAR_Q, 0.0, &[], &mut bounds);
    assert_close("dxb", &bounds, &[p[0] - q[0]]);
}

#[test]
fn planar_generated_agrees_with_the_evaluator() {
    agree(&gen::FramesPlanar::default(), &load("tests/models/frames_planar.loop"), &PLANAR_Q);
}

// ---- spatial ----

const SPATIAL_Q: [f64; 4] = [0.8, 0.1, 0.6, 0.3];

#[test]
fn spatial_generated_rows_are_in_the_frame_or_the_world() {
    let m = gen::FramesSpatial::default();
    let [r, th, psi, u] = SPATIAL_Q;
    let house = |p: V3| ry(psi, add([1.0, 2.0, 0.0], p));
    let boom = |p: V3| house(rz(th, add([0.0, 0.0, 0.5], p)));
    let f = |p: V3| add([5.0, 0.0, 1.0], rx(0.3, p));
    let (b, w) = ([1.0, 0.0, 0.5], [u, r, -u]);
    let (a_l, a2_l, p_l, c_l, c2_l) =
        (polar(r, th), [u, 0.2, 0.0], [u, 0.2, -0.3], [r, u, 0.1], [0.1, 0.2, u]);
    let (a, p, c, d) = (house(a_l), house(p_l), boom(c_l), f([u, r, 0.2]));
    let expected: [(&str, &[f64]); 9] = [
        ("ww", &sub(w, b)),
        ("hw", &sub(a, b)),
        ("wh", &sub(b, a)),
        ("plane", &sub(a_l, a2_l)[..2]),
        ("hh", &sub(a_l, p_l)),
        ("hf", &sub(p, d)),
        ("bw", &sub(c, b)),
        ("bh", &sub(c, p)),
        ("bb", &sub(c_l, c2_l)),
    ];
    let res = residual(&m, &SPATIAL_Q);
    for (name, want) in expected {
        assert_close(name, &rows(&m, &res, name), want);
    }
    for (name, want) in [("B", b), ("W", w), ("A", a), ("P", p), ("C", c), ("D", d)] {
        assert_close(name, &point(&m, &SPATIAL_Q, name), &want);
    }
    assert_close("dz", &[output(&m, &SPATIAL_Q, "dz")], &[p[2] - a[2]]);
    assert_close("len", &[output(&m, &SPATIAL_Q, "len")], &[norm(sub(c, p))]);
}

#[test]
fn spatial_generated_agrees_with_the_evaluator() {
    agree(&gen::FramesSpatial::default(), &load("tests/models/frames_spatial.loop"), &SPATIAL_Q);
}

// ---- the issue's models, solved ----

/// Solves `m` from its initial guess; returns the world positions of A and B there.
fn solved(m: &dyn Mechanism) -> (V3, V3) {
    let mut q = vec![0.0; m.dims().n];
    m.initial_guess(&mut q);
    let opts = NewtonOptions::default().with_full_turn_wraps(m);
    Newton::new(m).unwrap().solve(m, &mut q, 0.0, &[], &opts).unwrap_or_else(|e| panic!("{}: {e}", m.name()));
    (point(m, &q, "A"), point(m, &q, "B"))
}

#[test]
fn the_issue_models_solve_to_one_world_point() {
    let planar = gen::Framed::default();
    let res = residual(&planar, &[0.8, 0.1]);
    assert_close("c", &res, &[5.0 + 0.8 * 0.1f64.cos() - 1.0, 0.8 * 0.1f64.sin()]);
    let (a, b) = solved(&planar);
    assert!(norm(sub(a, b)) < 1e-9, "A at the solution: {a:?}, B {b:?}");

    let house = gen::FramedHouse::default();
    let (a, b) = solved(&house);
    assert!(norm(sub(a, b)) < 1e-9, "A at the solution (house): {a:?}, B {b:?}");
    assert_close("B", &b, &[1.0, 0.0, 0.5]);
}
