"""How every rod method reaches a scene's load (NUMERICS.md: from high load down).

The rod is driven by the vertical clamp force ``f_z``: each method solves at a load from the
string guess at ``start_f_z`` (option) and follows the load by warm-started continuation
(:mod:`claspopt.numerics.continuation`). A scene that prescribes the cylinder height ``c_z``
instead is reached by bracketing: ``f_z`` is followed by factors of 1.5 from ``start_f_z``
until ``c_z`` crosses the prescribed height, and the last solution starts the solve with
``c_z`` prescribed.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..numerics.continuation import Predict, SolveAt, Trace, bracket, follow, load_path
from ..scene import Scene

__all__ = ["reach_scene_load"]


def reach_scene_load(scene: Scene, opts: dict[str, Any], solve_at: Callable[[str], SolveAt],
                     observe_c_z: Callable[[Any], float],
                     predict: Predict | None = None) -> Trace:
    """Reach the scene's load by continuation; the last state of the trace solves the scene.

    Parameters
    ----------
    scene, opts:
        The scene and its method's options (``start_f_z``, ``continuation_steps``).
    solve_at:
        ``mode -> solve_at(load, start)`` of the method, for ``mode`` ``"f_z"`` (load
        prescribed) and ``"c_z"`` (cylinder height prescribed).
    observe_c_z:
        The cylinder height of a state.
    predict:
        The method's secant predictor along the ``f_z`` load path (``None``: each step starts
        from the previous solution). Bracketing always starts from the previous solution.
    """
    p = scene.params
    start, steps = opts["start_f_z"], opts["continuation_steps"]
    if p["f_z"] is not None:
        first = max(start, p["f_z"]) if steps else p["f_z"]  # from high load down
        return follow(solve_at("f_z"), load_path(p["f_z"], first, steps), predict=predict)
    return bracket(solve_at("f_z"), observe_c_z, p["c_z"], start, hand_over=solve_at("c_z"),
                   names=("f_z", "c_z"))
