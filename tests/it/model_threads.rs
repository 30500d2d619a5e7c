//! One run-time `Model` shared by threads (`Model: Send + Sync`, its interpreter scratch is
//! per thread): two threads tracking the same model at the same time give bit for bit the run
//! of one thread alone.

use dragline::{
    track, Describe, Mechanism, Model, NewtonOptions, NoInputs, TimeGrid, TrackOptions, Trajectory,
};
use std::sync::Barrier;

fn run(model: &Model) -> Trajectory {
    let mut q0 = vec![0.0; model.dims().n];
    model.initial_guess(&mut q0);
    let opts = TrackOptions::default().with_newton(NewtonOptions::default().with_full_turn_wraps(model));
    let out = track(model, &TimeGrid::new(0.0, 2.0, 0.01), &q0, &mut NoInputs, &opts);
    assert!(out.is_complete(), "{:?}", out.error);
    out.trajectory
}

/// Every stored number of `a` and `b`, bit for bit.
fn bits(t: &Trajectory) -> Vec<u64> {
    (0..t.len())
        .flat_map(|i| {
            let row = [t.time(i), t.residual(i), t.cond(i)];
            row.into_iter().chain(t.q(i).iter().chain(t.qd(i)).chain(t.qdd(i)).copied()).collect::<Vec<_>>()
        })
        .map(f64::to_bits)
        .collect()
}

#[test]
fn two_threads_on_one_model_match_a_run_alone() {
    for file in ["models/dragline.loop", "models/fourbar.loop"] {
        let model = Model::load(file).unwrap();
        let alone = bits(&run(&model));
        let barrier = Barrier::new(2);
        let (a, b) = std::thread::scope(|s| {
            let go = || {
                barrier.wait();
                bits(&run(&model))
            };
            let (a, b) = (s.spawn(go), s.spawn(go));
            (a.join().unwrap(), b.join().unwrap())
        });
        assert_eq!(alone.len(), 201 * (3 + 3 * model.dims().n), "{file}");
        assert!(a == alone && b == alone, "{file}: a thread's run differs from the run alone");
    }
}
