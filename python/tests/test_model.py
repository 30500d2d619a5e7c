"""Loading, declarations, parameters, errors with their place, eval and solve."""

import math
import pathlib

import numpy as np
import pytest

import dragline
from conftest import ROOT

SLIDER = ROOT / "models" / "slider_crank.loop"


def slider_closed_form(t, r=0.05, l=0.20):
    """phi, s and s' of the in-line slider-crank with theta = 2 pi t."""
    th, w = 2 * np.pi * t, 2 * np.pi
    phi = np.arcsin(-r * np.sin(th) / l)
    s = r * np.cos(th) + l * np.cos(phi)
    phid = -r * np.cos(th) * w / (l * np.cos(phi))
    sd = -r * np.sin(th) * w - l * np.sin(phi) * phid
    return phi, s, sd


def test_load_declarations():
    m = dragline.load(SLIDER)
    assert m.name == "slider_crank" and m.description == "in-line slider-crank"
    assert m.file.endswith("slider_crank.loop")
    assert m.coords == ["phi", "s"] and m.constraints == ["closure.x", "closure.y"]
    assert m.inputs == ["theta"] and m.supplied_inputs == []
    assert m.points == ["O", "A", "B"] and m.outputs == ["rod_angle_deg"] and m.bounds == ["stroke"]
    assert dict(m.params) == {"r": 0.05, "l": 0.20}
    g = m.initial_guess
    assert g.dtype == np.float64 and g.shape == (2,) and list(g) == [-0.1, 0.24]
    assert "mechanism slider_crank" in m.source
    assert m.warnings == []


def test_missing_file_and_directory():
    with pytest.raises(FileNotFoundError):
        dragline.load(ROOT / "models" / "nope.loop")
    with pytest.raises(OSError, match="is a directory"):
        dragline.load(ROOT / "models")


def test_model_error_carries_file_line_column_and_caret():
    src = "mechanism bad\nparam r = 1\ncoord x = 0\nloop c: x == r +\n"
    with pytest.raises(dragline.ModelError) as info:
        dragline.Model.from_source(src, name="bad.loop")
    e = info.value
    assert isinstance(e, ValueError)
    assert e.file == "bad.loop" and (e.line, e.column) == (4, 17)
    assert e.message == "expected an expression, found end of file"
    text = str(e)
    assert text.startswith(f"bad.loop:{e.line}:{e.column}: error: {e.message}")
    assert "\n4 | loop c: x == r +" in text and "^" in text
    assert e.diagnostics[0] == ("error", e.line, e.column, e.message)


def test_model_error_from_a_file_and_lone_cr_line_ends(tmp_path):
    bad = tmp_path / "bad.loop"
    bad.write_text("mechanism bad\ncoord x = 0\nconstraint c: x = y\n")
    with pytest.raises(dragline.ModelError) as info:
        dragline.load(bad)
    e = info.value
    assert e.file == str(bad) and e.line == 3 and e.column == 19, (e.line, e.column, str(e))
    assert "`y`" in e.message
    # old Mac line ends: the same place as with LF
    cr = tmp_path / "cr.loop"
    cr.write_bytes(bad.read_bytes().replace(b"\n", b"\r"))
    with pytest.raises(dragline.ModelError) as info:
        dragline.load(cr)
    assert (info.value.line, info.value.column) == (3, 19)
    with pytest.raises(dragline.ModelError) as info:
        dragline.Model.from_source(bad.read_text().replace("\n", "\r"), name="cr.loop")
    assert (info.value.line, info.value.column) == (3, 19)


def test_params_are_a_live_view():
    m = dragline.load(SLIDER)
    p = m.params
    assert list(p) == ["r", "l"] and len(p) == 2 and p["l"] == 0.20
    p["l"] = 0.3
    assert m.params["l"] == 0.3
    run = m.track(t_end=1.0, dt=0.05)
    phi, s, _ = slider_closed_form(run.t, l=0.3)
    assert np.max(np.abs(run["phi"] - phi)) < 1e-10 and np.max(np.abs(run["s"] - s)) < 1e-10
    with pytest.raises(KeyError):
        p["nope"] = 1.0
    with pytest.raises(KeyError):
        p["nope"]
    with pytest.raises(TypeError):
        del p["l"]
    with pytest.raises(ValueError, match="finite"):
        p["l"] = float("nan")


def test_eval_shapes_and_derivatives_against_central_differences():
    m = dragline.load(SLIDER)
    q, qd, t = np.array([-0.2, 0.21]), np.array([0.3, -0.1]), 0.13
    e = m.eval(q, qd, t)
    assert set(e) == {"G", "J", "G_t", "G_tt", "J_t", "gamma"}
    for k in ("G", "G_t", "G_tt", "gamma"):
        assert e[k].shape == (2,) and e[k].dtype == np.float64
    assert e["J"].shape == (2, 2) and e["J_t"].shape == (2, 2)
    h = 1e-6
    for j in range(2):
        dq = np.zeros(2)
        dq[j] = h
        fd = (m.eval(q + dq, t=t)["G"] - m.eval(q - dq, t=t)["G"]) / (2 * h)
        assert np.max(np.abs(fd - e["J"][:, j])) < 1e-8
    fd_t = (m.eval(q, t=t + h)["G"] - m.eval(q, t=t - h)["G"]) / (2 * h)
    assert np.max(np.abs(fd_t - e["G_t"])) < 1e-8
    with pytest.raises(ValueError, match="q needs 2 values"):
        m.eval([1.0])
    with pytest.raises(ValueError, match="one-dimensional"):
        m.eval([[1.0, 2.0]])


def test_solve_against_the_closed_form():
    m = dragline.load(SLIDER)
    out = m.solve(t=0.1)
    phi, s, sd = slider_closed_form(0.1)
    assert abs(out["q"][0] - phi) < 1e-12 and abs(out["q"][1] - s) < 1e-12
    assert abs(out["qd"][1] - sd) < 1e-10
    assert out["q"].dtype == np.float64 and out["coords"] == ["phi", "s"]
    assert np.max(np.abs(m.eval(out["q"], t=0.1)["G"])) < 1e-12
    with pytest.raises(ValueError, match="q0 needs 2 values"):
        m.solve(q0=[0.0])


def test_solve_failure_is_a_solve_error():
    m = dragline.load(ROOT / "models" / "dragline_eq3.loop")
    with pytest.raises(dragline.SolveError, match="dragline_eq3.loop"):
        m.solve()




def test_solve_at_a_singular_configuration_is_a_solve_error():
    # the loop implies the cosines row: Newton converges, but J has rank 2 of 3 there
    m = dragline.load(ROOT / "tests" / "models" / "implied_fourbar.loop")
    with pytest.raises(dragline.SolveError, match=r"implied_fourbar.loop: the configuration at t = 0 s is singular \(rank 2 of 3; dependent: cosines"):
        m.solve()


def test_not_square_models_are_refused():
    m = dragline.Model.from_source("mechanism two\ncoord x = 0\ncoord y = 0\nconstraint c: x + y = 1\n", name="two.loop")
    assert m.coords == ["x", "y"] and len(m.constraints) == 1
    assert m.eval([0.5, 0.5])["J"].shape == (1, 2)
    for call in (lambda: m.track(1.0, 0.1), lambda: m.solve(), lambda: m.integrate(1.0, 0.1, 1.0, 1.0)):
        with pytest.raises(ValueError, match="2 coordinates and 1 constraints"):
            call()
