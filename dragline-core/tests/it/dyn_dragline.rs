//! Section 7 of the model document by hand: the digging dynamics (tensions and face force
//! against an independent Newton-Euler balance of the bucket, the power balance, the
//! driven-coordinate shortcut that fails it, the face-contact interval) and the released
//! bucket (energy, period, tensions, slack intervals).

use dragline_core::baumgarte::{DopriOptions, Method};
use dragline_core::dynamics::{
    inverse_dynamics, simulate, DynamicsRun, InverseOptions, SimStart, SimulateOptions,
};
use dragline_core::{track, NoInputs, TimeGrid, TrackOptions};
use dragline_testkit::dyn_models::dragline::*;
use dragline_testkit::dyn_models::planar::{conv, jac, pos};

use super::dyn_classic::power_balance;

fn dig(shortcut: bool, dt: f64, t0: f64, t_end: f64) -> DynamicsRun {
    let m = digging(shortcut);
    let grid = TimeGrid::new(t0, t_end, dt);
    let traj =
        track(&m, &grid, &m.guess.clone(), &mut NoInputs, &TrackOptions::default()).into_result().unwrap();
    inverse_dynamics(&m, &traj, &mut NoInputs, &InverseOptions::default()).unwrap()
}

/// T_h, T_d, N from Newton-Euler on the bucket at point k of a digging run.
fn newton_euler(run: &DynamicsRun, k: usize) -> [f64; 3] {
    let (q, qd, qdd) = (run.q(k), run.qd(k), run.qdd(k));
    let c_chain = bucket_point(COM);
    let jc = jac(&c_chain, q);
    let cv = conv(&c_chain, q, qd);
    let a: Vec<f64> = (0..2).map(|i| (0..5).map(|j| jc[i][j] * qdd[j]).sum::<f64>() + cv[i]).collect();
    let alpha = qdd[1];
    let c = pos(&c_chain, q);
    let e1 = pos(&bucket_point([L9 + L10, 0.0]), q);
    let f1p = pos(&f1(), q);
    let h1p = pos(&h1(), q);
    let dh = [-q[0].sin(), q[0].cos()];
    let dd = [-q[2].cos(), -q[2].sin()];
    let n = normal();
    let fc = [F_CUT * GAMMA.cos(), F_CUT * GAMMA.sin()];
    let cross = |r: [f64; 2], f: [f64; 2]| r[0] * f[1] - r[1] * f[0];
    let rel = |p: [f64; 2]| [p[0] - c[0], p[1] - c[1]];
    // columns: T_h, T_d, N
    let mat = [
        [dh[0], dd[0], n[0]],
        [dh[1], dd[1], n[1]],
        [cross(rel(e1), dh), cross(rel(f1p), dd), cross(rel(h1p), n)],
    ];
    let rhs = [MASS * a[0] - fc[0], MASS * a[1] - fc[1] + MASS * G, INERTIA * alpha - cross(rel(h1p), fc)];
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(mat);
    let mut out = [0.0; 3];
    for (col, o) in out.iter_mut().enumerate() {
        let mut mc = mat;
        for r in 0..3 {
            mc[r][col] = rhs[r];
        }
        *o = det(mc) / d;
    }
    out
}

