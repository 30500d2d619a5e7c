//! Feedforward tracking of regular motions against closed-form solutions.

use std::f64::consts::PI;

use dragline_core::{track, NewtonOptions, NoInputs, TimeGrid, TrackOptions, Trajectory};
use dragline_testkit::hand::*;

/// Exact 2-norm condition number of a 2 x 2 matrix from the invariants of J^T J.
fn cond2x2(j: &[f64]) -> f64 {
    let fro2: f64 = j.iter().map(|x| x * x).sum();
    let det = (j[0] * j[3] - j[1] * j[2]).abs();
    let disc = (fro2 * fro2 - 4.0 * det * det).max(0.0).sqrt();
    ((fro2 + disc) / (fro2 - disc)).sqrt()
}

struct Errors {
    q: f64,
    qd: f64,
    qdd: f64,
}

fn compare(tr: &Trajectory, truth: impl Fn(f64) -> ([f64; 2], [f64; 2], [f64; 2])) -> Errors {
    let mut e = Errors { q: 0.0, qd: 0.0, qdd: 0.0 };
    for i in 0..tr.len() {
        let (q, qd, qdd) = truth(tr.time(i));
        for k in 0..2 {
            e.q = e.q.max(angle_diff(tr.q(i)[k], q[k]).abs());
            e.qd = e.qd.max((tr.qd(i)[k] - qd[k]).abs());
            e.qdd = e.qdd.max((tr.qdd(i)[k] - qdd[k]).abs());
        }
    }
    e
}

#[test]
fn four_bar_full_crank_revolution_matches_freudenstein() {
    let drive = Drive::linear(0.0, 2.0 * PI);
    let bar = crank_rocker(drive);
    let m = Hand::new(bar);
    let grid = TimeGrid::new(0.0, 1.0, 0.005);
    let s0 = bar.closed_form(drive.poly(0.0));
    let q0 = [s0.q[0] + 0.05, s0.q[1] - 0.05];
    let out = track(&m, &grid, &q0, &mut NoInputs, &TrackOptions::default());
    assert!(out.is_complete(), "{:?}", out.error);
    let tr = &out.trajectory;
    assert_eq!(tr.len(), 201);
    assert_eq!(tr.time(200), 1.0);
    let e = compare(tr, |t| {
        let s = bar.closed_form(drive.poly(t));
        (s.q, s.qd, s.qdd)
    });
    let freud = (0..tr.len())
        .map(|i| bar.freudenstein(drive.poly(tr.time(i))[0], tr.q(i)[1]).abs())
        .fold(0.0, f64::max);
    let iters = (1..tr.len()).map(|i| tr.iterations(i)).max().unwrap();
    eprintln!(
        "four-bar revolution: |q| {:.1e}, |qd| {:.1e}, |qdd| {:.1e}, Freudenstein {freud:.1e}, \
         max|G| {:.1e}, max iterations {iters}",
        e.q,
        e.qd,
        e.qdd,
        tr.max_residual()
    );
    assert!(e.q < 1e-10 && e.qd < 1e-8 && e.qdd < 1e-8);
    assert!(freud < 1e-10 && iters <= 4);
    // full revolution: back where it started
    assert!(angle_diff(tr.q(200)[0], tr.q(0)[0]).abs() < 1e-10);

    // Hermite interpolation between grid points
    let (mut q, mut qd) = ([0.0; 2], [0.0; 2]);
    let (mut eq, mut eqd) = (0.0_f64, 0.0_f64);
    for k in 0..997 {
        let t = k as f64 * 0.001 + 0.0013;
        tr.sample(t, &mut q, &mut qd).unwrap();
        let s = bar.closed_form(drive.poly(t));
        for i in 0..2 {
            eq = eq.max(angle_diff(q[i], s.q[i]).abs());
            eqd = eqd.max((qd[i] - s.qd[i]).abs());
        }
    }
    eprintln!("four-bar Hermite sample (dt = 0.005): |q| {eq:.1e}, |qd| {eqd:.1e}");
    assert!(eq < 1e-7 && eqd < 1e-4);
}

