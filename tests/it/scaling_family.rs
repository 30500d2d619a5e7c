//! The scaling families of `tools/family` against independent truths:
//! - the ladder of four-bars, tracked over a whole crank revolution, against the closed-form
//!   four-bar solution chained loop by loop (N = 4 and 64);
//! - the finite-segment rope in equilibrium against the catenary of the same length and span,
//!   converging at O(1/N^2) (N = 32 and 128), at the start and after tracking the pay-out;
//! - a chain 256 points deep through the proc macro (the expansion runs inside rustc), against
//!   its geometric-series end point.
//!
//! Solved with the run-time evaluator (`Model`) and the dense Newton and tracker.

use dragline::{
    Describe, Mechanism, Model, Newton, NewtonOptions, NoInputs, TimeGrid, TrackOptions, Tracker, Trajectory,
};
use dragline_family::{rope_multipliers, Family, LADDER, ROPE};
use std::f64::consts::PI;

fn load(family: Family, n: usize) -> Model {
    let src = family.source(n).unwrap();
    Model::from_source(&format!("{}_{n}.loop", family.name()), &src).unwrap_or_else(|e| panic!("{e}"))
}

/// `x - y` reduced to (-pi, pi].
fn angle_diff(x: f64, y: f64) -> f64 {
    let d = (x - y).rem_euclid(2.0 * PI);
    if d > PI {
        d - 2.0 * PI
    } else {
        d
    }
}

// ---- the ladder ----

/// The two assemblies of a four-bar: the far coupler joint B at distance `b` from the driven
/// joint `a` and `r` from the pivot `p`, on the side `side` (+1: left of a -> p).
fn circle_intersection(a: (f64, f64), p: (f64, f64), b: f64, r: f64, side: f64) -> (f64, f64) {
    // law of cosines at `a`: the angle between a -> p and a -> B
    let (dx, dy) = (p.0 - a.0, p.1 - a.1);
    let dist = dx.hypot(dy);
    let cos = (b * b + dist * dist - r * r) / (2.0 * b * dist);
    assert!(cos.abs() < 1.0, "the loop does not assemble (cos {cos})");
    let angle = dy.atan2(dx) + side * cos.acos();
    (a.0 + b * angle.cos(), a.1 + b * angle.sin())
}

/// The ladder's coordinates `[phi1, psi1, phi2, psi2, ...]` at crank angle `theta`: each loop
/// solved from the previous one's output lever, each on its assembly side `sides[k]`.
fn ladder_truth(theta: f64, sides: &[f64]) -> Vec<f64> {
    let mut q = Vec::new();
    let mut lever = theta;
    for (k, &side) in sides.iter().enumerate() {
        let pivot_in = (k as f64 * LADDER.d, 0.0);
        let pivot_out = ((k + 1) as f64 * LADDER.d, 0.0);
        // odd loops (k even here) drive with the arm a, even loops with the arm c reversed
        let (arm_in, arm_out, dir) =
            if k % 2 == 0 { (LADDER.a, LADDER.c, lever) } else { (LADDER.c, LADDER.a, lever + PI) };
        let joint = (pivot_in.0 + arm_in * dir.cos(), pivot_in.1 + arm_in * dir.sin());
        let far = circle_intersection(joint, pivot_out, LADDER.b, arm_out, side);
        let psi = (far.1 - joint.1).atan2(far.0 - joint.0);
        lever = (far.1 - pivot_out.1).atan2(far.0 - pivot_out.0);
        q.push(lever);
        q.push(psi);
    }
    q
}

/// The side of each loop's assembly in a solved configuration: the sign of the turn from
/// (driven joint -> next pivot) to (driven joint -> far joint).
fn sides(q: &[f64], theta: f64) -> Vec<f64> {
    let n = q.len() / 2;
    (0..n)
        .map(|k| {
            let lever = if k == 0 { theta } else { q[2 * k - 2] };
            let (arm_in, dir) = if k % 2 == 0 { (LADDER.a, lever) } else { (LADDER.c, lever + PI) };
            let joint = (k as f64 * LADDER.d + arm_in * dir.cos(), arm_in * dir.sin());
            let to_pivot = ((k + 1) as f64 * LADDER.d - joint.0, -joint.1);
            let psi = q[2 * k + 1];
            let cross = to_pivot.0 * psi.sin() - to_pivot.1 * psi.cos();
            cross.signum()
        })
        .collect()
}

