//! The benchmarks' comparison implementations (`benches/references/mod.rs`) are correct: their
//! G and J agree with the generated code (hand-written and dual numbers to 1e-12, central finite
//! differences to 1e-6, the run-time evaluator to 1e-12), and the solvers reach the same
//! solutions on each. The benchmarks repeat these checks before timing.

#[path = "../benches/references/mod.rs"]
mod references;

use dragline::{Mechanism, Model, Newton};
use references::{
    gen, paper, CentralFd, FourbarDual, FourbarHand, PaperDual, PaperHand, PaperHandChecksAfter, Swapped,
};

const EXACT: f64 = 1e-12;
const FD: f64 = 1e-6;

fn paper_models() -> Vec<(&'static str, Box<dyn Mechanism>, f64)> {
    let base = gen::DraglinePaper::default;
    vec![
        ("hand", Box::new(Swapped { base: base(), alt: PaperHand }), EXACT),
        ("hand, checks after", Box::new(Swapped { base: base(), alt: PaperHandChecksAfter }), EXACT),
        ("fd", Box::new(Swapped { base: base(), alt: CentralFd { model: base() } }), FD),
        ("num-dual", Box::new(Swapped { base: base(), alt: PaperDual }), EXACT),
        ("runtime", Box::new(Model::load("models/dragline_paper.loop").unwrap()), EXACT),
    ]
}

fn fourbar_models() -> Vec<(&'static str, Box<dyn Mechanism>, f64)> {
    let base = gen::Fourbar::default;
    vec![
        ("hand", Box::new(Swapped { base: base(), alt: FourbarHand }), EXACT),
        ("fd", Box::new(Swapped { base: base(), alt: CentralFd { model: base() } }), FD),
        ("num-dual", Box::new(Swapped { base: base(), alt: FourbarDual }), EXACT),
        ("runtime", Box::new(Model::load("models/fourbar.loop").unwrap()), EXACT),
    ]
}

#[test]
fn folded_paper_constants_match_the_parameters() {
    let (k1, k2) = paper::k1_k2();
    assert!((k1 - paper::K1).abs() < 1e-13 && (k2 - paper::K2).abs() < 1e-13, "{k1} {k2}");
    let p = *gen::DraglinePaper::default().params();
    assert_eq!(p.q2, 32f64.to_radians());
    assert_eq!((p.L7, p.L8, p.L9 + p.L10), (paper::L8, paper::L8, paper::DUMP));
    assert_eq!((p.L5 + p.L6, p.L0), (91.4, 7.0));
}

#[test]
fn paper_references_agree_with_generated_code() {
    let reference = gen::DraglinePaper::default();
    let root = references::paper_root(&reference);
    let table2 = reference.initial_guess();
    for (name, alt, tol) in paper_models() {
        for center in [&root[..], &table2[..]] {
            references::check_gj(&reference, alt.as_ref(), center, 0.5, (0.0, 10.0), 200, tol)
                .unwrap_or_else(|e| panic!("{name}: {e}"));
        }
    }
}

#[test]
fn fourbar_references_agree_with_generated_code() {
    let reference = gen::Fourbar::default();
    let root = references::fourbar_root(&reference);
    for (name, alt, tol) in fourbar_models() {
        references::check_gj(&reference, alt.as_ref(), &root, 1.0, (0.0, 10.0), 200, tol)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

/// The finite-difference tolerance is not vacuous: the difference is well above rounding and
/// far below the tolerance.
#[test]
fn finite_differences_are_accurate_but_not_exact() {
    let reference = gen::DraglinePaper::default();
    let fd = Swapped { base: gen::DraglinePaper::default(), alt: CentralFd { model: reference.clone() } };
    let root = references::paper_root(&reference);
    let (_, worst_j) = references::check_gj(&reference, &fd, &root, 0.5, (0.0, 10.0), 200, FD).unwrap();
    assert!(worst_j > 1e-13 && worst_j < 1e-7, "{worst_j:e}");
}

#[test]
fn paper_root_is_the_documented_one() {
    let q = references::paper_root(&gen::DraglinePaper::default());
    let deg = q.map(f64::to_degrees);
    for (x, want) in deg.iter().zip([66.09, 48.80, -87.22]) {
        assert!((x - want).abs() < 0.01, "{deg:?}");
    }
}

/// Newton from the benchmark's perturbed guess converges on every implementation, to the same
/// root, in the same number of iterations give or take one.
#[test]
fn newton_reaches_the_same_root_on_every_implementation() {
    let reference = gen::DraglinePaper::default();
    let root = references::paper_root(&reference);
    let start = references::perturbed(root);
    let opts = references::newton_options();
    let solve = |m: &dyn Mechanism| {
        let mut q = start;
        let report = Newton::new(m).unwrap().solve(m, &mut q, 0.0, &[], &opts).unwrap();
        (q, report.iterations)
    };
    let (q_ref, it_ref) = solve(&reference);
    for (name, alt, _) in paper_models() {
        let (q, it) = solve(alt.as_ref());
        assert!(q.iter().zip(&q_ref).all(|(a, b)| (a - b).abs() < 1e-9), "{name}: {q:?} vs {q_ref:?}");
        assert!(it.abs_diff(it_ref) <= 1, "{name}: {it} iterations vs {it_ref}");
    }

    let reference = gen::Fourbar::default();
    let start = references::perturbed(references::fourbar_root(&reference));
    let solve = |m: &dyn Mechanism| {
        let mut q = start;
        Newton::new(m).unwrap().solve(m, &mut q, 0.0, &[], &opts).unwrap();
        q
    };
    let q_ref = solve(&reference);
    for (name, alt, _) in fourbar_models() {
        let q = solve(alt.as_ref());
        assert!(q.iter().zip(&q_ref).all(|(a, b)| (a - b).abs() < 1e-9), "{name}: {q:?} vs {q_ref:?}");
    }
}
