//! Operational bounds `lower <= b_i(q, t) <= upper` checked along a tracked trajectory.
//!
//! After each accepted step the bounded expressions are evaluated at the new grid point. The
//! first time a bound is found violated, the crossing is located between the two grid points:
//! q(t) is the cubic Hermite interpolant of the step (it matches q and qd at both ends, see
//! [`crate::trajectory`]), inputs come from the [`InputSource`] at each trial time, and the
//! signed excess `b_i - upper` (or `lower - b_i`) is bisected to the location tolerance. The
//! tracker then locates each such crossing again on solved configurations (Newton at each
//! bisection time: `BoundMonitor::relocate_on_solutions`), so the time is exact to the
//! tolerance even where the interpolant is poor, as next to a singularity; a step that fails
//! at a singularity is checked up to the last regular time located. The reported time is the
//! first one found violated, so the reported value lies on the violating side of the limit.
//! Each bound is reported once per run (its first violation).
//!
//! Checking allocates nothing: names are shared `Arc<str>`s made once in
//! [`BoundMonitor::new`], and the violation list has room for every bound.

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
    /// Bound index (as in [`Mechanism::bound_info`]).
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

/// Checks every bound of a mechanism along a trajectory and keeps the first violations.
#[derive(Clone, Debug)]
pub struct BoundMonitor {
    names: Vec<Arc<str>>,
    exprs: Vec<Arc<str>>,
    lower: Vec<Option<f64>>,
    upper: Vec<Option<f64>>,
    /// The values each bound accepts without a look at [`BoundMonitor::excess`]: the limits
    /// widened by their slack (infinite where absent), the per-step test.
    within: Vec<(f64, f64)>,
    values: Vec<f64>,
    trial_values: Vec<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    reported: Vec<bool>,
    violations: Vec<BoundViolation>,
}

impl BoundMonitor {
    /// A monitor for `mech`'s bounds.
    pub fn new<M: Mechanism + ?Sized>(mech: &M) -> Self {
        let d = mech.dims();
        let infos: Vec<_> = (0..d.bounds).map(|i| mech.bound_info(i)).collect();
        BoundMonitor {
            names: infos.iter().map(|b| Arc::from(b.name)).collect(),
            exprs: infos.iter().map(|b| Arc::from(b.expr)).collect(),
            lower: infos.iter().map(|b| b.lower).collect(),
            upper: infos.iter().map(|b| b.upper).collect(),
            within: infos
                .iter()
                .map(|b| {
                    let lo = b.lower.map_or(f64::NEG_INFINITY, |lo| lo - slack(lo));
                    let hi = b.upper.map_or(f64::INFINITY, |hi| hi + slack(hi));
                    (lo, hi)
                })
                .collect(),
            values: vec![0.0; d.bounds],
            trial_values: vec![0.0; d.bounds],
            q: vec![0.0; d.n],
            qd: vec![0.0; d.n],
            reported: vec![false; d.bounds],
            violations: Vec::with_capacity(d.bounds),
        }
    }

    /// Forgets every reported violation (a new run).
    pub fn reset(&mut self) {
        self.reported.fill(false);
        self.violations.clear();
    }

    /// The violations found so far, in order of detection (and of time within a step).
    pub fn violations(&self) -> &[BoundViolation] {
        &self.violations
    }

    /// The bound values at the last checked point.
    pub fn values(&self) -> &[f64] {
        &self.values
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

    /// Checks the first point of a run; violations there are located at `a.t`. Returns how
    /// many new violations were recorded.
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
            if self.reported[i] {
                continue;
            }
            if let Some((side, limit, _)) = self.excess(i, self.values[i]) {
                self.record(i, side, limit, a.t, self.values[i], a.t);
                new += 1;
            }
        }
        new
    }

    /// Checks the new grid point `b` after a step from `a`, locating each new violation
    /// within `[a.t, b.t]` to `tol` along the Hermite interpolant (coordinates in `wrap`
    /// unwrapped). Returns how many new violations were recorded.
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
        for i in 0..self.values.len() {
            let (lo, hi) = self.within[i];
            if self.reported[i] || (lo..=hi).contains(&self.values[i]) {
                continue;
            }
            let Some((side, limit, _)) = self.excess(i, self.values[i]) else {
                continue;
            };
            let (past, v_b) = (self.past(i, side), self.values[i]);
            let (q, qd, values) = (&mut self.q, &mut self.qd, &mut self.trial_values);
            let value_at = |t| {
                hermite(a, b, t, wrap, q, qd);
                inputs.inputs_at(t, u);
                mech.bound_values(q, t, u, values);
                Some(values[i])
            };
            // (the interpolant has a value everywhere: the fallback is never taken)
            let (t, v) = bisect_crossing(a.t, b.t, v_b, tol, value_at, past).unwrap_or((b.t, v_b));
            self.record(i, side, limit, t, v, b.t);
        }
        self.violations[first_new..].sort_unstable_by(|x, y| x.t.total_cmp(&y.t));
        self.violations.len() - first_new
    }

    /// Locates again the violations recorded from `first` on, which [`BoundMonitor::check_step`]
    /// placed on the Hermite interpolant of a step: by bisection of `[lo, hi]` (`lo` a solved
    /// point within the limits, `hi` the point that revealed them) on the solved
    /// configurations themselves. `values_at(t, out)` writes the bound values at the point
    /// solved at `t`, or returns false when there is none (near a singularity): that violation
    /// keeps the interpolant's time. The located times are then exact to `tol`, however far
    /// the interpolant strays (near a fold qd grows without bound, and so does its error).
    pub(crate) fn relocate_on_solutions(
        &mut self,
        first: usize,
        lo: f64,
        hi: f64,
        tol: f64,
        mut values_at: impl FnMut(f64, &mut [f64]) -> bool,
    ) {
        for k in first..self.violations.len() {
            let (i, side) = (self.violations[k].index, self.violations[k].side);
            // the value at hi is the one check_step saw
            let (past, v_hi) = (self.past(i, side), self.values[i]);
            let values = &mut self.trial_values;
            let value_at = |t| values_at(t, values).then(|| values[i]);
            if let Some((t, v)) = bisect_crossing(lo, hi, v_hi, tol, value_at, past) {
                (self.violations[k].t, self.violations[k].value) = (t, v);
            }
        }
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
