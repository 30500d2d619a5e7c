"""Field data from numpy arrays, check() against the CLI, and threads."""

import json
import threading

import numpy as np
import pytest

import dragline
from conftest import ROOT

DRAGLINE = ROOT / "models" / "dragline.loop"


def supplied_model():
    src = DRAGLINE.read_text()
    src = src.replace("input q7(t) = 75 - 1.32*t", "input q7(t) supplied")
    src = src.replace("input q8(t) = 75 + 2.54*t", "input q8(t) supplied")
    assert src.count("supplied") == 2
    return dragline.Model.from_source(src, name="supplied.loop")


def test_field_data_inputs_from_numpy_arrays():
    m = supplied_model()
    assert m.supplied_inputs == ["q7", "q8"]
    t = np.linspace(0.0, 10.0, 41)
    # linear samples: the spline through them is the formula, so the run is the formula's
    run = m.track(t_end=10.0, dt=0.05, inputs={"q7": (t, 75 - 1.32 * t), "q8": (list(t), 75 + 2.54 * t)})
    ref = dragline.load(DRAGLINE).track(t_end=10.0, dt=0.05)
    assert run.complete and run.columns == ref.columns
    for name in ("q4", "q5", "q6", "q7", "q8", "q4_dot"):
        assert np.max(np.abs(run[name] - ref[name])) < 1e-9, name
    # integer arrays are converted
    ti = np.arange(0, 11)
    run = m.track(t_end=1.0, dt=0.1, inputs={"q7": (ti, 75 - ti), "q8": (ti, 75 + 2 * ti)})
    assert np.max(np.abs(run["q7"] - (75 - run.t))) < 1e-12
    # solve with inputs
    out = m.solve(t=1.0, inputs={"q7": (t, 75 - 1.32 * t), "q8": (t, 75 + 2.54 * t)})
    at_1 = np.array([ref[c][20] for c in ("q4", "q5", "q6")])
    assert ref.t[20] == 1.0 and np.max(np.abs(out["q"] - at_1)) < 1e-9


def test_field_data_misuse():
    m = supplied_model()
    t = np.linspace(0.0, 1.0, 5)
    good = (t, 75 + t)
    cases = [
        ({"q7": good}, "inputs q8 are supplied at run time: give their data with inputs="),
        ({"q7": good, "q8": good, "q9": good}, "`q9` is not an input"),
        ({"q7": good, "q8": ([0.0, 1.0, 1.0], [1.0, 2.0, 3.0])}, r'inputs\["q8"\]: sample 2: t = 1 s repeats'),
        ({"q7": good, "q8": ([0.0, 1.0], [1.0, 2.0, 3.0])}, "2 times and 3 values"),
        ({"q7": good, "q8": ([0.0], [1.0])}, "at least 2 are needed"),
        ({"q7": good, "q8": ([0.0, 0.5], [1.0, 2.0])}, "covers t = 0 .. 0.5 s; the run needs 0 .. 1 s"),
        ({"q7": good, "q8": ([0.0, np.nan], [1.0, 2.0])}, "not a finite number"),
        ({"q7": good, "q8": 3.0}, "must be a pair"),
    ]
    for inputs, message in cases:
        with pytest.raises(ValueError, match=message):
            m.track(t_end=1.0, dt=0.1, inputs=inputs)
    # eval takes the supplied values and derivatives directly
    q = m.initial_guess
    e = m.eval(q, supplied={"q7": (75.0, -1.32, 0.0), "q8": (75.0, 2.54, 0.0)})
    ref = dragline.load(DRAGLINE).eval(q)
    assert np.array_equal(e["G"], ref["G"]) and np.array_equal(e["G_t"], ref["G_t"])
    with pytest.raises(ValueError, match="supplied input `q8` needs a value"):
        m.eval(q, supplied={"q7": (75.0, 0.0, 0.0)})
    with pytest.raises(ValueError, match="needs 3 values"):
        m.eval(q, supplied={"q7": (75.0,), "q8": (1.0, 2.0, 3.0)})


def test_check_equals_the_cli(cli):
    for model in ("dragline.loop", "slider_crank.loop", "dragline_eq3.loop"):
        path = ROOT / "models" / model
        p = cli("check", path, "--json")
        assert p.returncode == 0, p.stderr
        ours = dragline.load(path).check()
        theirs = json.loads(p.stdout)
        theirs["file"] = ours["file"]  # the CLI's path is relative to its working directory
        assert ours == theirs


def test_threads_track_one_model_while_another_reads_it():
    m = dragline.load(DRAGLINE)
    ref = m.track(t_end=2.0, dt=0.01)
    results, errors = [None] * 3, []

    def work(k):
        try:
            results[k] = m.track(t_end=2.0, dt=0.01)
        except Exception as e:  # noqa: BLE001 - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(3)]
    for th in threads:
        th.start()
    reads = 0
    while any(th.is_alive() for th in threads):
        assert m.params["L0"] == 7.0 and m.coords == ["q4", "q5", "q6"]
        reads += 1
    for th in threads:
        th.join(timeout=120)
        assert not th.is_alive()
    assert errors == [] and reads > 0
    for r in results:
        assert r.columns == ref.columns and all(np.array_equal(r[c], ref[c]) for c in ("q4", "q5", "q6"))
