//! Where a step failed: bisection to the last regular time, and whether it is a singularity
//! (singular, lost, a singular start).

use super::corrector::{Corrector, State};
use super::{InputSource, Tracker};
use crate::error::{SingularityKind, SolveError, TrackError};
use crate::linalg::{singular_summary, SingularSummary};
use crate::solver::SVD_MAX_N;
use crate::Mechanism;

impl Tracker {
    /// Bisects `[cur.t, t_bad]` for the last regular time: for a lost branch, the last time
    /// with a regular solution; for a sign change, the last with the sign of `cur`.
    pub(super) fn locate<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
        &mut self,
        mech: &M,
        inputs: &mut I,
        t_bad: f64,
        kind: SingularityKind,
    ) -> TrackError {
        let sign = self.cur.det_sign;
        let same_sign_needed = matches!(kind, SingularityKind::DetSignChange { .. });
        let tol = self.corrector.opts.locate_tol;
        self.lo.copy_from(&self.cur);
        let mut hi = t_bad;
        let mut guard = 0;
        while hi - self.lo.t > tol && guard < 200 {
            guard += 1;
            let mid = 0.5 * (self.lo.t + hi);
            let ok = self.corrector.attempt(mech, inputs, &self.lo, None, &mut self.trial, mid).is_ok()
                && (!same_sign_needed || self.trial.det_sign == sign);
            if ok {
                std::mem::swap(&mut self.lo, &mut self.trial);
            } else {
                hi = mid;
            }
        }
        let at_lo = summary_at(mech, inputs, &mut self.corrector, &self.lo);
        // Is it a singularity? Then sigma_min(J) -> 0 toward the located time, like
        // sqrt(t* - t) at a fold or |t* - t| at a crossing, so the condition number a
        // thousand tolerances earlier is far smaller. A lost solution with a regular J
        // (a jump, a predictor overshoot) shows no such growth.
        // The probe is solved from the last accepted point before it: `cur`, or `prev` when
        // the located time is `cur` itself (a singularity exactly on a grid point, where
        // Newton still converges and only the next step fails).
        let probe = self.lo.t - 1000.0 * tol;
        let probe_base = if probe > self.cur.t {
            Some(&self.cur)
        } else {
            // (prev.t < probe <= cur.t: also false at the start, where prev is cur)
            (self.prev.t < probe).then_some(&self.prev)
        };
        let at_probe = match probe_base {
            Some(base)
                if self.corrector.attempt(mech, inputs, base, None, &mut self.trial, probe).is_ok() =>
            {
                summary_at(mech, inputs, &mut self.corrector, &self.trial)
            }
            _ => summary_at(mech, inputs, &mut self.corrector, &self.cur),
        };
        // a singular J (or one past the condition limit) at the failed point is evidence too
        let failed_singular = matches!(
            &kind,
            SingularityKind::BranchLost { cause, .. } if matches!(**cause, SolveError::Singular { .. })
        );
        let singular = failed_singular || at_lo.cond.is_nan() || at_lo.cond > 10.0 * at_probe.cond;
        if !singular && self.prev.t == self.cur.t && probe <= self.cur.t {
            // (almost) no step from the start, and no earlier point to compare with
            if let Some(e) = self.singular_start(mech, inputs, &at_lo, t_bad, hi) {
                return e;
            }
        }
        if !singular {
            let cause = match kind {
                SingularityKind::BranchLost { cause, .. } => Some(cause),
                SingularityKind::DetSignChange { .. } | SingularityKind::SingularStart { .. } => None,
            };
            return TrackError::Lost { t: self.lo.t, t_fail: t_bad, cond: at_lo.cond, cause };
        }
        let n = self.lo.q.len();
        TrackError::Singular {
            t: self.lo.t,
            cond: at_lo.cond,
            col: at_lo.weakest_column,
            coord: if n > 0 { mech.coord_name(at_lo.weakest_column).to_string() } else { String::new() },
            bracket: (self.lo.t, hi),
            q: self.lo.q.clone(),
            kind,
        }
    }

    /// When no step from the start succeeded: whether the start is a singular configuration,
    /// tested by solving it again with a 100 times tighter tolerance. At a double root (a dead
    /// centre) Newton stops at a distance of order sqrt(tol) from the singular point, so J's
    /// condition number there grows about tenfold; at a regular root it does not change.
    #[cold]
    fn singular_start<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
        &mut self,
        mech: &M,
        inputs: &mut I,
        at_start: &SingularSummary,
        t_fail: f64,
        hi: f64,
    ) -> Option<TrackError> {
        let mut opts = self.corrector.opts.newton.clone();
        opts.tol_residual *= 0.01;
        self.trial.copy_from(&self.cur);
        inputs.inputs_at(self.cur.t, &mut self.corrector.u);
        let (newton, u) = (&mut self.corrector.newton, &self.corrector.u);
        newton.solve(mech, &mut self.trial.q, self.cur.t, u, &opts).ok()?;
        let tight = summary_at(mech, inputs, &mut self.corrector, &self.trial);
        let grows = tight.cond.is_nan() || tight.cond > 3.0 * at_start.cond;
        grows.then(|| TrackError::Singular {
            t: self.cur.t,
            cond: tight.cond,
            col: tight.weakest_column,
            coord: mech.coord_name(tight.weakest_column).to_string(),
            bracket: (self.cur.t, hi),
            q: self.trial.q.clone(),
            kind: SingularityKind::SingularStart { cond: at_start.cond, cond_tight: tight.cond, t_fail },
        })
    }
}

/// SVD summary of J at a solved point (allocates; error path only). Above [`SVD_MAX_N`]
/// unknowns, from the LU instead: the 1-norm condition estimate (infinite when J is singular)
/// and, as the weakest column, that of the smallest pivot (or of the failed one); the singular
/// values are then NaN.
fn summary_at<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
    mech: &M,
    inputs: &mut I,
    corrector: &mut Corrector,
    s: &State,
) -> SingularSummary {
    let n = s.q.len();
    let u = &mut corrector.u;
    inputs.inputs_at(s.t, u);
    if n <= SVD_MAX_N {
        let mut j = vec![0.0; n * n];
        mech.jacobian(&s.q, s.t, u, &mut j);
        return singular_summary(&j, n, n);
    }
    let (cond, weakest_column) = match corrector.kin.factor(mech, &s.q, s.t, u) {
        Ok(r) => (r.cond_estimate, corrector.kin.lu().min_pivot().1),
        Err(SolveError::Singular { col, .. }) => (f64::INFINITY, col),
        Err(_) => (f64::NAN, 0),
    };
    SingularSummary { cond, sigma_max: f64::NAN, sigma_min: f64::NAN, weakest_column }
}
