//! The consistent Marion 7800 digging model (`models/dragline.loop`) end to end, generated code
//! against the run-time evaluator, side by side: the paper's experiments as it timed them
//! (initial condition search 2.125 s, 10 s of digging 1.095 s in Mathematica).
//!
//! `cargo bench --bench dragline`

use criterion::{criterion_group, criterion_main, Criterion};
use dragline::baumgarte::{integrate, Method, Start};
use dragline::{
    BaumgarteOptions, Mechanism, Model, Newton, NewtonOptions, NoInputs, TimeGrid, TrackOptions, Tracker,
    Trajectory,
};
use std::hint::black_box;
use std::time::Duration;

dragline::mechanism!("models/dragline.loop");

/// The paper's Table 2 angles: the start guess of the initial condition search.
const TABLE_2: [f64; 3] = [-0.0437, 0.2831, -0.4692];

fn workloads<M: Mechanism>(c: &mut Criterion, label: &str, m: &M) {
    let mut group = c.benchmark_group(format!("dragline/{label}"));
    group.measurement_time(Duration::from_secs(4)).sample_size(20);
    let opts = NewtonOptions::default();
    let mut newton = Newton::new(m).unwrap();
    let mut q = TABLE_2;
    let report = newton.solve(m, &mut q, 0.0, &[], &opts).unwrap();
    assert!(report.residual < 1e-10);
    let start = q;
    group.bench_function("initial condition search (Newton from Table 2)", |b| {
        b.iter(|| {
            let mut q = TABLE_2;
            newton.solve(m, black_box(&mut q), 0.0, &[], &opts).unwrap();
            q
        })
    });
    let grid = TimeGrid::new(0.0, 10.0, 1e-3);
    let mut tracker = Tracker::new(m, &TrackOptions::default()).unwrap();
    let mut traj = Some(Trajectory::with_capacity(m.dims(), grid.len()));
    {
        let out = tracker.run(m, &grid, &start, &mut NoInputs, traj.take().unwrap());
        let tr = &out.trajectory;
        let iterations: usize = (0..tr.len()).map(|i| tr.iterations(i)).sum();
        eprintln!(
            "dragline/{label}: tracked {} points, {:.4} Newton iterations per step, max|G| {:.1e}",
            tr.len(),
            iterations as f64 / (tr.len() - 1) as f64,
            tr.max_residual()
        );
        traj = Some(out.trajectory);
    }
    group.bench_function("track 10 s at 1 ms (10,001 points)", |b| {
        b.iter(|| {
            let out = tracker.run(m, &grid, &start, &mut NoInputs, traj.take().unwrap());
            assert!(out.error.is_none() && out.trajectory.len() == 10_001);
            traj = Some(out.trajectory);
        })
    });
    let bopts = BaumgarteOptions::default().with_gains(1.0, 0.25).with_method(Method::Rk4);
    let bgrid = TimeGrid::new(0.0, 10.0, 1e-3);
    let as_given = Start::AsGiven { q0: &TABLE_2, qd0: &[0.0; 3] };
    group.bench_function("Baumgarte RK4 (1, 0.25) from Table 2, 10 s at 1 ms", |b| {
        b.iter(|| integrate(m, &bgrid, as_given, &mut NoInputs, &bopts).unwrap())
    });
    group.finish();
}

fn benches(c: &mut Criterion) {
    workloads(c, "generated", &Dragline::default());
    workloads(c, "runtime", &Model::load("models/dragline.loop").unwrap());
}

criterion_group!(dragline_benches, benches);
criterion_main!(dragline_benches);
