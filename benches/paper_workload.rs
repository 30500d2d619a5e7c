//! The paper workload side by side: dragline's own solvers on the generated paper model
//! (`models/dragline_paper.loop`, the printed Eqs. (1)-(3)) against the hand-written reference
//! (`benches/references/paper_workload.rs`: closed-form G, J, G_t and gamma, plain Newton with
//! nalgebra's fixed-size LU), in one run, each kernel one criterion group with a `dragline` and a
//! `reference` entry:
//!
//! - `G+J`: one evaluation at q0 = (-3.07361839, -0.68363142, 0.18910048) rad, t = 0;
//! - `newton`: one solve at t = 0 from q0 + (0.05, -0.05, 0.05), `max |G_i| <= 1e-12`, step guard
//!   1e-14 (`dragline, condition off`: `NewtonOptions::condition` off);
//! - `track 10 s at 1 ms`, `track 10 s at 10 ms`: tracking over [0, 10] s from q0 with the same
//!   tolerances, with velocities (dragline's `Tracker::run` with its default options otherwise,
//!   storing its usual columns; the reference stores q and qd); the storage is reused;
//! - `rk4 10 s at 1 ms`: Baumgarte RK4 over [0, 10] s, alpha = 2, beta = 0.25, from the
//!   consistent start at q0 (computed once, outside the timing); `dragline, final state`
//!   records the final state only (`Record::Last`) into a reused run.
//!
//! Before anything is timed, both sides' results are compared (the Newton root, q and qd at
//! every tracked and integrated point) and the run stops if they differ by more than 1e-10; the
//! differences and the Newton iterations per tracked point are printed.
//!
//! Run: `cargo bench --bench paper_workload`; results in `docs/benchmarks.md`.

#[allow(dead_code)] // the other benches' comparison implementations
mod references;

use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};
use dragline::baumgarte::{self, BaumgarteRun, Record, Start};
use dragline::{Kinematics, Mechanism, Newton, NoInputs, TimeGrid, Tracker, Trajectory};
use references::gen::DraglinePaper;
use references::paper_workload::{self as reference, Motion, NEWTON_OFFSET, Q0};
use std::hint::black_box;
use std::time::Duration;

/// Agreement demanded of the two sides before timing.
const AGREE: f64 = 1e-10;

fn newton_start() -> [f64; 3] {
    std::array::from_fn(|i| Q0[i] + NEWTON_OFFSET[i])
}

/// dragline's tracked trajectory over [0, 10] s at `dt`, into `storage`.
fn dragline_track(
    m: &DraglinePaper,
    tracker: &mut Tracker,
    grid: &TimeGrid,
    storage: Trajectory,
) -> Trajectory {
    let out = tracker.run(m, grid, &Q0, &mut NoInputs, storage);
    assert!(out.is_complete(), "dragline's tracking stopped: {:?}", out.error);
    out.trajectory
}

/// Compares both sides on every kernel and prints the differences; panics on disagreement.
fn verify(m: &DraglinePaper) -> ([f64; 3], [f64; 3]) {
    let (mut q, mut q_ref) = (newton_start(), newton_start());
    let report = Newton::new(m).unwrap().solve(m, &mut q, 0.0, &[], &reference::dragline_newton()).unwrap();
    let steps = reference::newton(&mut q_ref, 0.0).expect("the reference's Newton converges");
    let d = reference::max_difference(&q, &q_ref);
    println!("newton: dragline {} iterations, reference {steps}; root difference {d:.1e}", report.iterations);
    let level = Newton::new(m).unwrap().rounding_level(m, &Q0, 0.0, &[]);
    println!("rounding level of G at q0: {level:.2e} (the floor: {:.2e})", 16.0 * level);
    assert!(d <= AGREE);

    for dt in [1e-3, 1e-2] {
        let grid = TimeGrid::new(0.0, 10.0, dt);
        let mut tracker = Tracker::new(m, &reference::dragline_track()).unwrap();
        let trajectory =
            dragline_track(m, &mut tracker, &grid, Trajectory::with_capacity(m.dims(), grid.len()));
        let mut motion = Motion::with_capacity(grid.len());
        let steps = reference::track(Q0, 0.0, dt, grid.len() - 1, &mut motion).expect("the reference tracks");
        let (dq, dqd) = reference::track_difference(&trajectory, &motion);
        let ours: usize = (0..trajectory.len()).map(|k| trajectory.iterations(k)).sum();
        let points = grid.len() as f64;
        println!(
            "track at {dt} s: Newton iterations per point: dragline {:.3}, reference {:.3}; differences q {dq:.1e}, qd {dqd:.1e}",
            ours as f64 / points,
            steps as f64 / points
        );
        assert!(dq <= AGREE && dqd <= AGREE);
    }

    let (q0, qd0) = consistent_start(m);
    let grid = TimeGrid::new(0.0, 10.0, 1e-3);
    let start = Start::AsGiven { q0: &q0, qd0: &qd0 };
    let run = baumgarte::integrate(m, &grid, start, &mut NoInputs, &reference::dragline_baumgarte()).unwrap();
    let mut motion = Motion::with_capacity(grid.len());
    reference::baumgarte_rk4(q0, qd0, 0.0, 1e-3, grid.len() - 1, &mut motion).expect("regular J");
    let (dq, dqd) = reference::baumgarte_difference(&run, &motion);
    println!("rk4 at 1 ms: differences q {dq:.1e}, qd {dqd:.1e}");
    assert!(dq <= AGREE && dqd <= AGREE);
    (q0, qd0)
}

