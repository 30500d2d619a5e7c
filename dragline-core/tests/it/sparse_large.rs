//! Large sparse mechanisms through the sparse LU backend: Newton, tracking and Baumgarte
//! integration on a hand-written ladder of 100..500 four-bars (n = 200..1000), against the
//! closed form and against the dense backends; singular configurations name their column.

use dragline_testkit::ladder;

use dragline_core::baumgarte::{integrate, Start};
use dragline_core::verify::{check_derivatives, VerifyOptions};
use dragline_core::{
    Backend, BackendChoice, BaumgarteOptions, Kinematics, Mechanism, Newton, NewtonOptions, NoInputs,
    SolveError, TimeGrid, TrackOptions, Tracker, Trajectory,
};
use ladder::Ladder;

const SPARSE: BackendChoice = BackendChoice::Force(Backend::FaerSparse);
const DENSE: BackendChoice = BackendChoice::Force(Backend::FaerDense);

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// A guess a few degrees off the closed form.
fn perturbed(m: &Ladder, t: f64) -> Vec<f64> {
    let (q, _, _) = m.closed_form(t);
    q.iter().enumerate().map(|(k, x)| x + 0.03 * (k as f64 * 0.7).sin()).collect()
}

#[test]
fn the_hand_model_has_consistent_derivatives() {
    let m = Ladder::new(6);
    let opts = VerifyOptions::default().with_points(5);
    check_derivatives(&m, &opts).unwrap_or_else(|r| panic!("{r:?}"));
}

#[test]
fn newton_sparse_reaches_the_closed_form_and_the_dense_root() {
    for stages in [100, 500] {
        let m = Ladder::new(stages);
        let t = 0.3;
        let (exact, _, _) = m.closed_form(t);
        let opts = NewtonOptions::default();
        let mut auto = Newton::new(&m).unwrap();
        assert_eq!(auto.backend(), Backend::FaerSparse, "a large patterned model goes sparse");
        let mut q_sparse = perturbed(&m, t);
        let report = auto.solve(&m, &mut q_sparse, t, &[], &opts).unwrap();
        assert!(report.iterations <= 6 && report.cond_estimate.is_finite(), "{report:?}");
        assert!(max_diff(&q_sparse, &exact) < 1e-10, "n = {}: {:e}", 2 * stages, max_diff(&q_sparse, &exact));

        let mut dense = Newton::with_backend(&m, DENSE).unwrap();
        assert_eq!(dense.backend(), Backend::FaerDense);
        let mut q_dense = perturbed(&m, t);
        let dense_report = dense.solve(&m, &mut q_dense, t, &[], &opts).unwrap();
        assert!(max_diff(&q_sparse, &q_dense) < 1e-10);
        assert_eq!(report.iterations, dense_report.iterations);
        // the same matrix, two estimators on two factorizations: the same estimate
        let (a, b) = (report.cond_estimate, dense_report.cond_estimate);
        assert!((a - b).abs() < 1e-6 * a, "{a} {b}");
        // J stays in pattern form: no dense n x n buffer in the workspace
        assert_eq!(auto.jacobian().len(), m.jacobian_pattern().unwrap().len());
    }
}

