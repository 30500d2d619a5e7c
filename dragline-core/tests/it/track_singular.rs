//! Tracking into singular configurations: the located time against closed forms.

use std::f64::consts::PI;

use dragline_core::{
    track, NewtonOptions, NoInputs, SingularityKind, TimeGrid, TrackError, TrackOptions, Tracker, Trajectory,
};
use dragline_testkit::hand::*;

/// Slider-crank driven by its slider, r = 0.1, l = 0.3, x(t) = r + l - 0.1 + 0.3 t: the slider
/// reaches the outer dead centre x = r + l (crank and rod aligned, no assembly beyond) at
/// t* = 1/3.
#[test]
fn slider_driven_dead_centre_is_located() {
    let (r, l) = (0.1, 0.3);
    let drive = Drive::linear(r + l - 0.1, 0.3);
    let sd = SliderDriven { r, l, drive };
    let m = Hand::new(sd);
    let t_star = 0.1 / 0.3;
    let q0 = sd.closed_form(drive.poly(0.0)[0]);
    let grid = TimeGrid::new(0.0, 1.0, 0.01);
    let out = track(&m, &grid, &[q0[0] + 0.05, q0[1]], &mut NoInputs, &TrackOptions::default());
    let err = out.error.clone().expect("the dead centre stops tracking");
    eprintln!("{err}");
    let TrackError::Singular { t, cond, bracket, ref kind, ref q, .. } = err else {
        panic!("expected Singular, got {err:?}");
    };
    eprintln!("dead centre: located {t:.12} vs closed form {t_star:.12}: |dt| {:.1e}", (t - t_star).abs());
    assert!((t - t_star).abs() < 1e-6);
    assert!(t <= t_star + 1e-12, "the located time is a regular one, before t*");
    assert!(bracket.1 - bracket.0 <= 1e-9 && bracket.0 == t);
    assert!(cond > 1e3, "{cond}");
    assert!(matches!(kind, SingularityKind::BranchLost { t_fail, .. } if (*t_fail - 0.34).abs() < 1e-12));
    // at the located time, crank and rod are (nearly) aligned with the slider line
    assert!(q[0].abs() < 1e-3 && q[1].abs() < 1e-3, "{q:?}");
    assert!(err.to_string().starts_with("singular Jacobian at t = 0.3333 s"));
    // the partial trajectory is kept and correct up to the last grid point before t*
    let tr = &out.trajectory;
    assert_eq!(tr.len(), 34);
    assert!((tr.time(33) - 0.33).abs() < 1e-12);
    let worst = (0..tr.len())
        .map(|i| {
            let c = sd.closed_form(drive.poly(tr.time(i))[0]);
            angle_diff(tr.q(i)[0], c[0]).abs().max(angle_diff(tr.q(i)[1], c[1]).abs())
        })
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "{worst}");
}

/// Four-bar (a, b, c, d) = (0.05, 0.20, 0.15, 0.18) driven by its rocker, crank and coupler
/// unknown. Crank and coupler align when |O2 B| = a + b, i.e. at cos th4* = ((a + b)^2 - d^2
/// - c^2) / (2 d c). The rocker turns down through th4* at 0.4 rad/s, t* = 0.2937 / 0.4.
#[test]
fn rocker_driven_four_bar_alignment_is_located() {
    let mut rd = RockerDriven { a: 0.05, b: 0.20, c: 0.15, d: 0.18, drive: Drive::linear(0.0, 0.0) };
    let th4_star = rd.aligned_rocker_angle();
    rd.drive = Drive::linear(th4_star + 0.2937, -0.4);
    let t_star = 0.2937 / 0.4;
    let m = Hand::new(rd);
    let q0 = rd.closed_form(rd.drive.poly(0.0)[0]);
    let grid = TimeGrid::new(0.0, 2.0, 0.01);
    let out = track(&m, &grid, &[q0[0] - 0.05, q0[1] + 0.05], &mut NoInputs, &TrackOptions::default());
    let err = out.error.expect("alignment stops tracking");
    eprintln!("{err}");
    let t = err.singular_time().expect("a located singularity");
    eprintln!(
        "rocker-driven alignment: th4* = {th4_star:.12} rad, located {t:.12} vs {t_star:.12}: \
         |dt| {:.1e}",
        (t - t_star).abs()
    );
    assert!((t - t_star).abs() < 1e-6);
    let TrackError::Singular { q, cond, .. } = &err else { unreachable!() };
    assert!(angle_diff(q[0], q[1]).abs() < 1e-3, "crank and coupler aligned: {q:?}");
    assert!(*cond > 1e3);
    assert_eq!(out.trajectory.len(), 74); // t = 0 .. 0.73
}

