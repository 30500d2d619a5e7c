//! Rows of G that reach many coordinates (a rope's closure: sums down the whole chain) get
//! their J row by reverse accumulation in `derive`; the values are forward mode's.

use dragline_lang::evaluator::tape::{Env, Tape};
use dragline_lang::quantity::Quantity;
use dragline_lang::symbolic::diff::jacobian;

/// A hoist rope of `n` segments hanging in equilibrium (the `dragline-family rope` model).
fn rope(n: usize) -> String {
    let mut s = format!(
        "mechanism rope \"test rope\"\nparam span = 30\nparam drop = 20\nparam L0 = 40\nparam v = 1\n\
         param mu = 1\ninput L(t) = L0 + v*t\nlet l = L / {n}\n"
    );
    for k in 1..=n {
        s += &format!("coord th{k} = {}\n", -1.1 + 0.01 * k as f64);
    }
    s += "point P0 = origin\n";
    for k in 1..=n {
        s += &format!("point P{k} = P{} + polar(l, th{k})\n", k - 1);
    }
    s += &format!("point bucket = (span, -drop)\nloop hoist: P{n} == bucket\n");
    let terms: Vec<String> = (1..=n).map(|k| format!("y(P{} + P{k})", k - 1)).collect();
    s += &format!("equilibrium hang: minimize mu*l/2*({})\n", terms.join(" + "));
    s
}

#[test]
fn wide_rows_agree_with_forward_mode() {
    let c = dragline_lang::compile(&rope(40)).expect("the rope compiles");
    let mut g = c.model.graph.clone();
    let n = c.model.n();
    let forward: Vec<_> = jacobian(&mut g, &c.derived[Quantity::Residual], n).into_iter().flatten().collect();
    let fast = Tape::compile(&g, &c.derived[Quantity::Jacobian]).unwrap();
    let slow = Tape::compile(&g, &forward).unwrap();
    let params: Vec<f64> = c.model.params.iter().map(|p| p.default).collect();
    let mut regs = Vec::new();
    let mut eval = |tape: &Tape, q: &[f64]| {
        let env = Env { q, qd: &[], t: 0.3, params: &params, inputs: &[] };
        let mut out = vec![0.0; tape.num_outputs()];
        tape.eval(&env, &mut regs, &mut out);
        out
    };
    for s in 0..5 {
        let q: Vec<f64> = (0..n).map(|k| ((k * 7 + s * 3) % 11) as f64 * 0.3 - 1.5).collect();
        let (a, b) = (eval(&fast, &q), eval(&slow, &q));
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() <= 1e-12 * (1.0 + y.abs()), "{x} vs {y}");
        }
        // the reverse rows really are used and really are nonzero
        assert!(a.iter().filter(|x| **x != 0.0).count() > 3 * n);
    }
}
