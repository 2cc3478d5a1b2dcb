"""Benchmark of method ``nlp`` of the elastic clasp: opening angles and time per mesh.

Configuration 3 (l_A = 20, w_A = 2, l_B = 7.5, w_B = 2) with extensible rods at
``f_z = 0.05``, solved from the cold guess by the default continuation on each mesh (without
the halved-mesh check, which is the next row). Error = max |theta - theta_finest| over A and B
in degrees against the finest mesh of the run (not a Richardson estimate: no clean order was
observed, see the notes). Exposes :data:`BENCHES` for ``claspopt bench``.
"""

from __future__ import annotations

from typing import Any

from ..benchcase import BenchSection, Column, Measured
from ..numerics.timing import median_time
from ..scene import load_scene

__all__ = ["BENCHES", "measure"]

PARAMS = {"l_A": 20.0, "w_A": 2.0, "l_B": 7.5, "w_B": 2.0, "f_z": 0.05}
MESHES = (0.1, 0.05, 0.025)


def _solve(mesh: float) -> Any:
    from .. import solve

    return solve(load_scene({"model": "elastic_clasp", "effects": ["bending", "extensible"],
                             "params": PARAMS,
                             "options": {"nlp": {"mesh": mesh, "check_mesh": False}}}))


def measure(quick: bool = False) -> Measured:
    """One row per mesh: theta_A, theta_B, h, the error against the finest mesh, time."""
    meshes = MESHES[:2] if quick else MESHES
    rows = []
    for m in meshes:
        t = median_time(lambda m=m: _solve(m), repeat=1)
        r = t.value
        rows.append({"case": "conf3 f_z=0.05", "method": "nlp", "setting": f"mesh={m:g}",
                     "mesh": m, "theta_A": r.theta_A_deg, "theta_B": r.theta_B_deg,
                     "h": r.h, "t": t.seconds})
    ref = rows[-1]
    for row in rows:
        row["error"] = max(abs(row["theta_A"] - ref["theta_A"]),
                           abs(row["theta_B"] - ref["theta_B"]))
        row["time_s"] = row["t"]
    return Measured(rows, {"finest": ref["mesh"]})


def _accuracy(m: Measured) -> list[dict]:
    return [r for r in m.rows if r["mesh"] != m.info["finest"]]


BENCHES: dict[str, BenchSection] = {
    "elastic_clasp_nlp": BenchSection(
        title="## elastic_clasp: method nlp, opening angles per mesh",
        measure=measure,
        intro="Configuration 3 with extensible rods at f_z = 0.05, cold continuation per "
              "mesh; error against the finest mesh ({finest:g}).",
        columns=(Column("mesh", "mesh", "g"), Column("theta_A (deg)", "theta_A", ".4f"),
                 Column("theta_B (deg)", "theta_B", ".4f"), Column("h", "h", ".6f"),
                 Column("error (deg)", "error", ".3g"), Column("time (s)", "t", ".3g")),
        accuracy=_accuracy,
    ),
}
