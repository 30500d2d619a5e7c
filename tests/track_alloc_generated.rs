//! Zero heap allocations per tracking step for a *generated* fixed-size model (the four-bar
//! from `models/fourbar.loop`), counted by a global allocator. One test in this binary; only
//! the test's own thread is counted, so the harness's threads cannot disturb it.

use dragline::{Mechanism, NoInputs, TimeGrid, TrackOptions, Tracker, Trajectory};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

dragline::mechanism!("models/fourbar.loop");

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    static ACTIVE: Cell<bool> = const { Cell::new(false) };
}

fn note() {
    if ACTIVE.with(|a| a.get()) {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn count<R>(f: impl FnOnce() -> R) -> (usize, R) {
    ALLOCATIONS.store(0, Ordering::Relaxed);
    ACTIVE.with(|a| a.set(true));
    let r = f();
    ACTIVE.with(|a| a.set(false));
    (ALLOCATIONS.load(Ordering::Relaxed), r)
}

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
