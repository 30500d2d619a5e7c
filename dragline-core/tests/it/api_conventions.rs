//! The solvers' shared conventions: a slice of the wrong length or a mechanism other than the
//! workspace's is a typed error (never a panic), wrapped errors expose their cause as
//! `source()`, and the velocity-only solve with a caller's factorization agrees with the full
//! one.

use std::error::Error;
use std::f64::consts::PI;

use dragline_core::{
    track, Argument, Describe, Dims, Kinematics, Mechanism, Newton, NewtonOptions, NoInputs, SolveError,
    TimeGrid, TrackError, TrackOptions, Tracker, Trajectory,
};
use dragline_testkit::hand::*;

/// x^2 = t: one coordinate, one row (a mechanism of other dimensions than the four-bar's).
struct Root;
impl Describe for Root {}
impl Mechanism for Root {
    fn dims(&self) -> Dims {
        Dims { n: 1, m: 1, ..Dims::default() }
    }
    fn residual(&self, q: &[f64], t: f64, _: &[[f64; 3]], g: &mut [f64]) {
        g[0] = q[0] * q[0] - t
    }
    fn jacobian(&self, q: &[f64], _: f64, _: &[[f64; 3]], j: &mut [f64]) {
        j[0] = 2.0 * q[0]
    }
    fn g_t(&self, _: &[f64], _: f64, _: &[[f64; 3]], out: &mut [f64]) {
        out[0] = -1.0
    }
    fn g_tt(&self, _: &[f64], _: f64, _: &[[f64; 3]], out: &mut [f64]) {
        out[0] = 0.0
    }
    fn j_t(&self, _: &[f64], _: f64, _: &[[f64; 3]], out: &mut [f64]) {
        out[0] = 0.0
    }
    fn gamma(&self, _: &[f64], qd: &[f64], _: f64, _: &[[f64; 3]], out: &mut [f64]) {
        out[0] = -2.0 * qd[0] * qd[0]
    }
}

fn fourbar() -> Hand<FourBar> {
    Hand::new(crank_rocker(Drive::linear(0.0, 2.0 * PI)))
}

fn length(what: Argument, expected: usize, got: usize) -> SolveError {
    SolveError::Length { what, expected, got }
}

#[test]
fn wrong_lengths_are_typed_errors() {
    let m = fourbar();
    let truth = m.model.closed_form(m.model.drive.poly(0.0));
    let opts = NewtonOptions::default();
    let mut newton = Newton::new(&m).unwrap();
    assert_eq!(newton.solve(&m, &mut [0.1; 3], 0.0, &[], &opts), Err(length(Argument::Q, 2, 3)));
    assert_eq!(
        newton.solve(&m, &mut truth.q.clone(), 0.0, &[[0.0; 3]], &opts),
        Err(length(Argument::Inputs, 0, 1))
    );

    let mut kin = Kinematics::new(&m).unwrap();
    let (mut qd, mut qdd) = ([0.0; 2], [0.0; 2]);
    assert_eq!(kin.factor(&m, &[0.1], 0.0, &[]), Err(length(Argument::Q, 2, 1)));
    assert_eq!(kin.velocity(&m, &truth.q, 0.0, &[], &mut [0.0; 3]), Err(length(Argument::Qd, 2, 3)));
    let e = kin.velocity_acceleration(&m, &truth.q, 0.0, &[], &mut qd, &mut [0.0; 1]);
    assert_eq!(e, Err(length(Argument::Qdd, 2, 1)));
    assert!(kin.velocity_acceleration(&m, &truth.q, 0.0, &[], &mut qd, &mut qdd).is_ok());

    let mut tracker = Tracker::new(&m, &TrackOptions::default()).unwrap();
    let e = tracker.start(&m, 0.0, &[0.1; 3], &mut NoInputs).unwrap_err();
    assert_eq!(e, TrackError::Solve(length(Argument::Q, 2, 3)));
    let grid = TimeGrid::new(0.0, 0.1, 0.01);
    let small = Trajectory::with_capacity(Root.dims(), 11);
    let out = tracker.run(&m, &grid, &truth.q, &mut NoInputs, small);
    assert_eq!(out.error, Some(TrackError::Solve(length(Argument::Trajectory, 2, 1))));
    assert!(out.trajectory.is_empty());
}

