"""Benchmark of ``sliding_clasp``: method ``max_tension`` on two meshes, configuration 1 at
t0 = 0.05 with mu = 0.32, and the frictionless case (K = 1 exactly in the continuum).
Baseline, in the same run: the same solve on mesh 0.2 with CasADi's own derivatives of the
same NLP (option ``rowwise = false``) instead of the term-by-term assembly of
:mod:`claspopt.sliding_clasp.vector_rows`.

Error of the frictional K: against the finer mesh (no exact value is known); of the
frictionless K: |K - 1|. Time: one cold solve including the planar start and the NLP builds
(no warm-up: a solve builds its NLPs afresh). Exposes :data:`BENCHES` for ``claspopt bench``.
"""

from __future__ import annotations

from ..benchcase import BenchSection, Column, Measured, Row
from ..numerics.timing import median_time
from ..scene import bundled_scenes, load_scene
from . import max_tension

__all__ = ["BENCHES", "measure"]

MESHES = (0.2, 0.1)


def _scene(mesh: float, friction: bool, rowwise: bool = True):
    sc = load_scene(bundled_scenes()["sliding_clasp_conf1"])
    d = sc.to_dict(defaults=False)
    d["effects"] = ["friction", "bending", "extensible"] if friction else ["bending",
                                                                           "extensible"]
    d["options"] = {"max_tension": {"mesh": mesh, "mesh_check": False, "rowwise": rowwise}}
    return load_scene(d)


def measure(quick: bool = False) -> Measured:
    """Rows (case, mesh, K, error, time) for ``claspopt bench``."""
    rows: list[Row] = []
    base = median_time(lambda: max_tension.solve(_scene(MESHES[0], True, False)), 1,
                       warmup=False)
    for friction in (True, False):
        ks = {}
        for mesh in MESHES[:1] if quick else MESHES:
            timed = median_time(lambda m=mesh, f=friction: max_tension.solve(_scene(m, f)), 1,
                                warmup=False)
            ks[mesh] = timed.value.tension_ratio
            rows.append({"case": "mu = 0.32" if friction else "mu = 0", "mesh": mesh,
                         "derivatives": "row families", "K": ks[mesh],
                         "time_s": timed.seconds, "status": str(timed.value.status)})
        for r in rows[-len(ks):]:
            r["error"] = (abs(r["K"] - 1.0) if not friction else
                          abs(r["K"] - ks[min(ks)]) if len(ks) > 1 and r["mesh"] != min(ks)
                          else None)
    k_base = base.value.tension_ratio
    rows.append({"case": "mu = 0.32", "mesh": MESHES[0], "derivatives": "CasADi (baseline)",
                 "K": k_base, "time_s": base.seconds, "status": str(base.value.status),
                 "error": abs(k_base - rows[1]["K"]) if not quick else None})
    return Measured(rows, {})


def _accuracy(m: Measured) -> list[Row]:
    return [{"case": f"sliding_clasp conf 1 {r['case']}", "method": "max_tension",
             "setting": f"mesh={r['mesh']}, {r['derivatives']}", "error": r["error"],
             "time_s": r["time_s"]}
            for r in m.rows if r["error"] is not None]


BENCHES: dict[str, BenchSection] = {"sliding_clasp_max_tension": BenchSection(
    title="## sliding_clasp: max_tension on two meshes",
    measure=measure,
    intro="Configuration 1 (bundled scene sliding_clasp_conf1), t0 = 0.05. Error: mu = 0.32 "
          "against the finer mesh; mu = 0 against K = 1. Time: one cold solve (planar start, "
          "NLP builds and solves). Baseline: mesh 0.2 with CasADi's own derivatives of the "
          "same NLP (rowwise = false).",
    columns=(Column("case", "case"), Column("mesh", "mesh", "g"),
             Column("derivatives", "derivatives"), Column("K", "K", ".6f"),
             Column("error", "error", ".1e"), Column("time (s)", "time_s", ".1f"),
             Column("status", "status")),
    accuracy=_accuracy,
    in_reproduce=False,  # minutes per solve: claspopt bench --only sliding_clasp_max_tension
)}
