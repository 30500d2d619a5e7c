//! The tracker's fast path: Newton from a predicted point where every evaluation is one
//! [`Mechanism::tracking_terms`] call, which evaluates G, J, G_t and gamma as one block
//! around the solver's verdict and the two velocity solves. The evaluation that meets the
//! tolerances yields the velocity and acceleration too, so a tracking step evaluates the
//! sines and cosines of q once per Newton iterate, not once more for the kinematics.
//!
//! It drives the iteration core of [`Newton::solve`] (the [`iteration`](super::iteration)
//! module: the same verdicts on an iterate, with [`Memory::LastStep`]), takes full steps whose
//! |G|^2 passes the test [`Newton::solve`] makes of them, and declines everything else (a
//! non-finite value, a singular or ill-conditioned J, a step the line search would shorten, too
//! many steps): the caller then runs the full solve from the last good iterate, which reports
//! those cases with its usual errors.

use super::iteration::{decrease_limit, measure, Iteration, Memory, Path, Step, Verdict};
use super::{wrap_coordinates, Newton, NewtonOptions, NewtonReport, NewtonStop};
use crate::error::all_finite;
use crate::{Mechanism, PointSolver};

/// Full Newton steps the fast path takes before leaving a point to [`Newton::solve`].
const MAX_FAST_STEPS: usize = 8;

/// The outcome of [`Newton::track_point`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum TrackPoint {
    /// Converged: `q`, `qd` and `qdd` hold the solution and its kinematics; the factorization
    /// of J there is available as after a successful [`Newton::solve`].
    Solved(NewtonReport),
    /// Left to [`Newton::solve`] from `q` (the last iterate that was evaluated), after this many
    /// steps.
    Declined { iterations: usize },
}

impl Newton {
    /// Solves G(q, t) = 0 from the predicted `q` (wrapped first) by full Newton steps, each
    /// iterate evaluated by [`Mechanism::tracking_terms`]. It stops at the iterate that the core
    /// finds converged with a regular J whose condition estimate is at most `cond_limit`,
    /// applies the negligible polishing correction there to `q`, and writes the velocity and
    /// acceleration there into `qd` and `qdd`. When it declines, `qd` and `qdd` are unspecified.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn track_point<M: Mechanism + ?Sized>(
        &mut self,
        mech: &M,
        q: &mut [f64],
        t: f64,
        u: &[[f64; 3]],
        opts: &NewtonOptions,
        cond_limit: f64,
        qd: &mut [f64],
        qdd: &mut [f64],
    ) -> TrackPoint {
        // (a q that is not finite makes G so, which the judge declines)
        self.at_solution = false;
        wrap_coordinates(q, &opts.wrap);
        // the Newton steps to the current iterate, and the path there
        let (mut steps, mut path) = (0, Path::start(Memory::LastStep));
        // |G|^2 must not exceed this at the current iterate (the test of the step to it)
        let mut f_limit = f64::INFINITY;
        loop {
            let mut judge = Judge {
                iteration: &mut self.iteration,
                q: &*q,
                opts,
                cond_limit,
                f_limit,
                path,
                judged: Judged::NonFinite,
                residual: 0.0,
                f: 0.0,
                cond: 0.0,
            };
            let accepted = mech.tracking_terms(q, t, u, &mut self.g, &mut self.j, &mut judge, qd, qdd);
            let (judged, residual, f, cond_estimate) = (judge.judged, judge.residual, judge.f, judge.cond);
            let step = match judged {
                Judged::Accepted(stop) => {
                    if !(accepted && all_finite(qd) && all_finite(qdd)) {
                        return TrackPoint::Declined { iterations: steps };
                    }
                    move_by(q, &self.iteration.dq, &opts.wrap);
                    self.at_solution = true;
                    let report = NewtonReport { iterations: steps, residual, cond_estimate, stop };
                    return TrackPoint::Solved(report);
                }
                Judged::NoDecrease if path.last() == Step::Polish => {
                    // the polishing step did not decrease |G|^2 (near a singular J it may be
                    // noise): the iterate before stands as it is, evaluated once more
                    q.copy_from_slice(&self.q_trial);
                    (steps, path, f_limit) = (steps - 1, path.polish_undone(), f64::INFINITY);
                    continue;
                }
                Judged::Core(Verdict::Polish) => Step::Polish,
                Judged::Core(Verdict::Step { small: true }) => Step::Small,
                Judged::Core(Verdict::Step { small: false }) => Step::Full,
                _ => {
                    // the full solve takes over, from the iterate before a step (its line search
                    // shortens the step, its errors name the failure)
                    if path.last() != Step::None {
                        q.copy_from_slice(&self.q_trial);
                        return TrackPoint::Declined { iterations: steps - 1 };
                    }
                    return TrackPoint::Declined { iterations: steps };
                }
            };
            if steps == MAX_FAST_STEPS {
                return TrackPoint::Declined { iterations: steps };
            }
            f_limit = if step.tested(opts) { decrease_limit(f, 1.0) } else { f64::INFINITY };
            self.q_trial.copy_from_slice(q);
            move_by(q, &self.iteration.dq, &opts.wrap);
            (steps, path) = (steps + 1, path.took(step));
        }
    }
}

