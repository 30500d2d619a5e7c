//! Operational bounds `lower <= b_i(q, t) <= upper` checked along a tracked trajectory.
//!
//! After each accepted step the bounded expressions are evaluated at the new grid point. When a
//! bound is found on the other side of its limits than at the point before (it left them, or it
//! holds again), the crossing is located between the two grid points: q(t) is the cubic Hermite
//! interpolant of the step (it matches q and qd at both ends, see [`crate::trajectory`]), inputs
//! come from the [`InputSource`] at each trial time, and the signed excess `b_i - upper` (or
//! `lower - b_i`) is bisected to the location tolerance. The tracker then locates each such
//! crossing again on solved configurations (Newton at each bisection time:
//! `BoundMonitor::relocate_on_solutions`), so the time is exact to the tolerance even where
//! the interpolant is poor, as next to a singularity; a step that fails at a singularity is
//! checked up to the last regular time located.
//!
//! Two records come out of it:
//! - [`BoundMonitor::violations`]: each bound's first violation, once per run. Its time is the
//!   first one found violated, so the reported value lies on the violating side of the limit.
//! - [`BoundMonitor::intervals`]: every excursion past a limit as a [`BoundInterval`], from the
//!   located time the bound leaves its limits (the first time found past them; the run's start
//!   when it is violated there) to the located time it holds again (the first time found within
//!   them), or open while it lasts. A bound's first interval starts at its first violation.
//!
//! An excursion that begins and ends between two grid points is not seen (the check is at the
//! grid points), nor is a return and a new departure within one step.
//!
//! The per-step test is one comparison per bound: its value against the window of values that
//! keep its state (within the limits, or past the limit it is past); only a change of state
//! does more. Checking allocates nothing: names are shared `Arc<str>`s made once in
//! [`BoundMonitor::new`], the violation list has room for every bound and the interval list
//! for four excursions of each (more grow it).

use std::fmt;
use std::sync::Arc;

/// Relative tolerance of a limit: `v > hi + BOUND_SLACK max(1, |hi|)` violates `v <= hi`.
pub const BOUND_SLACK: f64 = 1e-12;

use crate::track::InputSource;
use crate::trajectory::{hermite, Knot};
use crate::Mechanism;

/// Which limit of a bound was crossed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoundSide {
    /// `expr >= lower` failed.
    Lower,
    /// `expr <= upper` failed.
    Upper,
}

/// The first violation of one bound.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundViolation {
    /// Bound index (as in [`Describe::bound_info`](crate::Describe::bound_info)).
    pub index: usize,
    /// The bound's name.
    pub name: Arc<str>,
    /// The bounded expression's source text.
    pub expr: Arc<str>,
    /// The limit crossed.
    pub side: BoundSide,
    /// Its value.
    pub limit: f64,
    /// Located time of the crossing (the first time found on the violating side).
    pub t: f64,
    /// The expression's value at `t`.
    pub value: f64,
    /// The grid time at which the violation was detected.
    pub detected_at: f64,
}

impl fmt::Display for BoundViolation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "bound ")?;
        if self.name != self.expr {
            write!(f, "{}: ", self.name)?;
        }
        let op = match self.side {
            BoundSide::Lower => ">=",
            BoundSide::Upper => "<=",
        };
        write!(
            f,
            "{} {op} {} violated at t = {:.4} s ({} = {:.4})",
            self.expr, self.limit, self.t, self.expr, self.value
        )
    }
}

impl std::error::Error for BoundViolation {}

