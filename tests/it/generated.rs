//! Every shipped model through the macro: its generated finite-difference test module runs
//! here, and the generated code must agree with the run-time evaluator to 1e-12 (relative).

use dragline::{Mechanism, Model, PointSolver};

pub(crate) mod gen {
    dragline::mechanism!("models/fourbar.loop");
    dragline::mechanism!("models/slider_crank.loop");
    dragline::mechanism!("models/dragline_paper.loop");
    dragline::mechanism!(
        source = r#"
mechanism keyword_names "Rust keywords as parameter names"
param type = 2
param match = 0.5
coord x = 1
coord y = 0.3
constraint c1: x - type * cos(y) = 0
constraint c2: y - match * x / 10 = 0
"#
    );
}

const KEYWORD_NAMES: &str = r#"
mechanism keyword_names "Rust keywords as parameter names"
param type = 2
param match = 0.5
coord x = 1
coord y = 0.3
constraint c1: x - type * cos(y) = 0
constraint c2: y - match * x / 10 = 0
"#;

/// Rust keywords as names are raw fields (`r#type`) and agree with the evaluator, also
/// after a change through the field and by name.
#[test]
fn keyword_parameters_generated_agree_with_evaluator() {
    let mut evaluator = Model::from_source("keywords.loop", KEYWORD_NAMES).unwrap_or_else(|e| panic!("{e}"));
    agree(&gen::KeywordNames::default(), &evaluator);
    let mut changed = gen::KeywordNames::default();
    assert_eq!(changed.params_mut().r#type, 2.0);
    changed.params_mut().r#type = 3.0;
    evaluator.set_param("type", 3.0).unwrap();
    agree(&changed, &evaluator);
}

/// Small models forced into the large model's layout (J as its nonzeros, outputs written
/// through `&mut`), so that layout is checked on every construct the shipped models use.
mod sparse {
    dragline::mechanism!("models/dragline_paper.loop", jacobian = "sparse");
    dragline::mechanism!("models/dragline_swing.loop", jacobian = "sparse");
    dragline::mechanism!("models/cable_robot.loop", jacobian = "sparse");
    dragline::mechanism!(
        source = r#"
mechanism supplied_drive "a supplied input and a parameter-only angle"
param r = 0.3
param phase = 20 deg
input s(t) supplied
coord x = 0.5
coord y = 0.2
constraint c1: x + r * cos(y + phase) - s = 0
constraint c2: y - r * sin(x - 2 * phase) + s^2 / 10 = 0
output sum = x + y
bound 0 <= x <= 2
"#,
        jacobian = "sparse"
    );
}

/// splitmix64 in [-1, 1).
fn rand(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    2.0 * ((z >> 11) as f64 / (1u64 << 53) as f64) - 1.0
}

fn close(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1e-300) || (a - b).abs() < 1e-300
}

/// One quantity to compare: its name, length, and how to evaluate it.
type Case<'a> = (&'static str, usize, Box<dyn Fn(&dyn Mechanism, &mut [f64]) + 'a>);

