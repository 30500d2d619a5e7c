//! Bound checks along a tracked slider-crank (r = 0.1, l = 0.3, th = 0.1 + 2 pi t), with
//! crossing times known in closed form.

use std::f64::consts::PI;

use dragline_core::{track, BoundSide, NoInputs, TimeGrid, TrackError, TrackOptions};
use dragline_testkit::hand::*;

const R: f64 = 0.1;
const L: f64 = 0.3;

fn theta_time(th: f64) -> f64 {
    (th - 0.1) / (2.0 * PI)
}

fn bound(
    name: &'static str,
    expr: &'static str,
    of: Quantity,
    lower: Option<f64>,
    upper: Option<f64>,
) -> HandBound {
    HandBound { name, expr, of, lower, upper }
}

/// The model with its bounds and, for each, the closed-form first crossing (None: never).
fn model(with_start_violation: bool) -> (Hand<SliderCrank>, Vec<Option<f64>>) {
    let sc = SliderCrank { r: R, l: L, drive: Drive::linear(0.1, 2.0 * PI) };
    // x = 0.3 on the way down: l^2 = r^2 + x^2 - 2 r x cos th
    let t_stroke = theta_time(((R * R + 0.09 - L * L) / (2.0 * R * 0.3)).acos());
    // the crank itself
    let t_crank = theta_time(2.5);
    // phi = -asin(r sin th / l) reaches -0.3 when sin th = (l / r) sin 0.3
    let t_rod = theta_time((L / R * 0.3_f64.sin()).asin());
    // phi = +0.2 on the way back up, past th = pi
    let t_phi_hi = theta_time(PI + (L / R * 0.2_f64.sin()).asin());
    let mut m = Hand::new(sc)
        .with_bound(bound("stroke", "x", Quantity::Coord(1), Some(0.3), None))
        .with_bound(bound("crank", "theta", Quantity::Input, None, Some(2.5)))
        .with_bound(bound("phi", "phi", Quantity::Coord(0), Some(-0.3), None))
        .with_bound(bound("phi_range", "phi", Quantity::Coord(0), Some(-0.5), Some(0.2)))
        .with_bound(bound("reach", "x", Quantity::Coord(1), None, Some(0.5)));
    let mut times = vec![Some(t_stroke), Some(t_crank), Some(t_rod), Some(t_phi_hi), None];
    if with_start_violation {
        m = m.with_bound(bound("x", "x", Quantity::Coord(1), None, Some(0.35)));
        times.push(Some(0.0));
    }
    (m, times)
}

fn q0(m: &Hand<SliderCrank>) -> [f64; 2] {
    m.model.closed_form(m.model.drive.poly(0.0)).0
}

#[test]
fn every_bound_is_reported_once_at_its_crossing_time() {
    let (m, times) = model(true);
    let out = track(&m, &TimeGrid::new(0.0, 1.0, 0.01), &q0(&m), &mut NoInputs, &TrackOptions::default());
    assert!(out.is_complete(), "{:?}", out.error);
    assert_eq!(out.trajectory.len(), 101);
    let v = &out.bound_violations;
    for b in v {
        eprintln!("{b}");
    }
    assert_eq!(v.len(), 5, "{v:?}");
    // in order of detection: x (at the start), phi, stroke, crank, phi_range
    let order: Vec<usize> = v.iter().map(|b| b.index).collect();
    assert_eq!(order, [5, 2, 0, 1, 3]);
    let mut worst = 0.0_f64;
    for b in v {
        let t_true = times[b.index].expect("only bounds that are crossed");
        worst = worst.max((b.t - t_true).abs());
        assert!((b.t - t_true).abs() < 1e-6, "{b}: {t_true}");
        assert!(b.detected_at >= b.t && b.detected_at - b.t < 0.01 + 1e-12);
        if b.index != 5 {
            assert!((b.value - b.limit).abs() < 1e-6, "{b:?}");
        }
    }
    eprintln!("bounds: worst |t - closed form| = {worst:.1e}");
    assert_eq!(v[4].side, BoundSide::Upper);
    assert_eq!(v[1].side, BoundSide::Lower);
    assert_eq!(v[0].to_string(), "bound x <= 0.35 violated at t = 0.0000 s (x = 0.3993)");
    assert_eq!(v[3].to_string(), "bound crank: theta <= 2.5 violated at t = 0.3820 s (theta = 2.5000)");
    assert!(v[1].to_string().starts_with("bound phi >= -0.3 violated at t = 0.1575 s"));
}

