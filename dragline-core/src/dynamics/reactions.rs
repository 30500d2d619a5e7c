//! Reaction bounds along a run: each excursion past a limit as a [`BoundInterval`], both ends
//! located by bisection on the reactions computed at trial times (the forward run integrates
//! to them, the inverse run solves the configuration there), to the location tolerance.

use std::sync::Arc;

use super::point::reaction_values;
use super::{Dynamics, Reaction};
use crate::bounds::{BoundInterval, BoundSide, BOUND_SLACK};

/// At most this many state changes of one bound are located within one step.
const MAX_CHANGES_PER_STEP: usize = 4;

/// Watches every reaction bound of a model from point to point.
#[derive(Clone, Debug)]
pub(super) struct ReactionMonitor {
    names: Vec<Arc<str>>,
    exprs: Vec<Arc<str>>,
    lower: Vec<Option<f64>>,
    upper: Vec<Option<f64>>,
    /// Per bound, the side it is past and its open interval, or `None` within its limits.
    open: Vec<Option<(BoundSide, usize)>>,
    /// The reactions at the last point checked, and at a trial time.
    pub(super) values: Vec<f64>,
    trial: Vec<f64>,
    tol: f64,
}

fn slack(limit: f64) -> f64 {
    BOUND_SLACK * limit.abs().max(1.0)
}

/// The column name of a reaction: `<rope>_tension`, `<row>_force`, `<input>_force`.
pub fn reaction_column<M: Dynamics + ?Sized>(mech: &M, reaction: Reaction) -> String {
    match reaction {
        Reaction::Tension(k) => format!("{}_tension", mech.rope(k).name),
        Reaction::Row(i) => format!("{}_force", mech.constraint_name(i)),
        Reaction::Drive(i) => format!("{}_force", mech.input_name(i)),
    }
}

impl ReactionMonitor {
    /// A monitor of `mech`'s reaction bounds, locating crossings to `tol` seconds.
    pub(super) fn new<M: Dynamics + ?Sized>(mech: &M, tol: f64) -> Self {
        let k = mech.dynamic_dims().reaction_bounds;
        let infos: Vec<_> = (0..k).map(|i| mech.reaction_bound(i)).collect();
        ReactionMonitor {
            names: infos.iter().map(|b| Arc::from(b.name)).collect(),
            exprs: infos.iter().map(|b| Arc::from(reaction_column(mech, b.reaction))).collect(),
            lower: infos.iter().map(|b| b.lower).collect(),
            upper: infos.iter().map(|b| b.upper).collect(),
            open: vec![None; k],
            values: vec![0.0; k],
            trial: vec![0.0; k],
            tol,
        }
    }

    /// Which limit value `v` of bound `k` is past, if any.
    fn state(&self, k: usize, v: f64) -> Option<BoundSide> {
        if let Some(lo) = self.lower[k] {
            if v < lo - slack(lo) {
                return Some(BoundSide::Lower);
            }
        }
        if let Some(hi) = self.upper[k] {
            if v > hi + slack(hi) {
                return Some(BoundSide::Upper);
            }
        }
        None
    }

    fn limit(&self, k: usize, side: BoundSide) -> f64 {
        match side {
            BoundSide::Lower => self.lower[k].unwrap_or(f64::NEG_INFINITY),
            BoundSide::Upper => self.upper[k].unwrap_or(f64::INFINITY),
        }
    }

    /// Moves bound `k` from its current state to the state of `v` at time `t`.
    fn change(&mut self, k: usize, t: f64, v: f64, from_start: bool, intervals: &mut Vec<BoundInterval>) {
        if let Some((_, i)) = self.open[k].take() {
            intervals[i].t_end = Some(t);
            intervals[i].value_end = Some(v);
        }
        if let Some(side) = self.state(k, v) {
            self.open[k] = Some((side, intervals.len()));
            intervals.push(BoundInterval {
                index: k,
                name: self.names[k].clone(),
                expr: self.exprs[k].clone(),
                side,
                limit: self.limit(k, side),
                t_start: t,
                value_start: v,
                t_end: None,
                value_end: None,
                from_start,
            });
        }
    }

    /// Checks the first point of a run (reactions `mu` at time `t`).
    pub(super) fn start<M: Dynamics + ?Sized>(
        &mut self,
        mech: &M,
        t: f64,
        mu: &[f64],
        intervals: &mut Vec<BoundInterval>,
    ) {
        self.open.fill(None);
        reaction_values(mech, mu, &mut self.values);
        for k in 0..self.values.len() {
            let v = self.values[k];
            if self.state(k, v).is_some() {
                self.change(k, t, v, true, intervals);
            }
        }
    }

    /// Loads the reactions of the point that ends the next [`ReactionMonitor::step`], from
    /// its multipliers `mu`.
    pub(super) fn load<M: Dynamics + ?Sized>(&mut self, mech: &M, mu: &[f64]) {
        reaction_values(mech, mu, &mut self.values);
    }

    /// Checks the step from the last point at `t_a` to the point at `t_b` just loaded,
    /// bisecting every change of state with `reactions_at(t, out)`, which writes every
    /// bound's reaction at a time inside the step.
    pub(super) fn step<E>(
        &mut self,
        t_a: f64,
        t_b: f64,
        intervals: &mut Vec<BoundInterval>,
        mut reactions_at: impl FnMut(f64, &mut [f64]) -> Result<(), E>,
    ) -> Result<(), E> {
        for k in 0..self.values.len() {
            let end = self.state(k, self.values[k]);
            let mut lo = t_a;
            for _ in 0..MAX_CHANGES_PER_STEP {
                let cur = self.open[k].map(|(s, _)| s);
                if cur == end {
                    break;
                }
                // bisect for the first time found in another state than `cur`
                let (mut a, mut b, mut vb) = (lo, t_b, self.values[k]);
                while b - a > self.tol {
                    let mid = 0.5 * (a + b);
                    if mid <= a || mid >= b {
                        break;
                    }
                    reactions_at(mid, &mut self.trial)?;
                    if self.state(k, self.trial[k]) == cur {
                        a = mid;
                    } else {
                        (b, vb) = (mid, self.trial[k]);
                    }
                }
                self.change(k, b, vb, false, intervals);
                lo = b;
            }
        }
        Ok(())
    }
}
