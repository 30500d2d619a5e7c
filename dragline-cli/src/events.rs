//! The `events` of a run (the JSON key of `track`, `integrate` and `solve`, see `docs/cli.md`):
//! bounds left and re-entered, coordinate ranges left and re-entered, and what stopped the run,
//! each with its times at full precision.

use dragline::trajectory::{hermite, Knot};
use dragline::{
    BoundInterval, BoundMonitor, BoundSide, Describe, InputSource, Mechanism, Model, SolveError, TrackError,
};
use serde_json::{json, Value};

/// One event of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    /// `bound`, `range`, `singular`, `lost`, `jump` or `stop`.
    pub kind: &'static str,
    /// The bound's name, the coordinate's (range, singular, jump), or none.
    pub name: Option<String>,
    /// When it starts.
    pub t_start: f64,
    /// When it ends (a bound or range holds again); `None` while it lasts.
    pub t_end: Option<f64>,
    /// The coordinates at `t_start`, where known.
    pub q: Option<Vec<f64>>,
    /// The human text, times with [`time_decimals`] decimals.
    pub message: String,
}

/// Decimals for event times (and values) in messages: one more than the location
/// tolerance's, so the printed time is good to the tolerance (1e-9 s: 10), and at least 4.
pub fn time_decimals(tol: f64) -> usize {
    // (the guard keeps 1e-9, whose logarithm is not exactly -9, at 9 + 1)
    let digits = (-tol.log10() - 1e-6).ceil();
    if digits.is_finite() {
        (digits as usize + 1).clamp(4, 17)
    } else {
        17
    }
}

/// The events as the JSON list: `q` an object coordinate name -> value, times as they are
/// (serde_json writes the shortest text that reads back as the same f64).
pub fn to_json(model: &Model, events: &[Event]) -> Value {
    let list: Vec<Value> = events
        .iter()
        .map(|e| {
            let q = e.q.as_ref().map(|q| {
                let map: serde_json::Map<String, Value> =
                    q.iter().enumerate().map(|(i, v)| (model.coord_name(i).to_string(), json!(v))).collect();
                Value::Object(map)
            });
            json!({
                "kind": e.kind, "name": e.name, "t_start": e.t_start, "t_end": e.t_end, "q": q,
                "message": e.message,
            })
        })
        .collect();
    Value::Array(list)
}

/// Orders events by their start (a stable sort: at the same time bounds before ranges before
/// what stopped the run, as they are collected).
pub fn sort(events: &mut [Event]) {
    events.sort_by(|a, b| a.t_start.total_cmp(&b.t_start));
}

/// A bound interval as an event, with the coordinates `q` at its start. `single_point`: the
/// run is one configuration (`solve`).
pub fn bound(b: &BoundInterval, q: Option<Vec<f64>>, decimals: usize, single_point: bool) -> Event {
    let d = decimals;
    let expr = &b.expr;
    let head = bound_text(&b.name, expr, b.side, b.limit);
    let message = if single_point {
        format!("{head} violated at t = {:.d$} s ({expr} = {:.d$})", b.t_start, b.value_start)
    } else {
        let from = if b.from_start { "from the start, " } else { "from " };
        let start = format!("{head} violated {from}t = {:.d$} s ({expr} = {:.d$})", b.t_start, b.value_start);
        match (b.t_end, b.value_end) {
            (Some(t), Some(v)) => format!("{start}, to t = {t:.d$} s ({expr} = {v:.d$})"),
            _ => format!("{start}, to the end of the run"),
        }
    };
    Event { kind: "bound", name: Some(b.name.to_string()), t_start: b.t_start, t_end: b.t_end, q, message }
}

/// `bound NAME: EXPR <= LIMIT` (the name left out when it is the expression), as
/// `bound_violations` writes it.
fn bound_text(name: &str, expr: &str, side: BoundSide, limit: f64) -> String {
    let label = if name != expr { format!("{name}: ") } else { String::new() };
    let op = match side {
        BoundSide::Lower => ">=",
        BoundSide::Upper => "<=",
    };
    format!("bound {label}{expr} {op} {limit}")
}

