//! The slider-crank's inverse dynamics against the reduced one-coordinate Lagrange equation,
//! its power balance, and the free four-bar's energy under forward dynamics.

use dragline_core::baumgarte::{DopriOptions, Method};
use dragline_core::dynamics::{
    inverse_dynamics, simulate, DynamicsRun, InverseOptions, SimStart, SimulateOptions,
};
use dragline_core::{track, Describe, Mechanism, NoInputs, TimeGrid, TrackOptions};
use dragline_testkit::dyn_models::classic::{free_fourbar, slider_crank, SLIDER_CRANK};

/// The slider-crank's closed-form centres of mass (crank, rod, piston), rod angle and
/// piston position as functions of the crank angle.
fn closed(th: f64) -> ([[f64; 2]; 3], f64, f64) {
    let p = SLIDER_CRANK;
    let phi = -(p.r * th.sin() / p.l).asin();
    let x = p.r * th.cos() + p.l * phi.cos();
    let c1 = [0.5 * p.r * th.cos(), 0.5 * p.r * th.sin()];
    let c2 = [p.r * th.cos() + 0.5 * p.l * phi.cos(), p.r * th.sin() + 0.5 * p.l * phi.sin()];
    ([c1, c2, [x, 0.0]], phi, x)
}

/// d/dth by fourth-order central differences.
fn d4(f: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
    (f(x - 2.0 * h) - 8.0 * f(x - h) + 8.0 * f(x + h) - f(x + 2.0 * h)) / (12.0 * h)
}

/// The reduced generalized mass m(th) = sum m |dc/dth|^2 + I (dangle/dth)^2.
fn reduced_mass(th: f64) -> f64 {
    let p = SLIDER_CRANK;
    let h = 1e-3;
    let masses = [p.m_crank, p.m_rod, p.m_piston];
    let mut m = p.m_crank * p.r * p.r / 12.0;
    for (b, mb) in masses.iter().enumerate() {
        let dx = d4(|t| closed(t).0[b][0], th, h);
        let dy = d4(|t| closed(t).0[b][1], th, h);
        m += mb * (dx * dx + dy * dy);
    }
    let dphi = d4(|t| closed(t).1, th, h);
    m + p.m_rod * p.l * p.l / 12.0 * dphi * dphi
}

/// The crank torque at constant speed from the reduced Lagrange equation:
/// tau = m'(th) w^2 / 2 + V'(th) + F_gas dx/dth.
fn reduced_torque(th: f64) -> f64 {
    let p = SLIDER_CRANK;
    let h = 1e-3;
    let v = |t: f64| {
        let (c, _, _) = closed(t);
        9.81 * (p.m_crank * c[0][1] + p.m_rod * c[1][1] + p.m_piston * c[2][1])
    };
    0.5 * d4(reduced_mass, th, h) * p.omega * p.omega + d4(v, th, h) + p.gas * d4(|t| closed(t).2, th, h)
}

fn slider_crank_run() -> DynamicsRun {
    let m = slider_crank(SLIDER_CRANK);
    // 4th-order differences of the energy at 0.25 ms err by ~1e-7 W (the energy swings at 40 rad/s)
    let grid = TimeGrid::new(0.0, 0.5, 2.5e-4);
    let mut q0 = vec![0.0; 3];
    m.initial_guess(&mut q0);
    let traj = track(&m, &grid, &q0, &mut NoInputs, &TrackOptions::default()).into_result().unwrap();
    inverse_dynamics(&m, &traj, &mut NoInputs, &InverseOptions::default()).unwrap()
}

#[test]
fn slider_crank_torque_matches_the_reduced_lagrange_equation() {
    let run = slider_crank_run();
    assert_eq!(run.drives, vec![0], "the crank input is a drive");
    assert_eq!(run.least_squares.points, 0, "square and regular everywhere");
    let mut peak = 0.0f64;
    let mut err = 0.0f64;
    for k in 0..run.len() {
        let tau = run.drive_forces(k)[0];
        let expect = reduced_torque(run.q(k)[0]);
        peak = peak.max(expect.abs());
        err = err.max((tau - expect).abs());
    }
    eprintln!("slider-crank: crank torque peak {peak:.4} N m, error {err:.2e}");
    assert!(peak > 10.0);
    assert!(err < 1e-7 * peak, "{err:e} of a peak {peak}");
}

/// dE/dt by fourth-order differences of an energy column, at interior point k.
pub fn energy_rate(run: &DynamicsRun, k: usize) -> f64 {
    let h = run.t[1] - run.t[0];
    let e = |j: usize| run.energy(j);
    (e(k - 2) - 8.0 * e(k - 1) + 8.0 * e(k + 1) - e(k + 2)) / (12.0 * h)
}

