//! `equilibrium minimize V`, both forms, against independent truths: a pendulum hangs straight
//! down (determinant form), and a hanging chain of four equal links between two supports has
//! the discrete-catenary shape, equal steps of tan(angle) from link to link (Lagrange form).

use dragline::{Describe, Mechanism, Model, Newton, NewtonOptions};

fn solve(src: &str, q: &mut [f64]) -> Model {
    let model = Model::from_source("eq.loop", src).unwrap_or_else(|e| panic!("{e}"));
    let mut newton = Newton::new(&model).unwrap();
    newton.solve(&model, q, 0.0, &[], &NewtonOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    model
}

#[test]
fn a_pendulum_on_a_circle_hangs_straight_down() {
    // the bob (x, y) on a circle of radius 2 about (1, 3): one free degree of freedom
    let src = "mechanism pendulum\ncoord x = 1.5\ncoord y = 1.2\nconstraint rod: (x - 1)^2 + (y - 3)^2 = 4\nequilibrium minimize y\n";
    let mut q = [1.5, 1.2];
    let model = solve(src, &mut q);
    assert_eq!(model.dims().m, 2);
    assert!((q[0] - 1.0).abs() < 1e-12 && (q[1] - 1.0).abs() < 1e-12, "{q:?}");
}

#[test]
fn a_hanging_chain_takes_the_discrete_catenary_shape() {
    // four links of length 1 from (0, 0) to (3, 0): two free degrees of freedom, Lagrange form
    let src = r#"
mechanism chain
param l = 1
coord a1 = -0.6
coord a2 = -0.2
coord a3 = 0.2
coord a4 = 0.6
point P0 = origin
point P1 = P0 + polar(l, a1)
point P2 = P1 + polar(l, a2)
point P3 = P2 + polar(l, a3)
point P4 = P3 + polar(l, a4)
loop ends: P4 == (3, 0)
equilibrium hang: minimize y(P0 + P1) + y(P1 + P2) + y(P2 + P3) + y(P3 + P4)
"#;
    let model = Model::from_source("chain.loop", src).unwrap();
    let d = model.dims();
    assert_eq!((d.n, d.m), (6, 6), "4 angles and 2 multipliers; 2 loop rows and 4 stationarity rows");
    assert_eq!(model.coord_name(4), "lambda.ends.x");
    let mut q = vec![-0.6, -0.2, 0.2, 0.6, 0.0, 0.0];
    let model = solve(src, &mut q);
    let tan: Vec<f64> = q[..4].iter().map(|a| a.tan()).collect();
    let steps: Vec<f64> = tan.windows(2).map(|w| w[1] - w[0]).collect();
    for s in &steps {
        assert!((s - steps[0]).abs() < 1e-12, "tan steps {steps:?}");
    }
    // symmetric about the middle
    assert!((q[0] + q[3]).abs() < 1e-12 && (q[1] + q[2]).abs() < 1e-12, "{q:?}");
    let mut g = vec![0.0; 6];
    model.residual(&q, 0.0, &[], &mut g);
    assert!(g.iter().all(|r| r.abs() < 1e-12));
}
