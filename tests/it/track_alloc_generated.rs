//! Zero heap allocations per tracking step for a *generated* fixed-size model (the four-bar
//! from `models/fourbar.loop`), counted by a global allocator. One test in this binary; only
//! the test's own thread is counted, so the harness's threads cannot disturb it.

use dragline::{Mechanism, NoInputs, TimeGrid, TrackOptions, Tracker, Trajectory};

use crate::generated::gen::Fourbar;

use dragline_testkit::counting_alloc;

use counting_alloc::count;

#[test]
fn tracking_a_generated_model_does_not_allocate_per_step() {
    let m = Fourbar::default();
    let q0 = m.initial_guess(); // the inherent, fixed-size form
    let opts = TrackOptions::default();
    let (probe, v) = count(|| vec![1.0_f64; 4]);
    assert_eq!((probe, v.len()), (1, 4), "the counter counts");

    let mut tracker = Tracker::new(&m, &opts).unwrap();
    tracker.start(&m, 0.0, &q0, &mut NoInputs).unwrap();
    let (allocs, ()) = count(|| {
        for k in 1..=1000 {
            tracker.step(&m, k as f64 * 1e-3, &mut NoInputs).unwrap();
        }
    });
    assert_eq!(allocs, 0, "Tracker::step on the generated four-bar allocated");

    // whole runs into preallocated trajectories: 500 and 1000 steps cost the same
    let mut per_run = Vec::new();
    for steps in [500, 1000] {
        let grid = TimeGrid::new(0.0, steps as f64 * 1e-3, 1e-3);
        let traj = Trajectory::with_capacity(m.dims(), grid.len());
        let (allocs, out) = count(|| tracker.run(&m, &grid, &q0, &mut NoInputs, traj));
        assert!(out.is_complete() && out.trajectory.len() == steps + 1);
        assert!(out.trajectory.max_residual() < 1e-10);
        per_run.push(allocs);
    }
    assert_eq!(per_run[0], per_run[1], "allocations grow with the number of steps: {per_run:?}");
}