/// Isosceles slider-crank (r = l) driven by its crank, th = 0.3 + 2 t. At th = pi/2 the slider
/// reaches the crank pivot and the branches phi = -th (x = 2 r cos th) and phi = pi + th
/// (x = 0) cross; det J = l cos phi changes sign there, at t* = (pi/2 - 0.3) / 2, while Newton
/// keeps converging along phi = -th.
#[test]
fn det_sign_change_at_a_bifurcation_is_located() {
    let drive = Drive::linear(0.3, 2.0);
    let sc = SliderCrank { r: 0.2, l: 0.2, drive };
    let m = Hand::new(sc);
    let t_star = (PI / 2.0 - 0.3) / 2.0;
    let th0 = drive.poly(0.0)[0];
    let q0 = [-th0, 2.0 * sc.r * th0.cos()];
    let grid = TimeGrid::new(0.0, 1.0, 0.01);
    let out = track(&m, &grid, &q0, &mut NoInputs, &TrackOptions::default());
    let err = out.error.expect("the crossing stops tracking");
    eprintln!("{err}");
    let TrackError::Singular { t, ref kind, .. } = err else { panic!("expected Singular, got {err:?}") };
    eprintln!("bifurcation: located {t:.12} vs {t_star:.12}: |dt| {:.1e}", (t - t_star).abs());
    assert!(matches!(kind, SingularityKind::DetSignChange { t_after } if (*t_after - 0.64).abs() < 1e-12));
    assert!((t - t_star).abs() < 1e-6);
    assert!(err.to_string().contains("det(J) changes sign"));

    // without the monitor, tracking carries on along phi = -th, x = 2 r cos th
    let opts = TrackOptions::default().with_monitor_det(false);
    let out = track(&m, &grid, &q0, &mut NoInputs, &opts);
    assert!(out.is_complete(), "{:?}", out.error);
    let tr = &out.trajectory;
    let worst = (0..tr.len())
        .map(|i| {
            let th = drive.poly(tr.time(i))[0];
            (tr.q(i)[0] + th).abs().max((tr.q(i)[1] - 2.0 * sc.r * th.cos()).abs())
        })
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "{worst}");
}

#[test]
fn condition_limit_stops_before_the_singularity() {
    let mut rd = RockerDriven { a: 0.05, b: 0.20, c: 0.15, d: 0.18, drive: Drive::linear(0.0, 0.0) };
    rd.drive = Drive::linear(rd.aligned_rocker_angle() + 0.2937, -0.4);
    let m = Hand::new(rd);
    let q0 = rd.closed_form(rd.drive.poly(0.0)[0]);
    let opts = TrackOptions::default().with_cond_limit(50.0);
    let out = track(&m, &TimeGrid::new(0.0, 2.0, 0.01), &q0, &mut NoInputs, &opts);
    let err = out.error.expect("the limit stops tracking");
    let TrackError::Singular { t, cond, .. } = err else { panic!("expected Singular, got {err:?}") };
    eprintln!("cond limit 50: stopped at t = {t:.6} with 2-norm condition {cond:.1}");
    assert!(t < 0.2937 / 0.4 - 1e-4);
    // the 1-norm estimate crossed 50 there; the 2-norm condition is within a factor 2
    assert!((25.0..=100.0).contains(&cond), "{cond}");
    assert!(out.trajectory.cond(out.trajectory.len() - 1) <= 50.0);
}

