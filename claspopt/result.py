"""One result type for every model and method, in the spirit of SciPy's ``OptimizeResult``."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["Result", "SolverError"]


class SolverError(RuntimeError):
    """A solve failed. ``status`` is the solver's status; ``result`` the last iterate, if any."""

    def __init__(self, message: str, status: str = "failed", result: Result | None = None):
        super().__init__(message)
        self.status = status
        self.result = result


@dataclass
class Result:
    """Outcome of solving a scene.

    Attributes
    ----------
    success, status, message:
        Whether the solve converged, the solver's status string and a readable message.
    model, method, effects, params:
        What was solved.
    values:
        Scalar outputs (floats, ints, strings, bools), e.g. ``contact_halflength_A``.
    arrays:
        Array outputs (NumPy arrays), e.g. ``s_A``, ``curvature_A``.
    interpolants:
        Callables for arrays that have a natural interpolant, e.g. ``curvature_A(s_A)``.
    stats:
        Solver statistics: ``wall_time_s`` and, where relevant, iterations, build/solve times,
        IPOPT return status.

    Values and arrays are also reachable as attributes: ``res.tension_B``, ``res.s_A``;
    interpolants through :meth:`interp`: ``res.interp("curvature_A")(0.3)``.
    """

    model: str
    method: str
    effects: tuple[str, ...]
    params: Mapping[str, Any]
    success: bool = True
    status: str = "success"
    message: str = ""
    values: dict[str, Any] = field(default_factory=dict)
    arrays: dict[str, np.ndarray] = field(default_factory=dict)
    interpolants: Mapping[str, Callable[..., Any]] = field(default_factory=dict)
    stats: dict[str, Any] = field(default_factory=dict)

    def __getattr__(self, name: str) -> Any:
        # only called when normal lookup fails
        for table in ("values", "arrays", "interpolants"):
            d = self.__dict__.get(table, {})
            if name in d:
                return d[name]
        raise AttributeError(
            f"Result of {self.__dict__.get('model')!r}/{self.__dict__.get('method')!r} has no "
            f"output {name!r}; values: {', '.join(self.__dict__.get('values', {}))}"
        )

    def __getitem__(self, name: str) -> Any:
        return getattr(self, name)

    def interp(self, name: str) -> Callable[..., Any]:
        """The interpolant of array ``name`` (e.g. ``curvature_A`` as a function of ``s_A``)."""
        if name not in self.interpolants:
            raise KeyError(f"no interpolant {name!r}; available: {', '.join(self.interpolants)}")
        return self.interpolants[name]

    def check_finite(self) -> None:
        """Raise :class:`SolverError` if a successful result holds a NaN or infinity."""
        if not self.success:
            return
        bad = [k for k, v in self.values.items() if isinstance(v, float) and not math.isfinite(v)]
        bad += [
            k
            for k, v in self.arrays.items()
            if np.issubdtype(np.asarray(v).dtype, np.number) and not np.all(np.isfinite(v))
        ]
        if bad:
            self.success = False
            self.status = "non_finite_output"
            raise SolverError(
                f"{self.model}/{self.method}: non-finite output(s) {', '.join(bad)}",
                "non_finite_output",
                self,
            )

    def to_dict(self, arrays: bool = False) -> dict[str, Any]:
        """JSON-ready dictionary: status fields, params, values, stats (and arrays if asked)."""
        out: dict[str, Any] = {
            "success": bool(self.success),
            "status": self.status,
            "message": self.message,
            "model": self.model,
            "method": self.method,
            "effects": list(self.effects),
            "wall_time_s": float(self.stats.get("wall_time_s", float("nan"))),
            "params": dict(self.params),
        }
        for k, v in self.values.items():
            out[k] = _jsonable(v)
        out["stats"] = {k: _jsonable(v) for k, v in self.stats.items()}
        if arrays:
            out["arrays"] = {k: np.asarray(v).tolist() for k, v in self.arrays.items()}
        return out

    def summary(self) -> str:
        """A readable multi-line summary."""
        lines = [
            f"{self.model} / {self.method}  effects: {', '.join(self.effects) or '(none)'}",
            f"  status: {self.status}  ({'converged' if self.success else 'FAILED'})"
            + (f"  {self.message}" if self.message else ""),
            f"  wall time: {self.stats.get('wall_time_s', float('nan')) * 1e3:.3f} ms",
        ]
        width = max((len(k) for k in self.values), default=0)
        for k, v in self.values.items():
            text = f"{v:.12g}" if isinstance(v, float) else str(v)
            lines.append(f"  {k:<{width}}  {text}")
        return "\n".join(lines)


def _jsonable(v: Any) -> Any:
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, np.ndarray):
        return v.tolist()
    return v