/// One excursion of a bound past one of its limits, from where it leaves them to where it
/// holds again.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundInterval {
    /// Bound index (as in [`Describe::bound_info`](crate::Describe::bound_info)).
    pub index: usize,
    /// The bound's name.
    pub name: Arc<str>,
    /// The bounded expression's source text.
    pub expr: Arc<str>,
    /// The limit crossed.
    pub side: BoundSide,
    /// Its value.
    pub limit: f64,
    /// Located time the bound leaves its limits: the first time found past them, to the
    /// location tolerance; the run's start when it is violated there (`from_start`).
    pub t_start: f64,
    /// The expression's value at `t_start` (past the limit).
    pub value_start: f64,
    /// Located time the bound holds again: the first time found within its limits, to the
    /// location tolerance; `None` while it lasts (to the last time checked).
    pub t_end: Option<f64>,
    /// The expression's value at `t_end` (within the limits).
    pub value_end: Option<f64>,
    /// The bound was violated at the first point of the run.
    pub from_start: bool,
}

/// A crossing [`BoundMonitor::check_step`] located on the interpolant, for
/// [`BoundMonitor::relocate_on_solutions`]: the start (`end` false) or end of interval
/// `interval`, and whether it is also its bound's first violation.
#[derive(Clone, Copy, Debug)]
struct Crossing {
    interval: usize,
    end: bool,
    first_violation: bool,
}

/// Checks every bound of a mechanism along a trajectory and keeps the first violations and
/// every interval of violation.
#[derive(Clone, Debug)]
pub struct BoundMonitor {
    names: Vec<Arc<str>>,
    exprs: Vec<Arc<str>>,
    lower: Vec<Option<f64>>,
    upper: Vec<Option<f64>>,
    /// The values each bound accepts without a look at [`BoundMonitor::excess`]: the limits
    /// widened by their slack (infinite where absent).
    within: Vec<(f64, f64)>,
    /// The values that keep each bound's state, the per-step test: `within` for a bound
    /// within its limits, the values past the limit for one past it (endpoints included: the
    /// exact test is [`BoundMonitor::excess`]).
    window: Vec<(f64, f64)>,
    /// Per bound, the side it is past and its open interval, or `None` within its limits.
    open: Vec<Option<(BoundSide, usize)>>,
    values: Vec<f64>,
    trial_values: Vec<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    reported: Vec<bool>,
    violations: Vec<BoundViolation>,
    intervals: Vec<BoundInterval>,
    /// The crossings of the last [`BoundMonitor::check_step`] and where its first violation is.
    crossings: Vec<Crossing>,
    step_first_violation: usize,
}

impl BoundMonitor {
    /// A monitor for `mech`'s bounds.
    pub fn new<M: Mechanism + ?Sized>(mech: &M) -> Self {
        let d = mech.dims();
        let infos: Vec<_> = (0..d.bounds).map(|i| mech.bound_info(i)).collect();
        let within: Vec<(f64, f64)> = infos
            .iter()
            .map(|b| {
                let lo = b.lower.map_or(f64::NEG_INFINITY, |lo| lo - slack(lo));
                let hi = b.upper.map_or(f64::INFINITY, |hi| hi + slack(hi));
                (lo, hi)
            })
            .collect();
        BoundMonitor {
            names: infos.iter().map(|b| Arc::from(b.name)).collect(),
            exprs: infos.iter().map(|b| Arc::from(b.expr)).collect(),
            lower: infos.iter().map(|b| b.lower).collect(),
            upper: infos.iter().map(|b| b.upper).collect(),
            window: within.clone(),
            within,
            open: vec![None; d.bounds],
            values: vec![0.0; d.bounds],
            trial_values: vec![0.0; d.bounds],
            q: vec![0.0; d.n],
            qd: vec![0.0; d.n],
            reported: vec![false; d.bounds],
            violations: Vec::with_capacity(d.bounds),
            intervals: Vec::with_capacity(4 * d.bounds),
            crossings: Vec::with_capacity(2 * d.bounds),
            step_first_violation: 0,
        }
    }

    /// Forgets every reported violation and interval (a new run).
    pub fn reset(&mut self) {
        self.reported.fill(false);
        self.violations.clear();
        self.intervals.clear();
        self.crossings.clear();
        self.open.fill(None);
        self.window.copy_from_slice(&self.within);
    }

