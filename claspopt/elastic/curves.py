"""Opening angles against load for configurations 1-4 (main text Fig. 2e,f), one curve per
effect set, with the rod-on-cylinder prediction beside them.

Each curve is one warm-started continuation of the ``nlp`` method along increasing loads
(:func:`claspopt.elastic.nlp.curve`); a load step that fails is a row with ``success = False``
and its status, never a silent jump.
"""

from __future__ import annotations

import csv
import time
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..scene import Scene, load_scene

__all__ = ["CONFIGS", "EFFECT_SETS", "DEFAULT_LOADS", "QUICK_LOADS", "scene", "angle_curves",
           "write_csv", "ROWS_KEYS", "QUICK_SETS",
           "one_curve", "cylinder_curve", "grid_points", "curve_point"]

#: the rods of main text Fig. 2a-d (lengths in D)
CONFIGS: dict[int, dict[str, float]] = {
    1: {"l_A": 20.0, "w_A": 2.0, "l_B": 7.5, "w_B": 7.5},
    2: {"l_A": 20.0, "w_A": 2.0, "l_B": 20.0, "w_B": 2.0},
    3: {"l_A": 20.0, "w_A": 2.0, "l_B": 7.5, "w_B": 2.0},
    4: {"l_A": 20.0, "w_A": 14.0, "l_B": 7.5, "w_B": 7.5},
}

#: cumulative effect sets, so that a reader sees which effect moves the angles how much
EFFECT_SETS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("Kirchhoff", ("bending",)),
    ("+ extensible", ("bending", "extensible")),
    ("+ neo-Hookean + thinning", ("bending", "extensible", "neo_hookean", "thinning")),
    ("+ shearable", ("bending", "extensible", "neo_hookean", "thinning", "shearable")),
    ("+ compliant contact", ("bending", "extensible", "neo_hookean", "thinning", "shearable",
                             "compliant_contact")),
)

#: loads of the paper's Fig. 2 range (0.002 <= f_z <= 0.2) drawn by ``reproduce`` (its ends and
#: the loads of the issue's closing table): seven, because one warm-started nlp step costs
#: about 1-5 s (README, elastic clasp); denser curves are one call of :func:`angle_curves` away
DEFAULT_LOADS = np.array([0.002, 0.005, 0.01, 0.05, 0.1, 0.15, 0.2])
QUICK_LOADS = np.array([0.01, 0.05, 0.2])
#: the effect sets of the quick run
QUICK_SETS = 2
#: the nlp's mesh in the quick run (D; the default 0.05 elsewhere): at configuration 3,
#: f_z = 0.05 its theta(0.01 D) is 0.04 deg from the bvp reference (the bench's row)
QUICK_MESH = 0.1

#: the scalar outputs a curve's rows keep
ROWS_KEYS = ("theta_A_deg", "theta_B_deg", "theta_A_eps01_deg", "theta_B_eps01_deg",
             "theta_A_eps05_deg", "theta_B_eps05_deg", "theta_A_overlap_deg",
             "theta_B_overlap_deg", "h",
             "contact_halflength_A", "contact_halflength_B", "tip_gap", "max_strain",
             "contact_type", "ideal_clasp_distance")


def scene(config: int, effects: Sequence[str], f_z: float, method: str = "nlp",
          **options: Any) -> Scene:
    """The scene of configuration ``config`` with ``effects`` at load ``f_z``."""
    return load_scene({"model": "elastic_clasp", "method": method, "effects": list(effects),
                       "params": {**CONFIGS[config], "f_z": float(f_z)},
                       "options": {method: options} if options else {}})


def angle_curves(loads: Sequence[float] | np.ndarray = DEFAULT_LOADS,
                 configs: Iterable[int] = CONFIGS,
                 effect_sets: Sequence[tuple[str, tuple[str, ...]]] = EFFECT_SETS,
                 check_mesh: bool = False, **options: Any) -> list[dict[str, Any]]:
    """One row per (configuration, effect set, load): the outputs of :data:`ROWS_KEYS`,
    ``success``, ``status`` and the wall time of the whole curve.

    ``check_mesh``: the nlp method's halved-mesh re-solve of every step (off by default here:
    it doubles the cost, and theta at the extreme contact point, ill-conditioned for these
    nearly conformal contacts, moves 0.2-0.6 deg between meshes 0.05 and 0.025 D, so the
    check refuses it at its 0.1 deg tolerance; theta(eps) moves 0.05-0.2 deg; README)."""
    from .nlp import curve

    rows: list[dict[str, Any]] = []
    for config in configs:
        for label, effects in effect_sets:
            t0 = time.perf_counter()
            results = curve(scene(config, effects, float(loads[0]), **options),
                            [float(q) for q in loads], check_mesh=check_mesh)
            wall = time.perf_counter() - t0
            for q, res in zip(loads, results, strict=True):
                row: dict[str, Any] = {"config": config, "effects": label, "f_z": float(q),
                                       "success": bool(res.success),
                                       "status": str(res.status), "curve_wall_s": wall}
                for key in ROWS_KEYS:
                    row[key] = res.values.get(key, float("nan"))
                rows.append(row)
    return rows


def write_csv(rows: Sequence[dict[str, Any]], path: Path) -> Path:
    """Write ``rows`` (as from :func:`angle_curves`) to ``path``."""
    keys = list(dict.fromkeys(k for r in rows for k in r))
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    return path


def _loads(quick: bool) -> list[float]:
    return [float(q) for q in (QUICK_LOADS if quick else DEFAULT_LOADS)]


def one_curve(config: int, effect_set: int, quick: bool) -> list[dict[str, Any]]:
    """The rows of one curve (see :func:`claspopt.elastic.curves.angle_curves`); ``quick``:
    :data:`QUICK_LOADS` on the mesh :data:`QUICK_MESH`."""
    return angle_curves(_loads(quick), [config], [EFFECT_SETS[effect_set]],
                        **({"mesh": QUICK_MESH} if quick else {}))


def cylinder_curve(w_A: float, quick: bool) -> dict[str, Any]:
    """phi(f_z) of rod A (l = 20, width ``w_A``, extensible) on a rigid cylinder."""
    import numpy as np

    from ..rod.curves import RodCase, opening_angle_curve

    rows, _ = opening_angle_curve(RodCase(f"A, w = {w_A:g}", 20.0, w_A, 90.0, True),
                                  np.array(sorted(_loads(quick), reverse=True)))
    rows = sorted(rows, key=lambda r: r["f_z"])
    return {"w_A": w_A, "f_z": [r["f_z"] for r in rows],
            "theta_deg": [r.get("phi_deg", float("nan")) for r in rows]}


def grid_points(quick: bool) -> list[tuple]:
    """The grid the checks share (and the reproduce study draws): one point per
    (configuration, effect set) curve, and the rod-on-cylinder curves of rods A."""
    sets = QUICK_SETS if quick else len(EFFECT_SETS)
    return ([(config, k, quick) for config in CONFIGS for k in range(sets)]
            + [("cylinder", w, quick) for w in sorted({c["w_A"] for c in CONFIGS.values()})])


def curve_point(point: tuple) -> Any:
    """One point of :func:`grid_points`: the rows of an elastic clasp curve, or a rod-on-cylinder
    curve ``{"w_A", "f_z", "theta_deg"}``."""
    if point[0] == "cylinder":
        return cylinder_curve(point[1], point[2])
    return one_curve(*point)
