//! Dependent constraints and undetermined coordinates, against hand-derived truth.
// Index loops mirror the formulas (x_j, row i) in these checks.
#![allow(clippy::needless_range_loop)]

use dragline_testkit::diag_models;

use diag_models::{Circle, Crank, Extra, FourBar, Linear};
use dragline_core::{diagnose, diagnose_solved, DiagOptions, LsqOptions, Mechanism};

fn fourbar(crank: Crank, extra: Extra) -> FourBar {
    FourBar { a: 0.05, b: 0.20, c: 0.15, d: 0.18, crank, extra, guess: vec![] }
}

const DRIVEN: Crank = Crank::Driven { omega: 2.0 * std::f64::consts::PI };

/// (a) loop.x repeated, scaled by 2, as a third constraint: named, with coefficient 2, at any
/// configuration (on or off the manifold), no solve needed.
#[test]
fn scaled_duplicate_is_found_at_any_configuration() {
    let m = fourbar(DRIVEN, Extra::ScaledX(2.0));
    let mut worst_coef: f64 = 0.0;
    let mut worst_fit: f64 = 0.0;
    let mut count = 0;
    for k in 0..40 {
        let x = k as f64;
        // arbitrary configurations, mostly far off the loop
        let q = [(1.3 * x).sin() * 3.0, (0.7 * x + 0.4).cos() * 3.0];
        let t = 0.037 * x;
        // skip the four-bar's own singular set (coupler and rocker parallel)
        if (q[0] - q[1]).sin().abs() < 0.05 {
            continue;
        }
        count += 1;
        let d = diagnose(&m, &q, t, &[], &DiagOptions::default()).unwrap();
        assert_eq!(d.rank, 2, "{d}");
        assert_eq!(d.dependent_names(), ["loop.x2"], "{d}");
        let dep = &d.dependent[0];
        assert_eq!(dep.index, 2);
        let names: Vec<&str> = dep.combination.iter().map(|t| t.name.as_str()).collect();
        assert_eq!(names, ["loop.x", "loop.y"]);
        worst_coef = worst_coef
            .max((dep.combination[0].coefficient - 2.0).abs())
            .max(dep.combination[1].coefficient.abs());
        worst_fit = worst_fit.max(dep.fit_residual);
        assert!(d.undetermined.is_empty(), "{d}");
    }
    assert!(count > 30);
    assert!(worst_coef < 1e-12, "coefficient error {worst_coef:e}");
    assert!(worst_fit < 1e-14, "fit residual {worst_fit:e}");
    eprintln!("(a) {count} configurations: coefficient error {worst_coef:.2e}, fit {worst_fit:.2e}");
}

/// A general combination and a zero row on a linear model: r2 = 3 r0 - 2 r1 is named with
/// (3, -2); the zero row r3 depends on nothing; r4, independent, is not named.
#[test]
fn linear_combination_and_zero_row() {
    let r0 = [1.0, 2.0, 0.0, -1.0];
    let r1 = [0.5, -1.0, 4.0, 2.0];
    let r2: Vec<f64> = (0..4).map(|j| 3.0 * r0[j] - 2.0 * r1[j]).collect();
    let r3 = [0.0; 4];
    let r4 = [0.0, 0.0, 1.0, 7.0];
    let a: Vec<f64> = [&r0[..], &r1, &r2, &r3, &r4].concat();
    let lin = Linear::new(5, 4, a, vec![0.0; 5]);
    let d = diagnose(&lin, &[0.0; 4], 0.0, &[], &DiagOptions::default()).unwrap();
    assert_eq!(d.rank, 3);
    assert_eq!(d.dependent_names(), ["r2", "r3"], "{d}");
    let c = &d.dependent[0].combination;
    assert_eq!(c.len(), 2);
    assert!((c[0].coefficient - 3.0).abs() < 1e-13, "{d}");
    assert!((c[1].coefficient + 2.0).abs() < 1e-13, "{d}");
    assert!(d.dependent[1].combination.is_empty());
    assert_eq!(d.dependent[1].fit_residual, 0.0);
    // 4 unknowns, rank 3: a one-dimensional null space
    assert_eq!(d.null_space.len(), 1);
    eprintln!("{d}");
}

/// The four-bar's two loop equations plus the law of cosines for the distance they imply, with
/// the crank free (3 x 3): a point on the loop, and a guess near it.
fn cosine_model() -> (FourBar, [f64; 3], [f64; 3]) {
    let m = fourbar(Crank::Free, Extra::LawOfCosines);
    let t2 = 0.7;
    let [t3, t4] = m.closed_form(t2);
    let on = [t2, t3, t4];
    let guess = [t2 + 0.03, t3 - 0.02, t4 + 0.025];
    (m, on, guess)
}

