"""Benchmark of ``elastic_capstan``: method ``max_tension`` (IPOPT) on its meshes against the
``saturated`` closed form, one arc case (t0 = 0.1, mu = 0.32, wrap 180 deg, B = 1/16).

Error = |K - K_exact| with K_exact from method ``saturated``; time = median wall time of one
cold solve of the already built NLP (the mesh check off), the build time listed apart.
Exposes :data:`BENCHES` for ``claspopt bench``.
"""

from __future__ import annotations

from ..benchcase import BenchSection, Column, Measured, Row
from ..numerics.timing import median_time
from ..scene import load_scene
from . import ocp, saturated

__all__ = ["BENCHES", "measure"]

T0 = 0.1
MESHES = (16, 32, 64)


def _scene(method: str, **options):
    return load_scene({"model": "elastic_capstan", "method": method, "effects": ["bending"],
                       "params": {"t0": T0},
                       "options": {method: options} if options else {}})


def measure(quick: bool = False) -> Measured:
    """Rows (method, setting, K, error, time, build) for ``claspopt bench``."""
    reps = 1 if quick else 3
    exact = saturated.solve(_scene("saturated"))
    k_ref = exact.tension_ratio
    rows: list[Row] = [{"method": "saturated", "setting": "closed form", "K": k_ref,
                        "error": 0.0, "time_s": median_time(
                            lambda: saturated.solve(_scene("saturated")), reps).seconds,
                        "build": None}]
    for n in MESHES[:2] if quick else MESHES:
        scene = _scene("max_tension", n_intervals=n, mesh_check=False)
        # a fresh (uncached) build each call: the warm-up call must not make it free
        build = median_time(lambda n=n: ocp.built.__wrapped__(n, 3, False, False, 1e-10,
                                                              3000).solver(False), 1)
        timed = median_time(lambda s=scene: ocp.solve(s), reps)
        res = timed.value
        rows.append({"method": "max_tension", "setting": f"n_intervals={n}",
                     "K": res.tension_ratio, "error": abs(res.tension_ratio - k_ref),
                     "time_s": timed.seconds, "build": build.seconds,
                     "status": str(res.status)})
    return Measured(rows, {"k_ref": k_ref, "reps": reps})


def _accuracy(m: Measured) -> list[Row]:
    return [{"case": "elastic_capstan t0=0.1", "method": r["method"], "setting": r["setting"],
             "error": r["error"], "time_s": r["time_s"]} for r in m.rows]


BENCHES: dict[str, BenchSection] = {"elastic_capstan_max_tension": BenchSection(
    title="## elastic_capstan: max_tension against the saturated closed form",
    measure=measure,
    intro=f"Arc case t0 = {T0}, mu = 0.32, wrap 180 deg, B = 1/16; K_exact = {{k_ref:.10f}} "
          "(method saturated). Error = |K - K_exact|; time: median of {reps} cold solves of "
          "the built NLP without the two-mesh check; build once per process.",
    columns=(Column("method", "method"), Column("setting", "setting"),
             Column("K", "K", ".8f"), Column("error", "error", ".1e"),
             Column("time (s)", "time_s", ".3f"), Column("build (s)", "build", ".2f")),
    accuracy=_accuracy,
)}
