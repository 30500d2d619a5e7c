"""dynamics and simulate: the CLI's CSV and JSON on the shipped dynamic models, and refusals."""

import json

import numpy as np
import pytest

import dragline
from conftest import ROOT, read_csv
from test_runs import same

DYNAMICS = ROOT / "models" / "dragline_dynamics.loop"
RELEASE = ROOT / "models" / "dragline_release.loop"


def compare(run, csv):
    names, rows = read_csv(csv)
    assert run.columns == names
    for k, name in enumerate(names):
        assert same(run[name], [r[k] for r in rows]), name


def test_dynamics_equals_the_cli(cli, tmp_path):
    csv = tmp_path / "run.csv"
    p = cli("dynamics", DYNAMICS.relative_to(ROOT), "--t-end", 1, "--dt", 0.01, "--csv", csv, "--json")
    assert p.returncode == 0, p.stderr
    run = dragline.load(DYNAMICS).dynamics(t_end=1.0, dt=0.01)
    compare(run, csv)
    assert any(c.endswith("_tension") for c in run.columns) and "kinetic_energy" in run
    summary = json.loads(p.stdout)
    assert run.events == summary["events"] and run.complete == summary["complete"]
    assert any(e["kind"] == "bound" and e["name"] == "face_contact" for e in run.events)


@pytest.mark.parametrize("method", ["dopri", "rk4"])
def test_simulate_equals_the_cli(method, cli, tmp_path):
    csv = tmp_path / "run.csv"
    p = cli("simulate", RELEASE.relative_to(ROOT), "--t-end", 1, "--dt", 0.01, "--method", method, "--csv", csv, "--json")
    assert p.returncode == 0, p.stderr
    run = dragline.load(RELEASE).simulate(t_end=1.0, dt=0.01, method=method)
    compare(run, csv)
    summary = json.loads(p.stdout)
    assert run.summary["energy_drift"] == summary["energy_drift"] and run.max_residual == summary["max_residual"]


def test_dynamics_refusals():
    with pytest.raises(ValueError, match="needs a dynamic model"):
        dragline.load(ROOT / "models" / "dragline.loop").dynamics(1.0, 0.1)
    with pytest.raises(ValueError, match="needs a dynamic model"):
        dragline.load(ROOT / "models" / "dragline.loop").simulate(1.0, 0.1)
    with pytest.raises(ValueError, match="leave none of the 5 coordinates free"):
        dragline.load(DYNAMICS).simulate(1.0, 0.1)
    with pytest.raises(ValueError, match="qd0 needs 5 values"):
        dragline.load(RELEASE).simulate(1.0, 0.1, qd0=[0.0])