    /// The violations found so far, in order of detection (and of time within a step).
    pub fn violations(&self) -> &[BoundViolation] {
        &self.violations
    }

    /// Every interval of violation found so far, in order of detection: by the step that saw
    /// the bound leave its limits (within a step, by bound); those still open have no `t_end`.
    pub fn intervals(&self) -> &[BoundInterval] {
        &self.intervals
    }

    /// The bound values at the last checked point.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Whether the last [`BoundMonitor::check_step`] found a bound leaving its limits or
    /// holding again (crossings `BoundMonitor::relocate_on_solutions` would locate again).
    #[inline]
    pub fn crossed(&self) -> bool {
        !self.crossings.is_empty()
    }

    /// The excess of bound i's value `v` over its limits (positive: violated) and the side.
    /// A value within [`BOUND_SLACK`] (relative) of a limit is on it, not past it: a run that
    /// starts exactly on a limit (a rope at its full length) must not report a violation for
    /// the last bits of a solve.
    fn excess(&self, i: usize, v: f64) -> Option<(BoundSide, f64, f64)> {
        excess(self.lower[i], self.upper[i], v)
    }

    /// Whether bound i's value `v` is past its limit on `side` (for the bisections).
    fn past(&self, i: usize, side: BoundSide) -> impl Fn(f64) -> bool {
        let (lower, upper) = (self.lower[i], self.upper[i]);
        move |v| excess(lower, upper, v).is_some_and(|(s, _, _)| s == side)
    }

    /// The values that keep bound i in its present state (see `window`).
    fn set_window(&mut self, i: usize) {
        let (lo, hi) = self.within[i];
        self.window[i] = match self.open[i] {
            None => (lo, hi),
            Some((BoundSide::Upper, _)) => (hi, f64::INFINITY),
            Some((BoundSide::Lower, _)) => (f64::NEG_INFINITY, lo),
        };
    }

    /// Opens an interval of bound i past `side` from `t` (value `v`); returns its index.
    fn open_interval(
        &mut self,
        i: usize,
        side: BoundSide,
        limit: f64,
        t: f64,
        v: f64,
        from_start: bool,
    ) -> usize {
        let k = self.intervals.len();
        self.intervals.push(BoundInterval {
            index: i,
            name: self.names[i].clone(),
            expr: self.exprs[i].clone(),
            side,
            limit,
            t_start: t,
            value_start: v,
            t_end: None,
            value_end: None,
            from_start,
        });
        self.open[i] = Some((side, k));
        self.set_window(i);
        k
    }