#[test]
fn supplied_crank_input_gives_the_same_trajectory() {
    let drive = Drive::quadratic(0.3, 2.0 * PI, 4.0);
    let grid = TimeGrid::new(0.0, 0.8, 0.01);
    let computed = Hand::new(crank_rocker(drive));
    let supplied = Hand::new(crank_rocker(drive.supplied()));
    let s0 = computed.model.closed_form(drive.poly(0.0));
    let opts = TrackOptions::default();
    let a = track(&computed, &grid, &s0.q, &mut NoInputs, &opts);
    let b = track(&supplied, &grid, &s0.q, &mut drive_source(drive), &opts);
    assert!(a.is_complete() && b.is_complete());
    assert_eq!(a.trajectory, b.trajectory);
    let e = compare(&b.trajectory, |t| {
        let s = computed.model.closed_form(drive.poly(t));
        (s.q, s.qd, s.qdd)
    });
    eprintln!(
        "four-bar, accelerating supplied crank: |q| {:.1e}, |qd| {:.1e}, |qdd| {:.1e}",
        e.q, e.qd, e.qdd
    );
    assert!(e.q < 1e-10 && e.qd < 1e-8 && e.qdd < 1e-8);
}

#[test]
fn slider_crank_matches_its_closed_form() {
    let drive = Drive::quadratic(0.2, 2.0 * PI, -3.0);
    let sc = SliderCrank { r: 0.1, l: 0.3, drive };
    let m = Hand::new(sc);
    let grid = TimeGrid::new(0.0, 1.5, 0.002);
    let (q0, _, _) = sc.closed_form(drive.poly(0.0));
    let out = track(&m, &grid, &[q0[0] + 0.1, q0[1] + 0.02], &mut NoInputs, &TrackOptions::default());
    assert!(out.is_complete(), "{:?}", out.error);
    let tr = &out.trajectory;
    let e = compare(tr, |t| sc.closed_form(drive.poly(t)));
    // x against r cos th + sqrt(l^2 - r^2 sin^2 th) directly
    let ex = (0..tr.len())
        .map(|i| {
            let th = drive.poly(tr.time(i))[0];
            let x = sc.r * th.cos() + (sc.l * sc.l - (sc.r * th.sin()).powi(2)).sqrt();
            (tr.q(i)[1] - x).abs()
        })
        .fold(0.0, f64::max);
    eprintln!(
        "slider-crank: |q| {:.1e} (x {ex:.1e}), |qd| {:.1e}, |qdd| {:.1e}, {} points",
        e.q,
        e.qd,
        e.qdd,
        tr.len()
    );
    assert!(e.q < 1e-10 && ex < 1e-10 && e.qd < 1e-8 && e.qdd < 1e-8);
}

#[test]
fn condition_numbers_are_recorded_cheap_and_exact() {
    let drive = Drive::linear(0.0, 2.0 * PI);
    let bar = crank_rocker(drive);
    let m = Hand::new(bar);
    let grid = TimeGrid::new(0.0, 1.0, 0.01);
    let s0 = bar.closed_form(drive.poly(0.0));
    let cheap = track(&m, &grid, &s0.q, &mut NoInputs, &TrackOptions::default());
    let exact_opts = TrackOptions::default().with_exact_cond(true);
    let exact = track(&m, &grid, &s0.q, &mut NoInputs, &exact_opts);
    let (mut worst_exact, mut worst_ratio) = (0.0_f64, 1.0_f64);
    for i in 0..exact.trajectory.len() {
        let q = exact.trajectory.q(i);
        let j = [-bar.b * q[0].sin(), bar.c * q[1].sin(), bar.b * q[0].cos(), -bar.c * q[1].cos()];
        let truth = cond2x2(&j);
        worst_exact = worst_exact.max((exact.trajectory.cond(i) - truth).abs() / truth);
        // the 1-norm estimate is within a factor n = 2 of the 2-norm condition
        let ratio = cheap.trajectory.cond(i) / truth;
        worst_ratio = worst_ratio.max(ratio.max(1.0 / ratio));
    }
    eprintln!(
        "condition: exact (SVD) vs closed form rel {worst_exact:.1e}; cheap/exact within x{worst_ratio:.2}"
    );
    assert!(worst_exact < 1e-10 && worst_ratio <= 2.0 + 1e-9);
}

