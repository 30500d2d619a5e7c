"""Why a binding: a parameter sweep in a loop. The digging face angle from 30 deg upwards, and
the time at which the solution is lost (steeper faces fold the mechanism inside the 10 s).

    python examples/python/face_sweep.py
"""

import math
import pathlib

import dragline

root = pathlib.Path(__file__).resolve().parents[2]
model = dragline.load(root / "models" / "dragline.loop")
print("face angle [deg]   solution kept to t [s]   why it stopped")
for degrees in [30 + 2.5 * k for k in range(11)] + [60, 75]:
    model.params["gamma"] = math.radians(degrees)
    run = model.track(t_end=10.0, dt=0.01)
    # the located time of the stop (between grid points), else the end of the run
    stops = [e for e in run.events if e["kind"] in ("singular", "lost", "jump", "stop")]
    lost = stops[0]["t_start"] if stops else (run.t[-1] if len(run) else 0.0)
    why = stops[0]["kind"] if stops else "-"
    print(f"{degrees:16.1f}   {lost:22.6f}   {why}")
