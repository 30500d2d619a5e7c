//! The benchmarks' comparison implementations (`benches/references/mod.rs`) are correct: their
//! G and J agree with the generated code (hand-written and dual numbers to 1e-12, central finite
//! differences to 1e-6, the run-time evaluator to 1e-12), and the solvers reach the same
//! solutions on each. The benchmarks repeat these checks before timing.

#[path = "../../benches/references/mod.rs"]
mod references;

use dragline::{Mechanism, Model, Newton};
use references::{
    gen, paper, CentralFd, FourbarDual, FourbarHand, PaperDual, PaperHand, PaperHandChecksAfter, Swapped,
};

const EXACT: f64 = 1e-12;
const FD: f64 = 1e-6;

fn paper_models() -> Vec<(&'static str, Box<dyn Mechanism>, f64)> {
    let base = gen::DraglinePaper::default;
    vec![
        ("hand", Box::new(Swapped { base: base(), alt: PaperHand }), EXACT),
        ("hand, checks after", Box::new(Swapped { base: base(), alt: PaperHandChecksAfter }), EXACT),
        ("fd", Box::new(Swapped { base: base(), alt: CentralFd { model: base() } }), FD),
        ("num-dual", Box::new(Swapped { base: base(), alt: PaperDual }), EXACT),
        ("runtime", Box::new(Model::load("models/dragline_paper.loop").unwrap()), EXACT),
    ]
}

fn fourbar_models() -> Vec<(&'static str, Box<dyn Mechanism>, f64)> {
    let base = gen::Fourbar::default;
    vec![
        ("hand", Box::new(Swapped { base: base(), alt: FourbarHand }), EXACT),
        ("fd", Box::new(Swapped { base: base(), alt: CentralFd { model: base() } }), FD),
        ("num-dual", Box::new(Swapped { base: base(), alt: FourbarDual }), EXACT),
        ("runtime", Box::new(Model::load("models/fourbar.loop").unwrap()), EXACT),
    ]
}

#[test]
fn folded_paper_constants_match_the_parameters() {
    let (k1, k2) = paper::k1_k2();
    assert!((k1 - paper::K1).abs() < 1e-13 && (k2 - paper::K2).abs() < 1e-13, "{k1} {k2}");
    let p = *gen::DraglinePaper::default().params();
    assert_eq!(p.q2, 32f64.to_radians());
    assert_eq!((p.L7, p.L8, p.L9 + p.L10), (paper::L8, paper::L8, paper::DUMP));
    assert_eq!((p.L5 + p.L6, p.L0), (91.4, 7.0));
}

#[test]
fn paper_references_agree_with_generated_code() {
    let reference = gen::DraglinePaper::default();
    let root = references::paper_root(&reference);
    let table2 = reference.initial_guess();
    for (name, alt, tol) in paper_models() {
        for center in [&root[..], &table2[..]] {
            references::check_gj(&reference, alt.as_ref(), center, 0.5, (0.0, 10.0), 200, tol)
                .unwrap_or_else(|e| panic!("{name}: {e}"));
        }
    }
}