/// The largest |P - dE/dt| over the interior points, and the largest |P|.
pub fn power_balance(run: &DynamicsRun) -> (f64, f64) {
    let mut worst = 0.0f64;
    let mut peak = 0.0f64;
    for k in 2..run.len() - 2 {
        let p = run.power(k);
        peak = peak.max(
            run.rope_powers(k)
                .iter()
                .chain(run.drive_powers(k))
                .chain(run.force_powers(k))
                .fold(0.0, |a: f64, x| a.max(x.abs())),
        );
        worst = worst.max((p - energy_rate(run, k)).abs());
    }
    (worst, peak)
}

#[test]
fn slider_crank_power_balance() {
    let run = slider_crank_run();
    let (worst, peak) = power_balance(&run);
    eprintln!("slider-crank power balance: {worst:.2e} W of {peak:.3} W");
    assert!(worst < 1e-8 * peak, "{worst:e} of {peak}");
}

fn fourbar_run(method: Method, dt: f64, t_end: f64) -> DynamicsRun {
    let m = free_fourbar();
    let mut q0 = vec![0.0; 3];
    m.initial_guess(&mut q0);
    let opts = SimulateOptions::default().with_method(method);
    simulate(
        &m,
        &TimeGrid::new(0.0, t_end, dt),
        SimStart::Consistent { q0: &q0, qd0: &[3.0, 0.0, 0.0] },
        &mut NoInputs,
        &opts,
    )
    .unwrap()
}

#[test]
fn free_fourbar_energy_drift_is_below_1e_9_of_its_largest_kinetic_energy() {
    let dopri = Method::DormandPrince(DopriOptions::default().with_tolerances(1e-12, 1e-12));
    let run = fourbar_run(dopri, 1e-2, 10.0);
    let e0 = run.energy(0);
    let drift = (0..run.len()).map(|k| (run.energy(k) - e0).abs()).fold(0.0, f64::max);
    let kmax = run.kinetic_energy.iter().copied().fold(0.0, f64::max);
    let kmin = run.kinetic_energy.iter().copied().fold(f64::MAX, f64::min);
    eprintln!(
        "free four-bar, 10 s DOPRI 1e-12: drift {drift:.2e} J, largest T {kmax:.4} J (smallest {kmin:.4}), max|G| {:.1e}, {} steps",
        run.max_drift(),
        run.stats.steps
    );
    assert!(kmax - kmin > 0.1 * kmax, "the motion exchanges energy");
    assert!(drift < 1e-9 * kmax, "{drift:e}");
}

#[test]
fn rk4_converges_at_fourth_order_on_the_free_fourbar() {
    let t_end = 1.0;
    let reference = fourbar_run(
        Method::DormandPrince(DopriOptions::default().with_tolerances(1e-13, 1e-13)),
        0.01,
        t_end,
    );
    let last = reference.len() - 1;
    let mut errs = Vec::new();
    for dt in [0.01, 0.005, 0.0025] {
        let run = fourbar_run(Method::Rk4, dt, t_end);
        let k = run.len() - 1;
        let e = run.q(k).iter().zip(reference.q(last)).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        errs.push(e);
    }
    let ratios: Vec<f64> = errs.windows(2).map(|w| w[0] / w[1]).collect();
    eprintln!("RK4 errors {errs:?}, ratios {ratios:?}");
    for r in ratios {
        assert!((10.0..24.0).contains(&r), "ratio {r}");
    }
}

#[test]
fn inverse_dynamics_of_a_forward_run_returns_its_multipliers_by_least_squares() {
    use dragline_core::{StepRecord, Trajectory};
    let m = free_fourbar();
    let run = fourbar_run(Method::Rk4, 1e-3, 1.0);
    let mut traj = Trajectory::with_capacity(m.dims(), run.len());
    for k in 0..run.len() {
        let rec = StepRecord {
            t: run.t[k],
            q: run.q(k),
            qd: run.qd(k),
            qdd: run.qdd(k),
            residual: 0.0,
            iterations: 0,
            cond: 1.0,
        };
        traj.push(&rec);
    }
    let inv = inverse_dynamics(&m, &traj, &mut NoInputs, &InverseOptions::default()).unwrap();
    let ls = inv.least_squares;
    let dmu = (0..run.len())
        .flat_map(|k| run.mu(k).iter().zip(inv.mu(k)).map(|(a, b)| (a - b).abs()).collect::<Vec<_>>())
        .fold(0.0, f64::max);
    let scale = run.mu_flat.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    eprintln!("free four-bar inverse of forward: {} least-squares points, rank {:?}, force residual {:.1e}, |dmu| {dmu:.1e} of {scale:.3}", ls.points, ls.min_rank, ls.max_force_residual);
    assert_eq!((ls.points, ls.min_rank), (run.len(), Some(2)), "3 equations, 2 multipliers");
    assert!(ls.max_force_residual < 1e-9 * scale.max(1.0));
    assert!(dmu < 1e-9 * scale.max(1.0));
}
