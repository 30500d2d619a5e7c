//! The `events` key of `track`, `integrate` and `solve` (issue 12, item 5): bound intervals,
//! range intervals and the stops of a run, with their times at full precision, checked against
//! closed forms.

use crate::common::{dragline, scratch, stderr};
use serde_json::Value;
use std::path::Path;
use std::process::Output;

/// The location tolerance of the tracker (`TrackOptions::default().locate_tol`).
const LOCATE_TOL: f64 = 1e-9;

/// Writes a model file into `dir`.
fn model(dir: &Path, name: &str, text: &str) -> String {
    let file = dir.join(format!("{name}.loop"));
    std::fs::write(&file, text).unwrap();
    file.to_str().unwrap().to_string()
}

/// The JSON document on stdout.
fn json_stdout(o: &Output) -> Value {
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| {
        panic!("stdout is not JSON ({e}): {}\n{}", String::from_utf8_lossy(&o.stdout), stderr(o))
    })
}

fn json_file(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// (header, rows) of a CSV file.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    (header, rows)
}

/// The `events` list of a JSON summary; every event has exactly the documented keys.
fn events(v: &Value) -> Vec<Value> {
    let list = v["events"].as_array().unwrap_or_else(|| panic!("no `events` list in {v}")).clone();
    for e in &list {
        let keys: Vec<&str> = e.as_object().unwrap().keys().map(|k| k.as_str()).collect();
        let mut sorted = keys.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, ["kind", "message", "name", "q", "t_end", "t_start"], "{e}");
        assert!(
            ["bound", "range", "singular", "lost", "jump", "stop"].contains(&e["kind"].as_str().unwrap()),
            "{e}"
        );
        assert!(e["t_start"].is_f64() || e["t_start"].is_u64(), "{e}");
        assert!(e["t_end"].is_null() || e["t_end"].is_number(), "{e}");
        assert!(e["name"].is_null() || e["name"].is_string(), "{e}");
        assert!(e["q"].is_null() || e["q"].is_object(), "{e}");
    }
    list
}

fn of_kind<'a>(list: &'a [Value], kind: &str, name: Option<&str>) -> Vec<&'a Value> {
    list.iter().filter(|e| e["kind"] == kind && name.is_none_or(|n| e["name"] == n)).collect()
}

fn t_start(e: &Value) -> f64 {
    e["t_start"].as_f64().unwrap()
}

fn t_end(e: &Value) -> Option<f64> {
    e["t_end"].as_f64()
}

/// A located time `t` of a crossing at `t_true`: the first time found on the new side, so
/// within the location tolerance after it (and the rounding of the closed form before it).
fn assert_located(t: f64, t_true: f64, what: &str) {
    assert!(
        t >= t_true - 1e-12 && t - t_true <= LOCATE_TOL + 1e-12,
        "{what}: located at {t:.15}, closed form {t_true:.15} ({:.2e})",
        t - t_true
    );
}

