//! The linear-solver backends side by side on large sparse mechanisms: the hand-written ladder
//! of four-bars (`dragline_testkit::ladder`, n = 2 stages, six J entries per
//! stage), at n = 64, 256 and 1024, with each backend forced:
//!
//! - `small dense`: the hand-written LU (the small-system path);
//! - `faer dense`: faer's dense LU with partial pivoting;
//! - `faer sparse`: faer's sparse LU, COLAMD order computed once, numeric refactorization.
//!
//! Groups: `solvers/newton step/<n>` is one Newton iteration's work (G and J's values, factor,
//! solve); `solvers/track step/<n>` is one `Tracker::step` at dt = 1 ms (predictor, Newton
//! corrector, velocity and acceleration solves, condition estimate); `solvers/eval/<n>` is the
//! ladder's G and J values alone (to subtract from the two above). Before timing, every
//! backend's tracked points are checked against the closed form of the ladder.
//!
//! `solvers/dense lu/<n>` factors and solves a random dense, diagonally dominant matrix at
//! n = 8..128 with the two dense backends: where faer's blocking starts to beat the small LU
//! (`solver::SMALL_DENSE_MAX_N`). `solvers/dispatch/<n>` is factor + solve of 3 x 3 and
//! 6 x 6 matrices through `LinearSolver` (small backend), the small path's cost per solve.
//!
//! Run: `cargo bench --bench solvers`; results in `docs/solvers.md`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, SamplingMode};
use dragline::{Backend, BackendChoice, LinearSolver, Mechanism, NoInputs, TrackOptions, Tracker};
use dragline_testkit::ladder::Ladder;
use std::hint::black_box;
use std::time::Duration;

const SIZES: [usize; 3] = [64, 256, 1024];
const BACKENDS: [(&str, Backend); 3] = [
    ("small dense", Backend::SmallDense),
    ("faer dense", Backend::FaerDense),
    ("faer sparse", Backend::FaerSparse),
];
const DT: f64 = 1e-3;

fn tracker(m: &Ladder, backend: Backend) -> Tracker {
    let opts = TrackOptions::default().with_backend(BackendChoice::Force(backend));
    let mut tracker = Tracker::new(m, &opts).unwrap();
    let (q0, _, _) = m.closed_form(0.0);
    tracker.start(m, 0.0, &q0, &mut NoInputs).unwrap();
    tracker
}

/// Tracks 20 steps with `backend` and checks q, qd against the closed form.
fn check(m: &Ladder, backend: Backend) -> f64 {
    let mut t = tracker(m, backend);
    let mut iterations = 0;
    for k in 1..=20 {
        let time = k as f64 * DT;
        iterations += t.step(m, time, &mut NoInputs).unwrap().iterations;
        let (q, qd, _) = m.closed_form(time);
        let err = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        assert!(err(t.q(), &q) < 1e-10 && err(t.qd(), &qd) < 1e-8, "{backend:?} n = {}", m.dims().n);
    }
    iterations as f64 / 20.0
}

