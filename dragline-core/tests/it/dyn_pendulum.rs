//! Forward dynamics of the point-mass pendulums against their closed forms: the period (small
//! amplitude and the elliptic integral), the rope tension m g cos(th) + m L th'^2, the energy
//! and the spherical pendulum's vertical angular momentum.

use std::f64::consts::PI;

use dragline_core::baumgarte::{DopriOptions, Method};
use dragline_core::dynamics::{simulate, DynamicsRun, SimStart, SimulateOptions};
use dragline_core::{NoInputs, TimeGrid};
use dragline_testkit::dyn_models::pendulum::PointPendulum;

const M: f64 = 2.0;
const L: f64 = 1.5;
const G: f64 = 9.81;

/// K(k) by the arithmetic-geometric mean.
fn elliptic_k(k: f64) -> f64 {
    let (mut a, mut b) = (1.0, (1.0 - k * k).sqrt());
    for _ in 0..40 {
        (a, b) = (0.5 * (a + b), (a * b).sqrt());
    }
    PI / (2.0 * a)
}

fn period(theta0: f64) -> f64 {
    4.0 * (L / G).sqrt() * elliptic_k((0.5 * theta0).sin())
}

pub fn dopri(rtol: f64) -> SimulateOptions {
    SimulateOptions::default()
        .with_method(Method::DormandPrince(DopriOptions::default().with_tolerances(rtol, rtol)))
}

fn swing(theta0: f64, t_end: f64, dt: f64, opts: &SimulateOptions) -> DynamicsRun {
    let p = PointPendulum::<2> { mass: M, len: L, g: G };
    let q0 = [L * theta0.sin(), -L * theta0.cos()];
    simulate(
        &p,
        &TimeGrid::new(0.0, t_end, dt),
        SimStart::Consistent { q0: &q0, qd0: &[0.0, 0.0] },
        &mut NoInputs,
        opts,
    )
    .unwrap()
}

/// Times where x crosses zero upwards (x' > 0), each located on the cubic Hermite of (x, x')
/// between the grid points around it.
fn upward_crossings(run: &DynamicsRun) -> Vec<f64> {
    let mut out = Vec::new();
    for k in 1..run.len() {
        let (x0, x1) = (run.q(k - 1)[0], run.q(k)[0]);
        if x0 < 0.0 && x1 >= 0.0 {
            let (t0, h) = (run.t[k - 1], run.t[k] - run.t[k - 1]);
            let (v0, v1) = (run.qd(k - 1)[0] * h, run.qd(k)[0] * h);
            let f = |s: f64| {
                let (s2, s3) = (s * s, s * s * s);
                (2.0 * s3 - 3.0 * s2 + 1.0) * x0
                    + (s3 - 2.0 * s2 + s) * v0
                    + (-2.0 * s3 + 3.0 * s2) * x1
                    + (s3 - s2) * v1
            };
            let (mut a, mut b) = (0.0, 1.0);
            for _ in 0..60 {
                let m = 0.5 * (a + b);
                if f(m) < 0.0 {
                    a = m
                } else {
                    b = m
                }
            }
            out.push(t0 + 0.5 * (a + b) * h);
        }
    }
    out
}

fn measured_period(run: &DynamicsRun) -> f64 {
    let c = upward_crossings(run);
    assert!(c.len() >= 3, "{} crossings", c.len());
    (c[c.len() - 1] - c[0]) / (c.len() - 1) as f64
}

#[test]
fn small_swing_period_matches_the_linear_and_the_elliptic_period() {
    let theta0 = 0.01;
    let run = swing(theta0, 12.0, 1e-3, &dopri(1e-12));
    let t = measured_period(&run);
    let linear = 2.0 * PI * (L / G).sqrt();
    eprintln!("small swing: period {t:.12} s, elliptic {:.12}, linear {linear:.12}", period(theta0));
    assert!((t - linear).abs() < 1e-4 * linear);
    assert!((t - period(theta0)).abs() < 1e-9, "{t} vs {}", period(theta0));
}

#[test]
fn large_swing_period_matches_the_elliptic_integral() {
    let theta0 = 2.6;
    let run = swing(theta0, 20.0, 1e-3, &dopri(1e-12));
    let t = measured_period(&run);
    eprintln!("2.6 rad swing: period {t:.12} s, elliptic {:.12}", period(theta0));
    assert!((t - period(theta0)).abs() < 1e-9, "{t} vs {}", period(theta0));
}

#[test]
fn tension_and_energy_match_their_closed_forms_with_both_integrators() {
    for (name, opts) in
        [("dopri", dopri(1e-11)), ("rk4", SimulateOptions::default().with_method(Method::Rk4))]
    {
        let run = swing(1.2, 5.0, 1e-3, &opts);
        let mut worst_t = 0.0f64;
        let mut worst_e = 0.0f64;
        let e0 = run.energy(0);
        for k in 0..run.len() {
            let (q, v) = (run.q(k), run.qd(k));
            let closed = M * G * (-q[1] / L) + M * (v[0] * v[0] + v[1] * v[1]) / L;
            worst_t = worst_t.max((run.tensions(k)[0] - closed).abs());
            worst_e = worst_e.max((run.energy(k) - e0).abs());
        }
        eprintln!(
            "{name}: tension error {worst_t:.2e} N, energy drift {worst_e:.2e} J, max|G| {:.1e}",
            run.max_drift()
        );
        assert!(worst_t < 1e-8 * M * G, "{name}: tension off by {worst_t:e}");
        assert!(worst_e < 1e-9 * M * G * L, "{name}: energy drift {worst_e:e}");
        // the rope stays taut: no reaction-bound interval
        assert!(run.intervals.is_empty(), "{:?}", run.intervals);
    }
}

#[test]
fn spherical_pendulum_keeps_energy_and_vertical_angular_momentum() {
    let p = PointPendulum::<3> { mass: M, len: L, g: G };
    let th: f64 = 0.8;
    let q0 = [L * th.sin(), 0.0, -L * th.cos()];
    let qd0 = [0.0, 2.1, 0.0];
    let run = simulate(
        &p,
        &TimeGrid::new(0.0, 10.0, 1e-2),
        SimStart::Consistent { q0: &q0, qd0: &qd0 },
        &mut NoInputs,
        &dopri(1e-12),
    )
    .unwrap();
    let lz = |k: usize| M * (run.q(k)[0] * run.qd(k)[1] - run.q(k)[1] * run.qd(k)[0]);
    let (e0, l0) = (run.energy(0), lz(0));
    let de = (0..run.len()).map(|k| (run.energy(k) - e0).abs()).fold(0.0, f64::max);
    let dl = (0..run.len()).map(|k| (lz(k) - l0).abs()).fold(0.0, f64::max);
    eprintln!("spherical: energy drift {de:.2e} J, L_z drift {dl:.2e} (L_z = {l0:.6})");
    assert!(de < 1e-9 * M * G * L);
    assert!(dl < 1e-9 * l0.abs());
    // it does move in 3-D: z varies and the azimuth turns
    let zs: Vec<f64> = (0..run.len()).map(|k| run.q(k)[2]).collect();
    assert!(zs.iter().copied().fold(f64::MIN, f64::max) - zs.iter().copied().fold(f64::MAX, f64::min) > 0.1);
}
