//! Frames on the two sides of a loop (issue 12, item 1), and the other constructs that combine
//! two vectors: every row of G, point and output, evaluated by the run-time evaluator, against
//! world coordinates computed by hand. The rule: both sides in one frame give rows in that
//! frame's coordinates; otherwise the rows are in the world. A displacement (a difference of
//! positions) changes frame by rotation only.
//!
//! Self-contained: no shared test helpers, so this file also works as a module of a combined
//! test binary.

use dragline_lang::evaluator::tape::{Env, Tape};
use dragline_lang::quantity::Quantity;

/// Every row of G, point (world position), output and bounded expression of a model, by name.
struct Values {
    rows: Vec<(String, f64)>,
    points: Vec<(String, [f64; 3])>,
    outputs: Vec<(String, f64)>,
    bounds: Vec<(String, f64)>,
}

impl Values {
    /// The rows of loop `name`, in order (`name.x`, `name.y`[, `name.z`]).
    fn rows(&self, name: &str) -> Vec<f64> {
        let rows: Vec<f64> =
            self.rows.iter().filter(|(n, _)| n.split('.').next() == Some(name)).map(|(_, v)| *v).collect();
        assert!(!rows.is_empty(), "no rows of loop `{name}` in {:?}", self.rows);
        rows
    }

    fn point(&self, name: &str) -> [f64; 3] {
        self.points.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("no point `{name}`")).1
    }

    fn output(&self, name: &str) -> f64 {
        self.outputs.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("no output `{name}`")).1
    }

    fn bound(&self, name: &str) -> f64 {
        self.bounds.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("no bound `{name}`")).1
    }
}

/// Compiles `src` and evaluates everything at coordinates `q` (parameters at their defaults,
/// t = 0).
fn evaluate(src: &str, q: &[f64]) -> Values {
    let c = dragline_lang::compile(src).unwrap_or_else(|d| {
        let messages: Vec<String> = d
            .iter()
            .filter(|d| d.severity == dragline_lang::syntax::diag::Severity::Error)
            .map(|d| format!("{}: {}", &src[d.span.start..d.span.end], d.message))
            .collect();
        panic!("the model does not compile: {messages:?}")
    });
    let (m, d) = (&c.model, &c.derived);
    assert_eq!(m.n(), q.len(), "coordinates");
    let roots: Vec<_> = [Quantity::Residual, Quantity::Points, Quantity::Outputs, Quantity::Bounds]
        .into_iter()
        .flat_map(|k| &d[k])
        .copied()
        .collect();
    let tape = Tape::compile(&m.graph, &roots).expect("compiles to a tape");
    let params: Vec<f64> = m.params.iter().map(|p| p.default).collect();
    let inputs = vec![[0.0; 3]; m.inputs.len()];
    let env = Env { q, qd: &[], t: 0.0, params: &params, inputs: &inputs };
    let mut out = vec![0.0; tape.num_outputs()];
    tape.eval(&env, &mut Vec::new(), &mut out);
    let (rows, rest) = out.split_at(m.m());
    let (points, rest) = rest.split_at(3 * m.points.len());
    let (outputs, bounds) = rest.split_at(m.outputs.len());
    Values {
        rows: m.constraints.iter().map(|c| c.name.clone()).zip(rows.iter().copied()).collect(),
        points: m
            .points
            .iter()
            .map(|p| p.name.clone())
            .zip(points.chunks(3).map(|p| [p[0], p[1], p[2]]))
            .collect(),
        outputs: m.outputs.iter().map(|o| o.name.clone()).zip(outputs.iter().copied()).collect(),
        bounds: m.bounds.iter().map(|b| b.name.clone()).zip(bounds.iter().copied()).collect(),
    }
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
    assert_eq!(
        got.len(),
        want.len(),
        "{what}: {} rows, expected {} ({got:?} vs {want:?})",
        got.len(),
        want.len()
    );
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= 1e-12 * (1.0 + w.abs()),
            "{what}[{k}]: {g} (expected {w}); all: {got:?} vs {want:?}"
        );
    }
}

// ---- planar ----

/// A planar prelude: world points, a shifted frame (the issue's), a shifted and rotated one,
/// and one nested in that.
const PLANAR: &str = "
mechanism frames_planar
param a = 0.7
coord r = 0.8
coord th = 0.1 in -pi .. pi
coord u = 0.3
coord v = -0.4
frame f = shift(5, 0)
frame g = shift(1, 2) * rotate(z, a)
frame h = g * rotate(z, 0.4) * shift(0.5, 0)
point B = (1, 0)
point W = (u, v)
point A in f = polar(r, th)
point P in g = polar(r, th)
point Q in g = (u, v)
point C in h = (u, v)
point C2 in h = polar(r, th)
point C3 = C + polar(0.2, th)
";