/// Compares every trait method of `a` and `b` at 25 random states.
fn agree(a: &dyn Mechanism, b: &dyn Mechanism) {
    let d = a.dims();
    assert_eq!(d, b.dims());
    let mut s = 42u64;
    let mut guess = vec![0.0; d.n];
    a.initial_guess(&mut guess);
    let mut guess_b = vec![0.0; d.n];
    b.initial_guess(&mut guess_b);
    assert_eq!(guess, guess_b);
    for _ in 0..25 {
        let q: Vec<f64> = guess.iter().map(|g| g + 0.5 * rand(&mut s)).collect();
        let qd: Vec<f64> = (0..d.n).map(|_| rand(&mut s)).collect();
        let t = 5.0 + 5.0 * rand(&mut s);
        let u: Vec<[f64; 3]> = (0..d.supplied).map(|_| [rand(&mut s), rand(&mut s), rand(&mut s)]).collect();
        let cases: Vec<Case> = vec![
            ("G", d.m, Box::new(|m, o| m.residual(&q, t, &u, o))),
            ("J", d.m * d.n, Box::new(|m, o| m.jacobian(&q, t, &u, o))),
            ("G_t", d.m, Box::new(|m, o| m.g_t(&q, t, &u, o))),
            ("G_tt", d.m, Box::new(|m, o| m.g_tt(&q, t, &u, o))),
            ("J_t", d.m * d.n, Box::new(|m, o| m.j_t(&q, t, &u, o))),
            ("gamma", d.m, Box::new(|m, o| m.gamma(&q, &qd, t, &u, o))),
            ("outputs", d.outputs, Box::new(|m, o| m.outputs(&q, t, &u, o))),
            ("bounds", d.bounds, Box::new(|m, o| m.bound_values(&q, t, &u, o))),
        ];
        let mut cases = cases;
        let square = d.m == d.n;
        if square && a.jacobian_pattern().is_none() {
            // the fused methods against the evaluator's defaults (the separate methods)
            let (m, n) = (d.m, d.n);
            let (q, qd, u) = (&q, &qd, &u);
            cases.push((
                "acceleration_terms",
                3 * m + m * n,
                Box::new(move |mech, o| {
                    let (g, rest) = o.split_at_mut(m);
                    let (j, rest) = rest.split_at_mut(m * n);
                    let (gt, gamma) = rest.split_at_mut(m);
                    mech.acceleration_terms(q, qd, t, u, g, j, gt, gamma);
                }),
            ));
            let mut jac = vec![0.0; n * n];
            b.jacobian(q, t, u, &mut jac);
            let mut lu = dragline::LinearSolver::new(n, None, dragline::BackendChoice::Auto).unwrap();
            if lu.factor(&jac, 1e-10).is_ok() {
                cases.push((
                    "velocity_acceleration",
                    2 * n,
                    Box::new(move |mech, o| {
                        let mut scratch = vec![0.0; n];
                        let (qd_out, qdd_out) = o.split_at_mut(n);
                        mech.velocity_acceleration(
                            q,
                            t,
                            u,
                            &mut |x| lu.solve_in_place(x, &mut scratch),
                            qd_out,
                            qdd_out,
                        );
                    }),
                ));
                for accepts in [true, false] {
                    // G and J, then qd and qdd only when the solver accepts (7.0: untouched)
                    cases.push((
                        if accepts { "tracking_terms" } else { "tracking_terms, declined" },
                        m + m * n + 2 * n + 1,
                        Box::new(move |mech, o| {
                            let (g, rest) = o.split_at_mut(m);
                            let (j, rest) = rest.split_at_mut(m * n);
                            let (qd_out, rest) = rest.split_at_mut(n);
                            let (qdd_out, flag) = rest.split_at_mut(n);
                            qd_out.fill(7.0);
                            qdd_out.fill(7.0);
                            let mut solver = Factoring {
                                lu: dragline::LinearSolver::new(n, None, dragline::BackendChoice::Auto)
                                    .unwrap(),
                                scratch: vec![0.0; n],
                                accepts,
                            };
                            let accepted = mech.tracking_terms(q, t, u, g, j, &mut solver, qd_out, qdd_out);
                            flag[0] = if accepted { 1.0 } else { 0.0 };
                        }),
                    ));
                }
            }
        }
        for (what, len, f) in &cases {
            let (mut x, mut y) = (vec![0.0; *len], vec![0.0; *len]);
            f(a, &mut x);
            f(b, &mut y);
            for k in 0..*len {
                assert!(
                    close(x[k], y[k]),
                    "{} {what}[{k}]: generated {} vs evaluator {}",
                    a.name(),
                    x[k],
                    y[k]
                );
            }
        }
        let (mut p, mut pb) = (vec![[0.0; 3]; d.points], vec![[0.0; 3]; d.points]);
        a.point_velocities(&q, &qd, t, &u, &mut p);
        b.point_velocities(&q, &qd, t, &u, &mut pb);
        a.points(&q, t, &u, &mut p);
        b.points(&q, t, &u, &mut pb);
        for (x, y) in p.iter().flatten().zip(pb.iter().flatten()) {
            assert!(close(*x, *y), "{} point: {x} vs {y}", a.name());
        }
    }
}

/// The solver side of `tracking_terms` in the test: factors J and accepts, or declines.
struct Factoring {
    lu: dragline::LinearSolver,
    scratch: Vec<f64>,
    accepts: bool,
}

impl PointSolver for Factoring {
    fn accept(&mut self, _g: &[f64], j_values: &[f64]) -> bool {
        self.accepts && self.lu.factor(j_values, 1e-10).is_ok()
    }

    fn solve(&mut self, b: &mut [f64]) {
        self.lu.solve_in_place(b, &mut self.scratch);
    }
}

