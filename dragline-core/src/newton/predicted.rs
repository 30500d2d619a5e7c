//! The tracker's fast path: Newton from a predicted point where every evaluation is one
//! [`Mechanism::tracking_terms`] call, which evaluates G, J, G_t and gamma as one block
//! around the solver's verdict and the two velocity solves. The evaluation that meets the
//! tolerances yields the velocity and acceleration too, so a tracking step evaluates the
//! sines and cosines of q once per Newton iterate, not once more for the kinematics.
//!
//! It makes the checks and the polishing correction of [`Newton::solve`], takes full Newton
//! steps while they decrease |G|^2 sufficiently, and declines everything else (a non-finite
//! value, a singular or ill-conditioned J, a step the line search would shorten, too many
//! iterations): the caller then runs the full solve from the last good iterate, which
//! reports those cases with its usual errors.

use super::iteration::{measure, negate};
use super::{wrap_coordinates, Newton, NewtonOptions, NewtonReport, ARMIJO_C};
use crate::error::all_finite;
use crate::linalg::by_size;
use crate::solver::LinearSolver;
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
    /// iterate evaluated by [`Mechanism::tracking_terms`]. It stops at the iterate whose G is
    /// within `opts.tol_residual` with a regular J (condition estimate at most `cond_limit`)
    /// and a negligible polishing correction, applies that correction to `q`, and writes the
    /// velocity and acceleration there into `qd` and `qdd`. When it declines, `qd` and `qdd`
    /// are unspecified.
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
        // the Newton steps to the current iterate; what the last one was
        let (mut steps, mut last) = (0, Step::None);
        // |G|^2 must fall below this at the current iterate (the line search's test)
        let mut f_limit = f64::INFINITY;
        loop {
            let mut judge = Judge {
                lu: &mut self.iteration.lu,
                dq: &mut self.iteration.dq,
                scratch: &mut self.iteration.scratch,
                q: &*q,
                opts,
                cond_limit,
                f_limit,
                as_is: matches!(last, Step::Polish | Step::Small | Step::Undone),
                verdict: Verdict::Unusable,
                residual: 0.0,
                f: 0.0,
                small: false,
                cond: 0.0,
            };
            let accepted = mech.tracking_terms(q, t, u, &mut self.g, &mut self.j, &mut judge, qd, qdd);
            let (verdict, residual, cond_estimate) = (judge.verdict, judge.residual, judge.cond);
            let (f, judge_small) = (judge.f, judge.small);
            match verdict {
                Verdict::Accepted => {
                    if !(accepted && all_finite(qd) && all_finite(qdd)) {
                        return TrackPoint::Declined { iterations: steps };
                    }
                    move_by(q, &self.iteration.dq, &opts.wrap);
                    self.at_solution = true;
                    return TrackPoint::Solved(NewtonReport { iterations: steps, residual, cond_estimate });
                }
                Verdict::NoDecrease if last == Step::Polish => {
                    // the polishing correction did not decrease |G|^2 (near a singular J it may
                    // be noise): the iterate before stands as it is, evaluated once more
                    q.copy_from_slice(&self.q_trial);
                    (steps, last, f_limit) = (steps - 1, Step::Undone, f64::INFINITY);
                }
                Verdict::Unusable | Verdict::NoDecrease => {
                    // the full solve takes over, from the iterate before a step (its line search
                    // shortens the step, its errors name the failure)
                    if matches!(last, Step::Full | Step::Small | Step::Polish) {
                        q.copy_from_slice(&self.q_trial);
                        return TrackPoint::Declined { iterations: steps - 1 };
                    }
                    return TrackPoint::Declined { iterations: steps };
                }
                Verdict::Far | Verdict::Correct => {
                    if steps == MAX_FAST_STEPS {
                        return TrackPoint::Declined { iterations: steps };
                    }
                    last = match verdict {
                        Verdict::Correct => Step::Polish,
                        _ if judge_small => Step::Small,
                        _ => Step::Full,
                    };
                    // as in `Newton::solve`: a polishing step must decrease |G|^2, a full step
                    // too when the line search is on, a step below the tolerance need not
                    let armijo = last == Step::Polish || (last == Step::Full && opts.line_search);
                    f_limit = if armijo { (1.0 - 2.0 * ARMIJO_C) * f } else { f64::INFINITY };
                    self.q_trial.copy_from_slice(q);
                    move_by(q, &self.iteration.dq, &opts.wrap);
                    steps += 1;
                }
            }
        }
    }
}