#[test]
fn tracking_with_the_sparse_lu_equals_dense_and_the_closed_form() {
    let m = Ladder::new(100);
    let grid = TimeGrid { t0: 0.0, t_end: 0.05, dt: 0.01 };
    let mut runs = Vec::new();
    for backend in [SPARSE, DENSE] {
        let opts = TrackOptions::default().with_backend(backend);
        let mut tracker = Tracker::new(&m, &opts).unwrap();
        let traj = Trajectory::with_capacity(m.dims(), grid.len());
        let out = tracker.run(&m, &grid, &perturbed(&m, 0.0), &mut NoInputs, traj);
        assert!(out.is_complete(), "{:?}", out.error);
        runs.push(out.trajectory);
    }
    let (sparse, dense) = (&runs[0], &runs[1]);
    assert_eq!(sparse.len(), 6);
    for k in 0..sparse.len() {
        let t = sparse.time(k);
        let (q, qd, qdd) = m.closed_form(t);
        assert!(max_diff(sparse.q(k), dense.q(k)) < 1e-10);
        assert!(max_diff(sparse.qd(k), dense.qd(k)) < 1e-10);
        assert!(max_diff(sparse.qdd(k), dense.qdd(k)) < 1e-9);
        assert!(max_diff(sparse.q(k), &q) < 1e-10, "q at {t}: {:e}", max_diff(sparse.q(k), &q));
        assert!(max_diff(sparse.qd(k), &qd) < 1e-8, "qd at {t}: {:e}", max_diff(sparse.qd(k), &qd));
        assert!(max_diff(sparse.qdd(k), &qdd) < 1e-8, "qdd at {t}: {:e}", max_diff(sparse.qdd(k), &qdd));
        let (a, b) = (sparse.cond(k), dense.cond(k));
        assert!((a - b).abs() < 1e-6 * a, "{a} {b}");
    }
}

#[test]
fn baumgarte_with_the_sparse_lu_equals_dense() {
    let m = Ladder::new(100);
    let (q0, qd0, _) = m.closed_form(0.0);
    let start = Start::AsGiven { q0: &q0, qd0: &qd0 };
    let runs: Vec<_> = [SPARSE, DENSE]
        .into_iter()
        .map(|backend| {
            let opts = BaumgarteOptions::default().with_backend(backend);
            integrate(&m, &TimeGrid::new(0.0, 0.02, 1e-3), start, &mut NoInputs, &opts).unwrap()
        })
        .collect();
    assert_eq!(runs[0].len(), 21);
    for k in 0..runs[0].len() {
        assert!(max_diff(runs[0].q(k), runs[1].q(k)) < 1e-12);
        assert!(max_diff(runs[0].qd(k), runs[1].qd(k)) < 1e-12);
        let (q, _, _) = m.closed_form(runs[0].t[k]);
        assert!(max_diff(runs[0].q(k), &q) < 1e-8);
    }
    assert!(runs[0].max_drift() < 1e-9 && runs[0].max_velocity_drift() < 1e-9);
}

#[test]
fn a_degenerate_stage_is_named_by_its_column() {
    // stage 37's coupler has zero length: its column c37 is zero, J singular everywhere
    let stages = 150;
    let k = 37;
    let mut b = vec![ladder::D; stages];
    b[k] = 0.0;
    let m = Ladder::with_couplers(b);
    for backend in [SPARSE, DENSE, BackendChoice::Auto] {
        let mut newton = Newton::with_backend(&m, backend).unwrap();
        let mut q = perturbed(&m, 0.0);
        match newton.solve(&m, &mut q, 0.0, &[], &NewtonOptions::default()) {
            Err(SolveError::Singular { col, coord, cond, .. }) => {
                assert_eq!((col, coord.as_str()), (2 * k, "c37"), "{backend:?}");
                assert!(cond.is_infinite());
            }
            other => panic!("{backend:?}: {other:?}"),
        }
    }
    // a fold of one stage (coupler along the rocker, c = r): J's null vector is zero before
    // stage k and nonzero from c_k on (the rocker's motion drives every later stage), so the
    // column where elimination fails lies in that range, whichever the order
    let m = Ladder::new(stages);
    let (mut q, _, _) = m.closed_form(0.0);
    q[2 * k] = q[2 * k + 1];
    for backend in [SPARSE, DENSE] {
        let mut kin = Kinematics::with_backend(&m, backend).unwrap();
        match kin.factor(&m, &q, 0.0, &[]) {
            Err(SolveError::Singular { col, .. }) => assert!(col >= 2 * k, "{backend:?}: {col}"),
            other => panic!("{backend:?}: {other:?}"),
        }
    }
}
