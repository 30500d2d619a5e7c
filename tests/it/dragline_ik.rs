//! `models/dragline_ik.loop`, the inverse problem: the bucket point slides down the digging
//! face at 3 m/s with its pitch held, the ropes follow. Checked against the closed-form
//! inverse kinematics, for the Eq. (9) crossing, and by feeding the computed rope commands
//! back into the forward digging model (`models/dragline.loop` with both rope lengths
//! supplied), whose bucket point must then follow the prescribed path.

use crate::dragline_support as truth;
#[allow(dead_code)]
use dragline::{
    track, BoundSide, Describe, InputSource, Mechanism, Model, NoInputs, TimeGrid, TrackOptions, Trajectory,
};

const DT: f64 = 0.01;

fn grid() -> TimeGrid {
    TimeGrid::new(0.0, 10.0, DT)
}

fn track_ik() -> (Model, dragline::TrackOutcome) {
    let model = Model::load("models/dragline_ik.loop").unwrap_or_else(|e| panic!("{e}"));
    let mut guess = [0.0; 4];
    model.initial_guess(&mut guess);
    assert_eq!(guess, [-0.0437, -0.4692, 75.0, 75.0]);
    let out = track(&model, &grid(), &guess, &mut NoInputs, &TrackOptions::default());
    assert!(out.is_complete(), "{:?}", out.error);
    (model, out)
}

/// The time the closed-form drag rope length reaches its lower limit.
fn drag_limit_time() -> f64 {
    let q7 = |t: f64| truth::inverse_kinematics(truth::ik_bucket_path(t), truth::Q5_START)[2];
    truth::bisect(|t| q7(t) - truth::Q7_MIN, 0.0, 10.0)
}

#[test]
fn rope_commands_follow_the_closed_form_inverse_kinematics() {
    let (model, out) = track_ik();
    let traj = &out.trajectory;
    assert!(traj.max_residual() < 1e-10, "max|G| = {:e}", traj.max_residual());
    // t = 0 is the digging start: both ropes at 75 m, the forward start's angles
    let q0 = traj.q(0);
    assert!((q0[2] - 75.0).abs() < 1e-9 && (q0[3] - 75.0).abs() < 1e-9, "{q0:?}");
    assert!((q0[0] - truth::Q4_START).abs() < 1e-12);
    let mut worst: f64 = 0.0;
    let mut pts = vec![[0.0; 3]; model.dims().points];
    let h1 = (0..model.dims().points).find(|&i| model.point_name(i) == "H1").unwrap();
    for i in 0..traj.len() {
        let (t, q) = (traj.time(i), traj.q(i));
        let path = truth::ik_bucket_path(t);
        let expected = truth::inverse_kinematics(path, truth::Q5_START);
        for k in 0..4 {
            worst = worst.max((q[k] - expected[k]).abs());
        }
        model.points(q, t, &[], &mut pts);
        assert!((pts[h1][0] - path[0]).abs() < 1e-9 && (pts[h1][1] - path[1]).abs() < 1e-9);
    }
    assert!(worst < 1e-9, "tracked vs closed-form inverse kinematics: {worst:e}");
    // the rope speeds the operator must command, at the start: drag in at 1.9757 m/s, hoist
    // out at 1.4102 m/s (the paper's drivers: 1.32 and 2.54), against a one-sided difference
    // of the closed form
    let qd0 = traj.qd(0);
    assert!((qd0[2] + 1.9757).abs() < 1e-4 && (qd0[3] - 1.4102).abs() < 1e-4, "{qd0:?}");
    let h = 1e-6;
    let ahead = truth::inverse_kinematics(truth::ik_bucket_path(h), truth::Q5_START);
    for k in 0..4 {
        let fd = (ahead[k] - q0[k]) / h;
        assert!((qd0[k] - fd).abs() < 1e-5, "qd[{k}] = {} vs {fd}", qd0[k]);
    }
}

#[test]
fn the_drag_rope_limit_is_crossed_first() {
    let (_, out) = track_ik();
    let t_cross = drag_limit_time();
    let v = &out.bound_violations;
    assert_eq!(v.len(), 1, "only the drag limit is crossed in 10 s: {v:?}");
    assert_eq!(&*v[0].name, "drag_rope");
    assert_eq!(v[0].side, BoundSide::Lower);
    assert!((v[0].t - t_cross).abs() < 1e-6, "located at {} s, expected {t_cross} s", v[0].t);
    // at the crossing the hoist rope is still within its range
    let at = truth::inverse_kinematics(truth::ik_bucket_path(t_cross), truth::Q5_START);
    assert!((at[3] - 89.2025).abs() < 1e-4, "q8 = {}", at[3]);
    // the tracked trajectory, interpolated at the reported time, gives the same commands
    let (mut q, mut qd) = ([0.0; 4], [0.0; 4]);
    out.trajectory.sample(v[0].t, &mut q, &mut qd).unwrap();
    assert!((q[2] - truth::Q7_MIN).abs() < 1e-6 && (q[3] - at[3]).abs() < 1e-6, "{q:?}");
}