/// The step-wise API: a failed step leaves the tracker at its last accepted point.
#[test]
fn tracker_stays_at_the_last_good_point_after_a_singularity() {
    let (r, l) = (0.1, 0.3);
    let drive = Drive::linear(r + l - 0.1, 0.3);
    let sd = SliderDriven { r, l, drive };
    let m = Hand::new(sd);
    let mut tracker = Tracker::new(&m, &TrackOptions::default()).unwrap();
    assert!(matches!(tracker.step(&m, 0.1, &mut NoInputs), Err(TrackError::NotStarted)));
    let q0 = sd.closed_form(drive.poly(0.0)[0]);
    tracker.start(&m, 0.0, &q0, &mut NoInputs).unwrap();
    let mut t = 0.0;
    let err = loop {
        t += 0.05;
        match tracker.step(&m, t, &mut NoInputs) {
            Ok(_) => continue,
            Err(e) => break e,
        }
    };
    assert!((err.singular_time().unwrap() - 1.0 / 3.0).abs() < 1e-6);
    assert!((tracker.t() - 0.3).abs() < 1e-12);
    let c = sd.closed_form(drive.poly(tracker.t())[0]);
    assert!((tracker.q()[0] - c[0]).abs() < 1e-10);
}

/// Wrapping a coordinate G is not periodic in (here the slider position x into [0.15, 0.38))
/// loses the solution where x reaches 0.38 although J stays regular: `TrackError::Lost`, at
/// the closed-form time, cos th = (r^2 + 0.38^2 - l^2) / (2 r 0.38), th = 1 + 2 pi t.
#[test]
fn solution_lost_with_a_regular_jacobian_is_not_called_singular() {
    let drive = Drive::linear(1.0, 2.0 * PI);
    let sc = SliderCrank { r: 0.1, l: 0.3, drive };
    let m = Hand::new(sc);
    let opts = TrackOptions::default().with_newton(NewtonOptions::default().with_wrap(vec![(1, 0.15, 0.38)]));
    let (q0, _, _) = sc.closed_form(drive.poly(0.0));
    let out = track(&m, &TimeGrid::new(0.0, 1.0, 0.01), &q0, &mut NoInputs, &opts);
    let err = out.error.expect("the wrap breaks the solution");
    eprintln!("{err}");
    let TrackError::Lost { t, cond, .. } = err else { panic!("expected Lost, got {err:?}") };
    let (r, l, x): (f64, f64, f64) = (0.1, 0.3, 0.38);
    let th = 2.0 * PI - ((r * r + x * x - l * l) / (2.0 * r * x)).acos();
    let t_star = (th - 1.0) / (2.0 * PI);
    eprintln!("lost at {t:.12} vs {t_star:.12}: |dt| {:.1e}", (t - t_star).abs());
    assert!((t - t_star).abs() < 1e-6 && cond < 100.0);
}

#[test]
fn start_failure_and_non_finite_inputs_are_reported() {
    // no assembly at t0: the slider beyond reach
    let sd = SliderDriven { r: 0.1, l: 0.3, drive: Drive::linear(0.5, 0.0) };
    let m = Hand::new(sd);
    let out = track(&m, &TimeGrid::new(0.0, 1.0, 0.1), &[0.1, -0.1], &mut NoInputs, &TrackOptions::default());
    assert!(matches!(out.error, Some(TrackError::Solve(_))), "{:?}", out.error);
    assert!(out.trajectory.is_empty());

    // a supplied input turning NaN at t = 0.5
    let drive = Drive::linear(0.0, 2.0 * PI).supplied();
    let m = Hand::new(crank_rocker(drive));
    let s0 = m.model.closed_form(drive.poly(0.0));
    let mut source = |t: f64, u: &mut [[f64; 3]]| {
        u[0] = if t < 0.5 { drive.poly(t) } else { [f64::NAN; 3] };
    };
    let mut tracker = Tracker::new(&m, &TrackOptions::default()).unwrap();
    let out = tracker.run(
        &m,
        &TimeGrid::new(0.0, 1.0, 0.1),
        &s0.q,
        &mut source,
        Trajectory::with_capacity(m.dims_(), 11),
    );
    let err = out.error.expect("NaN input");
    eprintln!("{err}");
    assert!(err.to_string().contains("non-finite input at t = 0.5000 s"), "{err}");
    assert_eq!(out.trajectory.len(), 5);
}