const PLANAR_Q: [f64; 4] = [0.8, 0.1, 0.3, -0.4];

/// The planar prelude's points in the world, by hand.
struct Planar {
    b: V3,
    w: V3,
    a: V3,
    p: V3,
    q: V3,
    c: V3,
    c3: V3,
    /// P and Q, C and C2 in their frames.
    p_local: V3,
    q_local: V3,
    c_local: V3,
    c2_local: V3,
}

fn planar() -> Planar {
    let [r, th, u, v] = PLANAR_Q;
    let a = 0.7;
    let g = |p: V3| add([1.0, 2.0, 0.0], rz(a, p));
    let h = |p: V3| g(rz(0.4, add([0.5, 0.0, 0.0], p)));
    Planar {
        b: [1.0, 0.0, 0.0],
        w: [u, v, 0.0],
        a: add([5.0, 0.0, 0.0], polar(r, th)),
        p: g(polar(r, th)),
        q: g([u, v, 0.0]),
        c: h([u, v, 0.0]),
        c3: h(add([u, v, 0.0], polar(0.2, th))),
        p_local: polar(r, th),
        q_local: [u, v, 0.0],
        c_local: [u, v, 0.0],
        c2_local: polar(r, th),
    }
}

fn planar_rows(statements: &str) -> Values {
    evaluate(&format!("{PLANAR}{statements}"), &PLANAR_Q)
}

/// x and y of a planar vector: a planar loop has no z row.
fn xy(p: V3) -> Vec<f64> {
    assert_eq!(p[2], 0.0);
    p[..2].to_vec()
}

#[test]
fn the_issue_model_has_world_rows() {
    // issue 12's model as reported: the rows said r cos(th) - 1, dropping the frame's shift
    let src = "
mechanism framed
frame f = shift(5, 0)
coord r = 0.8
coord th = 0.1 in -pi .. pi
point A in f = polar(r, th)
point B = (1, 0)
loop c: A == B
";
    let vals = evaluate(src, &[0.8, 0.1]);
    assert_close("c", &vals.rows("c"), &[5.0 + 0.8 * 0.1f64.cos() - 1.0, 0.8 * 0.1f64.sin()]);
    // and at the solution r = 4, th = pi, A is where B is
    let vals = evaluate(src, &[4.0, std::f64::consts::PI]);
    assert_close("c at the solution", &vals.rows("c"), &[0.0, 0.0]);
    assert_close("A at the solution", &vals.point("A"), &vals.point("B"));
}

#[test]
fn planar_framed_point_and_world_point_meet_in_the_world() {
    let vals = planar_rows("loop fw: A == B\nloop wf: B == A\nloop gw: P == B\nloop wg: W == Q\n");
    let p = planar();
    assert_close("fw", &vals.rows("fw"), &xy(sub(p.a, p.b)));
    assert_close("wf", &vals.rows("wf"), &xy(sub(p.b, p.a)));
    assert_close("gw", &vals.rows("gw"), &xy(sub(p.p, p.b)));
    assert_close("wg", &vals.rows("wg"), &xy(sub(p.w, p.q)));
}

#[test]
fn planar_two_frames_meet_in_the_world() {
    let vals = planar_rows("loop fg: A == P\nloop gf: Q == A\n");
    let p = planar();
    assert_close("fg", &vals.rows("fg"), &xy(sub(p.a, p.p)));
    assert_close("gf", &vals.rows("gf"), &xy(sub(p.q, p.a)));
}

#[test]
fn planar_nested_frame_meets_the_world_its_parent_and_itself() {
    let vals = planar_rows("loop hw: C == B\nloop hg: C == Q\nloop hh: C == C2\nloop inherited: C3 == W\n");
    let p = planar();
    assert_close("hw", &vals.rows("hw"), &xy(sub(p.c, p.b)));
    assert_close("hg", &vals.rows("hg"), &xy(sub(p.c, p.q)));
    // both in h: rows in h's coordinates
    assert_close("hh", &vals.rows("hh"), &xy(sub(p.c_local, p.c2_local)));
    // C3 = C + polar(0.2, th) is in h too (it inherits C's frame)
    assert_close("inherited", &vals.rows("inherited"), &xy(sub(p.c3, p.w)));
    assert_close("C3", &vals.point("C3"), &p.c3);
}

