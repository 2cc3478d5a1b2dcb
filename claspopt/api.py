"""The public entry point: :func:`solve`."""

from __future__ import annotations

import importlib
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .result import Result, SolverError
from .scene import Scene, load_scene

__all__ = ["solve"]


def solve(
    scene: Scene | str | Path | Mapping[str, Any],
    method: str | None = None,
    *,
    throw: bool = True,
    **params: Any,
) -> Result:
    """Solve a scene with its method (or ``method``).

    Parameters
    ----------
    scene:
        A :class:`~claspopt.scene.Scene`, a path to a TOML scene, or a mapping.
    method:
        Override the scene's method.
    throw:
        If true (default) a failed solve raises :class:`~claspopt.result.SolverError` (whose
        ``result`` is always set); otherwise the failed :class:`~claspopt.result.Result` is
        returned with ``success=False``. The finiteness check runs in both cases: a NaN or
        infinite output gives ``success=False``, status ``non_finite_output``.
    **params:
        Parameter overrides.

    Returns
    -------
    Result
    """
    if not isinstance(scene, Scene):
        scene = load_scene(scene, method=method, **params)
    else:
        if params:
            scene = scene.with_params(**params)
        if method is not None:
            scene = scene.with_method(method)
    target = scene.spec.methods[scene.method]
    module, func = target.split(":")
    solver = getattr(importlib.import_module(module), func)
    t0 = time.perf_counter()
    try:
        result: Result = solver(scene)
    except SolverError as exc:
        if exc.result is None:  # every SolverError leaving solve() carries a Result
            exc.result = Result.failure(scene.model, scene.method, scene.effects,
                                        scene.params, exc.status, str(exc))
        exc.result.stats.setdefault("wall_time_s", time.perf_counter() - t0)
        if throw:
            raise
        return exc.result
    result.stats.setdefault("wall_time_s", time.perf_counter() - t0)
    result.check_finite(throw=throw)
    if throw and not result.success:
        raise SolverError(
            f"{scene.model}/{scene.method} failed: {result.status}: {result.message}",
            result.status,
            result,
        )
    return result