    /// Checks the first point of a run; violations there are located at `a.t`, and open
    /// intervals from there. Returns how many new violations were recorded.
    pub fn check_start<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
        &mut self,
        mech: &M,
        inputs: &mut I,
        u: &mut [[f64; 3]],
        a: Knot<'_>,
    ) -> usize {
        inputs.inputs_at(a.t, u);
        mech.bound_values(a.q, a.t, u, &mut self.values);
        let mut new = 0;
        for i in 0..self.values.len() {
            if self.reported[i] || self.open[i].is_some() {
                continue;
            }
            if let Some((side, limit, _)) = self.excess(i, self.values[i]) {
                self.record(i, side, limit, a.t, self.values[i], a.t);
                self.open_interval(i, side, limit, a.t, self.values[i], true);
                new += 1;
            }
        }
        new
    }

    /// Checks the new grid point `b` after a step from `a`: each bound that left its limits or
    /// holds again since `a` has the crossing located within `[a.t, b.t]` to `tol` along the
    /// Hermite interpolant (coordinates in `wrap` unwrapped), its interval opened or closed,
    /// and, on its first violation, that recorded. Returns how many new violations were
    /// recorded.
    #[allow(clippy::too_many_arguments)]
    pub fn check_step<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
        &mut self,
        mech: &M,
        inputs: &mut I,
        u: &mut [[f64; 3]],
        a: Knot<'_>,
        b: Knot<'_>,
        wrap: &[(usize, f64, f64)],
        tol: f64,
    ) -> usize {
        inputs.inputs_at(b.t, u);
        mech.bound_values(b.q, b.t, u, &mut self.values);
        let first_new = self.violations.len();
        self.step_first_violation = first_new;
        self.crossings.clear();
        for i in 0..self.values.len() {
            let (lo, hi) = self.window[i];
            if (lo..=hi).contains(&self.values[i]) {
                continue;
            }
            self.state_change(i, mech, inputs, u, a, b, wrap, tol);
        }
        self.violations[first_new..].sort_unstable_by(|x, y| x.t.total_cmp(&y.t));
        self.violations.len() - first_new
    }

    /// Bound i's value at `b` lies outside its window: when it did change sides, the
    /// crossings located on the interpolant of the step (see [`BoundMonitor::check_step`]).
    /// (Out of line: a change is rare, a step is not.)
    #[cold]
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn state_change<M: Mechanism + ?Sized, I: InputSource + ?Sized>(
        &mut self,
        i: usize,
        mech: &M,
        inputs: &mut I,
        u: &mut [[f64; 3]],
        a: Knot<'_>,
        b: Knot<'_>,
        wrap: &[(usize, f64, f64)],
        tol: f64,
    ) {
        let v_b = self.values[i];
        if v_b.is_nan() {
            return;
        }
        let now = self.excess(i, v_b).map(|(side, limit, _)| (side, limit));
        if now.map(|x| x.0) == self.open[i].map(|x| x.0) {
            // on the window's edge, yet in the same state
            return;
        }
        let was = self.open[i].take();
        let (past_was, past_now) = (was.map(|w| self.past(i, w.0)), now.map(|n| self.past(i, n.0)));
        let (q, qd, values) = (&mut self.q, &mut self.qd, &mut self.trial_values);
        let mut value_at = |t| {
            hermite(a, b, t, wrap, q, qd);
            inputs.inputs_at(t, u);
            mech.bound_values(q, t, u, values);
            Some(values[i])
        };
        // it holds again (or went past the other limit): the first time not past the old side;
        // it left: the first time past the new one. (The interpolant has a value everywhere:
        // the fallbacks are never taken.)
        let back = past_was.map(|past| {
            bisect_crossing(a.t, b.t, v_b, tol, &mut value_at, |v| !past(v)).unwrap_or((b.t, v_b))
        });
        let left = past_now
            .map(|past| bisect_crossing(a.t, b.t, v_b, tol, &mut value_at, past).unwrap_or((b.t, v_b)));
        if let (Some((_, k)), Some((t, v))) = (was, back) {
            (self.intervals[k].t_end, self.intervals[k].value_end) = (Some(t), Some(v));
            self.crossings.push(Crossing { interval: k, end: true, first_violation: false });
        }
        if let (Some((side, limit)), Some((t, v))) = (now, left) {
            let first_violation = !self.reported[i];
            if first_violation {
                self.record(i, side, limit, t, v, b.t);
            }
            let k = self.open_interval(i, side, limit, t, v, false);
            self.crossings.push(Crossing { interval: k, end: false, first_violation });
        }
        self.set_window(i);
    }

    /// Locates again the crossings of the last [`BoundMonitor::check_step`], which it placed on
    /// the Hermite interpolant of a step: by bisection of `[lo, hi]` (`lo` the solved point the
    /// step started from, `hi` the point that revealed them) on the solved configurations
    /// themselves. `values_at(t, out)` writes the bound values at the point solved at `t`, or
    /// returns false when there is none (near a singularity): that crossing keeps the
    /// interpolant's time. The located times are then exact to `tol`, however far the
    /// interpolant strays (near a fold qd grows without bound, and so does its error). A first
    /// violation moves with the start of its interval.
    pub(crate) fn relocate_on_solutions(
        &mut self,
        lo: f64,
        hi: f64,
        tol: f64,
        mut values_at: impl FnMut(f64, &mut [f64]) -> bool,
    ) {
        let first = self.step_first_violation;
        for c in 0..self.crossings.len() {
            let Crossing { interval: k, end, first_violation } = self.crossings[c];
            let (i, side) = (self.intervals[k].index, self.intervals[k].side);
            // the value at hi is the one check_step saw
            let (past, v_hi) = (self.past(i, side), self.values[i]);
            let values = &mut self.trial_values;
            let value_at = |t| values_at(t, values).then(|| values[i]);
            let located = if end {
                bisect_crossing(lo, hi, v_hi, tol, value_at, |v| !past(v))
            } else {
                bisect_crossing(lo, hi, v_hi, tol, value_at, past)
            };
            let Some((t, v)) = located else {
                continue;
            };
            let interval = &mut self.intervals[k];
            if end {
                (interval.t_end, interval.value_end) = (Some(t), Some(v));
            } else {
                (interval.t_start, interval.value_start) = (t, v);
            }
            if first_violation {
                if let Some(x) = self.violations[first..].iter_mut().find(|x| x.index == i) {
                    (x.t, x.value) = (t, v);
                }
            }
        }
        self.crossings.clear();
        self.violations[first..].sort_unstable_by(|x, y| x.t.total_cmp(&y.t));
    }

    fn record(&mut self, i: usize, side: BoundSide, limit: f64, t: f64, value: f64, at: f64) {
        self.reported[i] = true;
        self.violations.push(BoundViolation {
            index: i,
            name: self.names[i].clone(),
            expr: self.exprs[i].clone(),
            side,
            limit,
            t,
            value,
            detected_at: at,
        });
    }
}