/// (b) Off the manifold J is regular (barely); on it the rank drops to 2 and `closure` is named,
/// with the coefficients the derivation gives: on the loop, grad g3 = -2 b (cos th3 grad g1 +
/// sin th3 grad g2).
#[test]
fn law_of_cosines_is_dependent_on_the_manifold_only() {
    let (m, _, guess) = cosine_model();
    let opts = DiagOptions::default().with_lsq(LsqOptions::default().with_tol(1e-13));
    let off = diagnose(&m, &guess, 0.0, &[], &opts).unwrap();
    assert_eq!(off.rank, 3, "{off}");
    assert!(off.dependent.is_empty(), "{off}");
    assert!(off.undetermined.is_empty(), "{off}");
    let off_ratio = off.sigma_min / off.singular_values[0];
    assert!(off_ratio < 1e-2, "barely regular: {off_ratio:e}");

    let on = diagnose_solved(&m, &guess, 0.0, &[], &opts).unwrap();
    let report = on.solve.as_ref().unwrap();
    assert!(on.max_residual < 1e-12, "{on}");
    assert_eq!(on.rank, 2, "{on}");
    assert_eq!(on.dependent_names(), ["closure"], "{on}");
    let th3 = on.q[1];
    let c = &on.dependent[0].combination;
    let want = [-2.0 * m.b * th3.cos(), -2.0 * m.b * th3.sin()];
    let coef_err = (c[0].coefficient - want[0]).abs().max((c[1].coefficient - want[1]).abs());
    assert!(coef_err < 1e-10, "{coef_err:e}\n{on}");
    assert!(on.dependent[0].fit_residual < 1e-12, "{on}");
    // the solved configuration closes the loop (closed form at the solved crank angle)
    let [t3, t4] = m.closed_form(on.q[0]);
    let pos_err = (on.q[1] - t3).abs().max((on.q[2] - t4).abs());
    assert!(pos_err < 1e-10, "{pos_err:e}");

    // the null space is the mechanism's motion, (1, w3, w4) for a unit crank rate
    let (t2, t3, t4) = (on.q[0], on.q[1], on.q[2]);
    let w3 = m.a * (t4 - t2).sin() / (m.b * (t3 - t4).sin());
    let w4 = m.a * (t3 - t2).sin() / (m.c * (t3 - t4).sin());
    let norm = (1.0 + w3 * w3 + w4 * w4).sqrt();
    let mut motion = [1.0 / norm, w3 / norm, w4 / norm];
    let big = motion.iter().copied().fold(0.0, |a: f64, x| if x.abs() > a.abs() { x } else { a });
    if big < 0.0 {
        motion.iter_mut().for_each(|x| *x = -*x);
    }
    assert_eq!(on.undetermined_names(), ["theta2", "theta3", "theta4"]);
    assert_eq!(on.null_space.len(), 1);
    let v = &on.null_space[0].components;
    let null_err = (0..3).map(|j| (v[j].value - motion[j]).abs()).fold(0.0, f64::max);
    assert!(null_err < 1e-9, "{null_err:e}\n{on}");
    eprintln!(
        "(b) off: sigma_min/sigma_max = {off_ratio:.2e}; on after {} iterations: max|G| = {:.2e}, \
         coefficient error {coef_err:.2e}, fit {:.2e}, null-vector error {null_err:.2e}",
        report.iterations, on.max_residual, on.dependent[0].fit_residual
    );
    let text = on.to_string();
    assert!(text.contains("closure = "), "{text}");
    assert!(text.contains("undetermined coordinates: theta2, theta3, theta4"), "{text}");
    eprintln!("{text}");
}

/// One equation in two unknowns: the null space is the circle's tangent and names both.
#[test]
fn underdetermined_circle_names_both_coordinates() {
    let m = Circle { r: 1.0 };
    let d = diagnose(&m, &[0.6, 0.8], 0.0, &[], &DiagOptions::default()).unwrap();
    assert_eq!(d.rank, 1);
    assert!(d.dependent.is_empty());
    assert_eq!(d.undetermined_names(), ["x", "y"]);
    assert_eq!(d.null_space.len(), 1);
    let v = &d.null_space[0].components;
    // tangent (-y, x) = (-0.8, 0.6), sign chosen so the largest component is positive
    assert!((v[0].value - 0.8).abs() < 1e-15 && (v[1].value + 0.6).abs() < 1e-15, "{d}");
    // 1 x 2: the only singular value is |J| = 2
    assert!((d.singular_values[0] - 2.0).abs() < 1e-15);
}

/// A coordinate in no equation: exactly that one is named, with the null vector e_s.
#[test]
fn coordinate_in_no_equation_is_the_only_one_named() {
    let m = fourbar(DRIVEN, Extra::UnusedCoord);
    assert_eq!(m.dims().n, 3);
    let t = 0.3;
    let [t3, t4] = m.closed_form(2.0 * std::f64::consts::PI * t);
    let d = diagnose(&m, &[t3, t4, 5.0], t, &[], &DiagOptions::default()).unwrap();
    assert_eq!(d.rank, 2);
    assert!(d.full_rank());
    assert!(d.dependent.is_empty());
    assert_eq!(d.undetermined_names(), ["s"], "{d}");
    assert_eq!(d.null_space.len(), 1);
    let v = &d.null_space[0].components;
    assert_eq!(v.len(), 1);
    assert_eq!(v[0].name, "s");
    assert!((v[0].value - 1.0).abs() < 1e-15);
}
