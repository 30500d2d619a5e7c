//! The runtime benchmarks: generated kinematics against four other ways of getting G and J, on
//! the paper model (`models/dragline_paper.loop`, Eqs. (1)-(3)) and the four-bar
//! (`models/fourbar.loop`), all in one run, side by side in each group:
//!
//! | implementation | G | J |
//! |---|---|---|
//! | `generated` | `dragline::mechanism!` | generated |
//! | `hand` | closed form, by hand, constants folded | closed form, by hand |
//! | `hand, checks after` | the same, output length checks placed as generated code has them (paper model, G+J group only) | |
//! | `fd` | generated | central finite differences of the generated G |
//! | `num-dual` | written generically over `DualNum` | forward-mode `DualSVec64` |
//! | `runtime` | `dragline::Model::load` (tape interpreter) | tape interpreter |
//!
//! Every alternative is a full `Mechanism` (G_t, gamma and the rest from the generated model,
//! see `references::Swapped`), so the same solvers run on each, statically dispatched.
//!
//! Groups, per model: `G+J` (one `residual_jacobian`), `newton` (one solve from the root moved
//! by 0.05 rad per coordinate, max|G| <= 1e-10), `track` (feedforward tracking at dt = 1 ms with
//! velocities and accelerations: the paper model over [0, 3] s, since its branch folds at
//! t = 3.79 s, the four-bar over [0, 10] s), `baumgarte` (RK4 at dt = 1 ms over the same spans),
//! and `parts` (the generated model's other per-step costs, to see where time goes).
//!
//! Before anything is timed, every alternative's results are checked against the generated
//! code's (G and J, Newton's root, the whole tracked and integrated trajectories); a mismatch
//! aborts the run. The checks and the solver statistics (iterations and G+J evaluations per
//! step) are printed first.
//!
//! Run: `cargo bench --bench kinematics` (about 4 minutes on 2 cores); criterion's options
//! follow `--`, e.g. `-- --measurement-time 1 track` for a quicker run of one group. Results
//! and what they suggest: `docs/benchmarks.md`.

mod references;

use criterion::measurement::WallTime;
use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion, SamplingMode};
use dragline::baumgarte::{self, BaumgarteError, BaumgarteRun, Start};
use dragline::{
    Backend, BackendChoice, BaumgarteOptions, Kinematics, LinearSolver, Mechanism, Model, Newton, NoInputs,
    TimeGrid, TrackOptions, Tracker, Trajectory,
};
use references::solvers::{self as hand, FourbarByHand, HandModel, PaperByHand};
use references::{
    gen, CentralFd, FourbarDual, FourbarHand, PaperDual, PaperHand, PaperHandChecksAfter, ResidualJacobian,
    Swapped,
};
use std::cell::Cell;
use std::hint::black_box;
use std::time::Duration;

/// Something done once per implementation of a model, statically dispatched (so the solvers
/// are monomorphized for each, as in an application).
trait PerImpl {
    fn run<M: Mechanism>(&mut self, name: &str, mech: &M);

    /// Also run the variants that only matter for G+J timing (`hand, checks after`).
    fn wants_variants(&self) -> bool {
        false
    }
}

/// The two benchmarked models and their workloads.
#[derive(Clone, Copy, Debug)]
enum Case {
    Paper,
    Fourbar,
}

