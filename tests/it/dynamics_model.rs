//! `dragline::Model`'s [`Dynamics`] for the shipped dynamic models, against finite differences
//! of its own energies, lengths and load powers (through the trait only, so the same checks
//! read any implementation).

use dragline::{Describe, Dynamics, Mechanism, Model};
use dragline_testkit::dyn_check::dyn_check;
use dragline_testkit::dyn_models::dragline::{digging, released};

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

/// Every quantity of `m` against differences (`dyn_check`: M as the Hessian of T in qd, h as
/// `(dM/dt) qd - dT/dq`, Q as `-dV/dq` plus the loads' virtual work, the ropes' gradients and
/// rates), and the fused terms against the separate ones.
fn check(m: &Model, t: f64) {
    let (q, qd) = state(m);
    let e = dyn_check(m, &q, &qd, t, &[], 1e-5);
    assert!(e.max() < 1e-6, "{e:?}");
    let n = m.dims().n;
    let (mut m1, mut h1, mut f1) = (vec![0.0; n * n], vec![0.0; n], vec![0.0; n]);
    m.mass_matrix(&q, t, &[], &mut m1);
    m.velocity_terms(&q, &qd, t, &[], &mut h1);
    m.applied_forces(&q, &qd, t, &[], &mut f1);
    let (mut m2, mut h2, mut f2) = (vec![0.0; n * n], vec![0.0; n], vec![0.0; n]);
    m.dynamic_terms(&q, &qd, t, &[], &mut m2, &mut h2, &mut f2);
    assert_eq!((m2, h2, f2), (m1, h1, f1));
}

/// One quantity read through the trait.
type Read<'a> = Box<dyn Fn(&dyn Dynamics) -> Vec<f64> + 'a>;

/// The symbolic derivation against the testkit's hand-written model of the same section 7
/// data (closed-form M, h, Q, rope lengths and gradients): equal to rounding at a state off the
/// constraints.
fn agrees_with_hand_model(m: &Model, hand: &dyn Dynamics, t: f64) {
    let n = m.dims().n;
    let (q, qd) = state(m);
    let pairs: [(&str, Read<'_>); 5] = [
        (
            "M",
            Box::new(|d: &dyn Dynamics| {
                let mut v = vec![0.0; n * n];
                d.mass_matrix(&q, t, &[], &mut v);
                v
            }),
        ),
        (
            "h",
            Box::new(|d: &dyn Dynamics| {
                let mut v = vec![0.0; n];
                d.velocity_terms(&q, &qd, t, &[], &mut v);
                v
            }),
        ),
        (
            "Q",
            Box::new(|d: &dyn Dynamics| {
                let mut v = vec![0.0; n];
                d.applied_forces(&q, &qd, t, &[], &mut v);
                v
            }),
        ),
        (
            "T, V",
            Box::new(|d: &dyn Dynamics| {
                vec![d.kinetic_energy(&q, &qd, t, &[]), d.potential_energy(&q, t, &[])]
            }),
        ),
        (
            "dl/dq, by rope name",
            Box::new(|d: &dyn Dynamics| {
                let r = d.dynamic_dims().ropes;
                let mut v = vec![0.0; r * n];
                d.rope_gradients(&q, t, &[], &mut v);
                let mut by_name: Vec<(&str, &[f64])> =
                    (0..r).map(|k| (d.rope(k).name, &v[k * n..(k + 1) * n])).collect();
                by_name.sort_by(|a, b| a.0.cmp(b.0));
                by_name.iter().flat_map(|(_, g)| g.iter().copied()).collect()
            }),
        ),
    ];
    for (what, f) in &pairs {
        let (a, b) = (f(m), f(hand));
        let scale = max_abs(&b).max(1.0);
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() <= 1e-10 * scale, "{what}: {a:?} vs {b:?}");
        }
    }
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
    agrees_with_hand_model(&m, &digging(false), 0.4);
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
    agrees_with_hand_model(&m, &released(), 0.0);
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