#[test]
fn wrapped_crank_coordinate_tracks_through_the_wrap() {
    // crank as a coordinate (3 x 3 system), turning 1.5 revolutions, wrapped into [-pi, pi)
    let drive = Drive::linear(2.5, 2.0 * PI);
    let bar = crank_rocker(drive);
    let m = Hand::new(FourBar3 { bar });
    let grid = TimeGrid::new(0.0, 1.5, 0.004);
    let s0 = bar.closed_form(drive.poly(0.0));
    let opts = TrackOptions::default().with_newton(NewtonOptions::default().with_wrap(vec![(0, -PI, PI)]));
    let out = track(&m, &grid, &[2.5, s0.q[0], s0.q[1]], &mut NoInputs, &opts);
    assert!(out.is_complete(), "{:?}", out.error);
    let tr = &out.trajectory;
    let (mut eq, mut eqd) = (0.0_f64, 0.0_f64);
    for i in 0..tr.len() {
        let th2 = drive.poly(tr.time(i))[0];
        let s = bar.closed_form(drive.poly(tr.time(i)));
        let q = tr.q(i);
        assert!((-PI..PI).contains(&q[0]), "{q:?}");
        eq = eq.max(angle_diff(q[0], th2).abs());
        for k in 0..2 {
            eq = eq.max(angle_diff(q[k + 1], s.q[k]).abs());
            eqd = eqd.max((tr.qd(i)[k + 1] - s.qd[k]).abs());
        }
        eqd = eqd.max((tr.qd(i)[0] - 2.0 * PI).abs());
    }
    // sampling across the wrap at th2 = pi (t = (pi - 2.5) / 2 pi and one turn later)
    let (mut q, mut qd) = ([0.0; 3], [0.0; 3]);
    let mut es = 0.0_f64;
    for t in [0.1019, 0.10204, 0.1022, 1.1019, 1.10204] {
        tr.sample(t, &mut q, &mut qd).unwrap();
        assert!((-PI..PI).contains(&q[0]), "{q:?}");
        es = es.max(angle_diff(q[0], drive.poly(t)[0]).abs());
        es = es.max((qd[0] - 2.0 * PI).abs());
    }
    eprintln!("wrapped 3x3 four-bar: |q| {eq:.1e}, |qd| {eqd:.1e}; samples at the wrap {es:.1e}");
    assert!(eq < 1e-10 && eqd < 1e-8 && es < 1e-9);
}

#[test]
fn invalid_grids_are_rejected() {
    let m = Hand::new(crank_rocker(Drive::linear(0.0, 1.0)));
    for grid in [
        TimeGrid::new(0.0, 1.0, 0.0),
        TimeGrid::new(0.0, 1.0, -0.1),
        TimeGrid::new(1.0, 0.0, 0.1),
        TimeGrid::new(0.0, f64::NAN, 0.1),
    ] {
        let out = track(&m, &grid, &[0.8, 1.5], &mut NoInputs, &TrackOptions::default());
        assert!(matches!(out.error, Some(dragline_core::TrackError::Grid { .. })));
        assert!(out.trajectory.is_empty());
    }
    assert_eq!(TimeGrid::new(0.0, 1.0, 0.1).len(), 11);
    assert_eq!(TimeGrid::new(0.0, 0.0, 0.1).len(), 1);
    assert_eq!(TimeGrid::new(0.0, 1.05, 0.1).len(), 11);
}