#[test]
fn digging_tensions_match_newton_euler_and_the_power_balance_holds() {
    let run = dig(false, 1e-3, 0.0, 10.0);
    assert_eq!(run.drives, Vec::<usize>::new(), "both inputs are rope lengths");
    let mut worst = 0.0f64;
    for k in 0..run.len() {
        let ne = newton_euler(&run, k);
        let got = [run.tensions(k)[1], run.tensions(k)[0], run.mu(k)[2]];
        for i in 0..3 {
            worst = worst.max((ne[i] - got[i]).abs());
        }
    }
    let (bal, peak) = power_balance(&run);
    let range = |f: &dyn Fn(usize) -> f64| {
        (0..run.len()).map(f).fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)))
    };
    let th = range(&|k| run.tensions(k)[1]);
    let td = range(&|k| run.tensions(k)[0]);
    let nf = range(&|k| run.mu(k)[2]);
    let last = run.len() - 1;
    for k in [0, last / 2, last] {
        eprintln!(
            "dig t = {:>4.1} s: T_h = {:.1} kN, T_d = {:.1} kN, N = {:.1} kN, P_h = {:.1} kW, P_d = {:.1} kW, P_cut = {:.1} kW, dE/dt = {:.1} kW",
            run.t[k],
            run.tensions(k)[1] / 1e3,
            run.tensions(k)[0] / 1e3,
            run.mu(k)[2] / 1e3,
            run.rope_powers(k)[1] / 1e3,
            run.rope_powers(k)[0] / 1e3,
            run.force_powers(k)[0] / 1e3,
            run.power(k) / 1e3
        );
    }
    eprintln!(
        "dig ranges: T_h {:.1}..{:.1} kN, T_d {:.1}..{:.1} kN, N {:.1}..{:.1} kN; Newton-Euler {worst:.2e} N; power balance {bal:.2e} W of {peak:.1} W",
        th.0 / 1e3, th.1 / 1e3, td.0 / 1e3, td.1 / 1e3, nf.0 / 1e3, nf.1 / 1e3
    );
    for i in &run.intervals {
        eprintln!(
            "dig interval: {} {:?} from {} to {:?} (from start {})",
            i.name, i.side, i.t_start, i.t_end, i.from_start
        );
    }
    assert!(worst < 1e-6, "Newton-Euler differs by {worst:e} N");
    assert!(bal < 1e-8 * peak, "power balance {bal:e} of {peak}");
    // the sanity values of section 7
    let near = |x: f64, v: f64| (x / 1e3 - v).abs() < 1.0;
    assert!(near(run.tensions(0)[1], 618.0) && near(run.tensions(0)[0], 336.0) && near(run.mu(0)[2], -246.0));
    assert!(
        near(run.tensions(last)[1], 97.0)
            && near(run.tensions(last)[0], 185.0)
            && near(run.mu(last)[2], 266.0)
    );
}

#[test]
fn the_driven_coordinate_shortcut_fails_the_power_balance() {
    // the shortcut: the hoist row's multiplier taken as the tension, the force along the row's
    // gradient (through the sheave centre); its power is still the rope's, -T_h dl_h/dt
    let good = dig(false, 1e-3, 0.0, 2.0);
    let bad = dig(true, 1e-3, 0.0, 2.0);
    let hoist_power = |run: &DynamicsRun, k: usize| -run.tensions(k)[1] * (run.qd(k)[4] - RS * run.qd(k)[0]);
    let balance = |run: &DynamicsRun| {
        let mut worst = 0.0f64;
        for k in 2..run.len() - 2 {
            let p = run.rope_powers(k)[0] + hoist_power(run, k) + run.force_powers(k)[0];
            worst = worst.max((p - super::dyn_classic::energy_rate(run, k)).abs());
        }
        worst
    };
    let (_, peak) = power_balance(&good);
    let (ok, wrong) = (balance(&good), balance(&bad));
    let off = (bad.tensions(0)[1] - good.tensions(0)[1]) / good.tensions(0)[1];
    eprintln!(
        "shortcut: T_h(0) = {:.1} kN ({:+.2} %), power balance off by {wrong:.3e} W (rope model: {ok:.2e} W) of {peak:.1} W",
        bad.tensions(0)[1] / 1e3,
        off * 100.0
    );
    assert!(ok < 1e-8 * peak);
    assert!(wrong > 1e-3 * peak);
    assert!(off.abs() > 0.01);
}

#[test]
fn face_contact_interval_is_located_by_bisection_on_solved_points() {
    let coarse = dig(false, 0.01, 0.0, 1.0);
    let fine = dig(false, 0.001, 0.0, 1.0);
    let face =
        |run: &DynamicsRun| run.intervals.iter().find(|i| &*i.name == "face_contact").cloned().unwrap();
    let (a, b) = (face(&coarse), face(&fine));
    assert!(a.from_start && a.t_start == 0.0 && a.value_start < 0.0);
    let (ta, tb) = (a.t_end.unwrap(), b.t_end.unwrap());
    eprintln!("face_contact: violated from 0 to {ta:.10} s (dt 0.01), {tb:.10} s (dt 0.001)");
    assert!((ta - tb).abs() < 1e-8, "{ta} vs {tb}");
    // linear interpolation of N between the coarse grid points is off by O(dt^2)
    let k = (1..coarse.len()).find(|&k| coarse.mu(k - 1)[2] < 0.0 && coarse.mu(k)[2] >= 0.0).unwrap();
    let (n0, n1) = (coarse.mu(k - 1)[2], coarse.mu(k)[2]);
    let linear = coarse.t[k - 1] - n0 / (n1 - n0) * (coarse.t[k] - coarse.t[k - 1]);
    eprintln!(
        "face_contact by linear interpolation (dt 0.01): {linear:.10} s, off by {:.1e} s",
        (linear - tb).abs()
    );
    assert!((linear - tb).abs() > 1e-8, "the grid alone would not locate it to 1e-8");
    // the face force changes sign there: just before and just after, on tracked points
    let before = dig(false, 1e-3, ta - 2e-7, ta - 1e-7);
    let after = dig(false, 1e-3, ta + 1e-7, ta + 2e-7);
    assert!(before.mu(0)[2] < 0.0 && after.mu(0)[2] > 0.0, "{} {}", before.mu(0)[2], after.mu(0)[2]);
}