/// The IK trajectory's rope lengths, as the forward model's supplied inputs (value, speed,
/// acceleration): exact at the grid points, Hermite-interpolated in between (where the bound
/// monitor bisects).
struct RopeCommands<'a> {
    ik: &'a Trajectory,
    q: [f64; 4],
    qd: [f64; 4],
}

impl InputSource for RopeCommands<'_> {
    fn inputs_at(&mut self, t: f64, u: &mut [[f64; 3]]) {
        let i = (t / DT).round() as usize;
        let (q7, q8) = (2, 3);
        if i < self.ik.len() && (self.ik.time(i) - t).abs() < 1e-12 {
            let (q, qd, qdd) = (self.ik.q(i), self.ik.qd(i), self.ik.qdd(i));
            u[0] = [q[q7], qd[q7], qdd[q7]];
            u[1] = [q[q8], qd[q8], qdd[q8]];
        } else {
            self.ik.sample(t, &mut self.q, &mut self.qd).expect("inside the IK run");
            let k = ((t / DT).floor() as usize).min(self.ik.len() - 2);
            let s = (t - self.ik.time(k)) / DT;
            let acc = |c: usize| (1.0 - s) * self.ik.qdd(k)[c] + s * self.ik.qdd(k + 1)[c];
            u[0] = [self.q[q7], self.qd[q7], acc(q7)];
            u[1] = [self.q[q8], self.qd[q8], acc(q8)];
        }
    }
}

#[test]
fn rope_commands_drive_the_forward_model_along_the_prescribed_path() {
    let (_, out) = track_ik();
    let ik = &out.trajectory;

    // the forward digging model, its two rope drivers replaced by supplied inputs
    let shipped = std::fs::read_to_string("models/dragline.loop").unwrap();
    let drivers = ["input q7(t) = 75 - 1.32*t", "input q8(t) = 75 + 2.54*t"];
    let mut source = shipped.clone();
    for (driver, name) in drivers.iter().zip(["q7", "q8"]) {
        assert!(source.contains(driver), "models/dragline.loop changed its drivers");
        source = source.replace(driver, &format!("input {name}(t) supplied"));
    }
    let forward = Model::from_source("dragline_supplied.loop", &source).unwrap_or_else(|e| panic!("{e}"));
    assert!(forward.warnings().is_empty(), "{:?}", forward.warnings());
    assert_eq!(forward.dims().supplied, 2);

    let mut commands = RopeCommands { ik, q: [0.0; 4], qd: [0.0; 4] };
    let mut q0 = [0.0; 3];
    forward.initial_guess(&mut q0);
    let run = track(&forward, &grid(), &q0, &mut commands, &TrackOptions::default());
    assert!(run.is_complete(), "{:?}", run.error);
    let traj = &run.trajectory;
    assert_eq!(traj.len(), ik.len());
    assert!(traj.max_residual() < 1e-10);

    let d = forward.dims();
    let h1 = (0..d.points).find(|&i| forward.point_name(i) == "H1").unwrap();
    let mut pts = vec![[0.0; 3]; d.points];
    let mut vel = vec![[0.0; 3]; d.points];
    let mut u = [[0.0; 3]; 2];
    let (mut worst_path, mut worst_angles, mut worst_speed): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for i in 0..traj.len() {
        let (t, q, qd) = (traj.time(i), traj.q(i), traj.qd(i));
        commands.inputs_at(t, &mut u);
        forward.points(q, t, &u, &mut pts);
        let path = truth::ik_bucket_path(t);
        worst_path = worst_path.max((pts[h1][0] - path[0]).abs()).max((pts[h1][1] - path[1]).abs());
        // the forward solution is the IK configuration, with the bucket pitch held
        let qi = ik.q(i);
        worst_angles = worst_angles
            .max((q[0] - qi[0]).abs())
            .max((q[1] - truth::Q5_START).abs())
            .max((q[2] - qi[1]).abs());
        // and the bucket point moves down the face at 3 m/s
        forward.point_velocities(q, qd, t, &u, &mut vel);
        let speed = vel[h1][0].hypot(vel[h1][1]);
        worst_speed = worst_speed.max((speed - 3.0).abs());
        assert!(qd[1].abs() < 1e-8, "t = {t}: the pitch moves, q5' = {}", qd[1]);
    }
    assert!(worst_path < 1e-9, "bucket point off the prescribed path by {worst_path:e} m");
    assert!(worst_angles < 1e-9, "forward vs inverse configuration: {worst_angles:e}");
    assert!(worst_speed < 1e-8, "bucket speed off 3 m/s by {worst_speed:e}");

    // the forward run sees the same drag limit crossing, through the supplied q7
    let v = &run.bound_violations;
    assert_eq!(v.len(), 1, "{v:?}");
    assert!((v[0].t - drag_limit_time()).abs() < 1e-6, "{}", v[0]);
}
