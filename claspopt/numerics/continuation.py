"""Load continuation for any model that follows a load (rod on a cylinder, and the elastic
models that come next).

The module is model-free: a model is seen only through callables.

``solve_at(load, start) -> (state, stats)``
    One solve at ``load``. ``start`` is ``None`` (the model's own cold first iterate) or a
    state of an earlier solve, possibly moved by a predictor; a state carries whatever the
    model needs to warm-start (a primal-dual iterate, a mesh, ...). ``stats`` is a dict
    (``"iterations"`` is summed by :meth:`Trace.sum`). A failure raises
    :class:`~claspopt.result.SolverError`.
``predict(older, newer, ratio) -> start``
    The secant predictor through the two latest states, linear in log-load:
    ``newer + ratio (newer - older)`` with the ratio of :func:`secant_ratio`. Geometric load
    steps are equal steps in log-load, so the predictor is the tangent of the branch there.
``observe(state) -> float``
    A quantity that :func:`bracket` follows to a target (e.g. a displacement, when the model
    can only be driven by its load from a cold start).

Three routines: :func:`load_path` (geometric steps), :func:`follow` (solve along a path with
warm starts and the predictor) and :func:`bracket` (follow the load by a factor until the
observed quantity crosses its target, then hand over to a solve that prescribes it). For
IPOPT-based models, whose state is the ``x``/``lam_x``/``lam_g`` of ``nlpsol``,
:func:`warm_start` and :func:`secant_primal` are the usual adaptors.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..result import SolverError, Status

__all__ = ["SolveAt", "Predict", "Trace", "load_path", "log_secant_ratio", "secant_ratio",
           "follow", "bracket", "warm_start", "secant_primal"]

SolveAt = Callable[[float, Any], tuple[Any, dict[str, Any]]]
Predict = Callable[[Any, Any, float], Any]


@dataclass
class Trace:
    """The solves of one continuation run, in order: ``loads[i]`` gave ``states[i]`` with
    ``stats[i]``. ``error`` is the :class:`~claspopt.result.SolverError` that stopped a run of
    :func:`follow` with ``stop_on_error=True`` (else ``None``)."""

    loads: list[float] = field(default_factory=list)
    states: list[Any] = field(default_factory=list)
    stats: list[dict[str, Any]] = field(default_factory=list)
    error: SolverError | None = None

    def append(self, load: float, state: Any, stats: dict[str, Any]) -> None:
        """Record one solve."""
        self.loads.append(load)
        self.states.append(state)
        self.stats.append(stats)

    @property
    def state(self) -> Any:
        """The latest state (``None`` before the first solve)."""
        return self.states[-1] if self.states else None

    @property
    def n_solves(self) -> int:
        """The number of solves."""
        return len(self.states)

    def sum(self, key: str = "iterations") -> int:
        """The sum of ``stats[key]`` over the solves (e.g. the total iteration count)."""
        return sum(int(s.get(key, 0)) for s in self.stats)


def load_path(target: float, start: float, steps: int) -> np.ndarray:
    """Geometric load steps from ``start`` to ``target`` (both included): ``steps + 1``
    loads, or ``[target]`` alone when ``steps <= 0`` or ``start`` is ``target``."""
    if steps <= 0 or math.isclose(target, start):
        return np.array([target])
    return np.geomspace(start, target, steps + 1)


def log_secant_ratio(older: float, newer: float, following: float) -> float:
    """``(log|following| - log|newer|) / (log|newer| - log|older|)``: how far the next load
    lies beyond the last step, in log-load (0 when the last step has zero length)."""
    a, b, c = (math.log(abs(float(q))) for q in (older, newer, following))
    return (c - b) / (b - a) if b != a else 0.0


def secant_ratio(loads: Sequence[float] | np.ndarray, k: int) -> float:
    """Step ratio of the secant predictor in log-load between steps k-1 -> k -> k+1."""
    return log_secant_ratio(loads[k - 1], loads[k], loads[k + 1])


def follow(solve_at: SolveAt, loads: Sequence[float] | np.ndarray, state: Any = None,
           predict: Predict | None = None, stop_on_error: bool = False) -> Trace:
    """Solve along ``loads``, each solve started from the previous state.

    Parameters
    ----------
    solve_at:
        One solve at a load from a start (module docstring).
    loads:
        The load path (e.g. from :func:`load_path`).
    state:
        A state to start the first solve from (``None``: a cold start).
    predict:
        The secant predictor; used once two states of this run exist (before that the
        previous state is the start as it is). ``None``: always the previous state.
    stop_on_error:
        On a :class:`~claspopt.result.SolverError`, return the solves so far with the error
        in :attr:`Trace.error` instead of raising (a branch that ends inside the path).
    """
    loads = np.asarray(loads, dtype=float)
    trace = Trace()
    for k, q in enumerate(loads):
        start = state
        if predict is not None and trace.n_solves >= 2:
            start = predict(trace.states[-2], state, secant_ratio(loads, k - 1))
        try:
            state, st = solve_at(float(q), start)
        except SolverError as exc:
            if not stop_on_error:
                raise
            trace.error = exc
            return trace
        trace.append(float(q), state, st)
    return trace


def _short(x: float) -> str:
    """``1e-07`` -> ``1e-7``: a compact number for messages."""
    return f"{x:.0e}".replace("e-0", "e-").replace("e+0", "e").replace("e+", "e")


def bracket(solve_at: SolveAt, observe: Callable[[Any], float], target: float, start: float,
            hand_over: Callable[[float, Any], tuple[Any, dict[str, Any]]] | None = None,
            factor: float = 1.5, load_range: tuple[float, float] = (1e-7, 1e4),
            names: tuple[str, str] = ("load", "observed")) -> Trace:
    """Follow the load until ``observe(state)`` crosses ``target``, then hand over.

    A cold solve at ``start``; the load is then divided by ``factor`` while the observed
    quantity is above the target (multiplied while below), each solve warm-started from the
    previous state, until the quantity has crossed the target. ``hand_over(target, state)``
    then solves the problem with the quantity prescribed, started from that state; its solve
    is the last entry of the trace (its "load" is ``target``).

    Parameters
    ----------
    names:
        ``(load, observed quantity)`` as named in the error message, e.g. ``("f_z", "c_z")``.

    Raises
    ------
    SolverError
        With :attr:`Status.LOAD_OUT_OF_RANGE` when the load leaves ``load_range`` before the
        target is crossed; any error of ``solve_at`` or ``hand_over`` as it is.
    """
    if factor <= 1.0:
        raise ValueError(f"bracket: factor = {factor!r}; expected a number > 1")
    trace = Trace()
    state, st = solve_at(float(start), None)
    trace.append(float(start), state, st)
    q, down = float(start), observe(state) > target
    while (observe(state) > target) == down:
        q = q / factor if down else q * factor
        if q < load_range[0] or q > load_range[1]:
            lo, hi = (_short(v) for v in load_range)
            raise SolverError(f"{names[1]} = {target:g} is not reached for {names[0]} in "
                              f"[{lo}, {hi}]", Status.LOAD_OUT_OF_RANGE)
        state, st = solve_at(q, state)
        trace.append(q, state, st)
    if hand_over is not None:
        state, st = hand_over(float(target), state)
        trace.append(float(target), state, st)
    return trace


def warm_start(state: Mapping[str, Any] | None) -> dict[str, Any]:
    """Keyword arguments ``x0``, ``lam_x0``, ``lam_g0`` of a warm start from an ``nlpsol``
    state (a mapping with ``x``, ``lam_x``, ``lam_g``); none for ``None`` (cold start)."""
    if state is None:
        return {}
    return {"x0": state["x"], "lam_x0": state["lam_x"], "lam_g0": state["lam_g"]}


def secant_primal(older: Mapping[str, Any], newer: Mapping[str, Any],
                  ratio: float) -> dict[str, Any]:
    """The secant predictor of an ``nlpsol`` state: the primal ``x`` moved along the last
    step, the multipliers of ``newer`` as they are."""
    x = newer["x"]
    return {**newer, "x": x + ratio * (x - older["x"])}
