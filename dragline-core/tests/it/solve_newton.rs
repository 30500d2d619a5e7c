//! Position (Newton) and velocity/acceleration solves at single configurations, against the
//! closed forms of `common`.

use std::f64::consts::PI;

use dragline_core::{
    BoundInfo, Describe, Dims, Kinematics, Mechanism, Newton, NewtonOptions, SolveError, ValueKind,
};
use dragline_testkit::hand::*;

fn crank_at(t: f64) -> (Hand<FourBar>, [f64; 3]) {
    let drive = Drive::linear(0.0, 2.0 * PI);
    (Hand::new(crank_rocker(drive)), drive.poly(t))
}

#[test]
fn converges_from_a_perturbed_guess_in_few_iterations() {
    let mut worst_q = 0.0_f64;
    let mut most_iter = 0;
    for k in 0..50 {
        let t = k as f64 / 50.0;
        let (m, th2) = crank_at(t);
        let truth = m.model.closed_form(th2);
        let mut q = [truth.q[0] + 0.2, truth.q[1] - 0.15];
        let mut newton = Newton::new(&m).unwrap();
        let rep = newton.solve(&m, &mut q, t, &[], &NewtonOptions::default()).unwrap();
        assert!(rep.residual <= 1e-10);
        assert!(rep.cond_estimate.is_finite() && rep.cond_estimate < 1e3, "{rep:?}");
        assert!(newton.lu().is_some());
        most_iter = most_iter.max(rep.iterations);
        for (x, y) in q.iter().zip(truth.q) {
            worst_q = worst_q.max(angle_diff(*x, y).abs());
        }
    }
    eprintln!("Newton from +-0.2 rad: worst |q - closed form| {worst_q:.1e}, max iterations {most_iter}");
    assert!(worst_q < 1e-12);
    assert!(most_iter <= 6);
}

#[test]
fn quadratic_convergence_and_zero_iterations_at_a_solution() {
    let (m, th2) = crank_at(0.37);
    let truth = m.model.closed_form(th2);
    let mut newton = Newton::new(&m).unwrap();
    let mut q = truth.q;
    let rep = newton.solve(&m, &mut q, 0.37, &[], &NewtonOptions::default()).unwrap();
    assert_eq!(rep.iterations, 0);
    // errors square each iteration: from 1e-2, three steps reach rounding
    let mut q = [truth.q[0] + 1e-2, truth.q[1] + 1e-2];
    let opts = NewtonOptions::default().with_tol_residual(1e-15);
    let rep = newton.solve(&m, &mut q, 0.37, &[], &opts).unwrap();
    assert!(rep.iterations <= 4, "{rep:?}");
}

#[test]
fn converges_on_the_step_when_the_residual_tolerance_is_unreachable() {
    let (m, th2) = crank_at(0.1);
    let truth = m.model.closed_form(th2);
    let mut q = [truth.q[0] + 0.05, truth.q[1] + 0.05];
    let opts = NewtonOptions::default().with_tol_residual(0.0);
    let rep = Newton::new(&m).unwrap().solve(&m, &mut q, 0.1, &[], &opts).unwrap();
    assert!(rep.residual < 1e-15 && rep.iterations < 10, "{rep:?}");
}

#[test]
fn line_search_recovers_from_poor_guesses() {
    // guesses up to ~1.5 rad off: Newton with line search reaches an assembly (G = 0, and
    // Freudenstein's equation holds) from every one that is not singular
    let (m, th2) = crank_at(0.6);
    let mut newton = Newton::new(&m).unwrap();
    let (mut solved, mut most_iter) = (0, 0);
    for i in 0..8 {
        for k in 0..8 {
            let mut q = [0.1 + 0.4 * i as f64, 0.2 + 0.4 * k as f64];
            match newton.solve(&m, &mut q, 0.6, &[], &NewtonOptions::default()) {
                Ok(rep) => {
                    let mut g = [0.0; 2];
                    m.residual(&q, 0.6, &[], &mut g);
                    assert!(g.iter().all(|x| x.abs() <= 1e-10), "{rep:?}");
                    assert!(m.model.freudenstein(th2[0], q[1]).abs() < 1e-9);
                    solved += 1;
                    most_iter = most_iter.max(rep.iterations);
                }
                Err(e) => assert!(matches!(e, SolveError::Singular { .. }), "{e:?}"),
            }
        }
    }
    eprintln!("poor guesses: {solved} of 64 solved, max iterations {most_iter}");
    assert!(solved >= 60, "{solved}");
}

