"""dragline: closed-loop rope mechanism kinematics from ``.loop`` files, numpy arrays out.

>>> import dragline
>>> model = dragline.load("models/dragline.loop")
>>> run = model.track(t_end=10.0, dt=0.01)
>>> run["q4"], run.t, run.stopped

Every number is the ``dragline`` command line tool's: the package calls the same run layer
(``dragline_cli``), with the interpreter released while it computes. Columns are named as in
the CLI's CSV.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, MutableMapping
from typing import Any, Dict, Iterator, List, Optional, Sequence, Tuple

import numpy as np

from ._dragline import ModelError, SolveError, _Model, _rust_track_seconds

__all__ = ["Model", "ModelError", "Params", "Run", "SolveError", "load"]


def _vector(x: Any, what: str) -> Optional[np.ndarray]:
    """``x`` as a contiguous 1-D float64 array (``None`` stays ``None``)."""
    if x is None:
        return None
    a = np.ascontiguousarray(x, dtype=np.float64)
    if a.ndim != 1:
        raise ValueError(f"{what} must be one-dimensional, found shape {a.shape}")
    return a


def _samples(inputs: Optional[Mapping[str, Any]]) -> List[Tuple[str, np.ndarray, np.ndarray]]:
    """``{name: (t, values)}`` as the extension takes it."""
    if inputs is None:
        return []
    if not isinstance(inputs, Mapping):
        raise TypeError("inputs must be a mapping {name: (t, values)}")
    out = []
    for name, data in inputs.items():
        try:
            t, v = data
        except (TypeError, ValueError):
            raise ValueError(f"inputs[{name!r}] must be a pair (t, values)") from None
        out.append((str(name), _vector(t, f"inputs[{name!r}] times"), _vector(v, f"inputs[{name!r}] values")))
    return out


class Params(MutableMapping):
    """The model's parameters by name, a live view: setting one changes the model.

    Parameters cannot be added or deleted.
    """

    def __init__(self, model: "Model") -> None:
        self._model = model

    def __getitem__(self, name: str) -> float:
        names = self._model._info["params"]
        if name not in names:
            raise KeyError(name)
        return self._model._m.param_values()[names.index(name)]

    def __setitem__(self, name: str, value: float) -> None:
        self._model._m.set_param(name, float(value))

    def __delitem__(self, name: str) -> None:
        raise TypeError("a model's parameters cannot be deleted")

    def __iter__(self) -> Iterator[str]:
        return iter(self._model._info["params"])

    def __len__(self) -> int:
        return len(self._model._info["params"])

    def __repr__(self) -> str:
        return f"Params({dict(self)!r})"


class Run:
    """The result of :meth:`Model.track` or :meth:`Model.integrate`.

    Columns are numpy float64 arrays named as in the CLI's CSV: ``run["q4"]``, ``run.t``,
    ``run.columns``. A run that stopped early holds the points up to there: ``complete`` is
    false and ``stopped`` says why.
    """

    def __init__(self, columns: Sequence[Tuple[str, np.ndarray]], meta: Dict[str, Any]) -> None:
        self._columns: Dict[str, np.ndarray] = dict(columns)
        self.summary: Dict[str, Any] = meta
        """Everything the CLI's ``--json`` summary and ``--json-out`` file hold, but the columns."""

    @property
    def columns(self) -> List[str]:
        """The column names, in the CSV's order."""
        return list(self._columns)

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self._columns[name]
        except KeyError:
            raise KeyError(f"{name!r} is not a column; the columns are {', '.join(self._columns)}") from None

    def __contains__(self, name: object) -> bool:
        return name in self._columns

    def __len__(self) -> int:
        return len(self.t)

    @property
    def t(self) -> np.ndarray:
        """The times."""
        return self._columns["t"]

    @property
    def complete(self) -> bool:
        """The run reached its end time."""
        return bool(self.summary.get("complete", True))

    @property
    def stopped(self) -> Optional[str]:
        """Why the run stopped early (``None`` when it is complete)."""
        return self.summary.get("stopped")

    @property
    def events(self) -> List[Dict[str, Any]]:
        """Bounds and ranges left and re-entered, and what stopped the run, in order of time."""
        return self.summary.get("events", [])

    @property
    def bound_violations(self) -> List[str]:
        """The first violation of each bound (tracking)."""
        return self.summary.get("bound_violations", [])

    @property
    def range_warnings(self) -> List[str]:
        """Coordinates that left a partial declared range."""
        return self.summary.get("range_warnings", [])

    @property
    def warnings(self) -> List[str]:
        """The integrator's warnings about its gains and step (integration)."""
        return self.summary.get("warnings", [])

    @property
    def max_residual(self) -> float:
        """The largest constraint error max|G| along the run."""
        return float(self.summary["max_residual"])

    def to_dict(self) -> Dict[str, np.ndarray]:
        """The columns as a dict of arrays."""
        return dict(self._columns)

    def to_pandas(self):
        """The columns as a pandas DataFrame (pandas must be installed)."""
        import pandas as pd

        return pd.DataFrame(self._columns)

    def __repr__(self) -> str:
        state = "complete" if self.complete else "stopped"
        return f"<dragline.Run: {len(self)} points, {len(self._columns)} columns, {state}>"