impl Case {
    fn label(self) -> &'static str {
        match self {
            Case::Paper => "paper",
            Case::Fourbar => "fourbar",
        }
    }

    /// Runs `v` on every implementation, the generated code first.
    fn for_each<V: PerImpl>(self, v: &mut V) {
        match self {
            Case::Paper => {
                let generated = gen::DraglinePaper::default();
                v.run("generated", &generated);
                v.run("hand", &Swapped { base: generated.clone(), alt: PaperHand });
                if v.wants_variants() {
                    let alt = PaperHandChecksAfter;
                    v.run("hand, checks after", &Swapped { base: generated.clone(), alt });
                }
                v.run(
                    "fd",
                    &Swapped { base: generated.clone(), alt: CentralFd { model: generated.clone() } },
                );
                v.run("num-dual", &Swapped { base: generated.clone(), alt: PaperDual });
                v.run("runtime", &load("models/dragline_paper.loop"));
            }
            Case::Fourbar => {
                let generated = gen::Fourbar::default();
                v.run("generated", &generated);
                v.run("hand", &Swapped { base: generated.clone(), alt: FourbarHand });
                v.run(
                    "fd",
                    &Swapped { base: generated.clone(), alt: CentralFd { model: generated.clone() } },
                );
                v.run("num-dual", &Swapped { base: generated.clone(), alt: FourbarDual });
                v.run("runtime", &load("models/fourbar.loop"));
            }
        }
    }

    /// The solved configuration at t = 0 (by the generated model).
    fn root(self) -> Vec<f64> {
        match self {
            Case::Paper => references::paper_root(&gen::DraglinePaper::default()).to_vec(),
            Case::Fourbar => references::fourbar_root(&gen::Fourbar::default()).to_vec(),
        }
    }

    /// Newton's starting point: the root moved by 0.05 rad per coordinate.
    fn newton_start(self) -> Vec<f64> {
        let root = self.root();
        match self {
            Case::Paper => references::perturbed::<3>(root.try_into().unwrap()).to_vec(),
            Case::Fourbar => references::perturbed::<2>(root.try_into().unwrap()).to_vec(),
        }
    }

    /// The tracking and integration span: the paper model's branch folds at t = 3.79 s.
    fn t_end(self) -> f64 {
        match self {
            Case::Paper => 3.0,
            Case::Fourbar => 10.0,
        }
    }

    fn grid(self) -> TimeGrid {
        TimeGrid::new(0.0, self.t_end(), DT)
    }

    /// The tolerance of the G and J check for an implementation.
    fn tolerance(name: &str) -> f64 {
        if name == "fd" {
            1e-6
        } else {
            1e-12
        }
    }
}

/// The time step of tracking and integration.
const DT: f64 = 1e-3;

fn load(path: &str) -> Model {
    Model::load(path).unwrap_or_else(|e| panic!("{e}"))
}

fn baumgarte_options() -> BaumgarteOptions {
    // alpha^2 = 4 beta (critical damping, the paper's Eq. (13)); alpha dt = 0.01
    BaumgarteOptions::default().with_gains(10.0, 25.0)
}

/// The consistent start of the Baumgarte runs (as given to [`Start::AsGiven`]): the root and
/// its velocity.
fn baumgarte_start(case: Case) -> (Vec<f64>, Vec<f64>) {
    let q0 = case.root();
    let mut qd0 = vec![0.0; q0.len()];
    let mut run =
        |m: &dyn Mechanism| Kinematics::new(m).unwrap().velocity(m, &q0, 0.0, &[], &mut qd0).unwrap();
    match case {
        Case::Paper => run(&gen::DraglinePaper::default()),
        Case::Fourbar => run(&gen::Fourbar::default()),
    };
    (q0, qd0)
}