#[test]
fn planar_every_combination_in_one_model() {
    let vals = planar_rows(
        "loop ww: W == B\nloop fw: A == B\nloop wf: B == A\nloop gg: P == Q\nloop fg: A == P\n\
         loop hw: C == B\nloop hg: C == Q\nloop hh: C == C2\n",
    );
    let p = planar();
    assert_close("ww", &vals.rows("ww"), &xy(sub(p.w, p.b)));
    assert_close("fw", &vals.rows("fw"), &xy(sub(p.a, p.b)));
    assert_close("wf", &vals.rows("wf"), &xy(sub(p.b, p.a)));
    // same frame: rows in g's coordinates (not the world's: g rotates)
    assert_close("gg", &vals.rows("gg"), &xy(sub(p.p_local, p.q_local)));
    assert_close("fg", &vals.rows("fg"), &xy(sub(p.a, p.p)));
    assert_close("hw", &vals.rows("hw"), &xy(sub(p.c, p.b)));
    assert_close("hg", &vals.rows("hg"), &xy(sub(p.c, p.q)));
    assert_close("hh", &vals.rows("hh"), &xy(sub(p.c_local, p.c2_local)));
    for (name, want) in [("B", p.b), ("W", p.w), ("A", p.a), ("P", p.p), ("Q", p.q), ("C", p.c), ("C3", p.c3)]
    {
        assert_close(name, &vals.point(name), &want);
    }
}

#[test]
fn planar_displacements_change_frame_by_rotation_only() {
    // P - Q is a displacement in g: in the world it is rotated, not shifted; (P + Q) / 2 is a
    // position, P + Q counts g's origin twice, u P + (1 - u) B (a varying weight) is on the
    // segment from B to P
    let vals = planar_rows(
        "loop vv: P - Q == W - B\nloop mid: (P + Q) / 2 == B\nloop twice: P + Q == B\n\
         loop lerp: u*P + (1 - u)*B == W\noutput dx = x(P - Q)\noutput dy = y(P - Q)\n\
         output len = norm(P - Q)\noutput d = dist(P, Q)\nbound dxb: x(P - Q) <= 10\n",
    );
    let p = planar();
    let d = sub(p.p, p.q);
    assert_close("vv", &vals.rows("vv"), &xy(sub(d, sub(p.w, p.b))));
    let mid = [(p.p[0] + p.q[0]) / 2.0, (p.p[1] + p.q[1]) / 2.0, 0.0];
    assert_close("mid", &vals.rows("mid"), &xy(sub(mid, p.b)));
    assert_close("twice", &vals.rows("twice"), &xy(sub(add(p.p, p.q), p.b)));
    let u = PLANAR_Q[2];
    let lerp = add(p.p.map(|c| u * c), p.b.map(|c| (1.0 - u) * c));
    assert_close("lerp", &vals.rows("lerp"), &xy(sub(lerp, p.w)));
    assert_close("dx, dy", &[vals.output("dx"), vals.output("dy")], &xy(d));
    assert_close("len", &[vals.output("len")], &[norm(d)]);
    assert_close("dist", &[vals.output("d")], &[norm(d)]);
    assert_close("bound", &[vals.bound("dxb")], &[d[0]]);
}

#[test]
fn planar_arithmetic_across_frames_is_in_the_world() {
    // a framed point plus a world displacement; a framed point minus a world point
    let vals = planar_rows(
        "point M = P + (B - W)\npoint N = A + (P - Q)\noutput px = x(P - B)\noutput py = y(P - B)\n\
         output fg = norm(A - P)\nloop m: M == N\n",
    );
    let p = planar();
    let m = add(p.p, sub(p.b, p.w));
    let n = add(p.a, sub(p.p, p.q));
    assert_close("M", &vals.point("M"), &m);
    assert_close("N", &vals.point("N"), &n);
    assert_close("P - B", &[vals.output("px"), vals.output("py")], &xy(sub(p.p, p.b)));
    assert_close("|A - P|", &[vals.output("fg")], &[norm(sub(p.a, p.p))]);
    assert_close("m", &vals.rows("m"), &xy(sub(m, n)));
}

#[test]
fn a_position_given_in_another_frame_than_the_points_is_refused() {
    // `in f` says: these are coordinates in f; B's are the world's, P's are g's
    for (line, given) in [("point Z in f = B + (0, 1)", "the world"), ("point Z in f = P", "frame `g`")] {
        let src = format!("{PLANAR}{line}\nloop z: Z == B\n");
        let err = dragline_lang::compile(&src).err().unwrap_or_else(|| panic!("`{line}` compiles"));
        assert!(
            err.iter().any(|d| d.message.contains(&format!("this position is given in {given}"))),
            "{line}: {:?}",
            err.iter().map(|d| &d.message).collect::<Vec<_>>()
        );
    }
}

// ---- spatial ----

