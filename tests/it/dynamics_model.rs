//! `dragline::Model`'s [`Dynamics`] for the shipped dynamic models, against finite differences
//! of its own energies, lengths and load powers (through the trait only, so the same checks
//! read any implementation).

use dragline::{Describe, Dynamics, Mechanism, Model};

fn load(name: &str) -> Model {
    Model::load(format!("models/{name}.loop")).unwrap_or_else(|e| panic!("{e}"))
}

/// A state off the constraints, every velocity non-zero.
fn state(m: &Model) -> (Vec<f64>, Vec<f64>) {
    let n = m.dims().n;
    let mut q = vec![0.0; n];
    m.initial_guess(&mut q);
    let q = q.iter().enumerate().map(|(k, x)| x + 0.01 * (k as f64 + 1.0)).collect();
    let qd = (0..n).map(|k| 0.3 - 0.17 * k as f64).collect();
    (q, qd)
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn perturbed(q: &[f64], j: usize, s: f64) -> Vec<f64> {
    let mut a = q.to_vec();
    a[j] += s;
    a
}

/// Every quantity of `m` against differences: M as the Hessian of T in qd, h as
/// `(dM/dt) qd - dT/dq`, Q as `-dV/dq` plus the virtual work of the loads (their power at a
/// unit velocity), rope gradients and rates, and the fused terms against the separate ones.
fn check(m: &Model, t: f64) {
    let n = m.dims().n;
    let u: &[[f64; 3]] = &[];
    let (q, qd) = state(m);
    let mut mm = vec![0.0; n * n];
    m.mass_matrix(&q, t, u, &mut mm);
    let scale = max_abs(&mm);
    let s = 1e-2;
    for j in 0..n {
        for k in 0..n {
            let tk = |dj: f64, dk: f64| {
                let mut v = qd.clone();
                v[j] += dj;
                v[k] += dk;
                m.kinetic_energy(&q, &v, t, u)
            };
            let fd = (tk(s, s) - tk(s, -s) - tk(-s, s) + tk(-s, -s)) / (4.0 * s * s);
            assert!((fd - mm[j * n + k]).abs() <= 1e-7 * scale, "M[{j}][{k}] = {} vs {fd}", mm[j * n + k]);
        }
    }
    let eps = 1e-6;
    let mut h = vec![0.0; n];
    m.velocity_terms(&q, &qd, t, u, &mut h);
    let along = |s: f64| -> Vec<f64> { q.iter().zip(&qd).map(|(a, v)| a + s * v).collect() };
    let (mut mp, mut mn) = (vec![0.0; n * n], vec![0.0; n * n]);
    m.mass_matrix(&along(eps), t + eps, u, &mut mp);
    m.mass_matrix(&along(-eps), t - eps, u, &mut mn);
    let hs = max_abs(&h).max(1.0);
    for j in 0..n {
        let mdot: f64 = (0..n).map(|k| (mp[j * n + k] - mn[j * n + k]) / (2.0 * eps) * qd[k]).sum();
        let dtdq = (m.kinetic_energy(&perturbed(&q, j, eps), &qd, t, u)
            - m.kinetic_energy(&perturbed(&q, j, -eps), &qd, t, u))
            / (2.0 * eps);
        assert!((mdot - dtdq - h[j]).abs() <= 1e-6 * hs, "h[{j}] = {} vs {}", h[j], mdot - dtdq);
    }
    let dims = m.dynamic_dims();
    let mut f = vec![0.0; n];
    m.applied_forces(&q, &qd, t, u, &mut f);
    let fs = max_abs(&f);
    let mut powers = vec![0.0; dims.forces];
    for j in 0..n {
        let dv = (m.potential_energy(&perturbed(&q, j, eps), t, u)
            - m.potential_energy(&perturbed(&q, j, -eps), t, u))
            / (2.0 * eps);
        let mut unit = vec![0.0; n];
        unit[j] = 1.0;
        m.force_powers(&q, &unit, t, u, &mut powers);
        let work = -dv + powers.iter().sum::<f64>();
        assert!((work - f[j]).abs() <= 1e-7 * fs, "Q[{j}] = {} vs {work}", f[j]);
    }
    let r = dims.ropes;
    let (mut l, mut grad, mut rate) = (vec![0.0; r], vec![0.0; r * n], vec![0.0; r]);
    m.rope_gradients(&q, t, u, &mut grad);
    m.rope_rates(&q, &qd, t, u, &mut rate);
    for j in 0..n {
        let mut lp = vec![0.0; r];
        m.rope_lengths(&perturbed(&q, j, eps), t, u, &mut lp);
        m.rope_lengths(&perturbed(&q, j, -eps), t, u, &mut l);
        for k in 0..r {
            let fd = (lp[k] - l[k]) / (2.0 * eps);
            assert!((fd - grad[k * n + j]).abs() <= 1e-7, "rope {k}: dl/dq{j} = {} vs {fd}", grad[k * n + j]);
        }
    }
    for k in 0..r {
        let dot: f64 = (0..n).map(|j| grad[k * n + j] * qd[j]).sum();
        assert!((dot - rate[k]).abs() <= 1e-12 * dot.abs().max(1.0));
    }
    let (mut m2, mut h2, mut f2) = (vec![0.0; n * n], vec![0.0; n], vec![0.0; n]);
    m.dynamic_terms(&q, &qd, t, u, &mut m2, &mut h2, &mut f2);
    assert_eq!((m2, h2, f2), (mm, h, f));
}

#[test]
fn the_digging_model_is_dynamic_with_its_inputs_as_coordinates() {
    let m = load("dragline_dynamics");
    assert!(m.is_dynamic());
    let names: Vec<&str> = (0..m.dims().n).map(|i| m.coord_name(i)).collect();
    assert_eq!(names, ["q4", "q5", "q6", "q7", "q8"]);
    let rows: Vec<&str> = (0..m.dims().m).map(|i| m.constraint_name(i)).collect();
    assert_eq!(rows, ["closure.x", "closure.y", "face", "q7", "q8"]);
    let ropes: Vec<_> = (0..2).map(|k| m.rope(k)).collect();
    assert_eq!((ropes[0].name, ropes[0].row, ropes[1].name, ropes[1].row), ("hoist", 4, "drag", 3));
    assert_eq!(m.drive_row(0).map(|d| (d.row, d.du)), Some((3, -1.0)));
    let b = m.reaction_bound(2);
    assert_eq!((b.name, b.lower, b.upper), ("face_contact", Some(0.0), None));
    check(&m, 0.4);
}

#[test]
fn the_released_bucket_has_locked_ropes() {
    let m = load("dragline_release");
    let rows: Vec<&str> = (0..m.dims().m).map(|i| m.constraint_name(i)).collect();
    assert_eq!(rows, ["closure.x", "closure.y", "hoist", "drag"]);
    // at the start guesses the locked rows hold exactly
    let mut q = vec![0.0; 5];
    m.initial_guess(&mut q);
    let mut g = vec![0.0; 4];
    m.residual(&q, 0.0, &[], &mut g);
    assert!(g[2].abs() < 1e-12 && g[3].abs() < 1e-12, "{g:?}");
    check(&m, 0.0);
}

#[test]
fn a_kinematic_model_has_no_dynamics() {
    let m = load("dragline");
    assert!(!m.is_dynamic());
    let mut mm = vec![1.0; 9];
    m.mass_matrix(&[0.0; 3], 0.0, &[], &mut mm);
    assert_eq!(mm, vec![0.0; 9]);
    assert_eq!(m.dynamic_dims(), dragline::DynDims::new());
}