/// `q += dq`, wrapped.
#[inline]
fn move_by(q: &mut [f64], dq: &[f64], wrap: &[(usize, f64, f64)]) {
    for (x, d) in q.iter_mut().zip(dq) {
        *x += d;
    }
    wrap_coordinates(q, wrap);
}

/// What the judge made of an iterate.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Judged {
    /// G or J is not finite (or |G|^2 overflows): for the full solve.
    NonFinite,
    /// |G|^2 did not decrease as the step to the iterate demands.
    NoDecrease,
    /// The core's verdict, when it is not a solution with a regular J.
    Core(Verdict),
    /// A solution, but J's condition estimate exceeds the limit (or is NaN).
    IllConditioned,
    /// A solution with a regular, well-conditioned J, factored for the velocity solves; `dq`
    /// holds the correction to add to q (zero when there is none).
    Accepted(NewtonStop),
}

/// The verdict on an iterate inside [`Mechanism::tracking_terms`], and the solves with its J.
struct Judge<'a> {
    iteration: &'a mut Iteration,
    /// The iterate.
    q: &'a [f64],
    opts: &'a NewtonOptions,
    cond_limit: f64,
    /// |G|^2 must not exceed this.
    f_limit: f64,
    /// The path to the iterate.
    path: Path,
    judged: Judged,
    residual: f64,
    /// |G|^2.
    f: f64,
    cond: f64,
}

impl Judge<'_> {
    fn judge(&mut self, g: &[f64], j_values: &[f64]) -> Judged {
        // as `Newton::solve` measures a point: max |G_i| and |G|^2 (infinite when G or J is not
        // finite, or on overflow: left to the full solve either way)
        let (residual, f) = measure(g, j_values);
        (self.f, self.residual) = (f, residual);
        if !f.is_finite() {
            return Judged::NonFinite;
        }
        if f > self.f_limit {
            return Judged::NoDecrease;
        }
        let verdict = self.iteration.decide(self.path, self.q, g, j_values, residual, self.opts);
        // (a root with J singular too is for `Newton::solve` to report)
        let Verdict::Converged { stop, regular: true, correct } = verdict else {
            return Judged::Core(verdict);
        };
        if !correct {
            self.iteration.dq.fill(0.0);
        }
        self.cond = self.iteration.lu.condition_estimate_1norm();
        if self.cond <= self.cond_limit {
            Judged::Accepted(stop)
        } else {
            Judged::IllConditioned
        }
    }
}

