//! One workload, run once, for instruction counts: the model, the solver and the start are set
//! up first, then the workload alone runs inside [`measured`], which is never inlined, so
//! callgrind can count it and nothing else:
//!
//! ```text
//! valgrind --tool=callgrind --collect-atstart=no --toggle-collect='profile::measured*' \
//!     target/release/deps/profile-HASH dragline-track
//! ```
//!
//! `cargo bench --bench profile -- NAME` runs it without valgrind. `tools/baseline.sh` records
//! the three counts. The workloads are those of the criterion benches, same models, options and
//! starts:
//!
//! - `dragline-track`: `models/dragline.loop`, `Tracker::run` over [0, 10] s at dt = 1 ms with
//!   the default options, from the initial condition Newton finds from the Table 2 angles
//!   (`benches/dragline.rs`);
//! - `fourbar-newton`: 1,000 `Newton::solve` of `models/fourbar.loop` from its root at t = 0
//!   moved by 0.05 rad per coordinate (`benches/kinematics.rs`, newton group);
//! - `paper-baumgarte`: `models/dragline_paper.loop`, `baumgarte::integrate` with RK4 at
//!   dt = 1 ms over [0, 3] s, alpha = 10, beta = 25, from the root and its velocity
//!   (`benches/kinematics.rs`, baumgarte group).
//!
//! and those of the paper workload (`benches/paper_workload.rs`, `models/dragline_paper.loop`
//! from q0 = (-3.07361839, -0.68363142, 0.18910048) rad, `max |G_i| <= 1e-12`):
//!
//! - `paper-track`: `Tracker::run` over [0, 10] s at dt = 1 ms;
//! - `paper-newton`: 1,000 `Newton::solve` from q0 + (0.05, -0.05, 0.05) at t = 0;
//! - `paper-newton-lazy`: the same with `NewtonOptions::condition` off;
//! - `paper-rk4`: `baumgarte::integrate` with RK4 at dt = 1 ms over [0, 10] s, alpha = 2,
//!   beta = 0.25, from the consistent start;
//! - `paper-rk4-last`: the same by `baumgarte::integrate_into` into a run that held one
//!   before, recording the final state only (`Record::Last`);
//! - `reference-track`, `reference-newton`, `reference-rk4`: the hand-written reference
//!   (`benches/references/paper_workload.rs`) on the same three kernels.

#[allow(dead_code)] // only the generated models and the starts are used here
mod references;

use dragline::baumgarte::{self, Record, Start};
use dragline::{
    BaumgarteOptions, Kinematics, Mechanism, Newton, NewtonOptions, NoInputs, TimeGrid, TrackOptions,
    Tracker, Trajectory,
};
use references::gen;
use references::paper_workload as workload;
use std::hint::black_box;
use std::process::ExitCode;

dragline::mechanism!("models/dragline.loop");

/// The workloads, by name.
const WORKLOADS: [(&str, fn()); 11] = [
    ("dragline-track", dragline_track),
    ("fourbar-newton", fourbar_newton),
    ("paper-baumgarte", paper_baumgarte),
    ("paper-track", paper_track),
    ("paper-newton", paper_newton),
    ("paper-newton-lazy", paper_newton_lazy),
    ("paper-rk4", paper_rk4),
    ("paper-rk4-last", paper_rk4_last),
    ("reference-track", reference_track),
    ("reference-newton", reference_newton),
    ("reference-rk4", reference_rk4),
];

/// Runs `work`: the only code callgrind counts (`--toggle-collect='profile::measured*'`).
#[inline(never)]
fn measured<R>(work: impl FnOnce() -> R) -> R {
    work()
}

fn dragline_track() {
    let m = Dragline::default();
    let mut q = [-0.0437, 0.2831, -0.4692]; // the paper's Table 2 angles
    Newton::new(&m).unwrap().solve(&m, &mut q, 0.0, &[], &NewtonOptions::default()).unwrap();
    let grid = TimeGrid::new(0.0, 10.0, 1e-3);
    let mut tracker = Tracker::new(&m, &TrackOptions::default()).unwrap();
    let storage = Trajectory::with_capacity(m.dims(), grid.len());
    let out = measured(|| tracker.run(&m, black_box(&grid), &q, &mut NoInputs, storage));
    assert!(out.is_complete() && out.trajectory.len() == 10_001);
}

fn fourbar_newton() {
    let m = gen::Fourbar::default();
    let start = references::perturbed(references::fourbar_root(&m));
    let opts = references::newton_options();
    let mut newton = Newton::new(&m).unwrap();
    let converged = measured(|| {
        let mut converged = 0;
        for _ in 0..1000 {
            let mut q = start;
            converged += newton.solve(&m, black_box(&mut q), black_box(0.0), &[], &opts).is_ok() as usize;
        }
        converged
    });
    assert_eq!(converged, 1000);
}

