//! TEMPORARY: the shape of the shared run layer (`track::compute`) until it lands on main.
#![allow(dead_code)]

use crate::events::{self, Event};
use crate::run;
use crate::table::{Row, Table};
use dragline::{track, InputSource, Mechanism, Model, SplineInputs, TimeGrid, TrackOptions, TrackOutcome};
use serde_json::json;

pub use crate::track::TrackArgs;

pub struct TrackRun {
    pub outcome: TrackOutcome,
    pub table: Table,
    pub violations: Vec<String>,
    pub range_warnings: Vec<String>,
    pub events: Vec<Event>,
    pub stopped: Option<String>,
    pub t0: f64,
    pub last_t: f64,
}

impl TrackRun {
    pub fn extra(&self, model: &Model) -> serde_json::Map<String, serde_json::Value> {
        let mut extra = serde_json::Map::new();
        extra.insert("events".into(), events::to_json(model, &self.events));
        extra
    }
    pub fn summary(&self, model: &Model) -> serde_json::Value {
        json!({"file": model.file(), "events": events::to_json(model, &self.events)})
    }
}

pub fn options(model: &Model, stop_on_bound: bool, exact_cond: bool) -> TrackOptions {
    TrackOptions { stop_on_bound, exact_cond, newton: run::newton_options(model), ..TrackOptions::default() }
}

pub fn compute(
    model: &Model,
    inputs: &mut SplineInputs,
    grid: &TimeGrid,
    q0: &[f64],
    opts: &TrackOptions,
) -> TrackRun {
    let outcome = track(model, grid, q0, inputs, opts);
    let traj = &outcome.trajectory;
    let mut table = Table::for_model(model);
    let mut u = vec![[0.0; 3]; model.dims().supplied];
    for i in 0..traj.len() {
        inputs.inputs_at(traj.time(i), &mut u);
        let row = Row {
            t: traj.time(i),
            q: traj.q(i),
            qd: traj.qd(i),
            qdd: traj.qdd(i),
            residual: traj.residual(i),
            cond: traj.cond(i),
        };
        table.push(model, &row, &u);
    }
    let violations = outcome.bound_violations.iter().map(|v| v.to_string()).collect();
    let range_warnings = run::range_warnings(model, (0..traj.len()).map(|i| (traj.time(i), traj.q(i))));
    let last_t = if traj.is_empty() { grid.t0 } else { traj.time(traj.len() - 1) };
    let decimals = events::time_decimals(opts.locate_tol);
    let mut list: Vec<Event> =
        outcome.bound_intervals.iter().map(|b| events::bound(b, None, decimals, false)).collect();
    list.extend(events::ranges(model, (0..traj.len()).map(|i| (traj.time(i), traj.q(i))), decimals, false));
    if let Some(e) = &outcome.error {
        list.push(events::stopped(e, last_t, decimals, |_| None));
    }
    events::sort(&mut list);
    let stopped = outcome.error.as_ref().map(|e| e.to_string());
    TrackRun { outcome, table, violations, range_warnings, events: list, stopped, t0: grid.t0, last_t }
}