class Model:
    """A ``.loop`` model: :func:`load` a file or :meth:`from_source` a text."""

    def __init__(self, inner: _Model) -> None:
        self._m = inner
        self._info = json.loads(inner.describe())

    @classmethod
    def load(cls, path: "os.PathLike[str] | str") -> "Model":
        """Loads and compiles a ``.loop`` file; :class:`ModelError` if it has errors."""
        path = os.fspath(path)
        if not os.path.exists(path):
            raise FileNotFoundError(2, "no such .loop file", path)
        return cls(_Model.load(path))

    @classmethod
    def from_source(cls, text: str, name: str = "<string>") -> "Model":
        """Compiles a model from its text; ``name`` names it in messages."""
        return cls(_Model.from_source(text, name))

    def __repr__(self) -> str:
        return f"<dragline.Model {self.name!r} from {self.file!r}>"

    # what the model declares
    @property
    def name(self) -> str:
        """The mechanism's name."""
        return self._info["name"]

    @property
    def file(self) -> str:
        """The file it was loaded from (or the ``name`` given to :meth:`from_source`)."""
        return self._info["file"]

    @property
    def description(self) -> Optional[str]:
        """The mechanism's description, if it has one."""
        return self._info["description"]

    @property
    def source(self) -> str:
        """The ``.loop`` text."""
        return self._info["source"]

    @property
    def coords(self) -> List[str]:
        """The coordinates, file order."""
        return list(self._info["coords"])

    @property
    def constraints(self) -> List[str]:
        """The constraints, file order."""
        return list(self._info["constraints"])

    @property
    def inputs(self) -> List[str]:
        """Every input (symbolic and supplied), file order."""
        return list(self._info["inputs"])

    @property
    def supplied_inputs(self) -> List[str]:
        """The inputs supplied at run time (``inputs={name: (t, values)}``)."""
        return list(self._info["supplied_inputs"])

    @property
    def points(self) -> List[str]:
        """The named points."""
        return list(self._info["points"])

    @property
    def outputs(self) -> List[str]:
        """The named outputs."""
        return list(self._info["outputs"])

    @property
    def bounds(self) -> List[str]:
        """The named bounds."""
        return list(self._info["bounds"])

    @property
    def warnings(self) -> List[str]:
        """The compiler's warnings, rendered as the CLI prints them."""
        return list(self._info["warnings"])

    @property
    def params(self) -> Params:
        """The parameters by name; ``model.params["L"] = 2.0`` changes the model."""
        return Params(self)

    @property
    def initial_guess(self) -> np.ndarray:
        """The file's start guesses at the current parameters."""
        return self._m.initial_guess()

    # computations
    def check(self) -> Dict[str, Any]:
        """The ``dragline check --json`` object (declarations, rank, graph sizes)."""
        return json.loads(self._m.check())

    def eval(
        self,
        q: Any,
        qd: Any = None,
        t: float = 0.0,
        supplied: Optional[Mapping[str, Sequence[float]]] = None,
    ) -> Dict[str, np.ndarray]:
        """G, J, G_t, G_tt, J_t and gamma at one state, as ``dragline eval``.

        ``J`` and ``J_t`` have shape (m, n), the others (m,). ``supplied`` gives each supplied
        input's value and first two derivatives: ``{name: (v, d1, d2)}``.
        """
        values = [(str(k), tuple(float(x) for x in v)) for k, v in (supplied or {}).items()]
        for k, v in values:
            if len(v) != 3:
                raise ValueError(f"supplied[{k!r}] needs 3 values (value, d1, d2), found {len(v)}")
        out = {}
        for name, a, cols in self._m.eval(_vector(q, "q"), _vector(qd, "qd"), float(t), values):
            out[name] = a.reshape(-1, cols) if cols else a
        return out

    def solve(self, t: float = 0.0, q0: Any = None, inputs: Optional[Mapping[str, Any]] = None) -> Dict[str, Any]:
        """A consistent configuration at ``t`` (Newton from ``q0``, default the file's guesses),
        with its velocities and accelerations: the ``dragline solve --json`` object, ``q``,
        ``qd`` and ``qdd`` as arrays. :class:`SolveError` if Newton fails."""
        out = json.loads(self._m.solve(float(t), _vector(q0, "q0"), _samples(inputs)))
        for k in ("q", "qd", "qdd"):
            out[k] = np.asarray(out[k], dtype=np.float64)
        return out

    def track(
        self,
        t_end: float,
        dt: float,
        t0: float = 0.0,
        q0: Any = None,
        inputs: Optional[Mapping[str, Any]] = None,
        stop_on_bound: bool = False,
        exact_cond: bool = False,
    ) -> Run:
        """Tracks the motion from ``t0`` to ``t_end`` by ``dt`` (Newton at every step), as
        ``dragline track``. A run that stops early (a singular configuration, a lost solution,
        a bound with ``stop_on_bound``) returns its points and says why in ``Run.stopped``."""
        cols, meta = self._m.track(
            float(t0), float(t_end), float(dt), _vector(q0, "q0"), _samples(inputs), bool(stop_on_bound), bool(exact_cond)
        )
        return Run(cols, json.loads(meta))

    def integrate(
        self,
        t_end: float,
        dt: float,
        alpha: float,
        beta: float,
        t0: float = 0.0,
        method: str = "rk4",
        as_given: bool = False,
        q0: Any = None,
        qd0: Any = None,
        inputs: Optional[Mapping[str, Any]] = None,
    ) -> Run:
        """Integrates G'' + alpha G' + beta G = 0 (Baumgarte) with ``method`` ``"rk4"`` or
        ``"dopri"``, as ``dragline integrate``; from a consistent start, or from ``q0`` and
        ``qd0`` taken as they are with ``as_given``. :class:`SolveError` if it fails."""
        cols, meta = self._m.integrate(
            float(t0),
            float(t_end),
            float(dt),
            float(alpha),
            float(beta),
            str(method),
            bool(as_given),
            _vector(q0, "q0"),
            _vector(qd0, "qd0"),
            _samples(inputs),
        )
        return Run(cols, json.loads(meta))

    def dynamics(
        self,
        t_end: float,
        dt: float,
        t0: float = 0.0,
        q0: Any = None,
        inputs: Optional[Mapping[str, Any]] = None,
    ) -> Run:
        """Inverse dynamics along a tracked run, as ``dragline dynamics`` (a model with bodies):
        the track's columns plus rope tensions and powers, drive and row forces, load powers and
        energies. A track that stops early returns its points, as :meth:`track`."""
        cols, meta = self._m.dynamics(float(t0), float(t_end), float(dt), _vector(q0, "q0"), _samples(inputs))
        return Run(cols, json.loads(meta))

    def simulate(
        self,
        t_end: float,
        dt: float,
        alpha: float = 10.0,
        beta: float = 25.0,
        t0: float = 0.0,
        method: str = "dopri",
        rtol: float = 1e-10,
        atol: float = 1e-10,
        as_given: bool = False,
        q0: Any = None,
        qd0: Any = None,
        inputs: Optional[Mapping[str, Any]] = None,
    ) -> Run:
        """Forward dynamics of a model with free degrees of freedom, as ``dragline simulate``
        (the same defaults). :class:`SolveError` if the simulation fails."""
        cols, meta = self._m.simulate(
            float(t0),
            float(t_end),
            float(dt),
            float(alpha),
            float(beta),
            str(method),
            float(rtol),
            float(atol),
            bool(as_given),
            _vector(q0, "q0"),
            _vector(qd0, "qd0"),
            _samples(inputs),
        )
        return Run(cols, json.loads(meta))


def load(path: "os.PathLike[str] | str") -> Model:
    """Loads and compiles a ``.loop`` file (see :meth:`Model.load`)."""
    return Model.load(path)
