"""Many parameter points in one call: :func:`solve_batch` (issue 12, item 2).

``solve_batch(scene, theta_A_deg=a, theta_B_deg=b)`` evaluates a scene at every point of the
broadcast parameter arrays and returns a table: a dict of 1-D arrays, one per parameter and
per scalar output, plus ``success`` (bool) and ``status`` (the :class:`~claspopt.result.Status`
value of each point). A point that fails is a row with its status and NaN outputs, never a
silent NaN.

Vectorised method: the ideal clasp's shooting (``angle`` parametrisation): the EQT integrands
of all points are sampled by one mapped CasADi function per Chebyshev degree (blocks of
points, two threads), the Chebyshev algebra is NumPy broadcasting over the points, and each
point runs its own degree doubling, so that it gets the degree and (to rounding of the batched
products) the numbers of a single :func:`claspopt.solve`. Any other model or method (the
capstan's shooting included) is a loop of single solves with the same table, so the callers
(``claspopt sweep``, the atlas figure) have one interface.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .api import solve
from .result import SolverError, Status
from .scene import Scene, SceneError, load_scene

__all__ = ["solve_batch", "vectorised"]


def vectorised(scene: Scene) -> bool:
    """True if :func:`solve_batch` evaluates ``scene`` vectorised (not as a loop)."""
    return (scene.model == "ideal_clasp" and scene.method == "shooting"
            and scene.method_options("shooting")["parametrisation"] == "angle")


def _points(scene: Scene, arrays: Mapping[str, Any]) -> dict[str, np.ndarray]:
    """The broadcast, flattened parameter columns; every distinct value of a parameter is
    validated as the scene would validate it (a bad one is a SceneError naming the field)."""
    if not arrays:
        raise SceneError("solve_batch: give at least one parameter array, e.g. "
                         "theta_A_deg=[...]")
    names = list(arrays)
    for name in names:
        if name not in scene.params:
            raise SceneError(f"solve_batch: {name!r} is not a parameter of {scene.model}; "
                             f"known: {', '.join(scene.params)}")
    cols = np.broadcast_arrays(*(np.asarray(arrays[k]) for k in names))
    out = {k: np.ravel(c) for k, c in zip(names, cols, strict=True)}
    for name, col in out.items():
        for value in np.unique(col):
            scene.with_params(**{name: value.item()})
    return out


def solve_batch(scene: Scene | str | Path | Mapping[str, Any],
                **arrays: Any) -> dict[str, np.ndarray]:
    """Solve ``scene`` at every point of the broadcast parameter ``arrays``.

    Parameters
    ----------
    scene:
        A :class:`~claspopt.scene.Scene`, a TOML path or a mapping: the fixed parameters,
        options and method.
    **arrays:
        Parameter name -> array of values (broadcast together, then flattened).

    Returns
    -------
    dict of numpy.ndarray
        One 1-D column per parameter given, per scalar output of the method, ``success``
        and ``status`` (vectorised ideal clasp: also ``closure_error`` and
        ``chebyshev_degree``, which the single solve has in ``stats``). The outputs of a
        failed point are NaN; its ``status`` says why.
    """
    if not isinstance(scene, Scene):
        scene = load_scene(scene)
    cols = _points(scene, arrays)
    table = _clasp_batch(scene, cols) if vectorised(scene) else _loop(scene, cols)
    return {**cols, **table}


def _clasp_batch(scene: Scene, cols: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The ideal clasp's shooting, vectorised (:func:`claspopt.clasp.kinematics.quadrature_batch`
    and the same formulas as the single solve)."""
    from .clasp import geometry as G
    from .clasp.kinematics import quadrature_batch
    from .clasp.shooting import CLOSURE_FACTOR, closure, scalar_values

    k = next(iter(cols.values())).size
    prm = {name: np.broadcast_to(np.asarray(cols.get(name, value), dtype=float), (k,))
           for name, value in scene.params.items() if name in
           ("theta_A_deg", "theta_B_deg", "diameter", "tension_A")}
    rtol = scene.method_options("shooting")["rtol"]
    thA, thB = np.radians(prm["theta_A_deg"]), np.radians(prm["theta_B_deg"])
    eA, eB = G.supplement(prm["theta_A_deg"]), G.supplement(prm["theta_B_deg"])
    D, TA = prm["diameter"], prm["tension_A"]
    TB = TA * np.sin(eA / 2) / np.sin(eB / 2)
    q = quadrature_batch(np.atleast_1d(eA), np.atleast_1d(eB), rtol)
    tot, ends, peaks = q["totals"], q["ends"], q["peaks"]
    values = scalar_values(thA, D, TA, TB, tot[:, :3].T,
                           (ends[:, 1, 2, 0], ends[:, 0, 2, 1]),
                           (ends[:, 0, 3, 1], ends[:, 1, 3, 0]), peaks.T)
    values["closure_error"] = closure(thA, thB, tot[:, 2], tot[:, 3]) * D
    status = q["status"]
    with np.errstate(invalid="ignore"):
        bad = (status == Status.SUCCESS.value) & ~(values["closure_error"] / D
                                                  <= CLOSURE_FACTOR * rtol)
    status[bad] = Status.INVARIANT_VIOLATED.value
    success = status == Status.SUCCESS.value
    values = {name: np.where(success, v, np.nan) for name, v in values.items()}
    return {**values, "chebyshev_degree": q["degree"], "success": success,
            "status": status.astype(str)}


def _loop(scene: Scene, cols: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Any method: one single solve per point (``arrays = false`` where the method has it),
    failures as rows."""
    opts = scene.method_options()
    if "arrays" in opts:
        scene = load_scene({"model": scene.model, "method": scene.method,
                            "effects": list(scene.effects), "params": dict(scene.params),
                            "options": {**scene.options, scene.method: {**opts,
                                                                        "arrays": False}}})
    k = next(iter(cols.values())).size
    rows: list[dict[str, float]] = []
    status = np.empty(k, dtype=object)
    for i in range(k):
        point = {name: col[i].item() for name, col in cols.items()}
        try:
            res = solve(scene, throw=False, **point)
        except SolverError as exc:
            res = exc.result
        status[i] = str(res.status)
        rows.append({n: v for n, v in res.values.items() if isinstance(v, float | int)}
                    if res.success else {})
    names = sorted({n for r in rows for n in r})
    table = {n: np.array([r.get(n, np.nan) for r in rows], dtype=float) for n in names}
    success = status == Status.SUCCESS.value
    return {**table, "success": success, "status": status.astype(str)}
