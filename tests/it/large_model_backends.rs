//! The generated large model (40 four-bar loops in a chain, 80 coordinates, sparse layout)
//! through the solvers' backends: Newton and tracking with faer's sparse LU (the automatic
//! choice for its pattern) agree with faer's dense LU and with the run-time evaluator, which
//! reports its own pattern for a model this size.

use dragline::{
    Backend, BackendChoice, Mechanism, Model, Newton, NewtonOptions, NoInputs, TimeGrid, TrackOptions,
    Tracker, Trajectory,
};

use crate::large_model::gen::FourbarChain40 as Chain;

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

fn solve(m: &dyn Mechanism, choice: BackendChoice) -> (Backend, Vec<f64>) {
    let mut q = vec![0.0; m.dims().n];
    m.initial_guess(&mut q);
    let mut newton = Newton::with_backend(m, choice).unwrap();
    newton.solve(m, &mut q, 0.0, &[], &NewtonOptions::default()).unwrap();
    (newton.backend(), q)
}

#[test]
fn backends_and_evaluators_reach_one_root() {
    let chain = Chain::default();
    let model = Model::load("tests/models/fourbar_chain40.loop").unwrap();
    assert!(chain.jacobian_pattern().is_some() && model.jacobian_pattern().is_some());
    let (backend, q_sparse) = solve(&chain, BackendChoice::Auto);
    assert_eq!(backend, Backend::FaerSparse);
    for (m, choice) in [
        (&chain as &dyn Mechanism, BackendChoice::Force(Backend::FaerDense)),
        (&chain, BackendChoice::Force(Backend::SmallDense)),
        (&model, BackendChoice::Auto),
        (&model, BackendChoice::Force(Backend::FaerDense)),
    ] {
        let (_, q) = solve(m, choice);
        assert!(max_diff(&q, &q_sparse) < 1e-10, "{choice:?}: {:e}", max_diff(&q, &q_sparse));
    }
}

#[test]
fn tracking_sparse_equals_dense() {
    let chain = Chain::default();
    let (_, q0) = solve(&chain, BackendChoice::Auto);
    let grid = TimeGrid { t0: 0.0, t_end: 0.05, dt: 0.005 };
    let runs: Vec<Trajectory> = [BackendChoice::Auto, BackendChoice::Force(Backend::FaerDense)]
        .into_iter()
        .map(|backend| {
            let opts = TrackOptions::default().with_backend(backend);
            let mut tracker = Tracker::new(&chain, &opts).unwrap();
            let out = tracker.run(
                &chain,
                &grid,
                &q0,
                &mut NoInputs,
                Trajectory::with_capacity(chain.dims(), grid.len()),
            );
            assert!(out.is_complete(), "{backend:?}: {:?}", out.error);
            out.trajectory
        })
        .collect();
    assert_eq!(runs[0].len(), 11);
    for k in 0..runs[0].len() {
        assert!(max_diff(runs[0].q(k), runs[1].q(k)) < 1e-10);
        assert!(max_diff(runs[0].qd(k), runs[1].qd(k)) < 1e-9);
        assert!(
            max_diff(runs[0].qdd(k), runs[1].qdd(k))
                < 1e-7 * (1.0 + runs[1].qdd(k).iter().fold(0.0f64, |a, x| a.max(x.abs())))
        );
    }
}
