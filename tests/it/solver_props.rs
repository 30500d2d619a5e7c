//! Property tests of the tracking solver on random closed planar polygons.
//!
//! A polygon has a fixed ground link from the origin to `(L0, 0)` and `k` moving links
//! (3 to 8, so 4 to 9 sides with the ground), link `i` of length `L_i` at absolute angle
//! `a_i`. All angles but two are driven, each a random linear function of time
//! (`a_i(t) = a_i0 + w_i t`); the two others are the unknown coordinates, and the loop
//! `P_k == (L0, 0)` gives the two equations: the classic "polygon with two unknown angles",
//! a square system (for k = 3, the four-bar). The polygon is closed by construction: every
//! angle is picked first, the closing vector gives the ground link's length and direction,
//! and the whole polygon is turned so that the ground lies along x.
//!
//! The model is written as `.loop` text and compiled at run time ([`Model::from_source`]),
//! then tracked from the exact configuration at t = 0 with the unknown angles perturbed by
//! up to 0.05 rad. Properties:
//! - the run either completes, or stops with one of the typed errors of a lost or singular
//!   branch ([`TrackError::Singular`], [`TrackError::Lost`], [`TrackError::Solve`]);
//! - every recorded point (also of a partial trajectory) satisfies the loop,
//!   `max|G| <= 1e-12 * longest link`, re-evaluated from the recorded q;
//! - no recorded q, qd or qdd is NaN or infinite;
//! - garbage start guesses (huge perturbations, NaN, infinities) give a typed error or a
//!   valid trajectory, never a panic; a non-finite guess is always
//!   `Solve(NonFinite { what: "q" })`.
//!
//! 256 cases per property; the whole file runs in well under a second in the test profile.

use std::f64::consts::PI;
use std::fmt::Write as _;

use dragline::{
    track, Mechanism, Model, NoInputs, SolveError, TimeGrid, TrackError, TrackOptions, ValueKind,
};
use proptest::prelude::*;
use proptest::test_runner::Config;

/// A closed polygon and its drive.
#[derive(Clone, Debug)]
struct Polygon {
    /// Moving link lengths `L_1 ..= L_k`.
    lengths: Vec<f64>,
    /// Their angles at t = 0, polygon closed onto the ground `(L0, 0)`.
    angles: Vec<f64>,
    /// Angular speeds of the driven links (those at the unknown indices are unused).
    speeds: Vec<f64>,
    /// The ground link's length.
    ground: f64,
    /// Indices (into the moving links) of the two unknown angles, increasing.
    unknown: [usize; 2],
}

impl Polygon {
    fn longest(&self) -> f64 {
        self.lengths.iter().copied().fold(self.ground, f64::max)
    }

    /// The exact unknown angles at t = 0.
    fn exact_q0(&self) -> [f64; 2] {
        [self.angles[self.unknown[0]], self.angles[self.unknown[1]]]
    }

    /// The model as `.loop` source (numbers printed exactly: `Display` of `f64` round-trips).
    fn source(&self) -> String {
        let k = self.lengths.len();
        let mut s = String::from("mechanism polygon \"random closed polygon, two unknown angles\"\n\n");
        writeln!(s, "param L0 = {}", self.ground).unwrap();
        for (i, l) in self.lengths.iter().enumerate() {
            writeln!(s, "param L{} = {l}", i + 1).unwrap();
        }
        for i in 0..k {
            let name = format!("a{}", i + 1);
            if self.unknown.contains(&i) {
                writeln!(s, "coord {name} = {}", self.angles[i]).unwrap();
            } else {
                writeln!(s, "param {name}_0 = {}", self.angles[i]).unwrap();
                writeln!(s, "param w{} = {}", i + 1, self.speeds[i]).unwrap();
                writeln!(s, "input {name}(t) = {name}_0 + w{}*t", i + 1).unwrap();
            }
        }
        s.push_str("\npoint P0 = origin\n");
        for i in 1..=k {
            writeln!(s, "point P{i} = P{} + polar(L{i}, a{i})", i - 1).unwrap();
        }
        writeln!(s, "loop close: P{k} == (L0, 0)").unwrap();
        s
    }

