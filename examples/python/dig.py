"""The digging phase of the dragline in a few lines: the rope angles against time.

    pip install ./python          # once, from the repository root
    python examples/python/dig.py # writes dig.png when matplotlib is installed
"""

import pathlib

import dragline

root = pathlib.Path(__file__).resolve().parents[2]
model = dragline.load(root / "models" / "dragline.loop")
run = model.track(t_end=10.0, dt=0.01)
print(f"{len(run)} points to t = {run.t[-1]:.2f} s, max|G| = {run.max_residual:.1e}, stopped: {run.stopped}")
for event in run.events:
    print("  ", event["message"])
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: no figure")
else:
    for name in ("hoist_deg", "dump_deg", "drag_deg"):
        plt.plot(run.t, run[name], label=name)
    plt.xlabel("t [s]"), plt.ylabel("angle [deg]"), plt.legend(), plt.title(model.description)
    plt.savefig("dig.png", dpi=120)
    print("wrote dig.png")