fn ladder_over_a_revolution(n: usize, steps: usize) {
    let model = load(Family::Ladder, n);
    let d = model.dims();
    assert_eq!((d.n, d.m), (2 * n, 2 * n));
    let mut q0 = vec![0.0; d.n];
    model.initial_guess(&mut q0);
    let grid = TimeGrid::new(0.0, 1.0, 1.0 / steps as f64);
    let mut tracker = Tracker::new(&model, &TrackOptions::default()).unwrap();
    let out = tracker.run(&model, &grid, &q0, &mut NoInputs, Trajectory::with_capacity(d, grid.len()));
    let traj = out.into_result().unwrap_or_else(|e| panic!("N = {n}: {e}"));
    assert_eq!(traj.len(), steps + 1);
    let omega = LADDER.omega;
    let side = sides(traj.q(0), 0.0);
    // the assemblies alternate with the loops' orientation (see tools/family/src/ladder.rs)
    assert!(side.iter().enumerate().all(|(k, s)| *s == if k % 2 == 0 { side[0] } else { -side[0] }));
    let mut worst: f64 = 0.0;
    for i in 0..traj.len() {
        let t = traj.time(i);
        let truth = ladder_truth(omega * t, &side);
        for (k, (&got, &want)) in traj.q(i).iter().zip(&truth).enumerate() {
            let e = angle_diff(got, want).abs();
            assert!(
                e < 1e-9,
                "N = {n}, t = {t}: coordinate {} is {got}, closed form {want}",
                model.coord_name(k)
            );
            worst = worst.max(e);
        }
        // velocities against central differences of the closed form (every 10th step)
        if i % 10 == 5 {
            let h = 1e-6;
            let (p, m) = (ladder_truth(omega * (t + h), &side), ladder_truth(omega * (t - h), &side));
            for k in 0..d.n {
                let fd = angle_diff(p[k], m[k]) / (2.0 * h);
                let qd = traj.qd(i)[k];
                assert!((qd - fd).abs() < 1e-5 * (1.0 + fd.abs()), "N = {n}, t = {t}: qd[{k}] {qd} vs {fd}");
            }
        }
    }
    // every lever made a whole turn with the crank: two loops make a half turn
    let last = traj.len() - 1;
    let turned = traj.q(last)[2 * n - 2] - traj.q(0)[2 * n - 2];
    assert!((turned - 2.0 * PI).abs() < 1e-9, "N = {n}: the last lever turned {turned}");
    assert!(worst < 1e-9);
}

#[test]
fn a_ladder_of_4_follows_the_chained_closed_form() {
    ladder_over_a_revolution(4, 200);
}

#[test]
fn a_ladder_of_64_follows_the_chained_closed_form() {
    ladder_over_a_revolution(64, 100);
}

// ---- the rope ----

/// The catenary from the sheave (0, 0) to (span, -drop) of length `len`:
/// `y = a cosh((x - x0) / a) + c`. Returns `a` and the node at arc length `s`.
struct Catenary {
    a: f64,
    /// `(x_sheave - x0) / a`
    u1: f64,
}