fn load(path: &str) -> Model {
    Model::load(path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn fourbar_generated_agrees_with_evaluator() {
    agree(&gen::Fourbar::default(), &load("models/fourbar.loop"));
}

#[test]
fn slider_crank_generated_agrees_with_evaluator() {
    agree(&gen::SliderCrank::default(), &load("models/slider_crank.loop"));
}

#[test]
fn dragline_paper_generated_agrees_with_evaluator() {
    agree(&gen::DraglinePaper::default(), &load("models/dragline_paper.loop"));
}

/// The sparse layout agrees with the evaluator (dense J through the trait), and its values
/// are the dense J at the pattern, zero elsewhere.
fn sparse_agrees(a: &dyn Mechanism, b: &dyn Mechanism) {
    agree(a, b);
    let d = a.dims();
    let pattern = a.jacobian_pattern().expect("the sparse layout has a pattern");
    assert!(pattern.windows(2).all(|w| w[0] < w[1]));
    let mut q = vec![0.0; d.n];
    a.initial_guess(&mut q);
    let u: Vec<[f64; 3]> = (0..d.supplied).map(|k| [0.4 + k as f64, 0.1, -0.2]).collect();
    let (mut g, mut values, mut dense) =
        (vec![0.0; d.m], vec![0.0; pattern.len()], vec![f64::NAN; d.m * d.n]);
    a.residual_jacobian_values(&q, 0.7, &u, &mut g, &mut values);
    a.jacobian(&q, 0.7, &u, &mut dense);
    let mut rest = dense.clone();
    for (k, &(r, c)) in pattern.iter().enumerate() {
        let at = r as usize * d.n + c as usize;
        assert_eq!(values[k], dense[at]);
        rest[at] = 0.0;
    }
    assert!(rest.iter().all(|&x| x == 0.0), "{} nonzero off the pattern", a.name());
}

#[test]
fn sparse_layout_agrees_with_evaluator() {
    sparse_agrees(&sparse::DraglinePaper::default(), &load("models/dragline_paper.loop"));
    sparse_agrees(&sparse::DraglineSwing::default(), &load("models/dragline_swing.loop"));
    sparse_agrees(&sparse::CableRobot::default(), &load("models/cable_robot.loop"));
    let src = sparse::SuppliedDrive::default();
    let mut evaluator = Model::from_source("supplied.loop", SUPPLIED).unwrap_or_else(|e| panic!("{e}"));
    sparse_agrees(&src, &evaluator);
    // and through a parameter change (phase is cached: sin and cos of it, of 2 phase)
    let mut changed = sparse::SuppliedDrive::default();
    changed.params_mut().phase = 0.5;
    evaluator.set_param("phase", 0.5).unwrap();
    sparse_agrees(&changed, &evaluator);
}

const SUPPLIED: &str = r#"
mechanism supplied_drive "a supplied input and a parameter-only angle"
param r = 0.3
param phase = 20 deg
input s(t) supplied
coord x = 0.5
coord y = 0.2
constraint c1: x + r * cos(y + phase) - s = 0
constraint c2: y - r * sin(x - 2 * phase) + s^2 / 10 = 0
output sum = x + y
bound 0 <= x <= 2
"#;

#[test]
fn parameters_change_at_run_time() {
    let mut m = gen::Fourbar::default();
    let q = [0.3, 1.2];
    let before = m.residual(&q, 0.1, &[]);
    *m.params_mut().get_mut("a").unwrap() = 0.06;
    let after = m.residual(&q, 0.1, &[]);
    // closure.x = a cos(th2) + b cos(th3) - d - c cos(th4): changes by 0.01 cos(th2)
    let th2 = 2.0 * std::f64::consts::PI * 0.1;
    assert!((after[0] - before[0] - 0.01 * th2.cos()).abs() < 1e-15);
    assert!(m.params_mut().get_mut("nope").is_none());
}

/// The parameter cache (sin and cos of the boom angle q2, L5 + L6, ...) follows every way of
/// changing the parameters: the guard, `set_params` and `with_params` all agree with the
/// evaluator given the same values.
#[test]
fn the_parameter_cache_is_never_stale() {
    let mut evaluator = load("models/dragline_paper.loop");
    evaluator.set_param("q2", 0.7).unwrap();
    evaluator.set_param("L5", 40.0).unwrap();

    let mut guarded = gen::DraglinePaper::default();
    guarded.params_mut().q2 = 0.7;
    *guarded.params_mut().get_mut("L5").unwrap() = 40.0;
    agree(&guarded, &evaluator);

    let mut p = *gen::DraglinePaper::new().params();
    (p.q2, p.L5) = (0.7, 40.0);
    let mut set = gen::DraglinePaper::default();
    set.set_params(p);
    agree(&set, &evaluator);
    agree(&gen::DraglinePaper::with_params(p), &evaluator);
    assert_eq!(set, gen::DraglinePaper::with_params(p));
    assert_ne!(set, gen::DraglinePaper::default());
}
