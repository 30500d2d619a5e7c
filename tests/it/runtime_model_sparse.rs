//! The run-time evaluator on a large generated model reports J's sparsity pattern, and the
//! pattern's values are J's entries (against the dense J and central finite differences).

use dragline::{Mechanism, Model, PATTERN_THRESHOLD};

use dragline_testkit::ladder;

#[test]
fn a_large_model_reports_its_pattern_and_values() {
    let stages = 100;
    let model = Model::from_source("ladder.loop", &ladder::source(stages)).unwrap();
    let d = model.dims();
    let (n, m) = (d.n, d.m);
    assert_eq!((n, m), (2 * stages, 2 * stages));
    assert!(n * m > PATTERN_THRESHOLD);
    let pattern = model.jacobian_pattern().expect("a large model has a pattern").to_vec();
    // each loop's two equations touch at most three coordinates (previous rocker, coupler,
    // rocker): a banded J
    assert!(pattern.len() <= 6 * stages, "{} entries", pattern.len());
    let mut seen = vec![false; n * m];
    for &(i, j) in &pattern {
        assert!(!seen[i as usize * n + j as usize], "duplicate entry ({i}, {j})");
        seen[i as usize * n + j as usize] = true;
    }

    let q: Vec<f64> = (0..n).map(|k| 0.3 + 0.01 * k as f64 + 0.2 * (k as f64).sin()).collect();
    let t = 0.4;
    let mut dense = vec![0.0; n * m];
    model.jacobian(&q, t, &[], &mut dense);
    let mut values = vec![f64::NAN; pattern.len()];
    model.jacobian_values(&q, t, &[], &mut values);
    for (k, &(i, j)) in pattern.iter().enumerate() {
        assert_eq!(values[k], dense[i as usize * n + j as usize], "entry ({i}, {j})");
    }
    // everything outside the pattern is exactly zero
    for (idx, &v) in dense.iter().enumerate() {
        if !seen[idx] {
            assert_eq!(v, 0.0, "entry ({}, {}) outside the pattern", idx / n, idx % n);
        }
    }
    let (mut g, mut g2) = (vec![0.0; m], vec![0.0; m]);
    let mut values2 = vec![0.0; pattern.len()];
    model.residual_jacobian_values(&q, t, &[], &mut g, &mut values2);
    model.residual(&q, t, &[], &mut g2);
    assert_eq!(g, g2);
    assert_eq!(values, values2);

    // J against central differences of G
    let h = 1e-6;
    let (mut gp, mut gm) = (vec![0.0; m], vec![0.0; m]);
    let mut worst = 0.0f64;
    for j in 0..n {
        let mut qp = q.clone();
        qp[j] += h;
        let mut qm = q.clone();
        qm[j] -= h;
        model.residual(&qp, t, &[], &mut gp);
        model.residual(&qm, t, &[], &mut gm);
        for i in 0..m {
            let fd = (gp[i] - gm[i]) / (2.0 * h);
            worst = worst.max((fd - dense[i * n + j]).abs());
        }
    }
    assert!(worst < 1e-8, "J vs finite differences: {worst:e}");
}

#[test]
fn a_small_model_stays_dense() {
    let model = Model::from_source("ladder.loop", &ladder::source(3)).unwrap();
    assert!(model.jacobian_pattern().is_none());
}

#[test]
fn newton_on_the_loaded_model_uses_the_sparse_lu() {
    use dragline::{Backend, BackendChoice, Newton, NewtonOptions};
    let stages = 100;
    let model = Model::from_source("ladder.loop", &ladder::source(stages)).unwrap();
    let t = 0.3;
    let mut roots = Vec::new();
    for choice in [BackendChoice::Auto, BackendChoice::Force(Backend::FaerDense)] {
        let mut newton = Newton::with_backend(&model, choice).unwrap();
        let mut q: Vec<f64> =
            (0..2 * stages).map(|k| if k % 2 == 1 { ladder::theta(t)[0] + 0.02 } else { 0.02 }).collect();
        newton.solve(&model, &mut q, t, &[], &NewtonOptions::default()).unwrap();
        for (k, x) in q.iter().enumerate() {
            let exact = if k % 2 == 1 { ladder::theta(t)[0] } else { 0.0 };
            assert!((x - exact).abs() < 1e-10, "{choice:?}: q[{k}] = {x}, closed form {exact}");
        }
        roots.push((newton.backend(), q));
    }
    assert_eq!(roots[0].0, Backend::FaerSparse);
    assert!(roots[0].1.iter().zip(&roots[1].1).all(|(a, b)| (a - b).abs() < 1e-10));
}