fn benches(c: &mut Criterion) {
    for n in SIZES {
        let m = Ladder::new(n / 2);
        for (name, backend) in BACKENDS {
            println!("n = {n:5} {name:12}: {:.2} Newton iterations per tracking step", check(&m, backend));
        }
    }
    let mut group = c.benchmark_group("solvers/eval");
    group.sampling_mode(SamplingMode::Flat).sample_size(10).warm_up_time(Duration::from_millis(500));
    for n in SIZES {
        let m = Ladder::new(n / 2);
        let (q, _, _) = m.closed_form(0.1);
        let len = m.jacobian_pattern().map_or(n * n, <[_]>::len);
        let (mut g, mut j) = (vec![0.0; n], vec![0.0; len]);
        group.bench_with_input(BenchmarkId::new("G and J values", n), &n, |b, _| {
            b.iter(|| {
                m.residual_jacobian_values(&q, 0.1, &[], &mut g, &mut j);
                black_box(j[0])
            })
        });
    }
    group.finish();

    let mut group = c.benchmark_group("solvers/dense lu");
    group.sample_size(20).warm_up_time(Duration::from_millis(300));
    for n in [8, 16, 24, 32, 48, 64, 128] {
        // splitmix-style numbers in [-1, 1), diagonal made dominant
        let mut state = 0x9e37_79b9_7f4a_7c15_u64 ^ n as u64;
        let mut rand = move || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        };
        let mut a: Vec<f64> = (0..n * n).map(|_| rand()).collect();
        for i in 0..n {
            a[i * n + i] += 2.0 * (n as f64).sqrt();
        }
        let rhs: Vec<f64> = (0..n).map(|_| rand()).collect();
        for (name, backend) in &BACKENDS[..2] {
            let mut lu = LinearSolver::new(n, None, BackendChoice::Force(*backend)).unwrap();
            let (mut x, mut scratch) = (rhs.clone(), vec![0.0; n]);
            group.bench_with_input(BenchmarkId::new(*name, n), &n, |b, _| {
                b.iter(|| {
                    lu.factor(&a, 1e-13).unwrap();
                    x.copy_from_slice(&rhs);
                    lu.solve_in_place(&mut x, &mut scratch);
                    black_box(x[0])
                })
            });
        }
    }
    group.finish();

    let mut group = c.benchmark_group("solvers/dispatch");
    group.sample_size(30).warm_up_time(Duration::from_millis(300));
    for n in [3usize, 6] {
        let a: Vec<f64> =
            (0..n * n).map(|k| if k % (n + 1) == 0 { 4.0 } else { 1.0 / (1 + k) as f64 }).collect();
        let rhs: Vec<f64> = (0..n).map(|k| k as f64 - 1.0).collect();
        let (mut x, mut scratch) = (rhs.clone(), vec![0.0; n]);
        let mut solver = LinearSolver::new(n, None, BackendChoice::Auto).unwrap();
        assert_eq!(solver.backend(), Backend::SmallDense);
        group.bench_with_input(BenchmarkId::new("LinearSolver", n), &n, |b, _| {
            b.iter(|| {
                solver.factor(black_box(&a), 1e-13).unwrap();
                x.copy_from_slice(&rhs);
                solver.solve_in_place(&mut x, &mut scratch);
                black_box(x[0])
            })
        });
    }
    group.finish();

    let mut group = c.benchmark_group("solvers/newton step");
    group.sampling_mode(SamplingMode::Flat).sample_size(10).warm_up_time(Duration::from_millis(500));
    for n in SIZES {
        let m = Ladder::new(n / 2);
        let (q, _, _) = m.closed_form(0.1);
        let q: Vec<f64> = q.iter().enumerate().map(|(k, x)| x + 1e-3 * (k as f64).sin()).collect();
        for (name, backend) in BACKENDS {
            let mut lu = LinearSolver::for_mechanism(&m, BackendChoice::Force(backend)).unwrap();
            let (mut g, mut j, mut scratch) = (vec![0.0; n], vec![0.0; lu.values_len()], vec![0.0; n]);
            group.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
                b.iter(|| {
                    m.residual_jacobian_values(&q, 0.1, &[], &mut g, &mut j);
                    lu.factor(&j, 1e-13).unwrap();
                    lu.solve_in_place(&mut g, &mut scratch);
                    black_box(g[0])
                })
            });
        }
    }
    group.finish();

    let mut group = c.benchmark_group("solvers/track step");
    group.sampling_mode(SamplingMode::Flat).sample_size(10).warm_up_time(Duration::from_millis(500));
    for n in SIZES {
        let m = Ladder::new(n / 2);
        for (name, backend) in BACKENDS {
            let mut t = tracker(&m, backend);
            let mut time = 0.0;
            group.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
                b.iter(|| {
                    time += DT;
                    black_box(t.step(&m, time, &mut NoInputs).unwrap().iterations)
                })
            });
        }
    }
    group.finish();
}

criterion_group! {
    name = solvers;
    config = Criterion::default().measurement_time(Duration::from_secs(2));
    targets = benches
}
criterion_main!(solvers);
