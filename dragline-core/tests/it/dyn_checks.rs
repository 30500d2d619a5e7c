//! The hand dynamic models against finite differences (`dyn_check`), a planted error caught,
//! the typed errors of the dynamics solvers and their allocation-free steps.

use dragline_core::baumgarte::{DopriOptions, Method};
use dragline_core::dynamics::{
    inverse_dynamics, simulate, DynDims, Dynamics, DynamicsError, InverseOptions, SimStart, SimulateOptions,
};
use dragline_core::{track, Describe, Dims, Mechanism, NoInputs, TimeGrid, TrackOptions};
use dragline_testkit::counting_alloc::count;
use dragline_testkit::dyn_check::dyn_check;
use dragline_testkit::dyn_models::classic::{free_fourbar, slider_crank, SLIDER_CRANK};
use dragline_testkit::dyn_models::dragline::{digging, release_start, released};
use dragline_testkit::dyn_models::pendulum::PointPendulum;

#[test]
fn every_hand_model_passes_the_finite_difference_checks() {
    let qd = [0.3, -0.7, 0.45, -1.1, 0.8];
    let cases: Vec<(&str, Box<dyn Dynamics>, Vec<f64>)> = vec![
        ("pendulum", Box::new(PointPendulum::<2> { mass: 2.0, len: 1.5, g: 9.81 }), vec![0.6, -1.2]),
        ("spherical", Box::new(PointPendulum::<3> { mass: 2.0, len: 1.5, g: 9.81 }), vec![0.6, 0.3, -1.2]),
        ("fourbar", Box::new(free_fourbar()), vec![1.0, 0.3, 1.4]),
        ("slider_crank", Box::new(slider_crank(SLIDER_CRANK)), vec![0.7, -0.2, 0.42]),
        ("digging", Box::new(digging(false)), vec![0.01, 0.31, -0.33, 74.0, 76.0]),
        ("release", Box::new(released()), vec![0.01, 0.31, -0.33, 75.0, 75.0]),
    ];
    for (name, m, q) in cases {
        let n = q.len();
        let e = dyn_check(&*m, &q, &qd[..n], 0.3, &[], 1e-5);
        eprintln!("{name}: {e:?}");
        assert!(e.max() < 1e-6, "{name}: {e:?}");
    }
}

/// The digging model with its mass matrix 0.1 % too large in one entry.
struct Planted(dragline_testkit::dyn_models::chain::ChainModel);
impl Describe for Planted {}
impl Mechanism for Planted {
    fn dims(&self) -> Dims {
        self.0.dims()
    }
    fn residual(&self, q: &[f64], t: f64, u: &[[f64; 3]], g: &mut [f64]) {
        self.0.residual(q, t, u, g)
    }
    fn jacobian(&self, q: &[f64], t: f64, u: &[[f64; 3]], j: &mut [f64]) {
        self.0.jacobian(q, t, u, j)
    }
    fn g_t(&self, q: &[f64], t: f64, u: &[[f64; 3]], o: &mut [f64]) {
        self.0.g_t(q, t, u, o)
    }
    fn g_tt(&self, q: &[f64], t: f64, u: &[[f64; 3]], o: &mut [f64]) {
        self.0.g_tt(q, t, u, o)
    }
    fn j_t(&self, q: &[f64], t: f64, u: &[[f64; 3]], o: &mut [f64]) {
        self.0.j_t(q, t, u, o)
    }
    fn gamma(&self, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]], o: &mut [f64]) {
        self.0.gamma(q, qd, t, u, o)
    }
}
impl Dynamics for Planted {
    fn dynamic_dims(&self) -> DynDims {
        DynDims::new()
    }
    fn mass_matrix(&self, q: &[f64], t: f64, u: &[[f64; 3]], m: &mut [f64]) {
        self.0.mass_matrix(q, t, u, m);
        m[6] *= 1.001; // M[q5][q5]
    }
    fn velocity_terms(&self, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]], h: &mut [f64]) {
        self.0.velocity_terms(q, qd, t, u, h)
    }
    fn applied_forces(&self, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]], f: &mut [f64]) {
        self.0.applied_forces(q, qd, t, u, f)
    }
    fn kinetic_energy(&self, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]]) -> f64 {
        self.0.kinetic_energy(q, qd, t, u)
    }
    fn potential_energy(&self, q: &[f64], t: f64, u: &[[f64; 3]]) -> f64 {
        self.0.potential_energy(q, t, u)
    }
}

#[test]
fn a_planted_mass_matrix_error_is_caught() {
    let e = dyn_check(
        &Planted(digging(false)),
        &[0.01, 0.31, -0.33, 74.0, 76.0],
        &[0.3, -0.7, 0.45, -1.1, 0.8],
        0.0,
        &[],
        1e-5,
    );
    assert!(e.mass > 1e-5, "{e:?}");
}

