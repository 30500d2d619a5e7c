"""track and integrate: closed forms, the CLI's CSV on every shipped model, stops, misuse."""

import math

import numpy as np
import pytest

import dragline
from conftest import MODELS, ROOT, read_csv
from test_model import SLIDER, slider_closed_form


def same(a, b):
    """Equal as floats, NaN equal to NaN (bit for bit otherwise)."""
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and bool(np.all((a == b) | (np.isnan(a) & np.isnan(b))))


def test_track_slider_crank_closed_form():
    run = dragline.load(SLIDER).track(t_end=1.0, dt=0.01)
    assert run.complete and run.stopped is None and len(run) == 101
    phi, s, sd = slider_closed_form(run.t)
    assert np.max(np.abs(run["phi"] - phi)) < 1e-10
    assert np.max(np.abs(run["s"] - s)) < 1e-10
    assert np.max(np.abs(run["s_dot"] - sd)) < 1e-8
    assert run.max_residual < 1e-12


def test_run_columns_shapes_dtypes():
    run = dragline.load(SLIDER).track(t_end=0.5, dt=0.1, t0=0.1)
    assert run.columns[:3] == ["t", "phi", "s"] and run.columns[-1] == "iterations"
    for name in run.columns:
        a = run[name]
        assert isinstance(a, np.ndarray) and a.dtype == np.float64 and a.shape == (5,)
    assert np.allclose(run.t, [0.1, 0.2, 0.3, 0.4, 0.5], rtol=0, atol=1e-15)
    assert "s" in run and "nope" not in run
    with pytest.raises(KeyError, match="not a column"):
        run["nope"]
    d = run.to_dict()
    assert list(d) == run.columns
    assert repr(run) == f"<dragline.Run: 5 points, {len(run.columns)} columns, complete>"


def test_to_pandas():
    import pandas as pd  # CI installs pandas: the test runs, never skips

    run = dragline.load(SLIDER).track(t_end=0.2, dt=0.1)
    df = run.to_pandas()
    assert list(df.columns) == run.columns and len(df) == 3
    assert isinstance(df, pd.DataFrame)
    assert df["t"].tolist() == run.t.tolist()


@pytest.mark.parametrize("model", MODELS, ids=lambda p: p.name)
def test_track_equals_the_cli_csv(model, cli, tmp_path):
    csv = tmp_path / "run.csv"
    p = cli("track", model.relative_to(ROOT), "--t-end", 1, "--dt", 0.01, "--csv", csv, "--json")
    if p.returncode == 2:
        # a model the CLI refuses to track (not square): the same refusal, the same message
        with pytest.raises(ValueError) as info:
            dragline.load(model).track(t_end=1.0, dt=0.01)
        ours = str(info.value).replace(str(model), str(model.relative_to(ROOT)))
        assert ours == p.stderr.strip() and not csv.exists()
        return
    run = dragline.load(model).track(t_end=1.0, dt=0.01)
    names, rows = read_csv(csv)
    assert run.columns == names
    for k, name in enumerate(names):
        assert same(run[name], [r[k] for r in rows]), (model.name, name)
    # the same stop, or none, as the CLI's exit code says
    assert run.complete == (p.returncode == 0), p.stderr
    import json

    summary = json.loads(p.stdout)
    assert run.stopped == summary["stopped"] and run.events == summary["events"]
    assert run.bound_violations == summary["bound_violations"]


@pytest.mark.parametrize("name,method", [("slider_crank", "rk4"), ("fourbar", "dopri"), ("dragline", "rk4")])
def test_integrate_equals_the_cli_csv(name, method, cli, tmp_path):
    model = ROOT / "models" / f"{name}.loop"
    csv = tmp_path / "run.csv"
    p = cli("integrate", model, "--t-end", 1, "--dt", 0.01, "--alpha", 6, "--beta", 9, "--method", method, "--csv", csv)
    assert p.returncode == 0, p.stderr
    run = dragline.load(model).integrate(t_end=1.0, dt=0.01, alpha=6.0, beta=9.0, method=method)
    names, rows = read_csv(csv)
    assert run.columns == names and names[-1] == "velocity_residual"
    for k, col in enumerate(names):
        assert same(run[col], [r[k] for r in rows]), col