/// A spatial prelude: the issue's swung frame `house`, a frame nested in it, and an unrelated
/// one.
const SPATIAL: &str = "
mechanism frames_spatial
coord r = 0.8
coord th = 0.1
coord psi = 0.6
coord u = 0.3
frame house = rotate(y, psi) * shift(1, 2, 0)
frame boom = house * rotate(z, th) * shift(0, 0, 0.5)
frame f = shift(5, 0, 1) * rotate(x, 0.3)
point B = (1, 0, 0.5)
point W = (u, r, -u)
point A in house = polar(r, th)
point A2 in house = (u, 0.2)
point P in house = (u, 0.2, -0.3)
point C in boom = (r, u, 0.1)
point C2 in boom = (0.1, 0.2, u)
point D in f = (u, r, 0.2)
";

const SPATIAL_Q: [f64; 4] = [0.8, 0.1, 0.6, 0.3];

struct Spatial {
    b: V3,
    w: V3,
    a: V3,
    p: V3,
    c: V3,
    d: V3,
    a_local: V3,
    a2_local: V3,
    p_local: V3,
    c_local: V3,
    c2_local: V3,
}

fn spatial() -> Spatial {
    let [r, th, psi, u] = SPATIAL_Q;
    let house = |p: V3| ry(psi, add([1.0, 2.0, 0.0], p));
    let boom = |p: V3| house(rz(th, add([0.0, 0.0, 0.5], p)));
    let f = |p: V3| add([5.0, 0.0, 1.0], rx(0.3, p));
    Spatial {
        b: [1.0, 0.0, 0.5],
        w: [u, r, -u],
        a: house(polar(r, th)),
        p: house([u, 0.2, -0.3]),
        c: boom([r, u, 0.1]),
        d: f([u, r, 0.2]),
        a_local: polar(r, th),
        a2_local: [u, 0.2, 0.0],
        p_local: [u, 0.2, -0.3],
        c_local: [r, u, 0.1],
        c2_local: [0.1, 0.2, u],
    }
}

fn spatial_rows(statements: &str) -> Values {
    evaluate(&format!("{SPATIAL}{statements}"), &SPATIAL_Q)
}

#[test]
fn spatial_framed_point_and_world_point_meet_in_the_world() {
    // the issue's 3D case: a point in the swung house frame against a world point
    let vals = spatial_rows("loop hw: A == B\nloop wh: B == A\nloop fw: D == W\n");
    let s = spatial();
    assert_close("hw", &vals.rows("hw"), &sub(s.a, s.b));
    assert_close("wh", &vals.rows("wh"), &sub(s.b, s.a));
    assert_close("fw", &vals.rows("fw"), &sub(s.d, s.w));
}

#[test]
fn spatial_two_frames_and_nested_frames_meet_in_the_world() {
    let vals = spatial_rows("loop hf: P == D\nloop bw: C == B\nloop bh: C == P\nloop bf: D == C\n");
    let s = spatial();
    assert_close("hf", &vals.rows("hf"), &sub(s.p, s.d));
    assert_close("bw", &vals.rows("bw"), &sub(s.c, s.b));
    assert_close("bh", &vals.rows("bh"), &sub(s.c, s.p));
    assert_close("bf", &vals.rows("bf"), &sub(s.d, s.c));
}

#[test]
fn spatial_every_combination_in_one_model() {
    let vals = spatial_rows(
        "loop ww: W == B\nloop hw: A == B\nloop wh: B == A\nloop plane: A == A2\nloop hh: A == P\n\
         loop hf: P == D\nloop bw: C == B\nloop bh: C == P\nloop bb: C == C2\n\
         output dz = z(P - A)\noutput len = norm(C - P)\n",
    );
    let s = spatial();
    assert_close("ww", &vals.rows("ww"), &sub(s.w, s.b));
    assert_close("hw", &vals.rows("hw"), &sub(s.a, s.b));
    assert_close("wh", &vals.rows("wh"), &sub(s.b, s.a));
    // a planar loop in the swung frame stays two rows, in house coordinates
    assert_close("plane", &vals.rows("plane"), &sub(s.a_local, s.a2_local)[..2]);
    assert_close("hh", &vals.rows("hh"), &sub(s.a_local, s.p_local));
    assert_close("hf", &vals.rows("hf"), &sub(s.p, s.d));
    assert_close("bw", &vals.rows("bw"), &sub(s.c, s.b));
    assert_close("bh", &vals.rows("bh"), &sub(s.c, s.p));
    assert_close("bb", &vals.rows("bb"), &sub(s.c_local, s.c2_local));
    assert_close("z(P - A)", &[vals.output("dz")], &[sub(s.p, s.a)[2]]);
    assert_close("|C - P|", &[vals.output("len")], &[norm(sub(s.c, s.p))]);
    for (name, want) in [("B", s.b), ("W", s.w), ("A", s.a), ("P", s.p), ("C", s.c), ("D", s.d)] {
        assert_close(name, &vals.point(name), &want);
    }
}