trait DimsExt {
    fn dims_(&self) -> dragline_core::Dims;
}

impl<M: Model> DimsExt for Hand<M> {
    fn dims_(&self) -> dragline_core::Dims {
        dragline_core::Mechanism::dims(self)
    }
}

/// A bound crossed between the last grid point and a singularity is reported with the
/// singularity, at its time: the slider-driven slider-crank above, with `theta >= theta(t_b)`
/// for t_b = 0.332, between the grid point 0.33 and the dead centre at 1/3, where qd grows
/// like 1 / sqrt(t* - t) and the Hermite interpolant of the last step is poor.
#[test]
fn a_bound_crossed_just_before_a_singularity_is_reported_at_its_time() {
    let (r, l) = (0.1, 0.3);
    let drive = Drive::linear(r + l - 0.1, 0.3);
    let sd = SliderDriven { r, l, drive };
    let t_b = 0.332;
    let theta_b = sd.closed_form(drive.poly(t_b)[0])[0];
    let bound =
        HandBound { name: "lift", expr: "theta", of: Quantity::Coord(0), lower: Some(theta_b), upper: None };
    let m = Hand::new(sd).with_bound(bound);
    let q0 = sd.closed_form(drive.poly(0.0)[0]);
    let out = track(&m, &TimeGrid::new(0.0, 1.0, 0.01), &q0, &mut NoInputs, &TrackOptions::default());
    assert!(matches!(out.error, Some(TrackError::Singular { .. })), "{:?}", out.error);
    let [v] = &out.bound_violations[..] else { panic!("{:?}", out.bound_violations) };
    eprintln!("bound before the dead centre: located {:.12} vs {t_b}: |dt| {:.1e}", v.t, (v.t - t_b).abs());
    assert_eq!((v.index, v.side), (0, dragline_core::BoundSide::Lower));
    assert!((v.t - t_b).abs() < 1e-8, "{}", v.t);
    assert!(v.value < theta_b && v.value > theta_b - 1e-6, "{}", v.value);
}

/// A dead centre exactly on a grid point: Newton still converges there (the fold's J is only
/// ill-conditioned at the tolerance) and the next step finds no solution. The probe that tells
/// a singularity from a lost branch is then solved from the point before, so this is located
/// as singular at the grid point, not reported as a branch lost with a regular J.
#[test]
fn a_dead_centre_on_a_grid_point_is_singular_not_lost() {
    let (r, l) = (0.1, 0.3);
    for t_star in [0.2, 0.34, 0.5] {
        let drive = Drive::linear(r + l - 0.3 * t_star, 0.3);
        let sd = SliderDriven { r, l, drive };
        let q0 = sd.closed_form(drive.poly(0.0)[0]);
        let out = track(
            &Hand::new(sd),
            &TimeGrid::new(0.0, 1.0, 0.01),
            &q0,
            &mut NoInputs,
            &TrackOptions::default(),
        );
        let err = out.error.expect("no solution past the dead centre");
        let TrackError::Singular { t, cond, .. } = err else {
            panic!("t* = {t_star}: expected Singular, got {err}")
        };
        assert!((t - t_star).abs() < 1e-9 && cond > 1e4, "t* = {t_star}: {t} (cond {cond:e})");
    }
}