fn pendulum_sim(p: PointPendulum<2>, q0: [f64; 2], opts: &SimulateOptions) -> Result<(), DynamicsError> {
    simulate(
        &p,
        &TimeGrid::new(0.0, 1.0, 1e-2),
        SimStart::AsGiven { q0: &q0, qd0: &[0.0, 0.0] },
        &mut NoInputs,
        opts,
    )
    .map(|_| ())
}

#[test]
fn typed_errors_name_the_time_and_the_cause() {
    let rk4 = SimulateOptions::default().with_method(Method::Rk4);
    // no mass: the accelerations have no pivot
    let e = pendulum_sim(PointPendulum { mass: 0.0, len: 1.0, g: 9.81 }, [0.6, -0.8], &rk4).unwrap_err();
    assert!(
        matches!(&e, DynamicsError::Singular { t, unknown } if *t == 0.0 && unknown.ends_with("''")),
        "{e}"
    );
    // at the pivot the rope's direction is 0 / 0
    let e = pendulum_sim(PointPendulum { mass: 1.0, len: 1.0, g: 9.81 }, [0.0, 0.0], &rk4).unwrap_err();
    assert!(matches!(&e, DynamicsError::NonFinite { t, what: "Jacobian", .. } if *t == 0.0), "{e}");
    assert!(e.to_string().contains("rope/x"), "{e}");
    // the step control gives up
    let tight = SimulateOptions::default().with_method(Method::DormandPrince(
        DopriOptions::default().with_tolerances(1e-16, 0.0).with_step_limits(1e-3, 1.0),
    ));
    let e = pendulum_sim(PointPendulum { mass: 1.0, len: 1.0, g: 9.81 }, [0.6, -0.8], &tight).unwrap_err();
    assert!(matches!(e, DynamicsError::StepTooSmall { .. }), "{e}");
    // bad settings and lengths, before any work
    let p = PointPendulum::<2> { mass: 1.0, len: 1.0, g: 9.81 };
    let e = simulate(
        &p,
        &TimeGrid::new(0.0, 1.0, 0.0),
        SimStart::AsGiven { q0: &[0.6, -0.8], qd0: &[0.0, 0.0] },
        &mut NoInputs,
        &rk4,
    );
    assert!(matches!(e, Err(DynamicsError::Grid { .. })));
    let e = simulate(
        &p,
        &TimeGrid::new(0.0, 1.0, 0.1),
        SimStart::AsGiven { q0: &[0.6], qd0: &[0.0, 0.0] },
        &mut NoInputs,
        &rk4,
    );
    assert!(matches!(e, Err(DynamicsError::Length { what: "q0", expected: 2, got: 1 })));
    let e = simulate(
        &p,
        &TimeGrid::new(0.0, 1.0, 0.1),
        SimStart::AsGiven { q0: &[0.6, -0.8], qd0: &[0.0, 0.0] },
        &mut NoInputs,
        &rk4.clone().with_gains(f64::NAN, 1.0),
    );
    assert!(matches!(e, Err(DynamicsError::Gains { .. })));
}

/// Allocations of a forward run of `steps` steps (records reserved up front).
fn forward_allocs(method: Method, steps: usize) -> usize {
    let m = released();
    let q0 = release_start();
    let opts = SimulateOptions::default().with_method(method);
    let grid = TimeGrid::new(0.0, steps as f64 * 1e-3, 1e-3);
    count(|| {
        simulate(&m, &grid, SimStart::AsGiven { q0: &q0, qd0: &[0.0; 5] }, &mut NoInputs, &opts).unwrap()
    })
    .0
}

#[test]
fn dynamics_steps_do_not_allocate() {
    for method in [Method::Rk4, Method::DormandPrince(DopriOptions::default())] {
        let (a, b) = (forward_allocs(method, 100), forward_allocs(method, 1000));
        eprintln!("forward {method:?}: {a} allocations for 100 steps, {b} for 1000");
        assert_eq!(a, b);
    }
    let m = digging(false);
    let inverse = |steps: usize| {
        let grid = TimeGrid::new(0.0, steps as f64 * 1e-3, 1e-3);
        let traj = track(&m, &grid, &m.guess.clone(), &mut NoInputs, &TrackOptions::default())
            .into_result()
            .unwrap();
        count(|| inverse_dynamics(&m, &traj, &mut NoInputs, &InverseOptions::default()).unwrap()).0
    };
    // 0.2 s and 0.4 s both cross nothing (face_contact is violated from the start to 0.53 s)
    let (a, b) = (inverse(200), inverse(400));
    eprintln!("inverse: {a} allocations for 200 points, {b} for 400");
    assert_eq!(a, b);
}
