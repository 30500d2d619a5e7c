"""What the binding costs: the 10 s dig at 1 ms tracked from Python (`Model.track`, columns
into numpy) and from Rust alone (`dragline::Model::load` and the CLI's same `track::compute`,
the same options and stored columns, timed inside the extension), interleaved in one run.

    pip install ./python && python examples/python/speed.py
"""

import pathlib
import statistics
import time

import dragline
from dragline._dragline import _rust_track_seconds

root = pathlib.Path(__file__).resolve().parents[2]
path = root / "models" / "dragline.loop"
python_s, rust_s = [], []
for _ in range(5):
    start = time.perf_counter()
    run = dragline.load(path).track(t_end=10.0, dt=0.001)
    python_s.append(time.perf_counter() - start)
    seconds, points = _rust_track_seconds(str(path), 10.0, 0.001)
    rust_s.append(seconds)
assert points == len(run) == 10001
py, rs = statistics.median(python_s), statistics.median(rust_s)
print(f"{points} points, {len(run.columns)} columns; median of {len(python_s)} interleaved runs")
print(f"Python (load + track + numpy columns): {1e3 * py:8.2f} ms")
print(f"Rust   (load + track + columns):       {1e3 * rs:8.2f} ms")
print(f"ratio Python / Rust: {py / rs:.3f}")
