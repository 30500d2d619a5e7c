"""Why a binding: a parameter sweep in a loop. The digging face angle from 30 deg upwards, the
time at which the solution is lost (steeper faces fold the mechanism inside the 10 s), and from
the digging dynamics (models/dragline_dynamics.loop) the peak rope tensions and the intervals
in which the bucket lifts off the face (its contact force would have to pull).

    python examples/python/face_sweep.py
"""

import math
import pathlib

import numpy as np

import dragline

root = pathlib.Path(__file__).resolve().parents[2]
kinematics = dragline.load(root / "models" / "dragline.loop")
dynamics = dragline.load(root / "models" / "dragline_dynamics.loop")


def lost_at(run):
    """The located time of the stop (between grid points), else the end of the run."""
    stops = [e for e in run.events if e["kind"] in ("singular", "lost", "jump", "stop")]
    return stops[0]["t_start"] if stops else (run.t[-1] if len(run) else 0.0)


def lift_off(run):
    """The intervals of the `face_contact` reaction bound, as text."""
    spans = [(e["t_start"], e["t_end"]) for e in run.events if e["kind"] == "bound" and e["name"] == "face_contact"]
    return ", ".join(f"{a:.3f}..{'end' if b is None else f'{b:.3f}'}" for a, b in spans) or "-"


print("face [deg]  solution to t [s]  peak hoist [kN]  peak drag [kN]  lift-off [s]")
for degrees in [30 + 2.5 * k for k in range(11)] + [60, 75]:
    kinematics.params["gamma"] = dynamics.params["gamma"] = math.radians(degrees)
    run = kinematics.track(t_end=10.0, dt=0.01)
    dyn = dynamics.dynamics(t_end=10.0, dt=0.01)
    hoist = np.max(dyn["hoist_tension"]) / 1e3 if len(dyn) else math.nan
    drag = np.max(dyn["drag_tension"]) / 1e3 if len(dyn) else math.nan
    print(f"{degrees:10.1f}  {lost_at(run):17.6f}  {hoist:15.1f}  {drag:14.1f}  {lift_off(dyn)}")