/// The step that led to the current iterate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Step {
    /// None: the predicted point.
    None,
    /// A Newton step.
    Full,
    /// A Newton step below the step tolerance.
    Small,
    /// Newton's polishing correction at an iterate within tolerance.
    Polish,
    /// A polishing correction was taken back.
    Undone,
}

/// `q += dq`, wrapped.
#[inline]
fn move_by(q: &mut [f64], dq: &[f64], wrap: &[(usize, f64, f64)]) {
    for (x, d) in q.iter_mut().zip(dq) {
        *x += d;
    }
    wrap_coordinates(q, wrap);
}

/// What the iterate is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Verdict {
    /// Non-finite G, J or correction, or a singular or ill-conditioned J: for the full solve.
    Unusable,
    /// |G|^2 did not decrease as the step's line search demands.
    NoDecrease,
    /// The residual is above tolerance; J is factored for a Newton step.
    Far,
    /// Within tolerance, but the polishing correction (in `dq`) is not negligible: a step.
    Correct,
    /// Accepted.
    Accepted,
}

/// The verdict on an iterate, and the solves with its J.
struct Judge<'a> {
    lu: &'a mut LinearSolver,
    dq: &'a mut [f64],
    /// The iterate.
    q: &'a [f64],
    scratch: &'a mut [f64],
    opts: &'a NewtonOptions,
    cond_limit: f64,
    /// |G|^2 must not exceed this.
    f_limit: f64,
    /// Within tolerance, the iterate is accepted without a polishing correction (after a
    /// polishing step or a step below the step tolerance, as [`Newton::solve`] does).
    as_is: bool,
    verdict: Verdict,
    residual: f64,
    /// |G|^2.
    f: f64,
    /// The step `dq` is below the step tolerance (relative to q).
    small: bool,
    cond: f64,
}

impl Judge<'_> {
    fn verdict(&mut self, g: &[f64], j_values: &[f64]) -> Verdict {
        // as `Newton::solve` measures a point: max |G_i| and |G|^2 (infinite when G or J is not
        // finite, or on overflow: left to the full solve either way); -G for the Newton step
        let (residual, f) = measure(g, j_values);
        by_size!(g.len(), negate(g.len(), g, self.dq));
        (self.f, self.residual) = (f, residual);
        if !f.is_finite() {
            return Verdict::Unusable;
        }
        if f > self.f_limit {
            return Verdict::NoDecrease;
        }
        if self.lu.factor(j_values, self.opts.singular_tol).is_err() {
            return Verdict::Unusable;
        }
        let within = residual <= self.opts.tol_residual;
        if within && self.as_is {
            self.dq.fill(0.0);
        } else {
            // the Newton step; within tolerance it is the polishing correction, decided as in
            // `Newton::solve`: applied without evaluating G again when negligible relative to q
            // and in absolute terms too (only relative: q stays where G was measured; not
            // finite: noise near a singular J, q stays too), a step otherwise
            self.lu.solve_in_place(self.dq, self.scratch);
            // NaN fails both tests
            let tol = self.opts.tol_step;
            let (mut relative, mut absolute) = (true, true);
            for (d, x) in self.dq.iter().zip(self.q) {
                relative &= d.abs() <= tol * (1.0 + x.abs());
                absolute &= d.abs() <= tol;
            }
            let finite = all_finite(self.dq);
            self.small = relative;
            if !within {
                return if finite { Verdict::Far } else { Verdict::Unusable };
            }
            if finite && !relative {
                return Verdict::Correct;
            }
            if !absolute {
                self.dq.fill(0.0);
            }
        }
        self.cond = self.lu.condition_estimate_1norm();
        if self.cond <= self.cond_limit {
            Verdict::Accepted
        } else {
            Verdict::Unusable
        }
    }
}

impl PointSolver for Judge<'_> {
    fn accept(&mut self, g: &[f64], j_values: &[f64]) -> bool {
        self.verdict = self.verdict(g, j_values);
        self.verdict == Verdict::Accepted
    }

    fn solve(&mut self, b: &mut [f64]) {
        self.lu.solve_in_place(b, self.scratch);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{BoundInfo, Dims, Kinematics};

    /// x^2 + y^2 = (1 + t)^2 and y = sin x + 0.3 t: two roots, and J singular along the curve
    /// x + y cos x = 0, so starts around them meet full Newton steps and line searches.
    struct Crossing;

    impl Mechanism for Crossing {
        fn dims(&self) -> Dims {
            Dims { n: 2, m: 2, ..Dims::default() }
        }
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
        fn supplied_input(&self, _: usize) -> usize {
            0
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
}
