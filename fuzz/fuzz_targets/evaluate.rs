//! Bytes split at the first NUL into a model source and numbers. The source is compiled
//! (through `dragline::Model::from_source`, which also compiles every tape); if it compiles,
//! tapes of G, J (and every other derived quantity) are evaluated at a state decoded from the
//! number bytes, with `Tape::eval` and `Tape::eval_checked`. Must never panic; where the
//! checked evaluation succeeds the two must give the same values; `Model::check_domain` must
//! report the same first failure as the checked tapes do.
//!
//! Number encoding, one value per tag byte (`tag % 4`):
//! 0: the next 8 bytes as a little-endian `f64` (any bit pattern, NaN and infinities too);
//! 1: the next 2 bytes as an `i16`, divided by 64 (small, exact values, zero among them);
//! 2: the next byte indexes a table of special values;
//! 3: the default (the coordinate's guess for `q`, 0 otherwise).
//! When the bytes run out every remaining value is its default.
//! Order: t, q[0..n], qd[0..n], then [value, d1, d2] of every supplied input.
#![no_main]

use dragline::LoadError;
use dragline_lang::symbolic::graph::Id;
use dragline_lang::evaluator::tape::{DomainError, Env, Tape};
use libfuzzer_sys::fuzz_target;

const SPECIAL: [f64; 16] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    std::f64::consts::FRAC_PI_2,
    std::f64::consts::PI,
    -std::f64::consts::PI,
    1e-300,
    1e300,
    f64::MAX,
    f64::MIN_POSITIVE,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::NAN,
    5e-324,
];

struct Numbers<'a>(&'a [u8]);

impl Numbers<'_> {
    fn take<const N: usize>(&mut self) -> Option<[u8; N]> {
        if self.0.len() < N {
            self.0 = &[];
            return None;
        }
        let (head, rest) = self.0.split_at(N);
        self.0 = rest;
        head.try_into().ok()
    }

    fn next(&mut self, default: f64) -> f64 {
        let Some([tag]) = self.take::<1>() else { return default };
        match tag % 4 {
            0 => self.take::<8>().map_or(default, f64::from_le_bytes),
            1 => self.take::<2>().map_or(default, |b| i16::from_le_bytes(b) as f64 / 64.0),
            2 => self.take::<1>().map_or(default, |[b]| SPECIAL[b as usize % SPECIAL.len()]),
            _ => default,
        }
    }
}

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

fn tape(g: &dragline_lang::symbolic::graph::Graph, roots: &[Id], what: &str) -> Tape {
    Tape::compile(g, roots).unwrap_or_else(|e| panic!("Tape::compile({what}) failed on a compiled model: {e}"))
}

fuzz_target!(|data: &[u8]| {
    let split = data.iter().position(|&b| b == 0).unwrap_or(data.len());
    let (src, nums) = data.split_at(split);
    let nums = nums.get(1..).unwrap_or(&[]);
    let Ok(src) = std::str::from_utf8(src) else { return };

    let model = match dragline::Model::from_source("fuzz.loop", src) {
        Ok(model) => model,
        Err(LoadError::Internal(why)) => panic!("internal error on a compiled model: {why}"),
        Err(_) => return,
    };
    let compiled = model.compiled();
    let m = &compiled.model;
    let d = &compiled.derived;
    let g = &m.graph;
    let params: Vec<f64> = m.params.iter().map(|p| p.default).collect();
    let n = m.n();

    // defaults for q: the coordinates' guesses (they depend on parameters only)
    let guesses: Vec<Id> = m.coords.iter().map(|c| c.guess).collect();
    let guess_tape = tape(g, &guesses, "guesses");
    let no_inputs = vec![[0.0; 3]; m.inputs.len()];
    let env0 = Env { q: &[], qd: &[], t: 0.0, params: &params, inputs: &no_inputs };
    let mut regs = Vec::new();
    let mut guess = vec![0.0; n];
    guess_tape.eval(&env0, &mut regs, &mut guess);

    let mut numbers = Numbers(nums);
    let t = numbers.next(0.0);
    let q: Vec<f64> = guess.iter().map(|&g0| numbers.next(g0)).collect();
    let qd: Vec<f64> = (0..n).map(|_| numbers.next(0.0)).collect();
    let mut inputs = vec![[0.0; 3]; m.inputs.len()];
    let mut u = Vec::new();
    for (i, input) in m.inputs.iter().enumerate() {
        if matches!(input.kind, dragline_lang::semantics::model::InputKind::Supplied { .. }) {
            let v = [numbers.next(0.0), numbers.next(0.0), numbers.next(0.0)];
            inputs[i] = v;
            u.push(v);
        }
    }
    let env = Env { q: &q, qd: &qd, t, params: &params, inputs: &inputs };

    let both: Vec<Id> = d.residual.iter().chain(&d.jacobian).copied().collect();
    let input_roots: Vec<Id> = d.inputs.iter().flatten().copied().collect();
    // the order of `Model::check_domain` first, then the rest
    let quantities: [(&str, &[Id]); 12] = [
        ("G", &d.residual),
        ("J", &d.jacobian),
        ("G_t", &d.g_t),
        ("G_tt", &d.g_tt),
        ("gamma", &d.gamma),
        ("points", &d.points),
        ("outputs", &d.outputs),
        ("G+J", &both),
        ("J_t", &d.j_t),
        ("point_velocities", &d.point_velocities),
        ("bounds", &d.bounds),
        ("inputs", &input_roots),
    ];
    let mut first_failure: Option<(&str, DomainError)> = None;
    let mut regs2 = Vec::new();
    for (k, (what, roots)) in quantities.iter().enumerate() {
        let tp = tape(g, roots, what);
        assert_eq!(tp.num_outputs(), roots.len());
        let mut fast = vec![0.0; tp.num_outputs()];
        let mut checked = vec![0.0; tp.num_outputs()];
        tp.eval(&env, &mut regs, &mut fast);
        match tp.eval_checked(&env, &mut regs2, &mut checked) {
            Ok(()) => {
                for (i, (a, b)) in fast.iter().zip(&checked).enumerate() {
                    assert!(same(*a, *b), "{what}[{i}]: eval gives {a:?}, eval_checked gives {b:?}");
                }
            }
            Err(e) => {
                let _ = g.node(e.node); // the reported node exists (panics otherwise)
                if k < 7 && first_failure.is_none() {
                    first_failure = Some((what, e));
                }
            }
        }
    }

    // Model::check_domain evaluates the first seven quantities in the same order
    let reported = model.check_domain(&q, &qd, t, &u);
    match (first_failure, reported) {
        (None, None) => {}
        (Some((what, e)), Some(f)) => {
            assert_eq!(what, f.quantity, "check_domain names another quantity");
            assert_eq!(e.op, f.op, "check_domain names another operation");
            assert!(same(e.arg, f.arg), "check_domain argument {} vs {}", f.arg, e.arg);
            let _ = f.to_string();
        }
        (a, b) => panic!("checked tapes say {a:?}, check_domain says {b:?}"),
    }
});
