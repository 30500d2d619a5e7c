//! Tracks one lap of the two-link arm and prints its joint angles every half second, next to
//! the closed-form elbow angle and the tip's distance from the shoulder (a generated output).
#![deny(warnings)]

use dragline_embed::{closed_form, poses, track_circle, TwoLinkArm};
use std::process::ExitCode;

fn main() -> ExitCode {
    let arm = TwoLinkArm::default();
    let outcome = track_circle(&arm, arm.params().period, 0.05);
    if let Some(e) = &outcome.error {
        eprintln!("tracking stopped: {e}");
        return ExitCode::FAILURE;
    }
    println!(
        "{:>5}  {:>14}  {:>11}  {:>20}  {:>9}",
        "t [s]", "shoulder [deg]", "elbow [deg]", "law of cosines [deg]", "reach [m]"
    );
    for pose in poses(&outcome.trajectory).iter().step_by(10) {
        let [elbow_deg, reach] = arm.outputs(&[pose.shoulder, pose.elbow], pose.t, &[]);
        let closed = closed_form(arm.params(), pose.t).map_or(f64::NAN, |c| c.elbow.to_degrees());
        println!(
            "{:>5.2}  {:>14.6}  {:>11.6}  {:>20.6}  {:>9.6}",
            pose.t,
            pose.shoulder.to_degrees(),
            elbow_deg,
            closed,
            reach
        );
    }
    ExitCode::SUCCESS
}