#[test]
fn fourbar_references_agree_with_generated_code() {
    let reference = gen::Fourbar::default();
    let root = references::fourbar_root(&reference);
    for (name, alt, tol) in fourbar_models() {
        references::check_gj(&reference, alt.as_ref(), &root, 1.0, (0.0, 10.0), 200, tol)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

/// The finite-difference tolerance is not vacuous: the difference is well above rounding and
/// far below the tolerance.
#[test]
fn finite_differences_are_accurate_but_not_exact() {
    let reference = gen::DraglinePaper::default();
    let fd = Swapped { base: gen::DraglinePaper::default(), alt: CentralFd { model: reference.clone() } };
    let root = references::paper_root(&reference);
    let (_, worst_j) = references::check_gj(&reference, &fd, &root, 0.5, (0.0, 10.0), 200, FD).unwrap();
    assert!(worst_j > 1e-13 && worst_j < 1e-7, "{worst_j:e}");
}

#[test]
fn paper_root_is_the_documented_one() {
    let q = references::paper_root(&gen::DraglinePaper::default());
    let deg = q.map(f64::to_degrees);
    for (x, want) in deg.iter().zip([66.09, 48.80, -87.22]) {
        assert!((x - want).abs() < 0.01, "{deg:?}");
    }
}

/// Newton from the benchmark's perturbed guess converges on every implementation, to the same
/// root, in the same number of iterations give or take one.
#[test]
fn newton_reaches_the_same_root_on_every_implementation() {
    let reference = gen::DraglinePaper::default();
    let root = references::paper_root(&reference);
    let start = references::perturbed(root);
    let opts = references::newton_options();
    let solve = |m: &dyn Mechanism| {
        let mut q = start;
        let report = Newton::new(m).unwrap().solve(m, &mut q, 0.0, &[], &opts).unwrap();
        (q, report.iterations)
    };
    let (q_ref, it_ref) = solve(&reference);
    for (name, alt, _) in paper_models() {
        let (q, it) = solve(alt.as_ref());
        assert!(q.iter().zip(&q_ref).all(|(a, b)| (a - b).abs() < 1e-9), "{name}: {q:?} vs {q_ref:?}");
        assert!(it.abs_diff(it_ref) <= 1, "{name}: {it} iterations vs {it_ref}");
    }

    let reference = gen::Fourbar::default();
    let start = references::perturbed(references::fourbar_root(&reference));
    let solve = |m: &dyn Mechanism| {
        let mut q = start;
        Newton::new(m).unwrap().solve(m, &mut q, 0.0, &[], &opts).unwrap();
        q
    };
    let q_ref = solve(&reference);
    for (name, alt, _) in fourbar_models() {
        let q = solve(alt.as_ref());
        assert!(q.iter().zip(&q_ref).all(|(a, b)| (a - b).abs() < 1e-9), "{name}: {q:?} vs {q_ref:?}");
    }
}

/// Random states around a center: q within `spread` of it, qd in [-1, 1], t in [0, 3].
fn random_states<const N: usize>(
    center: [f64; N],
    spread: f64,
    count: usize,
) -> Vec<([f64; N], [f64; N], f64)> {
    let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
    let mut rand = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    (0..count)
        .map(|_| {
            let q = std::array::from_fn(|i| center[i] + spread * rand());
            let qd = std::array::from_fn(|_| rand());
            (q, qd, 1.5 + 1.5 * rand())
        })
        .collect()
}

fn assert_close(what: &str, hand: &[f64], generated: &[f64]) {
    for (h, g) in hand.iter().zip(generated) {
        assert!((h - g).abs() <= 1e-10 * (1.0 + g.abs()), "{what}: hand {hand:?}, generated {generated:?}");
    }
}

/// The hand-written G_t and gamma (the solver baselines) are the generated ones.
#[test]
fn hand_written_velocity_and_acceleration_terms_match_generated_code() {
    use references::solvers::{FourbarByHand, HandModel, PaperByHand};
    let paper = gen::DraglinePaper::default();
    let center = references::paper_root(&paper);
    for (q, qd, t) in random_states(center, 0.5, 200) {
        let (mut gt, mut gamma) = ([0.0; 3], [0.0; 3]);
        Mechanism::g_t(&paper, &q, t, &[], &mut gt);
        Mechanism::gamma(&paper, &q, &qd, t, &[], &mut gamma);
        assert_close("paper G_t", &PaperByHand::g_t(&q, t), &gt);
        assert_close("paper gamma", &PaperByHand::gamma(&q, &qd, t), &gamma);
    }
    let fourbar = gen::Fourbar::default();
    let center = references::fourbar_root(&fourbar);
    for (q, qd, t) in random_states(center, 1.0, 200) {
        let (mut gt, mut gamma) = ([0.0; 2], [0.0; 2]);
        Mechanism::g_t(&fourbar, &q, t, &[], &mut gt);
        Mechanism::gamma(&fourbar, &q, &qd, t, &[], &mut gamma);
        assert_close("four-bar G_t", &FourbarByHand::g_t(&q, t), &gt);
        assert_close("four-bar gamma", &FourbarByHand::gamma(&q, &qd, t), &gamma);
    }
}

/// The hand-written Newton (nalgebra's LU) reaches dragline's root from the benchmark's start,
/// in as many iterations.
#[test]
fn hand_written_newton_reaches_the_same_root() {
    use references::solvers::{newton, FourbarByHand, PaperByHand};
    let paper = gen::DraglinePaper::default();
    let root = references::paper_root(&paper);
    let mut q = references::perturbed(root);
    let iterations = newton::<PaperByHand, 3>(&mut q, 0.0, 1e-10).expect("hand Newton converges");
    let mut ours = references::perturbed(root);
    let report =
        Newton::new(&paper).unwrap().solve(&paper, &mut ours, 0.0, &[], &references::newton_options());
    assert_eq!(iterations, report.unwrap().iterations);
    assert_close("paper root", &q, &root);
    let fourbar = gen::Fourbar::default();
    let root = references::fourbar_root(&fourbar);
    let mut q = references::perturbed(root);
    newton::<FourbarByHand, 2>(&mut q, 0.0, 1e-10).expect("hand Newton converges");
    assert_close("four-bar root", &q, &root);
}

/// The hand-written Baumgarte RK4 integrates the same motion as `dragline::baumgarte`.
#[test]
fn hand_written_baumgarte_integrates_the_same_motion() {
    use dragline::baumgarte::{integrate, Start};
    use dragline::{BaumgarteOptions, Kinematics, NoInputs, TimeGrid};
    use references::solvers::{baumgarte_rk4, PaperByHand};
    let paper = gen::DraglinePaper::default();
    let q0 = references::paper_root(&paper);
    let mut qd0 = [0.0; 3];
    Kinematics::new(&paper).unwrap().velocity(&paper, &q0, 0.0, &[], &mut qd0).unwrap();
    let opts = BaumgarteOptions::default().with_gains(10.0, 25.0);
    let start = Start::AsGiven { q0: &q0, qd0: &qd0 };
    let run = integrate(&paper, &TimeGrid::new(0.0, 1.0, 1e-3), start, &mut NoInputs, &opts).unwrap();
    let mut hand = Vec::new();
    baumgarte_rk4::<PaperByHand, 3>(q0, qd0, 0.0, 1e-3, 1000, 10.0, 25.0, &mut hand).expect("regular J");
    assert_eq!(hand.len(), run.len());
    for (k, q) in hand.iter().enumerate() {
        assert_close("Baumgarte q", q, run.q(k));
    }
}

/// The paper workload's hand-written reference (`references::paper_workload`) reaches dragline's
/// states on every kernel: the Newton root from the perturbed start, q and qd at every point of
/// the tracked motion over [0, 10] s (at 1 ms and 10 ms) and of the Baumgarte RK4 run. q0 is a
/// root of the printed equations to its 8 digits, on a branch that does not fold in 10 s.
#[test]
fn paper_workload_reference_reaches_dragline_states() {
    use dragline::baumgarte::{integrate, Start};
    use dragline::{Kinematics, NoInputs, TimeGrid, Tracker, Trajectory};
    use references::paper_workload::{self as reference, Motion, NEWTON_OFFSET, Q0};
    const AGREE: f64 = 1e-10;
    let paper = gen::DraglinePaper::default();
    let opts = reference::dragline_newton();

    let mut root = Q0;
    Newton::new(&paper).unwrap().solve(&paper, &mut root, 0.0, &[], &opts).unwrap();
    assert!(reference::max_difference(&root, &Q0) < 1e-7, "{root:?}");
    let (q_ref, qd_ref) = reference::consistent_start(Q0, 0.0).expect("the reference's start");
    let mut qd0 = [0.0; 3];
    Kinematics::new(&paper).unwrap().velocity(&paper, &root, 0.0, &[], &mut qd0).unwrap();
    assert!(
        reference::max_difference(&root, &q_ref) <= AGREE
            && reference::max_difference(&qd0, &qd_ref) <= AGREE
    );

    let start: [f64; 3] = std::array::from_fn(|i| Q0[i] + NEWTON_OFFSET[i]);
    let (mut q, mut q_hand) = (start, start);
    Newton::new(&paper).unwrap().solve(&paper, &mut q, 0.0, &[], &opts).unwrap();
    reference::newton(&mut q_hand, 0.0).expect("the reference's Newton converges");
    assert!(reference::max_difference(&q, &q_hand) <= AGREE, "{q:?} vs {q_hand:?}");
    assert!(reference::max_difference(&q, &root) <= AGREE, "the perturbed start leads back to q0's root");

    for dt in [1e-3, 1e-2] {
        let grid = TimeGrid::new(0.0, 10.0, dt);
        let mut tracker = Tracker::new(&paper, &reference::dragline_track()).unwrap();
        let out = tracker.run(
            &paper,
            &grid,
            &Q0,
            &mut NoInputs,
            Trajectory::with_capacity(paper.dims(), grid.len()),
        );
        assert!(out.is_complete(), "dt {dt}: {:?}", out.error);
        let mut motion = Motion::default();
        reference::track(Q0, 0.0, dt, grid.len() - 1, &mut motion).expect("the reference tracks 10 s");
        let (dq, dqd) = reference::track_difference(&out.trajectory, &motion);
        assert!(dq <= AGREE && dqd <= AGREE, "dt {dt}: q differs by {dq:e}, qd by {dqd:e}");
        // the motion is not trivial: q moves by more than 0.1 rad over the run
        assert!(reference::max_difference(&motion.q[0], motion.q.last().unwrap()) > 0.1);
    }

    let grid = TimeGrid::new(0.0, 10.0, 1e-3);
    let start = Start::AsGiven { q0: &root, qd0: &qd0 };
    let run = integrate(&paper, &grid, start, &mut NoInputs, &reference::dragline_baumgarte()).unwrap();
    let mut motion = Motion::default();
    reference::baumgarte_rk4(root, qd0, 0.0, 1e-3, grid.len() - 1, &mut motion).expect("regular J");
    let (dq, dqd) = reference::baumgarte_difference(&run, &motion);
    assert!(dq <= AGREE && dqd <= AGREE, "Baumgarte: q differs by {dq:e}, qd by {dqd:e}");
}

/// At a tolerance below what the paper model's third row can reach (1e-12 on terms of 1.6e4),
/// tracking's fast path converges on the step test at the rounding floor, as `Newton::solve`
/// does, instead of stepping on and handing the point to the full solve: under one Newton
/// iteration per point at 1 ms, every point within its tolerance or at the floor.
#[test]
fn tracking_below_the_rounding_floor_stays_on_the_fast_path() {
    use dragline::{NoInputs, TimeGrid, Tracker, Trajectory};
    use references::paper_workload::{self as reference, Q0};
    let paper = gen::DraglinePaper::default();
    let grid = TimeGrid::new(0.0, 10.0, 1e-3);
    let opts = reference::dragline_track();
    let mut tracker = Tracker::new(&paper, &opts).unwrap();
    let out =
        tracker.run(&paper, &grid, &Q0, &mut NoInputs, Trajectory::with_capacity(paper.dims(), grid.len()));
    assert!(out.is_complete(), "{:?}", out.error);
    let traj = &out.trajectory;
    let iterations: usize = (0..traj.len()).map(|k| traj.iterations(k)).sum();
    let per_point = iterations as f64 / traj.len() as f64;
    assert!(per_point < 1.0, "{per_point:.3} Newton iterations per point");
    for k in 0..traj.len() {
        // the floor, 16 eps ||J||_inf (1 + max |q_i|)
        let (q, mut j) = (traj.q(k), [0.0; 9]);
        Mechanism::jacobian(&paper, q, traj.time(k), &[], &mut j);
        let j_inf = j.chunks(3).map(|r| r.iter().map(|x| x.abs()).sum::<f64>()).fold(0.0, f64::max);
        let floor = 16.0 * f64::EPSILON * j_inf * (1.0 + q.iter().fold(0.0f64, |m, x| m.max(x.abs())));
        assert!(traj.residual(k) <= opts.newton.tol_residual.max(floor), "point {k}: {}", traj.residual(k));
    }
}

/// `Newton::floor_warning` fires for the paper workload's tolerance, 1e-12, below the rounding
/// level of its third row at q0 (eps ||J||_inf (1 + max |q_i|), computed here by hand), and not
/// for the default 1e-10.
#[test]
fn tolerance_below_the_rounding_level_is_warned_about() {
    use dragline::NewtonOptions;
    use references::paper_workload::{self as reference, Q0};
    let paper = gen::DraglinePaper::default();
    let mut j = [0.0; 9];
    Mechanism::jacobian(&paper, &Q0, 0.0, &[], &mut j);
    let j_inf = j.chunks(3).map(|r| r.iter().map(|x| x.abs()).sum::<f64>()).fold(0.0, f64::max);
    let level = f64::EPSILON * j_inf * (1.0 + Q0.iter().fold(0.0f64, |m, x| m.max(x.abs())));
    let mut newton = Newton::new(&paper).unwrap();
    assert!((newton.rounding_level(&paper, &Q0, 0.0, &[]) / level - 1.0).abs() < 1e-12);
    assert!(level > 1e-12 && level < 1e-10, "{level:e}");
    let warning =
        newton.floor_warning(&paper, &Q0, 0.0, &[], &reference::dragline_newton()).expect("a warning");
    assert_eq!(
        (warning.tol_residual, warning.rounding_level, warning.t),
        (1e-12, newton.rounding_level(&paper, &Q0, 0.0, &[]), 0.0)
    );
    assert!(warning.to_string().contains("below the rounding level"), "{warning}");
    assert_eq!(newton.floor_warning(&paper, &Q0, 0.0, &[], &NewtonOptions::default()), None);

    // the tracker checks at its start
    use dragline::{NoInputs, TimeGrid, TrackOptions, Tracker, Trajectory};
    let grid = TimeGrid::new(0.0, 0.01, 1e-3);
    for (opts, warned) in [(reference::dragline_track(), true), (TrackOptions::default(), false)] {
        let mut tracker = Tracker::new(&paper, &opts).unwrap();
        let storage = Trajectory::with_capacity(paper.dims(), grid.len());
        assert!(tracker.run(&paper, &grid, &Q0, &mut NoInputs, storage).is_complete());
        let warning = tracker.floor_warning();
        assert_eq!(warning.is_some(), warned, "{warning:?}");
        assert!(warning.is_none_or(|w| w.t == 0.0 && w.tol_residual == 1e-12 && w.rounding_level > 1e-12));
    }
}

/// With `NewtonOptions::condition` off a solve reaches the same q in as many iterations, its
/// report's estimate is NaN, and `Newton::condition_estimate` gives the default report's value;
/// tracking with it off stores the same trajectory, condition column included.
#[test]
fn condition_estimate_on_demand_is_the_reported_one() {
    use dragline::{NoInputs, TimeGrid, TrackOptions, Tracker, Trajectory};
    use references::paper_workload::{self as reference, NEWTON_OFFSET, Q0};
    let paper = gen::DraglinePaper::default();
    let start: [f64; 3] = std::array::from_fn(|i| Q0[i] + NEWTON_OFFSET[i]);
    let (mut q, mut q_lazy) = (start, start);
    let mut newton = Newton::new(&paper).unwrap();
    let eager = newton.solve(&paper, &mut q, 0.0, &[], &reference::dragline_newton()).unwrap();
    let lazy_opts = reference::dragline_newton().with_condition(false);
    let lazy = newton.solve(&paper, &mut q_lazy, 0.0, &[], &lazy_opts).unwrap();
    assert_eq!((q, eager.iterations, eager.stop), (q_lazy, lazy.iterations, lazy.stop));
    assert!(lazy.cond_estimate.is_nan() && eager.cond_estimate > 1.0);
    assert_eq!(newton.condition_estimate(), Some(eager.cond_estimate));

    let grid = TimeGrid::new(0.0, 1.0, 1e-3);
    let run = |opts: &TrackOptions| {
        let mut tracker = Tracker::new(&paper, opts).unwrap();
        tracker.run(&paper, &grid, &Q0, &mut NoInputs, Trajectory::with_capacity(paper.dims(), grid.len()))
    };
    let eager = run(&reference::dragline_track());
    let mut opts = reference::dragline_track();
    opts.newton = lazy_opts;
    let lazy = run(&opts);
    assert!(eager.is_complete() && lazy.trajectory == eager.trajectory);
}

/// Baumgarte's `Record` modes record a subset of the same integration (bit for bit: every 7th
/// grid point and the last, or the last alone, for RK4 and Dormand-Prince), `integrate_into`
/// refills a run in its own buffers with the result `integrate` returns, and a stride of 0 is a
/// typed error.
#[test]
fn baumgarte_records_a_subset_into_reused_buffers() {
    use dragline::baumgarte::{integrate, integrate_into, DopriOptions, Method, Record, Start};
    use dragline::{BaumgarteError, BaumgarteRun, NoInputs, TimeGrid};
    use references::paper_workload::{self as reference, Q0};
    let paper = gen::DraglinePaper::default();
    let (q0, qd0) = reference::consistent_start(Q0, 0.0).unwrap();
    let start = Start::AsGiven { q0: &q0, qd0: &qd0 };
    let grid = TimeGrid::new(0.0, 2.0, 1e-3);
    let dopri = Method::DormandPrince(DopriOptions::default());
    for method in [Method::Rk4, dopri] {
        let opts = reference::dragline_baumgarte().with_method(method);
        let all = integrate(&paper, &grid, start, &mut NoInputs, &opts).unwrap();
        assert_eq!(all.len(), grid.len());
        let every =
            integrate(&paper, &grid, start, &mut NoInputs, &opts.clone().with_record(Record::Every(7)))
                .unwrap();
        let kept: Vec<usize> = (0..grid.len()).filter(|k| k % 7 == 0 || k + 1 == grid.len()).collect();
        assert_eq!(every.len(), kept.len());
        for (i, &k) in kept.iter().enumerate() {
            assert_eq!(
                (every.t[i], every.q(i), every.qd(i)),
                (all.t[k], all.q(k), all.qd(k)),
                "{method:?} point {k}"
            );
            assert_eq!((every.max_g[i], every.max_gdot[i]), (all.max_g[k], all.max_gdot[k]));
        }
        let last =
            integrate(&paper, &grid, start, &mut NoInputs, &opts.clone().with_record(Record::Last)).unwrap();
        let k = grid.len() - 1;
        assert_eq!((last.len(), last.q(0), last.qd(0), last.t[0]), (1, all.q(k), all.qd(k), all.t[k]));
        assert_eq!((last.stats, last.warnings.clone()), (all.stats, all.warnings.clone()));

        let mut reused = BaumgarteRun::default();
        integrate_into(&paper, &grid, start, &mut NoInputs, &opts, &mut reused).unwrap();
        let buffer = reused.q_flat.as_ptr();
        integrate_into(&paper, &grid, start, &mut NoInputs, &opts, &mut reused).unwrap();
        assert_eq!(reused, all);
        assert_eq!(reused.q_flat.as_ptr(), buffer, "the second run reuses the first's storage");
    }
    let zero = reference::dragline_baumgarte().with_record(Record::Every(0));
    let err = integrate(&paper, &grid, start, &mut NoInputs, &zero).unwrap_err();
    assert!(matches!(err, BaumgarteError::Record { every: 0 }), "{err}");
}
