//! The hand-written released bucket (`benches/references/release_bucket.rs`: closed-form M, h,
//! Q, J, nalgebra's LU, RK4) against `dynamics::simulate` on the testkit's chain model.

use dragline_core::baumgarte::Method;
use dragline_core::dynamics::{simulate, SimStart, SimulateOptions};
use dragline_core::{NoInputs, TimeGrid};
use dragline_testkit::dyn_models::dragline::{release_start, released};

#[path = "../../../benches/references/release_bucket.rs"]
mod release_bucket;

#[test]
fn hand_written_released_bucket_matches_simulate() {
    let m = released();
    let opts = SimulateOptions::default().with_method(Method::Rk4);
    let grid = TimeGrid::new(0.0, 10.0, 1e-3);
    let q0 = release_start();
    assert_eq!(q0, release_bucket::START);
    let run =
        simulate(&m, &grid, SimStart::AsGiven { q0: &q0, qd0: &[0.0; 5] }, &mut NoInputs, &opts).unwrap();
    // mid-swing accelerations and multipliers at the simulated state
    let k = 2500;
    let (q, qd) = (run.q(k).try_into().unwrap(), run.qd(k).try_into().unwrap());
    let (qdd, mu) = release_bucket::accel(q, qd, 10.0, 25.0);
    for (i, (a, b)) in qdd.iter().zip(run.qdd(k)).enumerate() {
        assert!((a - b).abs() < 1e-9 * (1.0 + a.abs()), "qdd[{i}]: {a} vs {b}");
    }
    for (i, (a, b)) in mu.iter().zip(run.mu(k)).enumerate() {
        assert!((a - b).abs() < 1e-9 * a.abs().max(1.0), "mu[{i}]: {a} vs {b}");
    }
    let (qf, qdf) = release_bucket::rk4(10_000, 1e-3, 10.0, 25.0);
    let last = run.len() - 1;
    let dq = (0..5).map(|i| (qf[i] - run.q(last)[i]).abs()).fold(0.0, f64::max);
    let dv = (0..5).map(|i| (qdf[i] - run.qd(last)[i]).abs()).fold(0.0, f64::max);
    eprintln!("reference vs simulate after 10 s: |dq| {dq:.2e}, |dqd| {dv:.2e}");
    assert!(dq < 1e-8 && dv < 1e-8);
}
