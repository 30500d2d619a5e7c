"""Type stub of the dragline package (for editors and type checkers)."""

import os
from collections.abc import Mapping, MutableMapping
from typing import Any, Dict, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, "os.PathLike[str]"]
_Vector = Union[npt.ArrayLike, Sequence[float]]
_Inputs = Mapping[str, Tuple[_Vector, _Vector]]

__all__ = ["Model", "ModelError", "Params", "Run", "SolveError", "load"]

class ModelError(ValueError):
    """A model that does not compile; ``str()`` is the CLI's text with the caret line."""

    file: str
    line: Optional[int]
    column: Optional[int]
    message: str
    diagnostics: List[Tuple[str, int, int, str]]

class SolveError(RuntimeError):
    """A computation that could not go on (a failed solve, a singular configuration)."""

class Params(MutableMapping[str, float]):
    """The model's parameters by name, a live view: setting one changes the model."""

    def __getitem__(self, name: str) -> float: ...
    def __setitem__(self, name: str, value: float) -> None: ...
    def __delitem__(self, name: str) -> None: ...
    def __iter__(self) -> Iterator[str]: ...
    def __len__(self) -> int: ...

class Run:
    """The result of ``Model.track`` or ``Model.integrate``: numpy columns named as in the CSV."""

    summary: Dict[str, Any]
    @property
    def columns(self) -> List[str]: ...
    def __getitem__(self, name: str) -> np.ndarray: ...
    def __contains__(self, name: object) -> bool: ...
    def __len__(self) -> int: ...
    @property
    def t(self) -> np.ndarray: ...
    @property
    def complete(self) -> bool: ...
    @property
    def stopped(self) -> Optional[str]: ...
    @property
    def events(self) -> List[Dict[str, Any]]: ...
    @property
    def bound_violations(self) -> List[str]: ...
    @property
    def range_warnings(self) -> List[str]: ...
    @property
    def warnings(self) -> List[str]: ...
    @property
    def max_residual(self) -> float: ...
    def to_dict(self) -> Dict[str, np.ndarray]: ...
    def to_pandas(self) -> Any: ...

class Model:
    """A ``.loop`` model."""

    @classmethod
    def load(cls, path: _Path) -> "Model": ...
    @classmethod
    def from_source(cls, text: str, name: str = "<string>") -> "Model": ...
    @property
    def name(self) -> str: ...
    @property
    def file(self) -> str: ...
    @property
    def description(self) -> Optional[str]: ...
    @property
    def source(self) -> str: ...
    @property
    def coords(self) -> List[str]: ...
    @property
    def constraints(self) -> List[str]: ...
    @property
    def inputs(self) -> List[str]: ...
    @property
    def supplied_inputs(self) -> List[str]: ...
    @property
    def points(self) -> List[str]: ...
    @property
    def outputs(self) -> List[str]: ...
    @property
    def bounds(self) -> List[str]: ...
    @property
    def warnings(self) -> List[str]: ...
    @property
    def params(self) -> Params: ...
    @property
    def initial_guess(self) -> np.ndarray: ...
    def check(self) -> Dict[str, Any]: ...
    def eval(
        self,
        q: _Vector,
        qd: Optional[_Vector] = None,
        t: float = 0.0,
        supplied: Optional[Mapping[str, Sequence[float]]] = None,
    ) -> Dict[str, np.ndarray]: ...
    def solve(self, t: float = 0.0, q0: Optional[_Vector] = None, inputs: Optional[_Inputs] = None) -> Dict[str, Any]: ...
    def track(
        self,
        t_end: float,
        dt: float,
        t0: float = 0.0,
        q0: Optional[_Vector] = None,
        inputs: Optional[_Inputs] = None,
        stop_on_bound: bool = False,
        exact_cond: bool = False,
    ) -> Run: ...
    def integrate(
        self,
        t_end: float,
        dt: float,
        alpha: float,
        beta: float,
        t0: float = 0.0,
        method: str = "rk4",
        as_given: bool = False,
        q0: Optional[_Vector] = None,
        qd0: Optional[_Vector] = None,
        inputs: Optional[_Inputs] = None,
    ) -> Run: ...
    def dynamics(
        self,
        t_end: float,
        dt: float,
        t0: float = 0.0,
        q0: Optional[_Vector] = None,
        inputs: Optional[_Inputs] = None,
    ) -> Run: ...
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
        q0: Optional[_Vector] = None,
        qd0: Optional[_Vector] = None,
        inputs: Optional[_Inputs] = None,
    ) -> Run: ...

def load(path: _Path) -> Model: ...