/// The Baumgarte run of `case` for `mech`: RK4 over the case's grid from [`baumgarte_start`].
fn baumgarte_run<M: Mechanism + ?Sized>(mech: &M, case: Case) -> Result<BaumgarteRun, BaumgarteError> {
    let (q0, qd0) = baumgarte_start(case);
    let start = Start::AsGiven { q0: &q0, qd0: &qd0 };
    baumgarte::integrate(mech, &case.grid(), start, &mut NoInputs, &baumgarte_options())
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

// ---------------------------------------------------------------------------------------------
// Checks before timing
// ---------------------------------------------------------------------------------------------

/// Counts G and G+J evaluations of the generated model.
struct Counting<M> {
    model: M,
    residual: Cell<usize>,
    residual_jacobian: Cell<usize>,
}

impl<M: Mechanism> ResidualJacobian for Counting<M> {
    fn residual(&self, q: &[f64], t: f64, g: &mut [f64]) {
        self.residual.set(self.residual.get() + 1);
        self.model.residual(q, t, &[], g)
    }
    fn residual_jacobian(&self, q: &[f64], t: f64, g: &mut [f64], j: &mut [f64]) {
        self.residual_jacobian.set(self.residual_jacobian.get() + 1);
        self.model.residual_jacobian(q, t, &[], g, j)
    }
}

/// What the generated model produced, to compare every alternative with.
struct Reference {
    newton_q: Vec<f64>,
    track: Trajectory,
    baumgarte: BaumgarteRun,
}

/// Runs every workload once on an implementation and checks it against the generated code's
/// results (the first implementation run).
struct Verify {
    case: Case,
    center: Vec<f64>,
    reference: Option<Reference>,
}

impl PerImpl for Verify {
    fn wants_variants(&self) -> bool {
        true
    }
    fn run<M: Mechanism>(&mut self, name: &str, mech: &M) {
        let case = self.case;
        let label = format!("{}/{name}", case.label());
        // G and J
        let (g_err, j_err) = match case {
            Case::Paper => references::check_gj(
                &gen::DraglinePaper::default(),
                mech,
                &self.center,
                0.5,
                (0.0, 10.0),
                200,
                Case::tolerance(name),
            ),
            Case::Fourbar => references::check_gj(
                &gen::Fourbar::default(),
                mech,
                &self.center,
                1.0,
                (0.0, 10.0),
                200,
                Case::tolerance(name),
            ),
        }
        .unwrap_or_else(|e| panic!("{label}: {e}"));

        // Newton from the perturbed root
        let mut q = case.newton_start();
        let newton = Newton::new(mech).unwrap().solve(mech, &mut q, 0.0, &[], &references::newton_options());
        let newton = newton.unwrap_or_else(|e| panic!("{label}: Newton: {e}"));

        // tracking
        let outcome =
            dragline::track(mech, &case.grid(), &case.root(), &mut NoInputs, &TrackOptions::default());
        if let Some(e) = &outcome.error {
            panic!("{label}: tracking stopped: {e}");
        }
        let tr = outcome.trajectory;
        assert_eq!(tr.len(), case.grid().len());
        let iterations: usize = (0..tr.len()).map(|i| tr.iterations(i)).sum();

        // Baumgarte
        let bg = baumgarte_run(mech, case).unwrap_or_else(|e| panic!("{label}: Baumgarte: {e}"));
        assert!(bg.warnings.is_empty(), "{label}: {:?}", bg.warnings);

        let reference = self.reference.get_or_insert_with(|| Reference {
            newton_q: q.clone(),
            track: tr.clone(),
            baumgarte: bg.clone(),
        });
        let dq_newton = max_diff(&q, &reference.newton_q);
        let (mut dq_track, mut dqd_track) = (0.0f64, 0.0f64);
        for i in 0..tr.len() {
            dq_track = dq_track.max(max_diff(tr.q(i), reference.track.q(i)));
            dqd_track = dqd_track.max(max_diff(tr.qd(i), reference.track.qd(i)));
        }
        let dq_bg = max_diff(&bg.q_flat, &reference.baumgarte.q_flat);
        // FD's J is good to ~1e-9 relative here; Newton's root is then the same to the
        // tolerance, velocities and the Baumgarte motion (through qdd) a little less
        let (tol_q, tol_qd) = if name == "fd" { (1e-9, 1e-6) } else { (1e-10, 1e-9) };
        assert!(dq_newton <= tol_q, "{label}: Newton root differs by {dq_newton:e}");
        assert!(
            dq_track <= tol_q && dqd_track <= tol_qd,
            "{label}: tracking differs: q {dq_track:e}, qd {dqd_track:e}"
        );
        assert!(dq_bg <= tol_qd, "{label}: Baumgarte motion differs by {dq_bg:e}");
        eprintln!(
            "{label:<26} G {g_err:8.1e}  J {j_err:8.1e}  | newton {} it, dq {dq_newton:7.1e} | track {:.4} it/step, \
             max|G| {:7.1e}, dq {dq_track:7.1e}, dqd {dqd_track:7.1e} | baumgarte drift {:7.1e}, dq {dq_bg:7.1e}",
            newton.iterations,
            iterations as f64 / (tr.len() - 1) as f64,
            tr.max_residual(),
            bg.max_drift(),
        );
    }
}

/// Checks every implementation, and prints how many G and G+J evaluations the solvers make.
fn verify(case: Case) {
    eprintln!("-- {}: every implementation against the generated code", case.label());
    if let Case::Paper = case {
        let (k1, k2) = references::paper::k1_k2();
        let folded = (references::paper::K1, references::paper::K2);
        assert!((k1 - folded.0).abs() < 1e-13 && (k2 - folded.1).abs() < 1e-13, "folded constants");
    }
    case.for_each(&mut Verify { case, center: case.root(), reference: None });
    match case {
        Case::Paper => count_evaluations(case, gen::DraglinePaper::default()),
        Case::Fourbar => count_evaluations(case, gen::Fourbar::default()),
    }
}

/// Prints the G+J and G evaluations per Newton solve, per tracking step and per RK4 step.
fn count_evaluations<M: Mechanism + Clone>(case: Case, model: M) {
    let mech = Swapped {
        base: model.clone(),
        alt: Counting { model, residual: Cell::new(0), residual_jacobian: Cell::new(0) },
    };
    let counters = &mech.alt;
    let report = |what: &str, per: usize| {
        let (g, gj) = (counters.residual.replace(0), counters.residual_jacobian.replace(0));
        eprintln!(
            "   generated, {what}: {:.3} G+J and {:.3} G evaluations each",
            gj as f64 / per as f64,
            g as f64 / per as f64
        );
    };
    let mut q = case.newton_start();
    Newton::new(&mech).unwrap().solve(&mech, &mut q, 0.0, &[], &references::newton_options()).unwrap();
    report("per Newton solve", 1);
    let grid = case.grid();
    let outcome = dragline::track(&mech, &grid, &case.root(), &mut NoInputs, &TrackOptions::default());
    assert!(outcome.is_complete());
    report("per tracking step (start included)", grid.len());
    let run = baumgarte_run(&mech, case).unwrap();
    report("per RK4 step (4 stages + the record)", run.stats.steps);
}

// ---------------------------------------------------------------------------------------------
// The timed workloads
// ---------------------------------------------------------------------------------------------

/// One `residual_jacobian` at the root, t = 0.
struct GjBench<'g, 'c> {
    group: &'g mut BenchmarkGroup<'c, WallTime>,
    q: Vec<f64>,
}

impl PerImpl for GjBench<'_, '_> {
    fn wants_variants(&self) -> bool {
        true
    }
    fn run<M: Mechanism>(&mut self, name: &str, mech: &M) {
        let d = mech.dims();
        let (mut g, mut j) = (vec![0.0; d.m], vec![0.0; d.m * d.n]);
        let q = &self.q;
        self.group.bench_function(name, |b| {
            b.iter(|| {
                mech.residual_jacobian(black_box(q), black_box(0.0), &[], &mut g, &mut j);
                black_box((&g, &j));
            })
        });
    }
}

/// One Newton solve from the perturbed root.
struct NewtonBench<'g, 'c> {
    group: &'g mut BenchmarkGroup<'c, WallTime>,
    start: Vec<f64>,
}

impl PerImpl for NewtonBench<'_, '_> {
    fn run<M: Mechanism>(&mut self, name: &str, mech: &M) {
        let mut newton = Newton::new(mech).unwrap();
        let opts = references::newton_options();
        let mut q = self.start.clone();
        self.group.bench_function(name, |b| {
            b.iter(|| {
                q.copy_from_slice(&self.start);
                let report = newton.solve(mech, black_box(&mut q), black_box(0.0), &[], &opts);
                black_box(report.is_ok());
            })
        });
    }
}

/// Tracking over the case's grid, reusing the tracker and the trajectory's storage.
struct TrackBench<'g, 'c> {
    group: &'g mut BenchmarkGroup<'c, WallTime>,
    case: Case,
    opts: TrackOptions,
    suffix: &'static str,
}

impl PerImpl for TrackBench<'_, '_> {
    fn run<M: Mechanism>(&mut self, name: &str, mech: &M) {
        let grid = self.case.grid();
        let q0 = self.case.root();
        let mut tracker = Tracker::new(mech, &self.opts).unwrap();
        let mut trajectory = Some(Trajectory::with_capacity(mech.dims(), grid.len()));
        self.group.bench_function(format!("{name}{}", self.suffix), |b| {
            b.iter(|| {
                let storage = trajectory.take().unwrap();
                let outcome = tracker.run(mech, black_box(&grid), &q0, &mut NoInputs, storage);
                assert!(outcome.is_complete());
                trajectory = Some(outcome.trajectory);
            })
        });
    }
}

/// RK4 Baumgarte integration over the case's span.
struct BaumgarteBench<'g, 'c> {
    group: &'g mut BenchmarkGroup<'c, WallTime>,
    case: Case,
}

impl PerImpl for BaumgarteBench<'_, '_> {
    fn run<M: Mechanism>(&mut self, name: &str, mech: &M) {
        let (q0, qd0) = baumgarte_start(self.case);
        let start = Start::AsGiven { q0: &q0, qd0: &qd0 };
        let (grid, opts) = (self.case.grid(), baumgarte_options());
        self.group.bench_function(name, |b| {
            b.iter(|| {
                let run = baumgarte::integrate(mech, &grid, black_box(start), &mut NoInputs, &opts).unwrap();
                black_box(run.max_drift());
            })
        });
    }
}

/// The name of the hand-written solver baselines in the `newton` and `baumgarte` groups.
const HAND_SOLVER: &str = "hand solver (nalgebra LU)";

/// The hand-written Newton ([`hand::newton`]) from the same start, after checking its root.
fn bench_hand_newton<H: HandModel<N>, const N: usize>(group: &mut BenchmarkGroup<'_, WallTime>, case: Case)
where
    nalgebra::Const<N>: nalgebra::DimMin<nalgebra::Const<N>, Output = nalgebra::Const<N>>,
{
    let start: [f64; N] = case.newton_start().try_into().unwrap();
    let mut q = start;
    hand::newton::<H, N>(&mut q, 0.0, 1e-10).expect("the hand-written Newton converges");
    let dq = max_diff(&q, &case.root());
    assert!(dq < 1e-10, "{}: the hand-written Newton's root differs by {dq:e}", case.label());
    group.bench_function(HAND_SOLVER, |b| {
        b.iter(|| {
            let mut q = start;
            black_box(hand::newton::<H, N>(black_box(&mut q), black_box(0.0), 1e-10));
            q
        })
    });
}

/// The hand-written Baumgarte RK4 ([`hand::baumgarte_rk4`]), after checking its motion.
fn bench_hand_baumgarte<H: HandModel<N>, const N: usize>(group: &mut BenchmarkGroup<'_, WallTime>, case: Case)
where
    nalgebra::Const<N>: nalgebra::DimMin<nalgebra::Const<N>, Output = nalgebra::Const<N>>,
{
    let (q0, qd0) = baumgarte_start(case);
    let (q0, qd0): ([f64; N], [f64; N]) = (q0.try_into().unwrap(), qd0.try_into().unwrap());
    let opts = baumgarte_options();
    let steps = case.grid().len() - 1;
    let mut out = Vec::with_capacity(steps + 1);
    hand::baumgarte_rk4::<H, N>(q0, qd0, 0.0, DT, steps, opts.alpha, opts.beta, &mut out).unwrap();
    let ours = baumgarte_run(&*gen_model(case), case).unwrap();
    let dq = out.iter().enumerate().fold(0.0f64, |m, (k, q)| m.max(max_diff(q, ours.q(k))));
    assert!(dq < 1e-9, "{}: the hand-written Baumgarte motion differs by {dq:e}", case.label());
    eprintln!("{:<26} Baumgarte RK4 motion: dq {dq:7.1e}", format!("{}/{HAND_SOLVER}", case.label()));
    group.bench_function(HAND_SOLVER, |b| {
        b.iter(|| {
            let run = hand::baumgarte_rk4::<H, N>(q0, qd0, 0.0, DT, steps, opts.alpha, opts.beta, &mut out);
            black_box((run, out.last().copied()));
        })
    });
}

/// The generated model of a case, behind the trait.
fn gen_model(case: Case) -> Box<dyn Mechanism> {
    match case {
        Case::Paper => Box::new(gen::DraglinePaper::default()),
        Case::Fourbar => Box::new(gen::Fourbar::default()),
    }
}

/// The generated model's other per-step costs: G_t, gamma, the LU of J with one solve, and
/// the condition estimate tracking takes at each point.
fn bench_parts<M: Mechanism>(group: &mut BenchmarkGroup<'_, WallTime>, mech: &M, q: &[f64]) {
    let n = mech.dims().n;
    let qd = vec![0.1; n];
    let mut out = vec![0.0; n];
    group.bench_function("generated G_t", |b| {
        b.iter(|| {
            mech.g_t(black_box(q), black_box(0.0), &[], &mut out);
            black_box(&out);
        })
    });
    group.bench_function("generated gamma", |b| {
        b.iter(|| {
            mech.gamma(black_box(q), black_box(&qd), black_box(0.0), &[], &mut out);
            black_box(&out);
        })
    });
    let mut j = vec![0.0; n * n];
    mech.jacobian(q, 0.0, &[], &mut j);
    let mut lu = LinearSolver::new(n, None, BackendChoice::Force(Backend::SmallDense)).unwrap();
    let mut scratch = vec![0.0; n];
    group.bench_function("LU factor + solve", |b| {
        b.iter(|| {
            lu.factor(black_box(&j), 1e-13).unwrap();
            out.fill(1.0);
            lu.solve_in_place(&mut out, &mut scratch);
            black_box(&out);
        })
    });
    group.bench_function("LU condition estimate", |b| {
        b.iter(|| black_box(lu.condition_estimate_1norm()));
    });
    let mut bounds = vec![0.0; mech.dims().bounds];
    group.bench_function("generated bound values", |b| {
        b.iter(|| {
            mech.bound_values(black_box(q), black_box(0.0), &[], &mut bounds);
            black_box(&bounds);
        })
    });
}

fn benches(c: &mut Criterion) {
    for case in [Case::Paper, Case::Fourbar] {
        verify(case);
    }
    for case in [Case::Paper, Case::Fourbar] {
        let label = case.label();
        let mut group = c.benchmark_group(format!("{label}/G+J"));
        case.for_each(&mut GjBench { group: &mut group, q: case.root() });
        group.finish();

        let mut group = c.benchmark_group(format!("{label}/newton"));
        case.for_each(&mut NewtonBench { group: &mut group, start: case.newton_start() });
        match case {
            Case::Paper => bench_hand_newton::<PaperByHand, 3>(&mut group, case),
            Case::Fourbar => bench_hand_newton::<FourbarByHand, 2>(&mut group, case),
        }
        group.finish();

        let mut group = c.benchmark_group(format!("{label}/parts"));
        match case {
            Case::Paper => bench_parts(&mut group, &gen::DraglinePaper::default(), &case.root()),
            Case::Fourbar => bench_parts(&mut group, &gen::Fourbar::default(), &case.root()),
        }
        group.finish();

        // whole runs take milliseconds: a fixed number of runs per sample
        let span = format!("{}s", case.t_end());
        let mut group = c.benchmark_group(format!("{label}/track {span}"));
        group.sampling_mode(SamplingMode::Flat).sample_size(10);
        let opts = TrackOptions::default();
        case.for_each(&mut TrackBench { group: &mut group, case, opts, suffix: "" });
        // the generated model once more, without the bound checks
        let opts = TrackOptions::default().with_check_bounds(false);
        let mut generated_only = TrackBench { group: &mut group, case, opts, suffix: " (no bounds)" };
        match case {
            Case::Paper => generated_only.run("generated", &gen::DraglinePaper::default()),
            Case::Fourbar => generated_only.run("generated", &gen::Fourbar::default()),
        }
        group.finish();

        let mut group = c.benchmark_group(format!("{label}/baumgarte rk4 {span}"));
        group.sampling_mode(SamplingMode::Flat).sample_size(10);
        case.for_each(&mut BaumgarteBench { group: &mut group, case });
        match case {
            Case::Paper => bench_hand_baumgarte::<PaperByHand, 3>(&mut group, case),
            Case::Fourbar => bench_hand_baumgarte::<FourbarByHand, 2>(&mut group, case),
        }
        group.finish();
    }
}

criterion_group! {
    name = kinematics;
    config = Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
        .sample_size(30);
    targets = benches
}
criterion_main!(kinematics);