#[test]
fn singular_start_gives_the_typed_error() {
    // crank-driven slider-crank with the rod vertical: the row d(closure.y)/dq = (l cos phi, 0)
    // vanishes and G != 0
    let sc = SliderCrank { r: 0.1, l: 0.3, drive: Drive::linear(0.0, 2.0 * PI) };
    let m = Hand::new(sc);
    let mut q = [PI / 2.0, 0.2];
    let err = Newton::new(&m).unwrap().solve(&m, &mut q, 0.25, &[], &NewtonOptions::default()).unwrap_err();
    match &err {
        SolveError::Singular { t, cond, col, coord } => {
            assert_eq!(*t, 0.25);
            assert!(*cond > 1e15, "{cond}");
            assert_eq!((*col, coord.as_str()), (1, "x"));
        }
        other => panic!("expected Singular, got {other:?}"),
    }
    let msg = err.to_string();
    eprintln!("{msg}");
    assert!(msg.starts_with("singular Jacobian at t = 0.2500 s (condition estimate"), "{msg}");
    assert!(msg.ends_with("in column x"), "{msg}");
}

#[test]
fn nan_gives_non_finite() {
    let (m, _) = crank_at(0.0);
    let mut newton = Newton::new(&m).unwrap();
    let mut q = [f64::NAN, 1.0];
    let err = newton.solve(&m, &mut q, 0.0, &[], &NewtonOptions::default()).unwrap_err();
    assert!(
        matches!(&err, SolveError::NonFinite { what: ValueKind::Q, index: 0, name, .. } if name == "theta3"),
        "{err:?}"
    );
    // a NaN parameter poisons G
    let bad = Hand::new(FourBar { b: f64::NAN, ..m.model });
    let mut q = [0.8, 1.5];
    let err =
        Newton::new(&bad).unwrap().solve(&bad, &mut q, 0.0, &[], &NewtonOptions::default()).unwrap_err();
    assert!(matches!(&err, SolveError::NonFinite { what: ValueKind::Residual, .. }), "{err:?}");
    eprintln!("{err}");
    assert!(err.to_string().contains("closure.x"));
}

#[test]
fn wrapping_keeps_angles_in_range() {
    let (m, th2) = crank_at(0.8);
    let truth = m.model.closed_form(th2);
    let mut newton = Newton::new(&m).unwrap();
    let guess = [truth.q[0] + 4.0 * PI + 0.1, truth.q[1] - 2.0 * PI - 0.05];
    // without wrapping Newton stays near the shifted guess
    let mut q = guess;
    newton.solve(&m, &mut q, 0.8, &[], &NewtonOptions::default()).unwrap();
    assert!((q[0] - (truth.q[0] + 4.0 * PI)).abs() < 1e-12, "{q:?} {:?}", truth.q);
    assert!((q[1] - (truth.q[1] - 2.0 * PI)).abs() < 1e-12, "{q:?} {:?}", truth.q);
    // wrapped into [-pi, pi) and [0, 2 pi)
    let opts = NewtonOptions::default().with_wrap(vec![(0, -PI, PI), (1, 0.0, 2.0 * PI)]);
    let mut q = guess;
    newton.solve(&m, &mut q, 0.8, &[], &opts).unwrap();
    assert!((-PI..PI).contains(&q[0]) && (0.0..2.0 * PI).contains(&q[1]), "{q:?}");
    for (x, y) in q.iter().zip(truth.q) {
        assert!(angle_diff(*x, y).abs() < 1e-12);
    }
}

#[test]
fn no_solution_and_iteration_limit_give_no_convergence() {
    // slider pushed past the dead centre x = r + l: no assembly exists
    let sd = SliderDriven { r: 0.1, l: 0.3, drive: Drive::linear(0.45, 0.0) };
    let m = Hand::new(sd);
    let mut q = [0.3, -0.1];
    let err = Newton::new(&m).unwrap().solve(&m, &mut q, 0.0, &[], &NewtonOptions::default()).unwrap_err();
    eprintln!("past the dead centre: {err}");
    assert!(
        matches!(err, SolveError::NoConvergence { residual, .. } if residual > 1e-3)
            || matches!(err, SolveError::Singular { .. }),
        "{err:?}"
    );
    // iteration limit
    let (m, th2) = crank_at(0.3);
    let truth = m.model.closed_form(th2);
    let mut q = [truth.q[0] + 0.3, truth.q[1] + 0.3];
    let opts = NewtonOptions::default().with_max_iter(1);
    let err = Newton::new(&m).unwrap().solve(&m, &mut q, 0.3, &[], &opts).unwrap_err();
    assert!(matches!(err, SolveError::NoConvergence { iterations: 1, .. }), "{err:?}");
    assert!(err.to_string().starts_with("Newton did not converge at t = 0.3000 s"));
}