/// The intervals of every bound along the points `(t, q, qd)` of a run that has no bound
/// checks of its own (`integrate`, `solve`): each leave and return located to `tol` on the
/// cubic Hermite interpolant between the points (coordinates in `wrap` unwrapped), each with
/// the interpolated coordinates at its start.
pub fn bounds_along<'a, I: InputSource + ?Sized>(
    model: &Model,
    inputs: &mut I,
    points: &[Knot<'a>],
    wrap: &[(usize, f64, f64)],
    tol: f64,
) -> Vec<(BoundInterval, Vec<f64>)> {
    let Some(first) = points.first() else { return Vec::new() };
    let mut monitor = BoundMonitor::new(model);
    let mut u = vec![[0.0; 3]; model.dims().supplied];
    monitor.check_start(model, inputs, &mut u, *first);
    for w in points.windows(2) {
        monitor.check_step(model, inputs, &mut u, w[0], w[1], wrap, tol);
    }
    let n = model.dims().n;
    let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
    monitor
        .intervals()
        .iter()
        .map(|b| {
            // the step holding t_start (the first point at the start)
            let k = points.partition_point(|p| p.t < b.t_start);
            if k == 0 {
                q.copy_from_slice(first.q);
            } else {
                let k = k.min(points.len() - 1);
                hermite(points[k - 1], points[k], b.t_start, wrap, &mut q, &mut qd);
            }
            (b.clone(), q.clone())
        })
        .collect()
}

/// The coordinates whose declared range is checked: those with a range that is not a full
/// turn (full turns are wrapped instead), as `(index, lo, hi)`.
pub fn checked_ranges(model: &Model) -> Vec<(usize, f64, f64)> {
    let wrapped: Vec<usize> = dragline::full_turn_wraps(model).iter().map(|w| w.0).collect();
    (0..model.dims().n)
        .filter(|i| !wrapped.contains(i))
        .filter_map(|i| model.coord_range(i).map(|(lo, hi)| (i, lo, hi)))
        .collect()
}

/// Whether `v` lies outside `lo .. hi` (by more than a relative 1e-12).
pub fn out_of_range(lo: f64, hi: f64, v: f64) -> bool {
    let slack = 1e-12 * lo.abs().max(hi.abs()).max(1.0);
    !(lo - slack..=hi + slack).contains(&v)
}

/// Each interval a coordinate spends outside its declared range, at the points `(t, q)` of a
/// run: from the first point outside to the first point inside again (`None`: to the end).
/// Not located between points. `single_point`: the run is one configuration (`solve`).
pub fn ranges<'a>(
    model: &Model,
    points: impl IntoIterator<Item = (f64, &'a [f64])>,
    decimals: usize,
    single_point: bool,
) -> Vec<Event> {
    let d = decimals;
    let ranges = checked_ranges(model);
    let mut open: Vec<Option<usize>> = vec![None; ranges.len()];
    let mut events: Vec<Event> = Vec::new();
    for (t, q) in points {
        for (k, &(i, lo, hi)) in ranges.iter().enumerate() {
            let name = model.coord_name(i);
            match (open[k], out_of_range(lo, hi, q[i])) {
                (None, true) => {
                    open[k] = Some(events.len());
                    events.push(Event {
                        kind: "range",
                        name: Some(name.to_string()),
                        t_start: t,
                        t_end: None,
                        q: Some(q.to_vec()),
                        message: format!(
                            "coordinate {name} {} its range {lo} .. {hi} at t = {t:.d$} s ({name} = {:.d$})",
                            if single_point { "is outside" } else { "left" },
                            q[i]
                        ),
                    });
                }
                (Some(e), false) => {
                    open[k] = None;
                    let e = &mut events[e];
                    e.t_end = Some(t);
                    e.message += &format!(" and was back in it at t = {t:.d$} s ({name} = {:.d$})", q[i]);
                }
                _ => {}
            }
        }
    }
    for e in open.into_iter().flatten().filter(|_| !single_point) {
        events[e].message += " and was not back in it at the end of the run";
    }
    events
}