/// The excess of `v` over the limits (positive: violated), the side and the limit crossed:
/// see [`BoundMonitor::excess`].
fn excess(lower: Option<f64>, upper: Option<f64>, v: f64) -> Option<(BoundSide, f64, f64)> {
    if let Some(hi) = upper {
        if v > hi + slack(hi) {
            return Some((BoundSide::Upper, hi, v - hi));
        }
    }
    if let Some(lo) = lower {
        if v < lo - slack(lo) {
            return Some((BoundSide::Lower, lo, lo - v));
        }
    }
    None
}

/// Bisects `[lo, hi]` for the first time a bound's value is `past` its limit: it is not at
/// `lo`, it is at `hi`, where the value is `v_hi`. `value_at(t)` is the value at `t`, or `None`
/// where there is none, which ends the bisection without a result. Returns the first time
/// found past the limit, to `tol` (at most 200 halvings), and the value there.
fn bisect_crossing(
    mut lo: f64,
    mut hi: f64,
    mut v_hi: f64,
    tol: f64,
    mut value_at: impl FnMut(f64) -> Option<f64>,
    past: impl Fn(f64) -> bool,
) -> Option<(f64, f64)> {
    for _ in 0..200 {
        if hi - lo <= tol {
            break;
        }
        let mid = 0.5 * (lo + hi);
        let v = value_at(mid)?;
        if past(v) {
            (hi, v_hi) = (mid, v);
        } else {
            lo = mid;
        }
    }
    Some((hi, v_hi))
}