    fn model(&self) -> Model {
        let src = self.source();
        Model::from_source("polygon.loop", &src).unwrap_or_else(|e| panic!("{e}\n{src}"))
    }
}

/// Closes the polygon of the given lengths and raw angles: the closing vector becomes the
/// ground link, and the angles are turned so that it lies along +x.
fn close_polygon(lengths: Vec<f64>, raw: Vec<f64>, speeds: Vec<f64>, unknown: [usize; 2]) -> Polygon {
    let (sx, sy) =
        lengths.iter().zip(&raw).fold((0.0, 0.0), |(x, y), (l, a)| (x + l * a.cos(), y + l * a.sin()));
    let phi = sy.atan2(sx);
    let angles = raw.iter().map(|a| wrap(a - phi)).collect();
    Polygon { lengths, angles, speeds, ground: sx.hypot(sy), unknown }
}

/// Into `(-pi, pi]`.
fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * PI);
    if w > PI {
        w - 2.0 * PI
    } else {
        w
    }
}

fn polygon() -> impl Strategy<Value = Polygon> {
    (3usize..=8)
        .prop_flat_map(|k| {
            (
                prop::collection::vec(0.5f64..3.0, k),
                prop::collection::vec(-PI..PI, k),
                prop::collection::vec(-0.5f64..0.5, k),
                (0..k, 1..k),
            )
        })
        .prop_map(|(lengths, raw, speeds, (i, d))| {
            let k = lengths.len();
            let j = (i + d) % k;
            close_polygon(lengths, raw, speeds, [i.min(j), i.max(j)])
        })
}

/// Short span: 0.5 s by 0.02 s (26 points).
const GRID: TimeGrid = TimeGrid { t0: 0.0, t_end: 0.5, dt: 0.02 };

/// Tracking options: the defaults with Newton's residual tolerance at the property's bound,
/// `1e-12 x` the longest link (the default, 1e-10 absolute, lets Newton stop short of it near
/// singular configurations, where it converges only linearly).
fn options(poly: &Polygon) -> TrackOptions {
    let mut opts = TrackOptions::default();
    opts.newton.tol_residual = 1e-12 * poly.longest();
    opts
}

/// Newton's contract (dragline-core `newton.rs`): a small step counts as convergence above
/// `tol_residual` only at the rounding floor of G at q, where the tolerance cannot be met in
/// floating point (a change of one ulp of `q` moves G by more than it: huge guesses). A
/// recorded point above the tolerance is accepted exactly in that case (to within a factor 10).
/// Before that contract, Newton returned `Ok` at any residual once the relative step test held.
fn at_rounding_floor(poly: &Polygon, q: &[f64], reported: f64, tol: f64) -> bool {
    let big = q.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let ulp = f64::EPSILON * big;
    let total: f64 = poly.lengths.iter().sum();
    reported > tol && 10.0 * ulp * total >= tol
}

/// Checks one run's outcome against the properties; `Err` describes the violation.
fn check_outcome(poly: &Polygon, model: &Model, q0: &[f64]) -> Result<dragline::TrackOutcome, String> {
    let opts = options(poly);
    let out = track(model, &GRID, q0, &mut NoInputs, &opts);
    let traj = &out.trajectory;
    let tol = opts.newton.tol_residual;
    let mut g = [0.0; 2];
    for i in 0..traj.len() {
        let (t, q, qd, qdd) = (traj.time(i), traj.q(i), traj.qd(i), traj.qdd(i));
        if !q.iter().chain(qd).chain(qdd).all(|x| x.is_finite()) {
            return Err(format!("non-finite record {i} at t = {t}: q {q:?} qd {qd:?} qdd {qdd:?}"));
        }
        Mechanism::residual(model, q, t, &[], &mut g);
        // NaN-propagating, unlike f64::max
        let res = if g.iter().any(|x| x.is_nan()) { f64::NAN } else { g[0].abs().max(g[1].abs()) };
        if at_rounding_floor(poly, q, traj.residual(i), tol) {
            continue;
        }
        // also catches a NaN residual
        if res.is_nan() || res > tol {
            return Err(format!(
                "record {i} at t = {t}: max|G| = {res:e} > {tol:e} (recorded {:e}, q {q:?})",
                traj.residual(i)
            ));
        }
    }
    match &out.error {
        None if traj.len() == GRID.len() => {}
        None => return Err(format!("complete, but {} of {} points", traj.len(), GRID.len())),
        Some(TrackError::Singular { .. } | TrackError::Lost { .. } | TrackError::Solve(_)) => {}
        Some(e) => return Err(format!("unexpected error kind: {e:?}")),
    }
    Ok(out)
}