impl Catenary {
    fn new(span: f64, drop: f64, len: f64) -> Catenary {
        // sqrt(L^2 - drop^2) = 2 a sinh(span / (2 a)): decreasing in a; bisect on log a
        let target = (len * len - drop * drop).sqrt();
        let f = |a: f64| 2.0 * a * (span / (2.0 * a)).sinh() - target;
        let (mut lo, mut hi) = ((span * 1e-3).ln(), (span * 1e6).ln());
        assert!(f(lo.exp()) > 0.0 && f(hi.exp()) < 0.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if f(mid.exp()) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let a = (0.5 * (lo + hi)).exp();
        // dy / L = tanh((u1 + u2) / 2), u2 - u1 = span / a
        let u1 = (-drop / len).atanh() - span / (2.0 * a);
        Catenary { a, u1 }
    }

    /// The point at arc length `s` from the sheave.
    fn at(&self, s: f64) -> (f64, f64) {
        let (a, u1) = (self.a, self.u1);
        let u = (s / a + u1.sinh()).asinh();
        (a * (u - u1), a * (u.cosh() - u1.cosh()))
    }
}

/// The largest distance of a rope node from the catenary point at the same arc length, and
/// the horizontal tension the multipliers give against the catenary's (`mu a`).
fn rope_error(model: &Model, q: &[f64], t: f64, n: usize) -> (f64, f64) {
    let len = ROPE.length0 + ROPE.speed * t;
    let cat = Catenary::new(ROPE.span, ROPE.drop, len);
    let mut points = vec![[0.0; 3]; model.dims().points];
    model.points(q, t, &[], &mut points);
    let mut worst: f64 = 0.0;
    for (k, p) in points.iter().enumerate().take(n + 1) {
        assert_eq!(model.point_name(k), format!("P{k}"));
        let (x, y) = cat.at(k as f64 * len / n as f64);
        worst = worst.max((p[0] - x).hypot(p[1] - y));
    }
    let lambda_x = q[n];
    assert_eq!(model.coord_name(n), "lambda.hoist.x");
    let tension = (lambda_x.abs() - ROPE.mu * cat.a).abs() / (ROPE.mu * cat.a);
    (worst, tension)
}

fn solved_rope(n: usize) -> (Model, Vec<f64>) {
    let model = load(Family::Rope, n);
    let d = model.dims();
    assert_eq!((d.n, d.m), (n + 2, n + 2), "N angles and 2 multipliers; 2 loop rows and N stationarity rows");
    let mut q = vec![0.0; d.n];
    model.initial_guess(&mut q);
    rope_multipliers(n, &mut q, |q, g| model.residual(q, 0.0, &[], g));
    let mut newton = Newton::new(&model).unwrap();
    let r = newton.solve(&model, &mut q, 0.0, &[], &NewtonOptions::default()).unwrap();
    assert!(r.iterations >= 2, "the guesses are rounded: Newton has work to do ({r:?})");
    (model, q)
}

#[test]
fn the_rope_converges_to_the_catenary_at_second_order() {
    let (m32, q32) = solved_rope(32);
    let (m128, q128) = solved_rope(128);
    let (e32, h32) = rope_error(&m32, &q32, 0.0, 32);
    let (e128, h128) = rope_error(&m128, &q128, 0.0, 128);
    // O(1/N^2): a 4 times finer rope is about 16 times closer
    let rate = (e32 / e128).log(4.0);
    eprintln!("off the catenary: {e32:.3e} m (N = 32), {e128:.3e} m (N = 128), rate {rate:.3}; tension {h32:.2e}, {h128:.2e}");
    assert!((1.9..2.1).contains(&rate), "rate {rate}: errors {e32} (N = 32), {e128} (N = 128)");
    assert!(e128 < 4e-4, "N = 128: {e128} m off the catenary (rope 40 m)");
    assert!(h128 < h32 / 10.0 && h128 < 1e-4, "horizontal tension off by {h32}, {h128} (relative)");
}

#[test]
fn the_paid_out_rope_stays_on_the_catenary() {
    let n = 32;
    let model = load(Family::Rope, n);
    let d = model.dims();
    let mut q0 = vec![0.0; d.n];
    model.initial_guess(&mut q0);
    rope_multipliers(n, &mut q0, |q, g| model.residual(q, 0.0, &[], g));
    let grid = TimeGrid::new(0.0, 2.0, 0.1);
    let mut tracker = Tracker::new(&model, &TrackOptions::default()).unwrap();
    let out = tracker.run(&model, &grid, &q0, &mut NoInputs, Trajectory::with_capacity(d, grid.len()));
    let traj = out.into_result().unwrap_or_else(|e| panic!("{e}"));
    let (e_start, _) = rope_error(&model, traj.q(0), 0.0, n);
    let last = traj.len() - 1;
    let (e_end, _) = rope_error(&model, traj.q(last), traj.time(last), n);
    // the same discretization error at 40 m and 42 m of rope (the shape changed by metres)
    assert!(e_end < 1.5 * e_start && e_end < 0.1, "{e_start} at t = 0, {e_end} at t = 2");
    // the rope sagged further as it was paid out
    let mut p0 = vec![[0.0; 3]; d.points];
    let mut p1 = p0.clone();
    model.points(traj.q(0), 0.0, &[], &mut p0);
    model.points(traj.q(last), 2.0, &[], &mut p1);
    assert!(p1[n / 2][1] < p0[n / 2][1] - 0.5, "middle node {} -> {}", p0[n / 2][1], p1[n / 2][1]);
    // a second-order predictor leaves about one Newton correction per step
    let iters: usize = (1..traj.len()).map(|i| traj.iterations(i)).sum();
    assert!(iters <= 2 * (traj.len() - 1), "{iters} iterations in {} steps", traj.len() - 1);
}

// ---- depth through the proc macro ----

dragline::mechanism!("models/family/curl_256.loop");

#[test]
fn a_chain_256_points_deep_expands_in_the_macro_and_agrees_with_its_series() {
    let curl = Curl256::new();
    let d = curl.dims();
    assert_eq!((d.n, d.m, d.points), (2, 2, 257));
    let mut q = curl.initial_guess();
    let mut newton = Newton::new(&curl).unwrap();
    newton.solve(&curl, &mut q, 0.0, &[], &NewtonOptions::default()).unwrap();
    // (s / N) sum_{k=1..N} exp(i k c / N) = (0.5, 0.5)
    let (c, s, n) = (q[0], q[1], 256.0);
    let (mut x, mut y) = (0.0, 0.0);
    for k in 1..=256 {
        let a = k as f64 * c / n;
        x += s / n * a.cos();
        y += s / n * a.sin();
    }
    assert!((x - 0.5).abs() < 1e-10 && (y - 0.5).abs() < 1e-10, "end point ({x}, {y}) for c = {c}, s = {s}");
    // about a quarter circle of radius 0.5
    assert!((c - PI / 2.0).abs() < 1e-2 && (s - PI / 4.0).abs() < 1e-2, "c = {c}, s = {s}");
    // the run-time evaluator reads the same file to the same numbers
    let model = Model::load(concat!(env!("CARGO_MANIFEST_DIR"), "/models/family/curl_256.loop")).unwrap();
    let g1 = curl.residual(&[1.2, 0.9], 0.0, &[]);
    let mut g2 = [0.0; 2];
    model.residual(&[1.2, 0.9], 0.0, &[], &mut g2);
    assert!((g1[0] - g2[0]).abs() < 1e-12 && (g1[1] - g2[1]).abs() < 1e-12, "{g1:?} vs {g2:?}");
}