/// How far a value may lie past `limit` and still be on it (see [`BoundMonitor::excess`]).
fn slack(limit: f64) -> f64 {
    BOUND_SLACK * limit.abs().max(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::NoInputs;
    use crate::{track, BoundInfo, Describe, Dims, TimeGrid, TrackError, TrackOptions};
    use std::f64::consts::PI;

    /// A slider driven by `s = 0.5 sin(2 pi t)`, with the bounds `-0.4 <= s <= 0.3` and
    /// `s >= 0.1` (violated at t = 0).
    struct Slider;

    const AMPLITUDE: f64 = 0.5;

    fn s_of(t: f64) -> [f64; 2] {
        let w = 2.0 * PI;
        [AMPLITUDE * (w * t).sin(), AMPLITUDE * w * (w * t).cos()]
    }

    /// `s(t) = v` at `asin(v / A) / (2 pi)` (and the mirror times).
    fn time_of(v: f64) -> f64 {
        (v / AMPLITUDE).asin() / (2.0 * PI)
    }

    impl Describe for Slider {
        fn name(&self) -> &str {
            "slider"
        }
        fn coord_name(&self, _: usize) -> &str {
            "s"
        }
        fn constraint_name(&self, _: usize) -> &str {
            "drive"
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
        fn bound_info(&self, i: usize) -> BoundInfo<'_> {
            [
                BoundInfo { name: "stroke", expr: "s", lower: Some(-0.4), upper: Some(0.3) },
                BoundInfo { name: "lifted", expr: "s", lower: Some(0.1), upper: None },
            ][i]
        }
        fn initial_guess(&self, q: &mut [f64]) {
            q[0] = 0.0;
        }
        fn coord_range(&self, _: usize) -> Option<(f64, f64)> {
            None
        }
    }

    impl Mechanism for Slider {
        fn dims(&self) -> Dims {
            Dims { n: 1, m: 1, bounds: 2, ..Dims::default() }
        }
        fn supplied_input(&self, _: usize) -> usize {
            0
        }
        fn inputs(&self, _: f64, _: &[[f64; 3]], _: &mut [[f64; 3]]) {}
        fn residual(&self, q: &[f64], t: f64, _: &[[f64; 3]], g: &mut [f64]) {
            g[0] = q[0] - s_of(t)[0];
        }
        fn jacobian(&self, _: &[f64], _: f64, _: &[[f64; 3]], j: &mut [f64]) {
            j[0] = 1.0;
        }
        fn g_t(&self, _: &[f64], t: f64, _: &[[f64; 3]], out: &mut [f64]) {
            out[0] = -s_of(t)[1];
        }
        fn g_tt(&self, _: &[f64], t: f64, _: &[[f64; 3]], out: &mut [f64]) {
            out[0] = (2.0 * PI).powi(2) * s_of(t)[0];
        }
        fn j_t(&self, _: &[f64], _: f64, _: &[[f64; 3]], out: &mut [f64]) {
            out[0] = 0.0;
        }
        fn gamma(&self, _: &[f64], _: &[f64], t: f64, _: &[[f64; 3]], out: &mut [f64]) {
            out[0] = -(2.0 * PI).powi(2) * s_of(t)[0];
        }
        fn points(&self, _: &[f64], _: f64, _: &[[f64; 3]], _: &mut [[f64; 3]]) {}
        fn point_velocities(&self, _: &[f64], _: &[f64], _: f64, _: &[[f64; 3]], _: &mut [[f64; 3]]) {}
        fn outputs(&self, _: &[f64], _: f64, _: &[[f64; 3]], _: &mut [f64]) {}
        fn bound_values(&self, q: &[f64], _: f64, _: &[[f64; 3]], out: &mut [f64]) {
            out.fill(q[0]);
        }
    }

    /// A located time of a crossing at `t_true`: the first time found on the new side.
    fn assert_located(t: f64, t_true: f64, tol: f64) {
        assert!(
            t >= t_true - 1e-12 && t - t_true <= tol,
            "located {t:.15} vs {t_true:.15}: {:.1e}",
            t - t_true
        );
    }

    /// The closed-form intervals of the slider over two periods: `stroke` past 0.3 on
    /// `(a, 1/2 - a)` and past -0.4 on `(1/2 + b, 1 - b)`, each again a period later;
    /// `lifted` below 0.1 from the start to `c`, on `(1/2 - c, 1 + c)` and from `3/2 - c` on.
    fn expected() -> Vec<(usize, BoundSide, f64, Option<f64>)> {
        let (a, b, c) = (time_of(0.3), time_of(0.4), time_of(0.1));
        let (up, low) = (BoundSide::Upper, BoundSide::Lower);
        let mut list = vec![
            (1, low, 0.0, Some(c)),
            (0, up, a, Some(0.5 - a)),
            (1, low, 0.5 - c, Some(1.0 + c)),
            (0, low, 0.5 + b, Some(1.0 - b)),
            (0, up, 1.0 + a, Some(1.5 - a)),
            (1, low, 1.5 - c, None),
            (0, low, 1.5 + b, Some(2.0 - b)),
        ];
        list.sort_by(|x, y| x.2.total_cmp(&y.2));
        list
    }

    fn knot<'a>(t: f64, q: &'a mut [f64; 1], qd: &'a mut [f64; 1]) -> Knot<'a> {
        [q[0], qd[0]] = s_of(t);
        Knot { t, q, qd }
    }

    /// Tracking records every leave and return, located on solved configurations to the
    /// location tolerance, while the first violations stay one per bound.
    #[test]
    fn tracking_records_every_interval_at_the_closed_form_times() {
        let opts = TrackOptions::default();
        let out = track(&Slider, &TimeGrid::new(0.0, 2.0, 0.01), &[0.0], &mut NoInputs, &opts);
        assert!(out.is_complete(), "{:?}", out.error);
        let got = &out.bound_intervals;
        let want = expected();
        assert_eq!(got.len(), want.len(), "{got:#?}");
        for (g, &(index, side, t0, t1)) in got.iter().zip(&want) {
            assert_eq!((g.index, g.side, g.from_start), (index, side, t0 == 0.0), "{g:?}");
            assert_eq!(&*g.name, ["stroke", "lifted"][index]);
            assert_located(g.t_start, t0, opts.locate_tol);
            match (g.t_end, t1) {
                (Some(t), Some(t1)) => assert_located(t, t1, opts.locate_tol),
                (None, None) => {}
                other => panic!("{other:?} in {g:?}"),
            }
            // the values on the violating side at the start, within the limits at the end
            let past = excess(
                Some(g.limit).filter(|_| side == BoundSide::Lower),
                Some(g.limit).filter(|_| side == BoundSide::Upper),
                g.value_start,
            );
            assert!(past.is_some(), "{g:?}");
            assert!(
                g.value_end.is_none_or(|v| excess(Some(-0.4), Some(0.3), v).is_none() || index == 1),
                "{g:?}"
            );
        }
        // the first violations: as they were, one per bound, each at its first interval's start
        let v = &out.bound_violations;
        assert_eq!(v.len(), 2, "{v:?}");
        assert_eq!((v[0].index, v[0].t), (1, 0.0));
        assert_eq!((v[1].index, v[1].t, v[1].side), (0, got[1].t_start, BoundSide::Upper));
        assert_eq!(v[1].value, got[1].value_start);
    }

    /// `stop_on_bound` stops where it did: at the first violation (here the start), with the
    /// interval open.
    #[test]
    fn stopping_at_a_bound_leaves_its_interval_open() {
        let opts = TrackOptions::default().with_stop_on_bound(true);
        let out = track(&Slider, &TimeGrid::new(0.0, 2.0, 0.01), &[0.0], &mut NoInputs, &opts);
        assert!(
            matches!(out.error, Some(TrackError::Bound(ref v)) if v.index == 1 && v.t == 0.0),
            "{:?}",
            out.error
        );
        assert_eq!(out.trajectory.len(), 1);
        let [i] = &out.bound_intervals[..] else { panic!("{:?}", out.bound_intervals) };
        assert_eq!((i.index, i.t_start, i.t_end, i.from_start), (1, 0.0, None, true));
    }

    /// The monitor on its own, on the exact interpolant's knots: a crossing only on the steps
    /// where a bound changes sides, located on the Hermite interpolant; `reset` forgets all.
    #[test]
    fn the_monitor_opens_and_closes_intervals_on_the_interpolant() {
        let mut m = BoundMonitor::new(&Slider);
        let (mut qa, mut qda, mut qb, mut qdb) = ([0.0], [0.0], [0.0], [0.0]);
        assert_eq!(m.check_start(&Slider, &mut NoInputs, &mut [], knot(0.0, &mut qa, &mut qda)), 1);
        let (dt, mut crossing_steps) = (0.01, 0);
        for k in 1..=200 {
            let (ta, tb) = ((k - 1) as f64 * dt, k as f64 * dt);
            let (a, b) = (knot(ta, &mut qa, &mut qda), knot(tb, &mut qb, &mut qdb));
            let new = m.check_step(&Slider, &mut NoInputs, &mut [], a, b, &[], 1e-12);
            assert!(new <= 1);
            crossing_steps += usize::from(m.crossed());
            // the window test agrees with the state: a change of sides is a crossing
            let changed = |t0: f64, t1: f64| {
                let side = |t: f64| excess(Some(-0.4), Some(0.3), s_of(t)[0]).map(|x| x.0);
                let lifted = |t: f64| s_of(t)[0] < 0.1 - slack(0.1);
                side(t0) != side(t1) || lifted(t0) != lifted(t1)
            };
            assert_eq!(m.crossed(), changed(ta, tb), "step to {tb}");
        }
        let want = expected();
        assert_eq!(
            crossing_steps,
            2 * want.len() - 2,
            "every leave and return but the start and the open end"
        );
        assert_eq!(m.intervals().len(), want.len());
        // the cubic interpolant of a sine at 10 ms is good to about 1e-9 s here
        for (g, &(_, _, t0, t1)) in m.intervals().iter().zip(&want) {
            assert!((g.t_start - t0).abs() < 1e-7, "{g:?} vs {t0}");
            assert!(g.t_end.zip(t1).is_none_or(|(t, t1)| (t - t1).abs() < 1e-7), "{g:?} vs {t1:?}");
        }
        assert_eq!(m.violations().len(), 2);
        m.reset();
        assert!(m.intervals().is_empty() && m.violations().is_empty() && !m.crossed());
        assert_eq!(m.window, m.within);
    }

    /// One step from past the upper limit to past the lower one closes the first interval and
    /// opens the next within it, in that order; a NaN value changes nothing.
    #[test]
    fn a_step_across_both_limits_closes_and_opens() {
        let mut m = BoundMonitor::new(&Slider);
        let (mut qa, mut qda, mut qb, mut qdb) = ([0.0], [0.0], [0.0], [0.0]);
        let a = knot(0.25, &mut qa, &mut qda);
        m.check_start(&Slider, &mut NoInputs, &mut [], a);
        assert_eq!(m.intervals().len(), 1, "stroke past 0.3 at the start; lifted holds");
        let b = knot(0.75, &mut qb, &mut qdb);
        assert_eq!(m.check_step(&Slider, &mut NoInputs, &mut [], a, b, &[], 1e-12), 1, "lifted's first");
        let list = m.intervals();
        assert_eq!(list.len(), 3, "{list:#?}");
        // (within a step, in the order of the bounds)
        let (up, low, lifted) = (&list[0], &list[1], &list[2]);
        assert_eq!((up.index, up.side, low.index, low.side), (0, BoundSide::Upper, 0, BoundSide::Lower));
        assert_eq!((lifted.index, lifted.side), (1, BoundSide::Lower));
        let (end, start) = (up.t_end.unwrap(), low.t_start);
        assert!(0.25 < end && end < lifted.t_start && lifted.t_start < start && start < 0.75, "{list:#?}");
        assert!(up.value_end.unwrap() <= 0.3 && low.value_start < -0.4 && low.t_end.is_none());
        // NaN at the next point: no change of state, no crossing
        let (mut qn, mut qdn) = ([f64::NAN], [0.0]);
        let n = Knot { t: 0.8, q: &mut qn, qd: &mut qdn };
        assert_eq!(m.check_step(&Slider, &mut NoInputs, &mut [], b, n, &[], 1e-12), 0);
        assert!(!m.crossed() && m.intervals().len() == 3);
    }
}
