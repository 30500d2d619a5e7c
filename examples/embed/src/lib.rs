//! dragline embedded in a crate of its own, as a user would: the mechanism is described in
//! `mechanisms/two_link_arm.loop`, [`dragline::mechanism!`] compiles it into the type
//! [`TwoLinkArm`] (its parameters in [`TwoLinkArmParams`]), and dragline's solvers run on it.
//!
//! The arm's inverse kinematics has a closed form, [`closed_form`]: the elbow angle by the law
//! of cosines, the shoulder angle from two `atan2`. The tests hold dragline's Newton solve and
//! its feedforward tracking to it, and `cargo test` also runs the finite-difference check of
//! the generated derivatives that the macro emits.
#![deny(warnings)]
#![warn(missing_docs)]

use dragline::{
    Newton, NewtonOptions, NoInputs, SolveError, TimeGrid, TrackOptions, TrackOutcome, Trajectory,
};
use std::f64::consts::TAU;

dragline::mechanism!("mechanisms/two_link_arm.loop");

/// The arm's joint angles and their rates at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Time [s].
    pub t: f64,
    /// Upper arm angle from +x [rad].
    pub shoulder: f64,
    /// Forearm angle relative to the upper arm [rad].
    pub elbow: f64,
    /// Shoulder rate [rad/s].
    pub shoulder_rate: f64,
    /// Elbow rate [rad/s].
    pub elbow_rate: f64,
}

/// Closed-form inverse kinematics at time `t` on the branch the file's initial guess selects
/// (elbow angle in `[0, pi]`), or `None` when the target is out of reach.
///
/// With the target `(x, y)` at distance `D` from the shoulder, the law of cosines gives
/// `cos(elbow) = (D^2 - l1^2 - l2^2) / (2 l1 l2)`, and
/// `shoulder = atan2(y, x) - atan2(l2 sin(elbow), l1 + l2 cos(elbow))`; the rates are the time
/// derivatives of these two formulas.
pub fn closed_form(p: &TwoLinkArmParams, t: f64) -> Option<Pose> {
    let w = TAU / p.period;
    let (sin_phase, cos_phase) = (w * t).sin_cos();
    let (x, y) = (p.cx + p.r * cos_phase, p.cy + p.r * sin_phase);
    let (xd, yd) = (-p.r * w * sin_phase, p.r * w * cos_phase);
    let d2 = x * x + y * y;
    let cos_elbow = (d2 - p.l1 * p.l1 - p.l2 * p.l2) / (2.0 * p.l1 * p.l2);
    if !(-1.0..=1.0).contains(&cos_elbow) {
        return None;
    }
    let elbow = cos_elbow.acos();
    let sin_elbow = elbow.sin();
    let shoulder = y.atan2(x) - (p.l2 * sin_elbow).atan2(p.l1 + p.l2 * cos_elbow);
    let elbow_rate = -(x * xd + y * yd) / (p.l1 * p.l2 * sin_elbow);
    let shoulder_rate = (x * yd - y * xd - p.l2 * (p.l1 * cos_elbow + p.l2) * elbow_rate) / d2;
    Some(Pose { t, shoulder, elbow, shoulder_rate, elbow_rate })
}

/// The joint angles `[shoulder, elbow]` at time `t`, by Newton from the file's initial guess.
pub fn solve_at(arm: &TwoLinkArm, t: f64) -> Result<[f64; 2], SolveError> {
    let mut q = arm.initial_guess();
    Newton::new(arm)?.solve(arm, &mut q, t, &[], &NewtonOptions::default())?;
    Ok(q)
}

/// Tracks the motion from `t = 0` to `t_end` on a grid of step `dt` with dragline's
/// feedforward tracker: Newton corrector at each point, velocities and accelerations from
/// `J qd = -G_t` and `J qdd = gamma`, the `bend` bound checked, singularities located.
pub fn track_circle(arm: &TwoLinkArm, t_end: f64, dt: f64) -> TrackOutcome {
    let grid = TimeGrid::new(0.0, t_end, dt);
    dragline::track(arm, &grid, &arm.initial_guess(), &mut NoInputs, &TrackOptions::default())
}