impl PointSolver for Judge<'_> {
    fn accept(&mut self, g: &[f64], j_values: &[f64]) -> bool {
        self.judged = self.judge(g, j_values);
        matches!(self.judged, Judged::Accepted(_))
    }

    fn solve(&mut self, b: &mut [f64]) {
        self.iteration.lu.solve_in_place(b, &mut self.iteration.scratch);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{BoundInfo, Describe, Dims, Kinematics};

    /// x^2 + y^2 = (1 + t)^2 and y = sin x + 0.3 t: two roots, and J singular along the curve
    /// x + y cos x = 0, so starts around them meet full Newton steps and line searches.
    struct Crossing;

    impl Describe for Crossing {
        fn name(&self) -> &str {
            "crossing"
        }
        fn coord_name(&self, i: usize) -> &str {
            ["x", "y"][i]
        }
        fn constraint_name(&self, i: usize) -> &str {
            ["circle", "curve"][i]
        }
        fn input_name(&self, _: usize) -> &str {
            ""
        }
        fn point_name(&self, _: usize) -> &str {
            ""
        }
        fn output_name(&self, _: usize) -> &str {
            ""
        }
        fn bound_info(&self, _: usize) -> BoundInfo<'_> {
            unreachable!()
        }
        fn initial_guess(&self, q: &mut [f64]) {
            q.copy_from_slice(&[1.0, 1.0]);
        }
        fn coord_range(&self, _: usize) -> Option<(f64, f64)> {
            None
        }
    }

    impl Mechanism for Crossing {
        fn dims(&self) -> Dims {
            Dims { n: 2, m: 2, ..Dims::default() }
        }
        fn supplied_input(&self, _: usize) -> usize {
            0
        }
        fn inputs(&self, _: f64, _: &[[f64; 3]], _: &mut [[f64; 3]]) {}
        fn residual(&self, q: &[f64], t: f64, _: &[[f64; 3]], g: &mut [f64]) {
            g[0] = q[0] * q[0] + q[1] * q[1] - (1.0 + t) * (1.0 + t);
            g[1] = q[0].sin() - q[1] + 0.3 * t;
        }
        fn jacobian(&self, q: &[f64], _: f64, _: &[[f64; 3]], j: &mut [f64]) {
            j.copy_from_slice(&[2.0 * q[0], 2.0 * q[1], q[0].cos(), -1.0]);
        }
        fn g_t(&self, _: &[f64], t: f64, _: &[[f64; 3]], out: &mut [f64]) {
            out.copy_from_slice(&[-2.0 * (1.0 + t), 0.3]);
        }
        fn g_tt(&self, _: &[f64], _: f64, _: &[[f64; 3]], out: &mut [f64]) {
            out.copy_from_slice(&[-2.0, 0.0]);
        }
        fn j_t(&self, _: &[f64], _: f64, _: &[[f64; 3]], out: &mut [f64]) {
            out.fill(0.0);
        }
        fn gamma(&self, q: &[f64], qd: &[f64], _: f64, _: &[[f64; 3]], out: &mut [f64]) {
            out[0] = -2.0 * qd[0] * qd[0] - 2.0 * qd[1] * qd[1] + 2.0;
            out[1] = q[0].sin() * qd[0] * qd[0];
        }
        fn points(&self, _: &[f64], _: f64, _: &[[f64; 3]], _: &mut [[f64; 3]]) {}
        fn point_velocities(&self, _: &[f64], _: &[f64], _: f64, _: &[[f64; 3]], _: &mut [[f64; 3]]) {}
        fn outputs(&self, _: &[f64], _: f64, _: &[[f64; 3]], _: &mut [f64]) {}
        fn bound_values(&self, _: &[f64], _: f64, _: &[[f64; 3]], _: &mut [f64]) {}
    }

    /// From every start of a grid, the fast path followed (when it declines) by `Newton::solve`
    /// from where it left q ends exactly where `Newton::solve` alone ends, after as many steps,
    /// with the velocity and acceleration of `Kinematics` there.
    #[test]
    fn agrees_with_newton_solve_and_kinematics() {
        let (m, t, opts) = (Crossing, 0.5, NewtonOptions::default());
        let (mut solved, mut declined, mut failed) = (0, 0, 0);
        for i in 0..15 {
            for k in 0..15 {
                let start = [-2.1 + 0.3 * i as f64, -2.05 + 0.3 * k as f64];
                let mut alone = Newton::new(&m).unwrap();
                let mut q_alone = start;
                let reference = alone.solve(&m, &mut q_alone, t, &[], &opts);
                let mut fast = Newton::new(&m).unwrap();
                let (mut q, mut qd, mut qdd) = (start, [0.0; 2], [0.0; 2]);
                let point = fast.track_point(&m, &mut q, t, &[], &opts, 1e12, &mut qd, &mut qdd);
                let Ok(reference) = reference else {
                    failed += 1;
                    assert!(matches!(point, TrackPoint::Declined { .. }), "start {start:?}: {point:?}");
                    continue;
                };
                let iterations = match point {
                    TrackPoint::Solved(report) => {
                        solved += 1;
                        let (mut qd_ref, mut qdd_ref) = ([0.0; 2], [0.0; 2]);
                        let mut kin = Kinematics::new(&m).unwrap();
                        kin.velocity_acceleration(&m, &q_alone, t, &[], &mut qd_ref, &mut qdd_ref).unwrap();
                        for (a, b) in qd.iter().chain(&qdd).zip(qd_ref.iter().chain(&qdd_ref)) {
                            assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "start {start:?}: {a} vs {b}");
                        }
                        assert_eq!(report.residual, reference.residual, "start {start:?}");
                        assert_eq!(report.stop, reference.stop, "start {start:?}");
                        assert!((report.cond_estimate / reference.cond_estimate - 1.0).abs() < 1e-12);
                        report.iterations
                    }
                    TrackPoint::Declined { iterations } => {
                        declined += 1;
                        iterations + fast.solve(&m, &mut q, t, &[], &opts).unwrap().iterations
                    }
                };
                assert_eq!(q, q_alone, "start {start:?}");
                assert_eq!(iterations, reference.iterations, "start {start:?}");
            }
        }
        // the grid meets both outcomes (108 and 117 of 225 starts when written)
        assert!(solved > 50 && declined > 50, "{solved} solved, {declined} declined, {failed} failed");
    }

    /// One coordinate, G(x) = g(x).
    struct Scalar {
        g: fn(f64) -> f64,
        dg: fn(f64) -> f64,
    }

    impl Describe for Scalar {
        fn name(&self) -> &str {
            "scalar"
        }
        fn coord_name(&self, _: usize) -> &str {
            "x"
        }
        fn constraint_name(&self, _: usize) -> &str {
            "g"
        }
        fn input_name(&self, _: usize) -> &str {
            ""
        }
        fn point_name(&self, _: usize) -> &str {
            ""
        }
        fn output_name(&self, _: usize) -> &str {
            ""
        }
        fn bound_info(&self, _: usize) -> BoundInfo<'_> {
            unreachable!()
        }
        fn initial_guess(&self, q: &mut [f64]) {
            q[0] = 1.0;
        }
        fn coord_range(&self, _: usize) -> Option<(f64, f64)> {
            None
        }
    }

    impl Mechanism for Scalar {
        fn dims(&self) -> Dims {
            Dims { n: 1, m: 1, ..Dims::default() }
        }
        fn supplied_input(&self, _: usize) -> usize {
            0
        }
        fn inputs(&self, _: f64, _: &[[f64; 3]], _: &mut [[f64; 3]]) {}
        fn residual(&self, q: &[f64], _: f64, _: &[[f64; 3]], g: &mut [f64]) {
            g[0] = (self.g)(q[0]);
        }
        fn jacobian(&self, q: &[f64], _: f64, _: &[[f64; 3]], j: &mut [f64]) {
            j[0] = (self.dg)(q[0]);
        }
        fn g_t(&self, _: &[f64], _: f64, _: &[[f64; 3]], out: &mut [f64]) {
            out[0] = 0.0;
        }
        fn g_tt(&self, _: &[f64], _: f64, _: &[[f64; 3]], out: &mut [f64]) {
            out[0] = 0.0;
        }
        fn j_t(&self, _: &[f64], _: f64, _: &[[f64; 3]], out: &mut [f64]) {
            out[0] = 0.0;
        }
        fn gamma(&self, _: &[f64], _: &[f64], _: f64, _: &[[f64; 3]], out: &mut [f64]) {
            out[0] = 0.0;
        }
        fn points(&self, _: &[f64], _: f64, _: &[[f64; 3]], _: &mut [[f64; 3]]) {}
        fn point_velocities(&self, _: &[f64], _: &[f64], _: f64, _: &[[f64; 3]], _: &mut [[f64; 3]]) {}
        fn outputs(&self, _: &[f64], _: f64, _: &[[f64; 3]], _: &mut [f64]) {}
        fn bound_values(&self, _: &[f64], _: f64, _: &[[f64; 3]], _: &mut [f64]) {}
    }

    /// Every way a solve stops, from starts chosen to reach it: `Newton::solve` reports it, and
    /// the fast path stops the same way at the same q (at a tolerance below the rounding floor
    /// too: one floor rule for both).
    #[test]
    fn each_stop_is_reported_by_both_drivers() {
        let square = Scalar { g: |x| x * x - 4.0, dg: |x| 2.0 * x };
        let two = Scalar { g: |x| x * x - 2.0, dg: |x| 2.0 * x };
        // Newton steps from x to -2x, so a polishing step raises |G|
        let cube_root = Scalar { g: |x| 1e-6 * x.cbrt(), dg: |x| 1e-6 / (3.0 * x.cbrt() * x.cbrt()) };
        let defaults = NewtonOptions::default();
        let tight = NewtonOptions::default().with_tol_residual(1e-12);
        let unreachable = NewtonOptions::default().with_tol_residual(0.0);
        let cases: [(&Scalar, f64, &NewtonOptions, NewtonStop, usize); 6] = [
            (&square, 2.0, &defaults, NewtonStop::Residual, 0),
            // a correction of one ulp, added without evaluating
            (&square, 2.0000000000000004, &defaults, NewtonStop::Residual, 0),
            (&square, 2.0 + 1e-11, &defaults, NewtonStop::Polished, 1),
            (&cube_root, 5e-13, &defaults, NewtonStop::PolishRejected, 0),
            (&square, 2.0 + 1e-12, &tight, NewtonStop::SmallStep, 1),
            (&two, 2f64.sqrt() + 1e-12, &unreachable, NewtonStop::StepAtFloor, 1),
        ];
        for (m, start, opts, stop, iterations) in cases {
            let mut q = [start];
            let report = Newton::new(m).unwrap().solve(m, &mut q, 0.0, &[], opts).unwrap();
            assert_eq!((report.stop, report.iterations), (stop, iterations), "from {start}: {report:?}");
            match stop {
                // (the correction of the second start is added)
                NewtonStop::Residual => assert!(report.residual <= opts.tol_residual && q == [2.0]),
                NewtonStop::PolishRejected => assert_eq!(q, [start]),
                NewtonStop::StepAtFloor => assert!(report.residual > 0.0 && report.residual < 1e-14),
                _ => {}
            }
            let mut fast = Newton::new(m).unwrap();
            let (mut q_fast, mut qd, mut qdd) = ([start], [0.0], [0.0]);
            let point = fast.track_point(m, &mut q_fast, 0.0, &[], opts, 1e12, &mut qd, &mut qdd);
            let TrackPoint::Solved(fast_report) = point else { panic!("from {start}: {point:?}") };
            assert_eq!(fast_report, report, "from {start}");
            assert_eq!(q_fast, q, "from {start}");
        }
    }
}
