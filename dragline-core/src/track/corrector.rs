//! One solved point from a neighbouring one: the predictor, the Newton corrector and the
//! kinematics.

use super::continuation::{continues, jump_error};
use super::{InputSource, TrackOptions};
use crate::error::SolveError;
use crate::kinematics::Kinematics;
use crate::linalg::singular_summary;
use crate::newton::{Newton, NewtonReport, TrackPoint};
use crate::trajectory::Knot;
use crate::Mechanism;

/// A solved point.
#[derive(Clone, Debug)]
pub(super) struct State {
    pub(super) t: f64,
    pub(super) q: Vec<f64>,
    pub(super) qd: Vec<f64>,
    pub(super) qdd: Vec<f64>,
    pub(super) det_sign: f64,
    pub(super) residual: f64,
    pub(super) iterations: usize,
    pub(super) cond: f64,
}

impl State {
    pub(super) fn new(n: usize) -> Self {
        State {
            t: 0.0,
            q: vec![0.0; n],
            qd: vec![0.0; n],
            qdd: vec![0.0; n],
            det_sign: 1.0,
            residual: 0.0,
            iterations: 0,
            cond: 1.0,
        }
    }

    pub(super) fn copy_from(&mut self, o: &State) {
        self.t = o.t;
        self.q.copy_from_slice(&o.q);
        self.qd.copy_from_slice(&o.qd);
        self.qdd.copy_from_slice(&o.qdd);
        self.det_sign = o.det_sign;
        self.residual = o.residual;
        self.iterations = o.iterations;
        self.cond = o.cond;
    }

    pub(super) fn knot(&self) -> Knot<'_> {
        Knot { t: self.t, q: &self.q, qd: &self.qd }
    }
}

/// Predictor, Newton corrector and kinematics: one solved point from a neighbouring one.
#[derive(Clone, Debug)]
pub(super) struct Corrector {
    pub(super) newton: Newton,
    pub(super) kin: Kinematics,
    pub(super) u: Vec<[f64; 3]>,
    pub(super) opts: TrackOptions,
}

impl Corrector {
    /// Solves the point at `t` into `out`, predicting from `base` (and from `before`, the point
    /// accepted before it, when given: see [`predict`]).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn attempt<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
        &mut self,
        mech: &M,
        inputs: &mut I,
        base: &State,
        before: Option<&State>,
        out: &mut State,
        t: f64,
    ) -> Result<(), SolveError> {
        let h = t - base.t;
        predict(base, before, h, &mut out.q);
        inputs.inputs_at(t, &mut self.u);
        let newton_opts = &self.opts.newton;
        let (cond_limit, (qd, qdd)) = (self.opts.cond_limit, (&mut out.qd, &mut out.qdd));
        // fused evaluations, the last of which gives the kinematics too; the full solve for the
        // rest (line searches, errors)
        let point = self.newton.track_point(mech, &mut out.q, t, &self.u, newton_opts, cond_limit, qd, qdd);
        let report = match point {
            TrackPoint::Solved(report) => report,
            TrackPoint::Declined { iterations } => {
                let report = self.solve(mech, base, out, t)?;
                NewtonReport { iterations: report.iterations + iterations, ..report }
            }
        };
        let lu = self.newton.solver();
        out.t = t;
        out.det_sign = lu.determinant_sign();
        out.residual = report.residual;
        out.iterations = report.iterations;
        out.cond = if self.opts.exact_cond {
            let n = out.q.len();
            match lu.pattern() {
                None => singular_summary(self.newton.jacobian(), n, n).cond,
                Some(_) => singular_summary(&lu.dense_matrix(self.newton.jacobian()), n, n).cond,
            }
        } else {
            report.cond_estimate
        };
        if h != 0.0 && !continues(base, out) {
            if let Some(jump) = jump_error(mech, base, out, &self.opts.newton.wrap) {
                return Err(jump);
            }
        }
        Ok(())
    }

    /// Newton from the predicted `out.q` (from `base.q` if that fails), then the velocity and
    /// acceleration there.
    fn solve<M: Mechanism + ?Sized>(
        &mut self,
        mech: &M,
        base: &State,
        out: &mut State,
        t: f64,
    ) -> Result<NewtonReport, SolveError> {
        let newton_opts = &self.opts.newton;
        let mut report = match self.newton.solve(mech, &mut out.q, t, &self.u, newton_opts) {
            Ok(r) => r,
            Err(first) if t != base.t => {
                out.q.copy_from_slice(&base.q);
                self.newton.solve(mech, &mut out.q, t, &self.u, newton_opts).map_err(|_| first)?
            }
            Err(first) => return Err(first),
        };
        if !newton_opts.condition {
            // every point's condition is tested against cond_limit, asked for or not
            report.cond_estimate = self.newton.condition_estimate().unwrap_or(f64::INFINITY);
        }
        let Some(lu) = self.newton.lu() else {
            return Err(self.newton.singular_error(mech, t, None, None));
        };
        if report.cond_estimate.is_nan() || report.cond_estimate > self.opts.cond_limit {
            return Err(self.newton.singular_error(mech, t, None, Some(report.cond_estimate)));
        }
        self.kin.velocity_acceleration_with(lu, mech, &out.q, t, &self.u, &mut out.qd, &mut out.qdd)?;
        Ok(report)
    }
}

/// The predictor: the Taylor polynomial of q about `base` to second order from its exact qd
/// and qdd, plus the third-order term with the jerk estimated by the backward difference of
/// qdd from `before` when that point is given (and the step to it is not much longer than
/// `h`, where the difference would extrapolate too far). The third-order term takes the
/// predictor error from O(h^3) to O(h^4): at dt = 1 ms the predicted point mostly satisfies
/// the tolerances already, and Newton's polishing step is left out.
fn predict(base: &State, before: Option<&State>, h: f64, q: &mut [f64]) {
    let jerk_from = before.filter(|b| {
        let back = base.t - b.t;
        back > 0.0 && back <= 4.0 * h.abs()
    });
    let (h2, h3) = (0.5 * h * h, h * h * h / 6.0);
    let (q0, qd, qdd) = (&base.q[..q.len()], &base.qd[..q.len()], &base.qdd[..q.len()]);
    let taylor = q.iter_mut().zip(q0).zip(qd).zip(qdd);
    match jerk_from {
        Some(b) => {
            let h3_back = h3 / (base.t - b.t);
            for ((((x, &x0), &v), &a), &a_before) in taylor.zip(&b.qdd) {
                *x = x0 + h * v + h2 * a + h3_back * (a - a_before);
            }
        }
        None => {
            for (((x, &x0), &v), &a) in taylor {
                *x = x0 + h * v + h2 * a;
            }
        }
    }
}
