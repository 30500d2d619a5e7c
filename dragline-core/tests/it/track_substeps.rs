//! Steps that do not continue the motion: followed in substeps when the motion is fast but
//! smooth (leaving a dead centre), reported as a jump when it is not (a discontinuous input).

use std::f64::consts::PI;

use dragline_core::{track, NoInputs, SingularityKind, SolveError, TimeGrid, TrackError, TrackOptions};
use dragline_testkit::hand::*;

/// Slider-driven slider-crank leaving its outer dead centre: x(t) = r + l - delta - 0.1 t.
/// The crank angle grows like sqrt(delta + 0.1 t), so at t = 0 its velocity is of order
/// 1 / sqrt(delta): a 10 ms grid step predicts far past the motion. Before steps had to
/// continue the motion, Newton converged on a configuration far from it and the run stopped
/// at the first step (`Lost`; with r = 0.05, l = 0.2 a point at th = -22349 rad was even
/// accepted). Now the first grid step is taken in substeps and every grid point matches the
/// closed form.
#[test]
fn leaving_a_dead_centre_is_followed_in_substeps() {
    let (r, l) = (0.1, 0.3);
    for delta in [1e-7, 1e-9] {
        let drive = Drive::linear(r + l - delta, -0.1);
        let sd = SliderDriven { r, l, drive };
        let m = Hand::new(sd);
        let q0 = sd.closed_form(drive.poly(0.0)[0]);
        let grid = TimeGrid::new(0.0, 0.5, 0.01);
        let out = track(&m, &grid, &q0, &mut NoInputs, &TrackOptions::default());
        assert!(out.error.is_none(), "delta {delta}: {:?}", out.error);
        let tr = &out.trajectory;
        assert_eq!(tr.len(), 51);
        let worst = (0..tr.len())
            .map(|i| {
                let c = sd.closed_form(drive.poly(tr.time(i))[0]);
                angle_diff(tr.q(i)[0], c[0]).abs().max(angle_diff(tr.q(i)[1], c[1]).abs())
            })
            .fold(0.0, f64::max);
        eprintln!(
            "delta {delta}: th(0) = {:.3e}, th_dot(0) = {:.3e}, worst |q - closed form| {worst:.1e}",
            tr.q(0)[0],
            tr.qd(0)[0]
        );
        assert!(worst < 1e-9, "delta {delta}: {worst}");
        // and the velocity after the first step satisfies J qd = -G_t
        let (th, phi) = (tr.q(1)[0], tr.q(1)[1]);
        let (w, v) = (tr.qd(1)[0], tr.qd(1)[1]);
        let xd = -0.1;
        assert!((-r * th.sin() * w - l * phi.sin() * v - xd).abs() < 1e-9);
        assert!((r * th.cos() * w + l * phi.cos() * v).abs() < 1e-9);
    }
}

