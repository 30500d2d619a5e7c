//! The tracker's fast path: a predicted point that already satisfies Newton's tolerances is
//! accepted from one [`Mechanism::tracking_terms`] call, which evaluates G, J, G_t and gamma
//! as one block around the solver's verdict and the two velocity solves.
//!
//! It makes exactly the checks and the polishing correction of a [`Newton::solve`] that stops
//! at iteration 0, and declines everything else (a residual above tolerance, a non-finite
//! value, a singular or ill-conditioned J, a correction that is not negligible): the caller
//! then runs the full solve, which reports those cases with its usual errors.

use super::{max_abs, wrap_coordinates, Newton, NewtonOptions, NewtonReport};
use crate::solver::LinearSolver;
use crate::{Mechanism, PointSolver};

impl Newton {
    /// Accepts `q` (wrapped first) as the solution at `t` when G there is within
    /// `opts.tol_residual`, J is regular with a condition estimate at most `cond_limit`, and
    /// the polishing correction is negligible; writes the velocity and acceleration there into
    /// `qd` and `qdd` and applies the correction to `q`. `None` leaves `q` (apart from the
    /// wrap) for a full [`Newton::solve`], and `qd` and `qdd` unspecified.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn accept_prediction<M: Mechanism + ?Sized>(
        &mut self,
        mech: &M,
        q: &mut [f64],
        t: f64,
        u: &[[f64; 3]],
        opts: &NewtonOptions,
        cond_limit: f64,
        qd: &mut [f64],
        qdd: &mut [f64],
    ) -> Option<NewtonReport> {
        self.at_solution = false;
        if !q.iter().all(|x| x.is_finite()) {
            return None;
        }
        wrap_coordinates(q, &opts.wrap);
        let mut judge = Judge {
            lu: &mut self.lu,
            dq: &mut self.dq,
            scratch: &mut self.scratch,
            opts,
            cond_limit,
            residual: 0.0,
            cond: 0.0,
        };
        if !mech.tracking_terms(q, t, u, &mut self.g, &mut self.j, &mut judge, qd, qdd) {
            return None;
        }
        let (residual, cond_estimate) = (judge.residual, judge.cond);
        if !qd.iter().chain(qdd.iter()).all(|x| x.is_finite()) {
            return None;
        }
        for (x, d) in q.iter_mut().zip(&self.dq) {
            *x += d;
        }
        wrap_coordinates(q, &opts.wrap);
        self.at_solution = true;
        Some(NewtonReport { iterations: 0, residual, cond_estimate })
    }
}

/// The verdict on a predicted point, and the solves with its J.
struct Judge<'a> {
    lu: &'a mut LinearSolver,
    dq: &'a mut [f64],
    scratch: &'a mut [f64],
    opts: &'a NewtonOptions,
    cond_limit: f64,
    residual: f64,
    cond: f64,
}

impl PointSolver for Judge<'_> {
    fn accept(&mut self, g: &[f64], j_values: &[f64]) -> bool {
        if !(all_finite(g) && all_finite(j_values)) {
            return false;
        }
        self.residual = max_abs(g);
        if self.residual > self.opts.tol_residual || self.lu.factor(j_values, self.opts.singular_tol).is_err()
        {
            return false;
        }
        // Newton's polishing step (see `Newton::solve`), taken here only when negligible both
        // relative to q and in absolute terms: |dq_i| <= tol_step (which implies the relative
        // test |dq_i| <= tol_step (1 + |q_i|)); NaN fails it
        for (d, g) in self.dq.iter_mut().zip(g) {
            *d = -g;
        }
        self.lu.solve_in_place(self.dq, self.scratch);
        if !self.dq.iter().all(|d| d.abs() <= self.opts.tol_step) {
            return false;
        }
        self.cond = self.lu.condition_estimate_1norm();
        self.cond <= self.cond_limit
    }

    fn solve(&mut self, b: &mut [f64]) {
        self.lu.solve_in_place(b, self.scratch);
    }
}

/// Whether every entry is finite: `0 * x` is 0 for a finite x and NaN otherwise, so one
/// well-predicted branch per slice.
fn all_finite(v: &[f64]) -> bool {
    v.iter().fold(0.0, |acc, x| acc + 0.0 * x) == 0.0
}