fn release(dt: f64, rtol: f64) -> DynamicsRun {
    let m = released();
    let q0 = release_start();
    let opts = SimulateOptions::default()
        .with_method(Method::DormandPrince(DopriOptions::default().with_tolerances(rtol, rtol)));
    simulate(
        &m,
        &TimeGrid::new(0.0, 10.0, dt),
        SimStart::Consistent { q0: &q0, qd0: &[0.0; 5] },
        &mut NoInputs,
        &opts,
    )
    .unwrap()
}

/// The swing's period from the times q6 passes its mean value upwards (linear between grid
/// points of a fine grid is enough for 1e-5 s).
fn q6_period(run: &DynamicsRun) -> f64 {
    let q6: Vec<f64> = (0..run.len()).map(|k| run.q(k)[2]).collect();
    let mid =
        0.5 * (q6.iter().copied().fold(f64::MAX, f64::min) + q6.iter().copied().fold(f64::MIN, f64::max));
    let mut ups = Vec::new();
    for k in 1..q6.len() {
        if q6[k - 1] < mid && q6[k] >= mid {
            let s = (mid - q6[k - 1]) / (q6[k] - q6[k - 1]);
            ups.push(run.t[k - 1] + s * (run.t[k] - run.t[k - 1]));
        }
    }
    (ups[ups.len() - 1] - ups[0]) / (ups.len() - 1) as f64
}

#[test]
fn released_bucket_swings_with_constant_energy_and_a_slack_drag_rope() {
    let run = release(1e-3, 1e-11);
    let e0 = run.energy(0);
    let drift = (0..run.len()).map(|k| (run.energy(k) - e0).abs()).fold(0.0, f64::max);
    let kmax = run.kinetic_energy.iter().copied().fold(0.0, f64::max);
    let range = |f: &dyn Fn(usize) -> f64| {
        (0..run.len()).map(f).fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)))
    };
    let q5 = range(&|k| run.q(k)[1]);
    let q6 = range(&|k| run.q(k)[2].to_degrees());
    let th = range(&|k| run.tensions(k)[0]);
    let td = range(&|k| run.tensions(k)[1]);
    let period = q6_period(&run);
    eprintln!(
        "release: period {period:.5} s, q5 {:.4}..{:.4} rad, q6 {:.2}..{:.2} deg, T_h {:.1}..{:.1} kN, T_d {:.1}..{:.1} kN, energy drift {drift:.2e} J of largest T {kmax:.1} J, max|G| {:.1e}",
        q5.0, q5.1, q6.0, q6.1, th.0 / 1e3, th.1 / 1e3, td.0 / 1e3, td.1 / 1e3, run.max_drift()
    );
    for i in &run.intervals {
        eprintln!("release interval: {} from {:.6} to {:?}", i.name, i.t_start, i.t_end);
    }
    assert!(drift < 1e-9 * kmax, "{drift:e} of {kmax}");
    assert!((period - 5.03).abs() < 0.01, "{period}");
    assert!(th.0 > 0.0, "the hoist rope stays taut");
    let slack: Vec<_> = run.intervals.iter().filter(|i| &*i.name == "drag_taut").collect();
    assert!(!slack.is_empty() && slack.iter().all(|i| i.t_end.is_some()));
    // the same intervals on a coarser grid, to the location tolerance and the integration's
    let coarse = release(1e-2, 1e-11);
    let c: Vec<_> = coarse.intervals.iter().filter(|i| &*i.name == "drag_taut").collect();
    assert_eq!(c.len(), slack.len());
    for (a, b) in c.iter().zip(&slack) {
        assert!(
            (a.t_start - b.t_start).abs() < 1e-7 && (a.t_end.unwrap() - b.t_end.unwrap()).abs() < 1e-7,
            "{a:?} vs {b:?}"
        );
    }
}