def test_integrate_slider_crank_closed_form_and_as_given():
    m = dragline.load(SLIDER)
    run = m.integrate(t_end=1.0, dt=0.001, alpha=6.0, beta=9.0)
    phi, s, _ = slider_closed_form(run.t)
    assert np.max(np.abs(run["s"] - s)) < 1e-8 and np.max(np.abs(run["phi"] - phi)) < 1e-8
    # from an inconsistent start the constraint error decays
    run = m.integrate(t_end=3.0, dt=0.001, alpha=6.0, beta=9.0, as_given=True, q0=[-0.1, 0.24], qd0=[0.0, 0.0])
    assert run["residual"][0] > 1e-3 and run["residual"][-1] < 1e-2 * run["residual"][0]


def test_a_run_that_stops_at_a_singularity_returns_its_points():
    m = dragline.load(ROOT / "models" / "dragline_fixed_hoist.loop")
    run = m.track(t_end=1.0, dt=0.01)
    assert not run.complete and "singular" in run.stopped
    assert 0.85 < run.t[-1] < 0.91 and len(run) == len(run["q5"]) > 80
    kinds = [e["kind"] for e in run.events]
    assert "singular" in kinds or "lost" in kinds or "stop" in kinds
    stop = run.events[-1]
    assert run.t[-1] <= stop["t_start"] < 0.91
    # a run that stops at its start: no points, and why
    run = dragline.load(ROOT / "models" / "dragline_eq3.loop").track(t_end=1.0, dt=0.01)
    assert not run.complete and len(run) == 0 and run["t"].shape == (0,)


def test_stop_on_bound():
    m = dragline.load(ROOT / "models" / "dragline.loop")
    run = m.track(t_end=10.0, dt=0.01)
    assert run.complete and len(run.bound_violations) == 1 and "hoist_rope" in run.bound_violations[0]
    bound = [e for e in run.events if e["kind"] == "bound"][0]
    assert 9.9 < bound["t_start"] < 9.92
    stopped = m.track(t_end=10.0, dt=0.01, stop_on_bound=True)
    assert not stopped.complete and "bound" in stopped.stopped
    stop = stopped.events[-1]
    assert stop["kind"] == "stop" and stop["name"] == "hoist_rope" and abs(stop["t_start"] - bound["t_start"]) < 1e-6
    assert bound["t_start"] <= stopped.t[-1] < bound["t_start"] + 0.01


def test_misuse_raises_value_errors():
    m = dragline.load(SLIDER)
    cases = [
        (lambda: m.track(t_end=1.0, dt=-0.1), "--dt must be positive"),
        (lambda: m.track(t_end=1.0, dt=2.0), "larger than the span"),
        (lambda: m.track(t_end=0.0, dt=0.1, t0=1.0), "before"),
        (lambda: m.track(t_end=1.0, dt=0.1, q0=[1.0, 2.0, 3.0]), "q0 needs 2 values"),
        (lambda: m.track(t_end=1.0, dt=0.1, q0=[1.0, math.nan]), "not a finite number"),
        (lambda: m.integrate(1.0, 0.1, 1.0, 1.0, method="euler"), "not one of rk4, dopri"),
        (lambda: m.integrate(1.0, 0.1, 1.0, 1.0, qd0=[0.0, 0.0]), "qd0 goes with as_given"),
        (lambda: m.integrate(1.0, 0.1, math.inf, 1.0), "alpha"),
        (lambda: m.track(t_end=1.0, dt=0.1, inputs={"theta": ([0, 1], [0, 1])}), "not an input the model declares"),
    ]
    for call, message in cases:
        with pytest.raises(ValueError, match=message):
            call()