/// The dragline digging run: the hoist rope q8 = 75 + 2.54 t reaches its limit 100.18 at
/// t = 25.18 / 2.54 = 9.91338582... s. The event has that time to the location tolerance (not
/// the 4 decimals of the message), the configuration there, and agrees with the CSV; the
/// `bound_violations` strings are unchanged.
#[test]
fn the_hoist_rope_limit_event_has_full_precision_and_agrees_with_the_csv() {
    let dir = scratch("events-hoist");
    let (csv, json) = (dir.join("dragline.csv"), dir.join("dragline.json"));
    let o = dragline(&[
        "track",
        "models/dragline.loop",
        "--t-end",
        "10",
        "--dt",
        "0.01",
        "--csv",
        csv.to_str().unwrap(),
        "--json-out",
        json.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = json_stdout(&o);
    let list = events(&summary);
    let hoist = of_kind(&list, "bound", Some("hoist_rope"));
    let [e] = hoist.as_slice() else { panic!("one hoist_rope interval expected: {list:?}") };
    let t_star = 25.18 / 2.54;
    assert_located(t_start(e), t_star, "hoist_rope");
    assert!((t_start(e) - 9.9134).abs() > 1e-6, "more than 4 decimals: {}", t_start(e));
    assert_eq!(e["t_end"], Value::Null, "the rope stays past its limit to the end: {e}");
    // the configuration there: the input at its limit, the angles solved
    let q = e["q"].as_object().unwrap();
    assert_eq!(q.keys().len(), 3, "{e}");
    for name in ["q4", "q5", "q6"] {
        assert!(q[name].as_f64().unwrap().is_finite(), "{e}");
    }
    // the message gives the time to one decimal beyond the tolerance's
    let msg = e["message"].as_str().unwrap();
    assert!(msg.contains(&format!("t = {:.10} s", t_start(e))), "{msg}");
    // the CSV: q8 at the grid points around the event is below and past the limit, and its
    // linear interpolation (q8 is linear in t) crosses 100.18 at the event's time
    let (header, rows) = read_csv(&csv);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (t, q8) = (col("t"), col("q8"));
    let k = rows.iter().position(|r| r[t] >= t_start(e)).unwrap();
    assert!(rows[k - 1][q8] <= 100.18 && rows[k][q8] > 100.18, "{:?} {:?}", rows[k - 1], rows[k]);
    let (a, b) = (&rows[k - 1], &rows[k]);
    let t_csv = a[t] + (100.18 - a[q8]) * (b[t] - a[t]) / (b[q8] - a[q8]);
    assert!((t_start(e) - t_csv).abs() <= LOCATE_TOL + 1e-9, "{} vs CSV {t_csv}", t_start(e));
    // the same events in the JSON file, and bound_violations as before
    let file = json_file(&json);
    assert_eq!(file["events"], summary["events"]);
    let violations = summary["bound_violations"].as_array().unwrap();
    assert!(violations
        .iter()
        .any(|v| v.as_str().unwrap().contains("hoist_rope: q8 <= 100.18 violated at t = 9.9134 s")));
    assert_eq!(file["bound_violations"], summary["bound_violations"]);
}

/// A slider driven by `s = 0.5 sin(2 pi t)` with the bound `-0.4 <= s <= 0.3`, one that holds
/// only from `s >= 0.1` (violated at the start) and the range `-0.45 .. 0.45`.
const SLIDER: &str = "mechanism slider \"a slider driven sinusoidally\"\n\
    input x(t) = 0.5*sin(2*pi*t)\n\
    coord s = 0 in -0.45 .. 0.45\n\
    constraint drive: s = x\n\
    bound stroke: -0.4 <= s <= 0.3\n\
    bound lifted: s >= 0.1\n";

/// `0.5 sin(2 pi t) = v` at `asin(2 v) / (2 pi)` (and the mirror times).
fn slider_time(v: f64) -> f64 {
    (2.0 * v).asin() / (2.0 * std::f64::consts::PI)
}

/// Every leave and return of the slider's bounds over two periods, each at its closed-form
/// time to the location tolerance; the bound violated at the start is reported from the start
/// with the time it holds again; `bound_violations` still lists each bound's first violation.
#[test]
fn bound_intervals_are_left_and_reentered_at_the_closed_form_times() {
    let dir = scratch("events-intervals");
    let file = model(&dir, "slider", SLIDER);
    let (csv, json) = (dir.join("slider.csv"), dir.join("slider.json"));
    let o = dragline(&[
        "track",
        &file,
        "--t-end",
        "2",
        "--dt",
        "0.01",
        "--json",
        "--csv",
        csv.to_str().unwrap(),
        "--json-out",
        json.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = json_stdout(&o);
    let list = events(&summary);

    // stroke: past 0.3 on (a, 1/2 - a), past -0.4 on (1/2 + b, 1 - b), then a period later
    let (a, b) = (slider_time(0.3), slider_time(0.4));
    let expected =
        [(a, 0.5 - a, 0.3), (0.5 + b, 1.0 - b, -0.4), (1.0 + a, 1.5 - a, 0.3), (1.5 + b, 2.0 - b, -0.4)];
    let stroke = of_kind(&list, "bound", Some("stroke"));
    assert_eq!(stroke.len(), expected.len(), "{stroke:?}");
    for (e, &(t0, t1, limit)) in stroke.iter().zip(&expected) {
        assert_located(t_start(e), t0, "stroke leaves");
        assert_located(t_end(e).expect("stroke holds again"), t1, "stroke holds again");
        let s = e["q"]["s"].as_f64().unwrap();
        assert!((s - limit).abs() < 1e-8, "q at t_start: s = {s} vs {limit}");
        let msg = e["message"].as_str().unwrap();
        assert!(
            msg.contains(&format!("{:.10}", t_start(e)))
                && msg.contains(&format!("{:.10}", t_end(e).unwrap())),
            "{msg}"
        );
    }

    // lifted: violated at the start (s = 0 < 0.1) until asin(0.2) / (2 pi), then below 0.1
    // again from 1/2 - c to 1 + c, and from 3/2 - c on to the end of the run
    let c = slider_time(0.1);
    let lifted = of_kind(&list, "bound", Some("lifted"));
    assert_eq!(lifted.len(), 3, "{lifted:?}");
    assert_eq!(t_start(lifted[0]), 0.0);
    assert_eq!(lifted[0]["q"]["s"].as_f64().unwrap(), 0.0);
    assert_located(t_end(lifted[0]).unwrap(), c, "lifted holds from the start");
    assert_located(t_start(lifted[1]), 0.5 - c, "lifted leaves");
    assert_located(t_end(lifted[1]).unwrap(), 1.0 + c, "lifted holds again");
    assert_located(t_start(lifted[2]), 1.5 - c, "lifted leaves again");
    assert_eq!(lifted[2]["t_end"], Value::Null, "still violated at t = 2: {}", lifted[2]);

    // the first violations as before: one string per bound, at 4 decimals
    let violations: Vec<&str> =
        summary["bound_violations"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    assert_eq!(violations.len(), 2, "{violations:?}");
    assert!(
        violations.iter().any(|v| v.contains("lifted: s >= 0.1 violated at t = 0.0000 s")),
        "{violations:?}"
    );
    assert!(
        violations.iter().any(|v| v.contains(&format!("stroke: s <= 0.3 violated at t = {a:.4} s"))),
        "{violations:?}"
    );

    // the range, at grid points: the first outside |s| <= 0.45 and the first inside again
    let (header, rows) = read_csv(&csv);
    let (tc, sc) =
        (header.iter().position(|h| h == "t").unwrap(), header.iter().position(|h| h == "s").unwrap());
    let outside: Vec<bool> = rows.iter().map(|r| r[sc].abs() > 0.45).collect();
    let mut expected_range = Vec::new();
    for k in 1..rows.len() {
        if outside[k] && !outside[k - 1] {
            expected_range.push((rows[k][tc], None));
        }
        if !outside[k] && outside[k - 1] {
            expected_range.last_mut().unwrap().1 = Some(rows[k][tc]);
        }
    }
    assert_eq!(expected_range.len(), 4);
    let range = of_kind(&list, "range", Some("s"));
    let got: Vec<(f64, Option<f64>)> = range.iter().map(|e| (t_start(e), t_end(e))).collect();
    assert_eq!(got, expected_range);
    assert!(range[0]["q"]["s"].as_f64().unwrap() > 0.45);
    // and the JSON file has the same events
    assert_eq!(json_file(&json)["events"], summary["events"]);
}

/// A unit circle and the line `y = 0.9 + 0.13 t` part at t* = 1 / 1.3 (a fold: J's column of
/// x, 2x, vanishes there): a singular event at that time, with the configuration; the shipped
/// paper model stops singular near t = 3.7.
#[test]
fn a_singular_stop_is_a_singular_event() {
    let dir = scratch("events-singular");
    let file = model(
        &dir,
        "fold",
        "mechanism fold \"a circle and a line that part\"\n\
         coord x = 0.4\n\
         coord y = 0.9\n\
         constraint circle: x^2 + y^2 = 1\n\
         constraint line: y = 0.9 + 0.13*t\n",
    );
    let o = dragline(&["track", &file, "--t-end", "2", "--dt", "0.01", "--json"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let list = events(&json_stdout(&o));
    let [e] = of_kind(&list, "singular", None)[..] else { panic!("one singular event: {list:?}") };
    let t_star = 1.0 / 1.3;
    // (good to the location tolerance and to how far past the fold Newton still converges,
    // tol_residual / |dG/dt|: 6e-10 s here)
    assert!((t_start(e) - t_star).abs() < 1e-8, "{e} vs {t_star}");
    assert_eq!(e["t_end"], Value::Null);
    assert_eq!(e["name"], "x");
    let (x, y) = (e["q"]["x"].as_f64().unwrap(), e["q"]["y"].as_f64().unwrap());
    assert!((x * x + y * y - 1.0).abs() < 1e-8 && (y - 0.9 - 0.13 * t_start(e)).abs() < 1e-8, "{e}");
    assert!(e["message"].as_str().unwrap().contains(&format!("t = {:.10} s", t_start(e))), "{e}");
    assert_eq!(list.len(), 1, "{list:?}");

    let o = dragline(&["track", "models/dragline_paper.loop", "--t-end", "10", "--dt", "0.01", "--json"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let summary = json_stdout(&o);
    let list = events(&summary);
    let [e] = of_kind(&list, "singular", None)[..] else { panic!("one singular event: {list:?}") };
    let stopped = summary["stopped"].as_str().unwrap();
    assert!(stopped.contains(&format!("singular Jacobian at t = {:.4} s", t_start(e))), "{stopped} vs {e}");
    assert!((3.7..3.8).contains(&t_start(e)), "{e}");
    assert!(e["q"].as_object().unwrap().len() == 3, "{e}");
}

/// A crank angle wrapped into 0 .. 2 pi drives a slider `y = s` that is not periodic in it:
/// when s wraps at `1 + 10 t = 2 pi`, y jumps by 2 pi (Newton converges, the motion does not
/// continue): a jump. A slider `s = 1 + 10 t` itself wrapped there has no solution in the
/// range at all past that time: the solution is lost. Both at t* = (2 pi - 1) / 10.
#[test]
fn lost_and_jump_stops_give_their_kinds() {
    let dir = scratch("events-lost");
    let t_star = (2.0 * std::f64::consts::PI - 1.0) / 10.0;
    let jump = model(
        &dir,
        "jump",
        "mechanism jump \"a wrapped angle read as a length\"\n\
         input w(t) = 1 + 10*t\n\
         coord s = 1 in 0 .. 2*pi\n\
         coord y = 1\n\
         constraint turn: sin(s - w) = 0\n\
         constraint read: y = s\n",
    );
    let o = dragline(&["track", &jump, "--t-end", "1", "--dt", "0.01", "--json"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let list = events(&json_stdout(&o));
    let [e] = of_kind(&list, "jump", None)[..] else { panic!("one jump event: {list:?}\n{}", stderr(&o)) };
    assert!((t_start(e) - t_star).abs() < 1e-8 && t_start(e) <= t_star, "{e} vs {t_star}");
    assert_eq!(e["name"], "y");
    assert_eq!(e["t_end"], Value::Null);
    assert!(of_kind(&list, "lost", None).is_empty() && of_kind(&list, "singular", None).is_empty());

    let lost = model(
        &dir,
        "lost",
        "mechanism lost \"a length wrapped as an angle\"\n\
         coord s = 1 in 0 .. 2*pi\n\
         constraint slide: s = 1 + 10*t\n",
    );
    let o = dragline(&["track", &lost, "--t-end", "1", "--dt", "0.01", "--json"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let list = events(&json_stdout(&o));
    let [e] = of_kind(&list, "lost", None)[..] else { panic!("one lost event: {list:?}\n{}", stderr(&o)) };
    assert!((t_start(e) - t_star).abs() < 1e-8, "{e} vs {t_star}");
    assert_eq!(e["t_end"], Value::Null);
    assert!(e["message"].as_str().unwrap().contains(&format!("t = {:.10} s", t_start(e))), "{e}");
}

/// `--stop-on-bound`: the bound's interval, open, and a stop event at the same time.
#[test]
fn a_run_stopped_at_a_bound_has_a_stop_event() {
    let dir = scratch("events-stop");
    let file = model(
        &dir,
        "slider",
        "mechanism slider \"a slider driven sinusoidally\"\n\
         input x(t) = 0.5*sin(2*pi*t)\n\
         coord s = 0\n\
         constraint drive: s = x\n\
         bound stroke: s <= 0.3\n",
    );
    let o = dragline(&["track", &file, "--t-end", "1", "--dt", "0.01", "--stop-on-bound", "--json"]);
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
    let list = events(&json_stdout(&o));
    let [bound] = of_kind(&list, "bound", Some("stroke"))[..] else { panic!("{list:?}") };
    let [stop] = of_kind(&list, "stop", None)[..] else { panic!("{list:?}") };
    assert_located(t_start(bound), slider_time(0.3), "stroke");
    assert_eq!(bound["t_end"], Value::Null);
    assert_eq!(t_start(stop), t_start(bound));
    assert_eq!(stop["name"], "stroke");
}

/// `integrate` and `solve` carry the key too: the integrated slider's bound intervals (located
/// on the interpolant of the integrated points) and range, and at one solved time the bounds
/// and ranges violated there.
#[test]
fn integrate_and_solve_carry_the_events() {
    let dir = scratch("events-integrate");
    let file = model(&dir, "slider", SLIDER);
    let json = dir.join("slider.json");
    let o = dragline(&[
        "integrate",
        &file,
        "--alpha",
        "10",
        "--beta",
        "25",
        "--t-end",
        "1",
        "--dt",
        "0.001",
        "--json",
        "--json-out",
        json.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = json_stdout(&o);
    let list = events(&summary);
    assert_eq!(json_file(&json)["events"], summary["events"]);
    let (a, b) = (slider_time(0.3), slider_time(0.4));
    let stroke = of_kind(&list, "bound", Some("stroke"));
    assert_eq!(stroke.len(), 2, "{stroke:?}");
    // RK4 at 1 ms and the Hermite interpolant between its points: close to the closed form
    for (e, (t0, t1)) in stroke.iter().zip([(a, 0.5 - a), (0.5 + b, 1.0 - b)]) {
        assert!((t_start(e) - t0).abs() < 1e-6 && (t_end(e).unwrap() - t1).abs() < 1e-6, "{e}");
    }
    assert_eq!(of_kind(&list, "range", Some("s")).len(), 2, "{list:?}");
    assert_eq!(of_kind(&list, "bound", Some("lifted"))[0]["t_start"], 0.0);

    // solve at t = 0.25: s = 0.5, past 0.3 and out of range; lifted holds
    let o = dragline(&["solve", &file, "--t", "0.25", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let list = events(&json_stdout(&o));
    let kinds: Vec<(&str, &str)> =
        list.iter().map(|e| (e["kind"].as_str().unwrap(), e["name"].as_str().unwrap())).collect();
    assert_eq!(kinds, [("bound", "stroke"), ("range", "s")]);
    for e in &list {
        assert_eq!((t_start(e), &e["t_end"]), (0.25, &Value::Null));
        assert!((e["q"]["s"].as_f64().unwrap() - 0.5).abs() < 1e-12);
    }
    // and none where nothing is violated
    let o = dragline(&["solve", "models/fourbar.loop", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(events(&json_stdout(&o)).len(), 0);
}