/// The tracked points of a trajectory as poses.
pub fn poses(trajectory: &Trajectory) -> Vec<Pose> {
    (0..trajectory.len())
        .map(|i| {
            let (q, qd) = (trajectory.q(i), trajectory.qd(i));
            Pose {
                t: trajectory.time(i),
                shoulder: q[0],
                elbow: q[1],
                shoulder_rate: qd[0],
                elbow_rate: qd[1],
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use dragline::{BoundSide, TrackError};

    const TOL: f64 = 1e-9;

    fn assert_close(what: &str, t: f64, got: f64, want: f64) {
        assert!((got - want).abs() <= TOL, "t = {t}: {what} = {got}, closed form {want}");
    }

    /// The first time the target is `dist` from the shoulder, while that distance still grows
    /// from its value at `t = 0` (the polar angle of the circle's centre, `alpha`, is ahead of
    /// the tip's starting phase 0): `D^2 = |c|^2 + r^2 + 2 r |c| cos(phase - alpha)`.
    fn time_at_distance(p: &TwoLinkArmParams, dist: f64) -> f64 {
        let (c, alpha) = (p.cx.hypot(p.cy), p.cy.atan2(p.cx));
        let k = (dist * dist - c * c - p.r * p.r) / (2.0 * p.r * c);
        let phase = alpha - k.acos();
        assert!(phase > 0.0, "the distance {dist} is not reached while growing");
        phase * p.period / TAU
    }

    #[test]
    fn newton_matches_the_law_of_cosines() {
        let arm = TwoLinkArm::default();
        for k in 0..16 {
            let t = arm.params().period * f64::from(k) / 16.0;
            let q = solve_at(&arm, t).unwrap_or_else(|e| panic!("t = {t}: {e}"));
            let want = closed_form(arm.params(), t).expect("the default circle is within reach");
            assert_close("shoulder", t, q[0], want.shoulder);
            assert_close("elbow", t, q[1], want.elbow);
        }
    }

    #[test]
    fn tracked_lap_matches_the_closed_form() {
        let arm = TwoLinkArm::default();
        let outcome = track_circle(&arm, arm.params().period, 0.05);
        assert!(outcome.error.is_none(), "{:?}", outcome.error);
        assert!(outcome.bound_violations.is_empty(), "{:?}", outcome.bound_violations);
        let tracked = poses(&outcome.trajectory);
        assert_eq!(tracked.len(), 81);
        for pose in tracked {
            let want = closed_form(arm.params(), pose.t).expect("within reach");
            assert_close("shoulder", pose.t, pose.shoulder, want.shoulder);
            assert_close("elbow", pose.t, pose.elbow, want.elbow);
            assert_close("shoulder rate", pose.t, pose.shoulder_rate, want.shoulder_rate);
            assert_close("elbow rate", pose.t, pose.elbow_rate, want.elbow_rate);
        }
    }

    #[test]
    fn overreaching_circle_stops_where_the_arm_is_stretched() {
        let mut arm = TwoLinkArm::default();
        arm.params_mut().r = 0.3; // the circle now leaves the arm's reach l1 + l2
        let p = *arm.params();
        // fine enough for a grid point between the two events below (0.415 s and 0.434 s)
        let outcome = track_circle(&arm, p.period, 0.01);

        // the `bend` bound elbow >= 10 deg fails first, where D^2 = l1^2 + l2^2 + 2 l1 l2 cos(10 deg)
        let bent = (p.l1 * p.l1 + p.l2 * p.l2 + 2.0 * p.l1 * p.l2 * 10f64.to_radians().cos()).sqrt();
        let [violation] = outcome.bound_violations.as_slice() else {
            panic!("expected one bound violation, got {:?}", outcome.bound_violations)
        };
        assert_eq!((&*violation.name, violation.side), ("bend", BoundSide::Lower));
        // located on the cubic Hermite interpolant of the step, not re-solved: good to 1e-5 s
        // this close to the fold, where the elbow angle changes like sqrt(t* - t)
        assert!((violation.t - time_at_distance(&p, bent)).abs() < 1e-5, "{violation:?}");

        // then J = dG/dq becomes singular at full stretch, D = l1 + l2: located by re-solving,
        // to about max(locate_tol, tol_residual / |dG/dt|) = 1e-9 s
        match outcome.error {
            Some(TrackError::Singular { t, q, .. }) => {
                assert!((t - time_at_distance(&p, p.l1 + p.l2)).abs() < 1e-8, "singular at t = {t}");
                assert!(q[1].abs() < 1e-2, "elbow {} at the singularity", q[1]);
            }
            other => panic!("expected a singularity, got {other:?}"),
        }
    }
}
