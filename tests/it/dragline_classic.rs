//! The classic rope mechanisms shipped beside the dragline, tracked and checked in closed
//! form: `models/crane.loop` (a luffing crane's hook hanging from a boom-tip sheave) and
//! `models/cable_robot.loop` (a planar cable-suspended platform).

use dragline::{track, Describe, Mechanism, Model, NoInputs, TimeGrid, TrackOptions, Trajectory};
use std::f64::consts::{FRAC_PI_2, PI};

const DEG: f64 = PI / 180.0;

fn load(path: &str) -> Model {
    Model::load(path).unwrap_or_else(|e| panic!("{e}"))
}

fn run(model: &Model, dt: f64) -> (Trajectory, usize) {
    let mut guess = vec![0.0; model.dims().n];
    model.initial_guess(&mut guess);
    let out = track(model, &TimeGrid::new(0.0, 10.0, dt), &guess, &mut NoInputs, &TrackOptions::default());
    assert!(out.is_complete(), "{}: {:?}", model.name(), out.error);
    (out.trajectory, out.bound_violations.len())
}

/// max_k |a_k - b_k|.
fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

fn point(model: &Model, q: &[f64], t: f64, name: &str) -> [f64; 3] {
    let mut pts = vec![[0.0; 3]; model.dims().points];
    model.points(q, t, &[], &mut pts);
    let i =
        (0..pts.len()).find(|&i| model.point_name(i) == name).unwrap_or_else(|| panic!("no point {name}"));
    pts[i]
}

// ---------------------------------------------------------------------------------------
// Luffing crane

const LB: f64 = 40.0;
const HP: f64 = 2.0;
const R: f64 = 0.6;
const WINCH: [f64; 2] = [-3.0, 2.5];

struct Crane {
    sheave: [f64; 2],
    /// Where the rope from the winch touches the sheave.
    arrival: [f64; 2],
    /// Its angular position on the sheave.
    alpha: f64,
    /// The hook: (phi, xh, yh) with phi = 0.
    q: [f64; 3],
}

/// The crane in closed form at t: the tangent from the winch to the sheave (of the two, the
/// one over the top), the wrap down to the vertical departure at angle 0, and the rest of the
/// paid-out rope hanging plumb.
fn crane(t: f64) -> Crane {
    let beta = 35.0 * DEG + 2.0 * DEG * t;
    let paid_out = 67.5 - 0.5 * t;
    let s = [LB * beta.cos(), HP + LB * beta.sin()];
    let to_winch = [WINCH[0] - s[0], WINCH[1] - s[1]];
    let d = to_winch[0].hypot(to_winch[1]);
    // the tangent points seen from the winch lie at angles angle(W - S) +- acos(R / d) on the
    // sheave; the rope comes over the top: the one clockwise from the winch direction
    let alpha = (to_winch[1].atan2(to_winch[0]) - (R / d).acos()).rem_euclid(2.0 * PI);
    assert!(alpha > FRAC_PI_2 && alpha < PI, "the upper-rear quadrant of the sheave");
    let arrival = [s[0] + R * alpha.cos(), s[1] + R * alpha.sin()];
    let span = (arrival[0] - WINCH[0]).hypot(arrival[1] - WINCH[1]);
    let hang = paid_out - span - R * alpha;
    Crane { sheave: s, arrival, alpha, q: [0.0, s[0] + R, s[1] - hang] }
}

#[test]
fn crane_hook_hangs_plumb_with_the_paid_out_rope() {
    let model = load("models/crane.loop");
    let (traj, violations) = run(&model, 0.01);
    assert_eq!(violations, 0, "the hook stays above ground, the luffing angle in range");
    assert!(traj.max_residual() < 1e-10);
    let (mut worst_q, mut worst_v): (f64, f64) = (0.0, 0.0);
    for i in 0..traj.len() {
        let (t, q, qd) = (traj.time(i), traj.q(i), traj.qd(i));
        let c = crane(t);
        worst_q = worst_q.max(max_diff(q, &c.q));
        // the rope leaves the winch tangent to the sheave, and its three pieces add up to
        // what the drum paid out
        let a = point(&model, q, t, "A");
        assert!((a[0] - c.arrival[0]).abs() < 1e-10 && (a[1] - c.arrival[1]).abs() < 1e-10, "t = {t}");
        let tangency = (a[0] - WINCH[0]) * (a[0] - c.sheave[0]) + (a[1] - WINCH[1]) * (a[1] - c.sheave[1]);
        assert!(tangency.abs() < 1e-10, "t = {t}: the winch rope is not tangent ({tangency:e})");
        let (tp, hook) = (point(&model, q, t, "T"), point(&model, q, t, "H"));
        let span = (a[0] - WINCH[0]).hypot(a[1] - WINCH[1]);
        let wrap = c.alpha - q[0];
        let hanging = (hook[0] - tp[0]).hypot(hook[1] - tp[1]);
        assert!((span + R * wrap + hanging - (67.5 - 0.5 * t)).abs() < 1e-10, "t = {t}: rope length");
        // velocities against central differences of the closed form
        let h = 1e-5;
        let (ahead, behind) = (crane(t + h).q, crane(t - h).q);
        let fd: Vec<f64> = ahead.iter().zip(behind).map(|(a, b)| (a - b) / (2.0 * h)).collect();
        worst_v = worst_v.max(max_diff(qd, &fd));
    }
    assert!(worst_q < 1e-10, "crane vs closed form: {worst_q:e}");
    assert!(worst_v < 1e-8, "crane velocities vs closed form: {worst_v:e}");
    // luffing from 35 to 55 deg while hoisting in 5 m lifts the hook by 14.20 m: 9.20 m of
    // it from luffing alone (shorter span, more wrap, higher sheave)
    let lift = traj.q(traj.len() - 1)[2] - traj.q(0)[2];
    assert!((lift - (crane(10.0).q[2] - crane(0.0).q[2])).abs() < 1e-10);
    assert!((lift - 14.2008).abs() < 1e-4, "lift {lift}");
}

