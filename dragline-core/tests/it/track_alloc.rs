//! Zero heap allocations per tracking step, counted by a global allocator.
//!
//! One test only in this binary; allocations are counted only on the thread that switched
//! counting on, so the harness's own threads cannot disturb the count.

use std::f64::consts::PI;

use dragline_core::{
    Kinematics, Mechanism, Newton, NewtonOptions, NoInputs, TimeGrid, TrackOptions, Tracker, Trajectory,
};
use dragline_testkit::hand::*;

use dragline_testkit::counting_alloc;

use counting_alloc::count;

#[test]
fn tracking_steps_do_not_allocate() {
    // four-bar with a supplied crank input and bounds, one of which is violated mid-run
    let drive = Drive::linear(0.0, 2.0 * PI).supplied();
    let m = Hand::new(crank_rocker(drive))
        .with_bound(HandBound {
            name: "rocker",
            expr: "theta4",
            of: Quantity::Coord(1),
            lower: None,
            upper: Some(1.9),
        })
        .with_bound(HandBound {
            name: "crank",
            expr: "theta2",
            of: Quantity::Input,
            lower: Some(-10.0),
            upper: Some(100.0),
        });
    let mut source = drive_source(drive);
    let q0 = m.model.closed_form(drive.poly(0.0)).q;
    let opts = TrackOptions::default();

    // the probe itself works
    let (probe, v) = count(|| vec![1.0_f64; 8]);
    assert_eq!((probe, v.len()), (1, 8));

    // 1. step-wise API: N steps
    let mut tracker = Tracker::new(&m, &opts).unwrap();
    tracker.start(&m, 0.0, &q0, &mut source).unwrap();
    let steps = 500;
    let (allocs, crossings) = count(|| {
        let mut new_violations = 0;
        for k in 1..=steps {
            let rep = tracker.step(&m, k as f64 * 0.002, &mut source).unwrap();
            new_violations += rep.new_violations;
        }
        new_violations
    });
    eprintln!("Tracker::step x {steps}: {allocs} allocations ({crossings} bound violation found)");
    assert_eq!(crossings, 1, "the rocker bound is crossed once");
    assert_eq!(allocs, 0);

    // 2. whole runs into preallocated trajectories: N and 2N steps cost the same
    let mut per_run = Vec::new();
    for n_steps in [250, 500] {
        let grid = TimeGrid::new(0.0, n_steps as f64 * 0.002, 0.002);
        let traj = Trajectory::with_capacity(m.dims(), grid.len());
        let (allocs, out) = count(|| tracker.run(&m, &grid, &q0, &mut source, traj));
        assert!(out.is_complete() && out.trajectory.len() == n_steps + 1);
        assert_eq!(out.bound_violations.len(), 1);
        per_run.push(allocs);
    }
    eprintln!("Tracker::run, 250 vs 500 steps: {per_run:?} allocations");
    assert_eq!(per_run[0], per_run[1], "allocations grow with the number of steps");
    assert!(per_run[0] <= 2, "{per_run:?}");

    // 3. a 3 x 3 model with a wrapped coordinate and no supplied inputs
    let bar = crank_rocker(Drive::linear(2.5, 2.0 * PI));
    let m3 = Hand::new(FourBar3 { bar });
    let s0 = bar.closed_form(bar.drive.poly(0.0));
    let opts3 = TrackOptions::default().with_newton(NewtonOptions::default().with_wrap(vec![(0, -PI, PI)]));
    let mut tracker3 = Tracker::new(&m3, &opts3).unwrap();
    tracker3.start(&m3, 0.0, &[2.5, s0.q[0], s0.q[1]], &mut NoInputs).unwrap();
    let (allocs, ()) = count(|| {
        for k in 1..=400 {
            tracker3.step(&m3, k as f64 * 0.004, &mut NoInputs).unwrap();
        }
    });
    eprintln!("3x3 wrapped model, 400 steps through 1.6 wraps: {allocs} allocations");
    assert_eq!(allocs, 0);

    // 4. the building blocks on their own
    let mut newton = Newton::new(&m).unwrap();
    let mut kin = Kinematics::new(&m).unwrap();
    let u = [drive.poly(0.3)];
    let truth = m.model.closed_form(u[0]);
    let (allocs, ()) = count(|| {
        for k in 0..100 {
            let mut q = [truth.q[0] + 0.01 * k as f64 / 100.0, truth.q[1]];
            newton.solve(&m, &mut q, 0.3, &u, &NewtonOptions::default()).unwrap();
            let (mut qd, mut qdd) = ([0.0; 2], [0.0; 2]);
            kin.velocity_acceleration(&m, &q, 0.3, &u, &mut qd, &mut qdd).unwrap();
        }
    });
    assert_eq!(allocs, 0, "Newton and Kinematics");
}