/// Crank-driven slider-crank whose crank angle input jumps by 1 rad at t_j = 0.2553 (not on
/// the grid): every configuration is assembled, but the motion is not continuous there, so
/// tracking stops with the solution lost at t_j, the cause a jump of the named coordinates.
#[test]
fn a_discontinuous_input_is_a_jump_located_at_its_time() {
    let t_j = 0.2553;
    let drive = Drive::linear(1.0, 2.0 * PI).supplied();
    let sc = SliderCrank { r: 0.1, l: 0.3, drive };
    let m = Hand::new(sc);
    let angle = move |t: f64| 1.0 + 2.0 * PI * t + if t >= t_j { 1.0 } else { 0.0 };
    let mut source = move |t: f64, u: &mut [[f64; 3]]| u[0] = [angle(t), 2.0 * PI, 0.0];
    let (q0, _, _) = sc.closed_form([angle(0.0), 2.0 * PI, 0.0]);
    let out = track(&m, &TimeGrid::new(0.0, 1.0, 0.01), &q0, &mut source, &TrackOptions::default());
    let err = out.error.expect("the jump stops tracking");
    eprintln!("{err}");
    let TrackError::Lost { t, t_fail, cond, cause: Some(cause) } = &err else {
        panic!("expected Lost with a cause, got {err:?}")
    };
    assert!((t - t_j).abs() < 1e-8 && *t <= t_j, "located {t} vs {t_j}");
    assert!((t_fail - 0.26).abs() < 1e-12 && *cond < 100.0, "{t_fail} {cond}");
    let SolveError::Jump { t_from, coord, moved, expected, .. } = &**cause else {
        panic!("expected a jump, got {cause:?}")
    };
    assert!(*t_from < t_j && t_j <= cause.time().unwrap(), "{cause}");
    assert!(coord == "phi" || coord == "x", "{coord}");
    assert!((moved - expected).abs() > 1e-3, "{cause}");
    // every point before the jump is the closed form's
    let tr = &out.trajectory;
    assert_eq!(tr.len(), 26);
    for i in 0..tr.len() {
        let (c, _, _) = sc.closed_form([angle(tr.time(i)), 2.0 * PI, 0.0]);
        assert!((tr.q(i)[0] - c[0]).abs() < 1e-9 && (tr.q(i)[1] - c[1]).abs() < 1e-9);
    }
    assert!(!matches!(err, TrackError::Singular { kind: SingularityKind::BranchLost { .. }, .. }));
}

/// Starting exactly at the outer dead centre, x(0) = r + l: Newton converges to it only
/// linearly (a double root) and stops 2e-5 rad short with a huge, meaningless velocity; no
/// step continues from there. Reported as a singular start at t = 0 (was: "solution lost ...
/// with J regular there").
#[test]
fn a_start_at_a_dead_centre_is_singular() {
    let (r, l) = (0.1, 0.3);
    let drive = Drive::linear(r + l, -0.1);
    let m = Hand::new(SliderDriven { r, l, drive });
    let out =
        track(&m, &TimeGrid::new(0.0, 0.5, 0.01), &[0.01, -0.003], &mut NoInputs, &TrackOptions::default());
    let err = out.error.expect("a singular start stops tracking");
    eprintln!("{err}");
    let TrackError::Singular {
        t,
        cond,
        kind: SingularityKind::SingularStart { cond: before, cond_tight, t_fail },
        ..
    } = &err
    else {
        panic!("expected a singular start, got {err:?}")
    };
    assert_eq!((*t, *t_fail), (0.0, 0.01));
    // the tighter solve is ten times closer to the dead centre: sigma_min ~ sqrt(tol)
    assert!(cond_tight / before > 5.0 && cond == cond_tight, "{before} -> {cond_tight}");
    assert!(err.to_string().contains("the start is a singular configuration"), "{err}");
    assert_eq!(out.trajectory.len(), 1);
}

/// A regular start whose input jumps right after it (at every t > 0): no step continues from
/// the start either, but J there is regular (its condition number does not move when solved
/// tighter), so the solution is lost, not singular.
#[test]
fn a_jump_right_after_a_regular_start_is_lost_not_singular() {
    let drive = Drive::linear(1.0, 2.0 * PI).supplied();
    let sc = SliderCrank { r: 0.1, l: 0.3, drive };
    let m = Hand::new(sc);
    let angle = |t: f64| 1.0 + 2.0 * PI * t + if t > 0.0 { 1.0 } else { 0.0 };
    let mut source = move |t: f64, u: &mut [[f64; 3]]| u[0] = [angle(t), 2.0 * PI, 0.0];
    let (q0, _, _) = sc.closed_form([1.0, 2.0 * PI, 0.0]);
    let out = track(&m, &TimeGrid::new(0.0, 1.0, 0.01), &q0, &mut source, &TrackOptions::default());
    let err = out.error.expect("the jump stops tracking");
    eprintln!("{err}");
    let TrackError::Lost { t, cond, cause: Some(cause), .. } = &err else {
        panic!("expected Lost, got {err:?}")
    };
    assert!(*t == 0.0 && *cond < 100.0, "{t} {cond}");
    assert!(matches!(**cause, SolveError::Jump { .. }), "{cause:?}");
}