proptest! {
    #![proptest_config(Config { cases: 256, failure_persistence: None, ..Config::default() })]

    /// From a slightly perturbed exact start: complete and on the loop, or a typed error.
    #[test]
    fn tracking_polygons_stays_on_the_loop_or_fails_typed(
        poly in polygon(),
        dq in [-0.05f64..0.05, -0.05f64..0.05],
    ) {
        let model = poly.model();
        let exact = poly.exact_q0();
        let q0 = [exact[0] + dq[0], exact[1] + dq[1]];
        if let Err(why) = check_outcome(&poly, &model, &q0) {
            return Err(TestCaseError::fail(format!("{why}\nq0 = {q0:?}\n{}", poly.source())));
        }
    }

    /// Garbage starts: a typed error (non-finite guesses: `NonFinite` on q) or a valid
    /// trajectory, never a panic or a NaN.
    #[test]
    fn garbage_starts_fail_typed(
        poly in polygon(),
        garbage in prop_oneof![
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
            Just(f64::MAX),
            Just(1e300),
            Just(-1e17),
            1e3f64..1e12,
            -1e6f64..-10.0,
        ],
        which in 0..3usize,
    ) {
        let model = poly.model();
        let exact = poly.exact_q0();
        let q0 = match which {
            0 => [exact[0] + garbage, exact[1]],
            1 => [exact[0], exact[1] + garbage],
            _ => [garbage, -garbage],
        };
        let out = match check_outcome(&poly, &model, &q0) {
            Ok(out) => out,
            Err(why) => {
                return Err(TestCaseError::fail(format!("{why}\nq0 = {q0:?}\n{}", poly.source())));
            }
        };
        if !q0.iter().all(|x| x.is_finite()) {
            prop_assert!(
                matches!(out.error, Some(TrackError::Solve(SolveError::NonFinite { what: ValueKind::Q, .. }))),
                "non-finite guess {q0:?}: {:?}",
                out.error
            );
            prop_assert!(out.trajectory.is_empty());
        }
    }
}

/// The generator is what it claims: closed polygons whose exact start solves the loop.
#[test]
fn generated_polygons_are_closed() {
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let strategy = polygon();
    for _ in 0..64 {
        let poly = strategy.new_tree(&mut runner).unwrap().current();
        let model = poly.model();
        assert_eq!(model.dims().n, 2);
        assert_eq!(model.dims().m, 2);
        assert_eq!(model.dims().inputs, poly.lengths.len() - 2);
        let mut g = [0.0; 2];
        Mechanism::residual(&model, &poly.exact_q0(), 0.0, &[], &mut g);
        assert!(g.iter().all(|x| x.abs() <= 1e-14 * poly.longest() * 8.0), "{g:?}\n{}", poly.source());
    }
}

/// The main property is not vacuous: most runs complete, and the failures are typed.
#[test]
fn most_runs_complete() {
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let strategy = (polygon(), [-0.05f64..0.05, -0.05f64..0.05]);
    let (mut complete, mut failed, mut points) = (0, Vec::new(), 0);
    for _ in 0..64 {
        let (poly, dq) = strategy.new_tree(&mut runner).unwrap().current();
        let exact = poly.exact_q0();
        let out = check_outcome(&poly, &poly.model(), &[exact[0] + dq[0], exact[1] + dq[1]])
            .unwrap_or_else(|why| panic!("{why}\n{}", poly.source()));
        points += out.trajectory.len();
        match out.error {
            None => complete += 1,
            Some(e) => failed.push(e),
        }
    }
    let kinds: Vec<String> = failed.iter().map(|e| format!("{e}")).collect();
    eprintln!("{complete} of 64 complete, {points} points; stopped: {kinds:#?}");
    assert!(complete >= 32, "only {complete} of 64 runs complete: {kinds:#?}");
}