#[test]
fn a_workspace_refuses_another_mechanism() {
    let m = fourbar();
    let other = SolveError::OtherMechanism { built: m.dims(), given: Root.dims() };
    let mut newton = Newton::new(&m).unwrap();
    assert_eq!(newton.solve(&Root, &mut [1.0], 2.0, &[], &NewtonOptions::default()), Err(other.clone()));
    let mut kin = Kinematics::new(&m).unwrap();
    assert_eq!(kin.factor(&Root, &[1.0], 2.0, &[]), Err(other.clone()));

    let truth = m.model.closed_form(m.model.drive.poly(0.0));
    let mut tracker = Tracker::new(&m, &TrackOptions::default()).unwrap();
    assert_eq!(tracker.start(&Root, 2.0, &[1.0], &mut NoInputs), Err(TrackError::Solve(other.clone())));
    tracker.start(&m, 0.0, &truth.q, &mut NoInputs).unwrap();
    assert_eq!(tracker.step(&Root, 0.01, &mut NoInputs), Err(TrackError::Solve(other.clone())));
    // the tracker is still at its start and goes on with its own mechanism
    assert_eq!(tracker.t(), 0.0);
    assert!(tracker.step(&m, 0.01, &mut NoInputs).is_ok());
    assert!(other.to_string().contains("n = 2") && other.to_string().contains("n = 1"), "{other}");
}

#[test]
fn wrapped_errors_expose_their_cause() {
    let m = fourbar();
    // no configuration near a guess of NaN: the start's solve error is the source
    let out =
        track(&m, &TimeGrid::new(0.0, 0.1, 0.01), &[f64::NAN, 0.0], &mut NoInputs, &TrackOptions::default());
    let err = out.error.expect("a NaN start fails");
    let source = err.source().expect("TrackError::Solve has a source");
    assert_eq!(
        source.to_string(),
        match &err {
            TrackError::Solve(e) => e.to_string(),
            other => panic!("{other:?}"),
        }
    );
    let lost = TrackError::Lost {
        t: 1.0,
        t_fail: 1.1,
        cond: 10.0,
        cause: Some(Box::new(length(Argument::Q, 2, 1))),
    };
    assert_eq!(lost.source().map(|s| s.to_string()), Some(length(Argument::Q, 2, 1).to_string()));
    let lost = TrackError::Lost { t: 1.0, t_fail: 1.1, cond: 10.0, cause: None };
    assert!(lost.source().is_none());
}

/// `velocity_with` on the factorization Newton leaves gives the velocity of the full solve,
/// and the closed form's.
#[test]
fn velocity_with_a_given_factorization() {
    let m = fourbar();
    let t = 0.3;
    let truth = m.model.closed_form(m.model.drive.poly(t));
    let mut q = [truth.q[0] + 1e-3, truth.q[1] - 1e-3];
    let mut newton = Newton::new(&m).unwrap();
    newton.solve(&m, &mut q, t, &[], &NewtonOptions::default()).unwrap();
    let mut kin = Kinematics::new(&m).unwrap();
    let mut qd = [0.0; 2];
    kin.velocity_with(newton.lu().unwrap(), &m, &q, t, &[], &mut qd).unwrap();
    let mut qd_full = [0.0; 2];
    kin.velocity(&m, &q, t, &[], &mut qd_full).unwrap();
    for i in 0..2 {
        assert!((qd[i] - qd_full[i]).abs() <= 1e-12 * qd_full[i].abs().max(1.0), "{qd:?} vs {qd_full:?}");
        assert!((qd[i] - truth.qd[i]).abs() < 1e-9, "{qd:?} vs closed form {:?}", truth.qd);
    }
    assert_eq!(
        kin.velocity_with(newton.lu().unwrap(), &m, &q, t, &[], &mut [0.0; 1]),
        Err(length(Argument::Qd, 2, 1))
    );
}