#[test]
fn velocity_and_acceleration_match_the_closed_form() {
    // accelerating crank, so G_tt has both terms
    let drive = Drive::quadratic(0.4, 2.0 * PI, 5.0);
    for (label, m) in [
        ("computed", Hand::new(crank_rocker(drive))),
        ("supplied", Hand::new(crank_rocker(drive.supplied()))),
    ] {
        let mut kin = Kinematics::new(&m).unwrap();
        let mut worst = [0.0_f64; 2];
        for k in 0..40 {
            let t = k as f64 / 40.0;
            let u = u_at(m.model.drive, t);
            let truth = m.model.closed_form(drive.poly(t));
            let (mut qd, mut qdd) = ([0.0; 2], [0.0; 2]);
            let rep = kin.velocity_acceleration(&m, &truth.q, t, &u, &mut qd, &mut qdd).unwrap();
            assert!(rep.cond_estimate.is_finite() && rep.determinant != 0.0);
            for i in 0..2 {
                worst[0] = worst[0].max((qd[i] - truth.qd[i]).abs());
                worst[1] = worst[1].max((qdd[i] - truth.qdd[i]).abs());
            }
            // the separate solves agree with the combined one
            let (mut qd2, mut qdd2) = ([0.0; 2], [0.0; 2]);
            kin.velocity(&m, &truth.q, t, &u, &mut qd2).unwrap();
            kin.acceleration(&m, &truth.q, &qd2, t, &u, &mut qdd2).unwrap();
            assert_eq!((qd, qdd), (qd2, qdd2));
        }
        eprintln!("kinematics ({label}): worst |qd| err {:.1e}, |qdd| err {:.1e}", worst[0], worst[1]);
        assert!(worst[0] < 1e-11 && worst[1] < 1e-10);
    }
}

#[test]
fn kinematics_at_a_dead_centre_is_singular() {
    let sd = SliderDriven { r: 0.1, l: 0.3, drive: Drive::linear(0.4, 0.3) };
    let m = Hand::new(sd);
    let mut qd = [0.0; 2];
    let err = Kinematics::new(&m).unwrap().velocity(&m, &[0.0, 0.0], 0.0, &[], &mut qd).unwrap_err();
    assert!(matches!(err, SolveError::Singular { t: 0.0, .. }), "{err:?}");
}

/// A four-bar claiming an extra constraint row, for the square-system check.
struct Overdetermined(Hand<FourBar>);

impl Describe for Overdetermined {
    fn name(&self) -> &str {
        "overdetermined"
    }
    fn coord_name(&self, i: usize) -> &str {
        self.0.coord_name(i)
    }
    fn constraint_name(&self, i: usize) -> &str {
        self.0.constraint_name(i)
    }
    fn input_name(&self, i: usize) -> &str {
        self.0.input_name(i)
    }
    fn point_name(&self, i: usize) -> &str {
        self.0.point_name(i)
    }
    fn output_name(&self, i: usize) -> &str {
        self.0.output_name(i)
    }
    fn bound_info(&self, i: usize) -> BoundInfo<'_> {
        self.0.bound_info(i)
    }
    fn initial_guess(&self, q: &mut [f64]) {
        self.0.initial_guess(q)
    }
    fn coord_range(&self, i: usize) -> Option<(f64, f64)> {
        self.0.coord_range(i)
    }
}

impl Mechanism for Overdetermined {
    fn dims(&self) -> Dims {
        Dims { m: 3, ..self.0.dims() }
    }
    fn supplied_input(&self, k: usize) -> usize {
        self.0.supplied_input(k)
    }
    fn inputs(&self, t: f64, u: &[[f64; 3]], out: &mut [[f64; 3]]) {
        self.0.inputs(t, u, out)
    }
    fn residual(&self, _: &[f64], _: f64, _: &[[f64; 3]], _: &mut [f64]) {}
    fn jacobian(&self, _: &[f64], _: f64, _: &[[f64; 3]], _: &mut [f64]) {}
    fn g_t(&self, _: &[f64], _: f64, _: &[[f64; 3]], _: &mut [f64]) {}
    fn g_tt(&self, _: &[f64], _: f64, _: &[[f64; 3]], _: &mut [f64]) {}
    fn j_t(&self, _: &[f64], _: f64, _: &[[f64; 3]], _: &mut [f64]) {}
    fn gamma(&self, _: &[f64], _: &[f64], _: f64, _: &[[f64; 3]], _: &mut [f64]) {}
    fn points(&self, _: &[f64], _: f64, _: &[[f64; 3]], _: &mut [[f64; 3]]) {}
    fn point_velocities(&self, _: &[f64], _: &[f64], _: f64, _: &[[f64; 3]], _: &mut [[f64; 3]]) {}
    fn outputs(&self, _: &[f64], _: f64, _: &[[f64; 3]], _: &mut [f64]) {}
    fn bound_values(&self, _: &[f64], _: f64, _: &[[f64; 3]], _: &mut [f64]) {}
}

#[test]
fn non_square_systems_are_rejected() {
    let (m, _) = crank_at(0.0);
    let over = Overdetermined(m);
    let err = Newton::new(&over).unwrap_err();
    assert_eq!(err, SolveError::NotSquare { n: 2, m: 3 });
    assert!(Kinematics::new(&over).is_err());
    assert!(err.to_string().contains("3 constraints for 2 coordinates"));
    // also through a trait object
    let dynm: &dyn Mechanism = &over;
    assert!(Newton::new(dynm).is_err());
}