/// The event of what stopped a tracking run: `singular` for a singularity located
/// ([`TrackError::Singular`]) or a singular J where the run could not start
/// ([`SolveError::Singular`]), `jump` for a solution lost in a jump ([`TrackError::Lost`] with
/// [`SolveError::Jump`]), `lost` for any other lost solution, and `stop` for the rest (a stop
/// at a bound, a failed start, non-finite inputs, an invalid grid). `last` is the time of the
/// run's last point (or its start without one); `q_at` gives the coordinates at a time where
/// it can (a stop at a bound).
pub fn stopped(
    error: &TrackError,
    last: f64,
    decimals: usize,
    q_at: impl FnOnce(f64) -> Option<Vec<f64>>,
) -> Event {
    let d = decimals;
    match error {
        TrackError::Singular { t, cond, coord, bracket, q, kind, .. } => Event {
            kind: "singular",
            name: (!coord.is_empty()).then(|| coord.clone()),
            t_start: *t,
            t_end: None,
            q: Some(q.clone()),
            message: format!(
                "singular Jacobian at t = {t:.d$} s (condition estimate {cond:.1e}) in column {coord}, \
                 located between t = {:.d$} and {:.d$} s: {kind}",
                bracket.0, bracket.1
            ),
        },
        TrackError::Lost { t, t_fail, cond, cause } => {
            let lost = format!("solution lost after t = {t:.d$} s with J regular there (condition estimate {cond:.1e})");
            match cause.as_deref() {
                Some(SolveError::Jump { t_from, t: t_to, coord, moved, expected, .. }) => Event {
                    kind: "jump",
                    name: Some(coord.clone()),
                    t_start: *t,
                    t_end: None,
                    q: None,
                    message: format!(
                        "{lost}: the solution jumped in the step from t = {t_from:.d$} to {t_to:.d$} s: \
                         {coord} moved by {moved:.3e} where its velocities give {expected:.3e}"
                    ),
                },
                other => Event {
                    kind: "lost",
                    name: None,
                    t_start: *t,
                    t_end: None,
                    q: None,
                    message: match other {
                        Some(e) => format!("{lost}; at t = {t_fail:.d$} s the solve failed: {e}"),
                        None => format!(
                            "{lost}; at t = {t_fail:.d$} s Newton converged onto another branch (det J changed sign)"
                        ),
                    },
                },
            }
        }
        TrackError::Solve(SolveError::Singular { t, cond, coord, .. }) => Event {
            kind: "singular",
            name: Some(coord.clone()),
            t_start: *t,
            t_end: None,
            q: None,
            message: format!(
                "run stopped: singular Jacobian at t = {t:.d$} s (condition estimate {cond:.1e}) in column {coord}"
            ),
        },
        TrackError::Bound(v) => Event {
            kind: "stop",
            name: Some(v.name.to_string()),
            t_start: v.t,
            t_end: None,
            q: q_at(v.t),
            message: format!(
                "run stopped at a bound (--stop-on-bound): {} violated at t = {:.d$} s ({} = {:.d$})",
                bound_text(&v.name, &v.expr, v.side, v.limit),
                v.t,
                v.expr,
                v.value
            ),
        },
        other => {
            let t = match other {
                TrackError::Solve(e) => e.time(),
                TrackError::Grid { t0, .. } => Some(*t0),
                _ => None,
            };
            Event {
                kind: "stop",
                name: None,
                t_start: t.unwrap_or(last),
                t_end: None,
                q: None,
                message: format!("run stopped: {other}"),
            }
        }
    }
}