// ---------------------------------------------------------------------------------------
// Cable robot

const ANCHORS: [[f64; 2]; 3] = [[0.0, 10.0], [10.0, 12.0], [12.0, 10.0]];
const ATTACH: [[f64; 2]; 3] = [[-0.6, 0.0], [0.0, 0.5], [0.6, 0.0]];
const W: f64 = 2.0 * PI / 10.0;

/// The planned pose (x, y, phi) and its time derivative.
fn plan(t: f64) -> ([f64; 3], [f64; 3]) {
    let (s1, c1) = (W * t).sin_cos();
    let (s2, c2) = (2.0 * W * t).sin_cos();
    let amp_phi = 8.0 * DEG;
    ([6.0 + 2.0 * s1, 4.0 + s2, amp_phi * s1], [2.0 * W * c1, 2.0 * W * c2, amp_phi * W * c1])
}

/// Cable lengths of the pose (x, y, phi): |A_i - (x, y) - Rot(phi) b_i|.
fn cable_lengths(pose: &[f64]) -> [f64; 3] {
    let (s, c) = pose[2].sin_cos();
    std::array::from_fn(|i| {
        let [bx, by] = ATTACH[i];
        let p = [pose[0] + c * bx - s * by, pose[1] + s * bx + c * by];
        (ANCHORS[i][0] - p[0]).hypot(ANCHORS[i][1] - p[1])
    })
}

#[test]
fn cable_robot_forward_kinematics_recovers_the_planned_pose() {
    let model = load("models/cable_robot.loop");
    let (traj, violations) = run(&model, 0.01);
    assert_eq!(violations, 0, "the platform tilts at most 8 deg");
    assert!(traj.max_residual() < 1e-10);
    let mut inputs = [[0.0; 3]; 3];
    let (mut worst_pose, mut worst_len, mut worst_v): (f64, f64, f64) = (0.0, 0.0, 0.0);
    let mut worst_cond: f64 = 0.0;
    for i in 0..traj.len() {
        let (t, q, qd) = (traj.time(i), traj.q(i), traj.qd(i));
        let (pose, rate) = plan(t);
        worst_pose = worst_pose.max(max_diff(q, &pose));
        worst_v = worst_v.max(max_diff(qd, &rate));
        // the cable lengths recomputed from the solved pose are the commanded inputs, which
        // are those of the planned pose
        model.inputs(t, &[], &mut inputs);
        let commanded = inputs.map(|u| u[0]);
        let (solved, planned) = (cable_lengths(q), cable_lengths(&pose));
        worst_len = worst_len.max(max_diff(&solved, &commanded)).max(max_diff(&planned, &commanded));
        worst_cond = worst_cond.max(traj.cond(i));
    }
    assert!(worst_pose < 1e-10, "pose vs plan: {worst_pose:e}");
    assert!(worst_len < 1e-10, "cable lengths vs inputs: {worst_len:e}");
    assert!(worst_v < 1e-9, "pose velocity vs plan: {worst_v:e}");
    assert!(worst_cond < 1e3, "the pose stays well conditioned: {worst_cond:e}");
}

#[test]
fn cable_robot_attachments_are_where_the_frame_puts_them() {
    let model = load("models/cable_robot.loop");
    let q: [f64; 3] = [6.3, 4.4, 0.1];
    let (s, c) = q[2].sin_cos();
    for (k, name) in ["P1", "P2", "P3"].iter().enumerate() {
        let p = point(&model, &q, 0.0, name);
        let [bx, by] = ATTACH[k];
        let expected = [q[0] + c * bx - s * by, q[1] + s * bx + c * by];
        assert!((p[0] - expected[0]).abs() < 1e-14 && (p[1] - expected[1]).abs() < 1e-14, "{name}: {p:?}");
        assert_eq!(p[2], 0.0);
    }
}