#[test]
fn stop_on_bound_ends_the_run_at_the_first_violation() {
    let (m, times) = model(false);
    let opts = TrackOptions::default().with_stop_on_bound(true);
    let out = track(&m, &TimeGrid::new(0.0, 1.0, 0.01), &q0(&m), &mut NoInputs, &opts);
    let Some(TrackError::Bound(b)) = &out.error else {
        panic!("expected a bound error, got {:?}", out.error)
    };
    eprintln!("{}", out.error.as_ref().unwrap());
    let t_rod = times[2].unwrap();
    assert_eq!(b.index, 2);
    assert!((b.t - t_rod).abs() < 1e-6);
    // the trajectory ends at the grid point that revealed the violation
    let tr = &out.trajectory;
    assert!((tr.time(tr.len() - 1) - (t_rod / 0.01).ceil() * 0.01).abs() < 1e-12);
    assert_eq!(out.bound_violations.len(), 1);

    // a violation at the start stops at once
    let (m, _) = model(true);
    let out = track(&m, &TimeGrid::new(0.0, 1.0, 0.01), &q0(&m), &mut NoInputs, &opts);
    assert!(matches!(&out.error, Some(TrackError::Bound(b)) if b.index == 5 && b.t == 0.0));
    assert_eq!(out.trajectory.len(), 1);
}

#[test]
fn bound_checks_can_be_switched_off() {
    let (m, _) = model(true);
    let opts = TrackOptions::default().with_check_bounds(false).with_stop_on_bound(true);
    let out = track(&m, &TimeGrid::new(0.0, 1.0, 0.01), &q0(&m), &mut NoInputs, &opts);
    assert!(out.is_complete() && out.bound_violations.is_empty());
}

#[test]
fn bound_times_are_located_between_coarse_grid_points() {
    // a coarse grid (dt = 0.05): the crossings are located on solved points, to the location
    // tolerance (1e-9 s), not on the interpolant of the step (1e-6 s here)
    let (m, times) = model(false);
    let out = track(&m, &TimeGrid::new(0.0, 1.0, 0.05), &q0(&m), &mut NoInputs, &TrackOptions::default());
    assert!(out.is_complete());
    let worst =
        out.bound_violations.iter().map(|b| (b.t - times[b.index].unwrap()).abs()).fold(0.0, f64::max);
    eprintln!("bounds on a dt = 0.05 grid: worst |t - closed form| = {worst:.1e}");
    assert_eq!(out.bound_violations.len(), 4);
    assert!(worst < 5e-9, "{worst}");
}

/// A run that starts exactly on a limit (within the solve's last bits, `BOUND_SLACK`) is on
/// it, not past it; a nanometre past it is a violation at the start.
#[test]
fn a_start_on_the_limit_is_not_a_violation() {
    let sc = SliderCrank { r: R, l: L, drive: Drive::linear(0.1, 2.0 * PI) };
    let x0 = sc.closed_form(sc.drive.poly(0.0)).0[1];
    // x falls from th = 0.1 on: starting at its limit, it only moves away
    for (limit, violated) in [(x0, false), (x0 * (1.0 - 1e-13), false), (x0 - 1e-9, true)] {
        let m = Hand::new(SliderCrank { r: R, l: L, drive: Drive::linear(0.1, 2.0 * PI) }).with_bound(bound(
            "reach",
            "x",
            Quantity::Coord(1),
            None,
            Some(limit),
        ));
        let out = track(&m, &TimeGrid::new(0.0, 0.2, 0.01), &q0(&m), &mut NoInputs, &TrackOptions::default());
        assert!(out.is_complete());
        assert_eq!(!out.bound_violations.is_empty(), violated, "limit {limit}: {:?}", out.bound_violations);
        if violated {
            assert_eq!((out.bound_violations[0].t, out.bound_violations[0].side), (0.0, BoundSide::Upper));
        }
    }
}