/// The consistent start at q0, t = 0, by dragline (the reference's agrees, see the test).
fn consistent_start(m: &DraglinePaper) -> ([f64; 3], [f64; 3]) {
    let mut q0 = Q0;
    Newton::new(m).unwrap().solve(m, &mut q0, 0.0, &[], &reference::dragline_newton()).unwrap();
    let mut qd0 = [0.0; 3];
    Kinematics::new(m).unwrap().velocity(m, &q0, 0.0, &[], &mut qd0).unwrap();
    (q0, qd0)
}

fn benches(c: &mut Criterion) {
    let m = DraglinePaper::default();
    let (q0, qd0) = verify(&m);

    let mut group = c.benchmark_group("paper workload/G+J");
    let (mut g, mut j) = ([0.0; 3], [0.0; 9]);
    group.bench_function("dragline", |b| {
        b.iter(|| {
            Mechanism::residual_jacobian(&m, black_box(&Q0), black_box(0.0), &[], &mut g, &mut j);
            black_box((g[0], j[0]))
        })
    });
    group.bench_function("reference", |b| {
        b.iter(|| black_box(reference::residual_jacobian(black_box(&Q0), black_box(0.0))))
    });
    group.finish();

    let mut group = c.benchmark_group("paper workload/newton");
    let mut newton = Newton::new(&m).unwrap();
    let opts = reference::dragline_newton();
    group.bench_function("dragline", |b| {
        b.iter(|| {
            let mut q = newton_start();
            black_box(newton.solve(&m, black_box(&mut q), 0.0, &[], &opts).unwrap().iterations)
        })
    });
    let lazy = reference::dragline_newton().with_condition(false);
    group.bench_function("dragline, condition off", |b| {
        b.iter(|| {
            let mut q = newton_start();
            black_box(newton.solve(&m, black_box(&mut q), 0.0, &[], &lazy).unwrap().iterations)
        })
    });
    group.bench_function("reference", |b| {
        b.iter(|| {
            let mut q = newton_start();
            black_box(reference::newton(black_box(&mut q), 0.0))
        })
    });
    group.finish();

    for (label, dt) in [("track 10 s at 1 ms", 1e-3), ("track 10 s at 10 ms", 1e-2)] {
        let mut group = c.benchmark_group(format!("paper workload/{label}"));
        group.sampling_mode(SamplingMode::Flat).sample_size(10).warm_up_time(Duration::from_millis(500));
        let grid = TimeGrid::new(0.0, 10.0, dt);
        let mut tracker = Tracker::new(&m, &reference::dragline_track()).unwrap();
        let mut storage = Some(Trajectory::with_capacity(m.dims(), grid.len()));
        group.bench_function("dragline", |b| {
            b.iter(|| {
                let trajectory = dragline_track(&m, &mut tracker, black_box(&grid), storage.take().unwrap());
                black_box(trajectory.len());
                storage = Some(trajectory);
            })
        });
        let mut motion = Motion::with_capacity(grid.len());
        group.bench_function("reference", |b| {
            b.iter(|| black_box(reference::track(black_box(Q0), 0.0, dt, grid.len() - 1, &mut motion)))
        });
        group.finish();
    }

    let mut group = c.benchmark_group("paper workload/rk4 10 s at 1 ms");
    group.sampling_mode(SamplingMode::Flat).sample_size(10).warm_up_time(Duration::from_millis(500));
    let grid = TimeGrid::new(0.0, 10.0, 1e-3);
    let opts = reference::dragline_baumgarte();
    group.bench_function("dragline", |b| {
        b.iter(|| {
            let start = Start::AsGiven { q0: &q0, qd0: &qd0 };
            black_box(baumgarte::integrate(&m, black_box(&grid), start, &mut NoInputs, &opts).unwrap().len())
        })
    });
    let last = reference::dragline_baumgarte().with_record(Record::Last);
    let mut run = BaumgarteRun::default();
    group.bench_function("dragline, final state", |b| {
        b.iter(|| {
            let start = Start::AsGiven { q0: &q0, qd0: &qd0 };
            baumgarte::integrate_into(&m, black_box(&grid), start, &mut NoInputs, &last, &mut run).unwrap();
            black_box(run.q(0)[0])
        })
    });
    let mut motion = Motion::with_capacity(grid.len());
    group.bench_function("reference", |b| {
        b.iter(|| {
            black_box(reference::baumgarte_rk4(black_box(q0), qd0, 0.0, 1e-3, grid.len() - 1, &mut motion))
        })
    });
    group.finish();
}

criterion_group! {
    name = paper_workload;
    config = Criterion::default().warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    targets = benches
}
criterion_main!(paper_workload);