fn paper_baumgarte() {
    let m = gen::DraglinePaper::default();
    let q0 = references::paper_root(&m);
    let mut qd0 = [0.0; 3];
    Kinematics::new(&m).unwrap().velocity(&m, &q0, 0.0, &[], &mut qd0).unwrap();
    let start = Start::AsGiven { q0: &q0, qd0: &qd0 };
    let (grid, opts) = (TimeGrid::new(0.0, 3.0, 1e-3), BaumgarteOptions::default().with_gains(10.0, 25.0));
    let run = measured(|| baumgarte::integrate(&m, &grid, black_box(start), &mut NoInputs, &opts));
    assert_eq!(run.unwrap().stats.steps, 3000);
}

fn paper_track() {
    let m = gen::DraglinePaper::default();
    let grid = TimeGrid::new(0.0, 10.0, 1e-3);
    let mut tracker = Tracker::new(&m, &workload::dragline_track()).unwrap();
    let storage = Trajectory::with_capacity(m.dims(), grid.len());
    let out = measured(|| tracker.run(&m, black_box(&grid), &workload::Q0, &mut NoInputs, storage));
    assert!(out.is_complete() && out.trajectory.len() == 10_001);
}

fn paper_newton() {
    paper_newtons(&workload::dragline_newton());
}

fn paper_newton_lazy() {
    paper_newtons(&workload::dragline_newton().with_condition(false));
}

fn paper_newtons(opts: &NewtonOptions) {
    let m = gen::DraglinePaper::default();
    let start: [f64; 3] = std::array::from_fn(|i| workload::Q0[i] + workload::NEWTON_OFFSET[i]);
    let mut newton = Newton::new(&m).unwrap();
    let converged = measured(|| {
        let mut converged = 0;
        for _ in 0..1000 {
            let mut q = start;
            converged += newton.solve(&m, black_box(&mut q), black_box(0.0), &[], opts).is_ok() as usize;
        }
        converged
    });
    assert_eq!(converged, 1000);
}

fn paper_rk4() {
    let m = gen::DraglinePaper::default();
    let mut q0 = workload::Q0;
    Newton::new(&m).unwrap().solve(&m, &mut q0, 0.0, &[], &workload::dragline_newton()).unwrap();
    let mut qd0 = [0.0; 3];
    Kinematics::new(&m).unwrap().velocity(&m, &q0, 0.0, &[], &mut qd0).unwrap();
    let start = Start::AsGiven { q0: &q0, qd0: &qd0 };
    let (grid, opts) = (TimeGrid::new(0.0, 10.0, 1e-3), workload::dragline_baumgarte());
    let run = measured(|| baumgarte::integrate(&m, &grid, black_box(start), &mut NoInputs, &opts));
    assert_eq!(run.unwrap().stats.steps, 10_000);
}

fn paper_rk4_last() {
    let m = gen::DraglinePaper::default();
    let (q0, qd0) = workload::consistent_start(workload::Q0, 0.0).unwrap();
    let start = Start::AsGiven { q0: &q0, qd0: &qd0 };
    let grid = TimeGrid::new(0.0, 10.0, 1e-3);
    let opts = workload::dragline_baumgarte().with_record(Record::Last);
    let mut run = baumgarte::BaumgarteRun::default();
    baumgarte::integrate_into(&m, &grid, start, &mut NoInputs, &opts, &mut run).unwrap();
    measured(|| baumgarte::integrate_into(&m, &grid, black_box(start), &mut NoInputs, &opts, &mut run))
        .unwrap();
    assert_eq!((run.stats.steps, run.len()), (10_000, 1));
}

fn reference_track() {
    let mut motion = workload::Motion::with_capacity(10_001);
    let steps = measured(|| workload::track(black_box(workload::Q0), 0.0, 1e-3, 10_000, &mut motion));
    assert!(steps.is_some() && motion.q.len() == 10_001);
}

fn reference_newton() {
    let start: [f64; 3] = std::array::from_fn(|i| workload::Q0[i] + workload::NEWTON_OFFSET[i]);
    let converged = measured(|| {
        let mut converged = 0;
        for _ in 0..1000 {
            let mut q = start;
            converged += workload::newton(black_box(&mut q), black_box(0.0)).is_some() as usize;
        }
        converged
    });
    assert_eq!(converged, 1000);
}

fn reference_rk4() {
    let (q0, qd0) = workload::consistent_start(workload::Q0, 0.0).unwrap();
    let mut motion = workload::Motion::with_capacity(10_001);
    let done = measured(|| workload::baumgarte_rk4(black_box(q0), qd0, 0.0, 1e-3, 10_000, &mut motion));
    assert!(done.is_some() && motion.q.len() == 10_001);
}

fn main() -> ExitCode {
    // `cargo bench` passes `--bench`
    let names: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    match WORKLOADS.iter().find(|(name, _)| names.len() == 1 && names[0] == *name) {
        Some((_, workload)) => {
            workload();
            ExitCode::SUCCESS
        }
        None => {
            let known: Vec<&str> = WORKLOADS.iter().map(|(name, _)| *name).collect();
            eprintln!("usage: profile WORKLOAD (one of: {})", known.join(", "));
            ExitCode::from(2)
        }
    }
}
