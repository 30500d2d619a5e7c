//! Run-time domain errors point at the `.loop` source: the operation, its argument, and the
//! line:col of the expression it came from, also when it fails inside a derivative.

use dragline::Model;

fn failure(src: &str, q: &[f64], t: f64) -> String {
    let model = Model::from_source("m.loop", src).unwrap_or_else(|e| panic!("{e}"));
    model.check_domain(q, &vec![0.0; q.len()], t, &[]).map(|f| f.to_string()).unwrap_or_default()
}

#[test]
fn each_domain_error_names_its_place() {
    let cases = [
        (
            "mechanism m\ncoord x\nconstraint c: sqrt(x) = 1\n",
            -4.0,
            "m.loop:3:15: error: sqrt of -4 in `sqrt(x)`",
        ),
        (
            "mechanism m\ncoord x\nconstraint c: x + ln(x - 1) = 0\n",
            0.5,
            "m.loop:3:19: error: ln of -0.5 in `ln(x - 1)`",
        ),
        (
            "mechanism m\ncoord x\nconstraint c: asin(2 * x) = 0\n",
            0.75,
            "m.loop:3:15: error: asin of 1.5 in `asin(2 * x)`",
        ),
        (
            "mechanism m\ncoord x\n\nconstraint c: acos(x) = 0\n",
            -3.0,
            "m.loop:4:15: error: acos of -3 in `acos(x)`",
        ),
        (
            "mechanism m\ncoord x\nconstraint c: 1 / (x - 2) = 1\n",
            2.0,
            "m.loop:3:15: error: division by 0 in `1 / (x - 2)`",
        ),
        (
            "mechanism m\ncoord x\nconstraint c: exp(x) = 1\n",
            800.0,
            "m.loop:3:15: error: exp of 800 in `exp(x)`",
        ),
    ];
    for (src, x, expected) in cases {
        let got = failure(src, &[x], 0.0);
        assert!(got.starts_with(expected), "{src}: got `{got}`");
        assert!(got.contains("evaluating G at t = 0 s"), "{got}");
    }
}

#[test]
fn derivatives_inherit_the_place_of_what_they_differentiate() {
    // d/dx sqrt(x) = 1 / (2 sqrt(x)) divides by zero at x = 0 where sqrt(x) itself is fine
    let got = failure("mechanism m\ncoord x\nlet r = sqrt(x)\nconstraint c: r = 0\n", &[0.0], 0.0);
    assert!(got.starts_with("m.loop:3:9: error: division by 0 in `sqrt(x)` (evaluating J"), "{got}");
    // through a time-driven input: G_t of sqrt(s(t))
    let src = "mechanism m\ncoord x\ninput s(t) = 1 - t\nconstraint c: x = sqrt(s)\n";
    let got = failure(src, &[0.0], 1.0);
    assert!(got.starts_with("m.loop:4:19: error: division by 0 in `sqrt(s)` (evaluating G_t"), "{got}");
}

#[test]
fn a_healthy_state_has_no_failure() {
    assert_eq!(failure("mechanism m\ncoord x\nconstraint c: sqrt(x) = 1\n", &[4.0], 0.0), "");
}

mod generated {
    dragline::mechanism!(
        source = r#"
mechanism roots
coord x = 4
input s(t) = 2 - t
constraint c: sqrt(x) + x * sqrt(s) = 2
"#
    );
}

#[test]
fn generated_checked_functions_name_the_place_too() {
    let m = generated::Roots::default();
    // where everything is defined, the checked function gives exactly the fast one's values
    assert_eq!(m.residual_checked(&[4.0], 0.5, &[]), Ok(m.residual(&[4.0], 0.5, &[])));
    assert_eq!(m.gamma_checked(&[4.0], &[0.3], 0.5, &[]), Ok(m.gamma(&[4.0], &[0.3], 0.5, &[])));
    let e = m.residual_checked(&[-1.0], 0.5, &[]).unwrap_err();
    assert_eq!(e.to_string(), "<inline>:5:15: error: sqrt of -1 in `sqrt(x)` (t = 0.5 s, q = [-1.0])");
    // past t = 2 the input's square root leaves its domain; at t = 2 its derivative divides by 0
    let e = m.residual_checked(&[4.0], 2.5, &[]).unwrap_err();
    assert_eq!((e.op, e.at, e.expr, e.t), ("sqrt", "<inline>:5:29", "sqrt(s)", 2.5));
    let e = m.g_t_checked(&[4.0], 2.0, &[]).unwrap_err();
    assert_eq!((e.op, e.expr), ("div", "sqrt(s)"));
}
