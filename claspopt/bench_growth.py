"""Benchmark ``cost_growth`` (issue 12, item 5): how every method's cost grows with its size.

One table over the models: each row times one method at several sizes (mesh intervals,
Chebyshev degree, output or grid points) with the one timer and fits the exponent p of
``time ~ size^p`` (:mod:`claspopt.numerics.growth`). The rows come from the models' bench
modules (``growth_cases(quick)`` of :mod:`claspopt.clasp.bench`,
:mod:`claspopt.capstan.growth`, :mod:`claspopt.rod.bench`); the elastic capstan's row is a
public ``solve()`` of its scene here. The elastic clasp's NLP is not run here: its curve
bench (``elastic_clasp_curve``) reports its cost. Exposes :data:`BENCHES`.
"""

from __future__ import annotations

from typing import Any

from .benchcase import BenchSection, Column, Measured, Row

__all__ = ["BENCHES", "measure"]

#: rows listed without a measurement: (model, method, where its cost is reported)
NOT_RUN = (("elastic_clasp", "nlp", "not run here: see the elastic_clasp_curve bench"),)


def _elastic_capstan_case(quick: bool):
    from .api import solve
    from .numerics.growth import GrowthCase
    from .scene import load_scene

    def make(n: int):
        scene = load_scene({"model": "elastic_capstan", "method": "max_tension",
                            "effects": ["bending"], "params": {"t0": 0.1},
                            "options": {"max_tension": {"n_intervals": n,
                                                        "mesh_check": False}}})
        return lambda: solve(scene, throw=False)

    return GrowthCase("elastic_capstan", "max_tension: solve() of a cached build",
                      "collocation intervals", (8, 12, 16), make, repeat=1,
                      note="t0 = 0.1, d = 3, no two-mesh check")


def cases(quick: bool) -> list[Any]:
    """Every :class:`~claspopt.numerics.growth.GrowthCase` of the section, by model."""
    from .capstan.growth import growth_cases as capstan
    from .clasp.bench import growth_cases as clasp
    from .rod.bench import growth_cases as rod

    return [*clasp(quick), *capstan(quick), *rod(quick), _elastic_capstan_case(quick)]


def measure(quick: bool) -> Measured:
    """Time every case at its sizes, fit the exponents; the not-run rows last."""
    from .numerics.growth import measure_growth

    rows = measure_growth(cases(quick))
    rows += [{"model": m, "method": meth, "size": "—", "sizes_text": "—", "times_text": "—",
              "exponent": None, "note": note} for m, meth, note in NOT_RUN]
    return Measured(rows)


def _notes(rows: list[Row], info: dict) -> list[str]:
    fitted = [r for r in rows if r["exponent"] is not None]
    if not fitted:
        return []
    worst = max(fitted, key=lambda r: r["exponent"])
    return [f"Steepest growth: {worst['model']} {worst['method']}, time ∝ "
            f"{worst['size']}^{worst['exponent']:.2f}. The exponents hold over the sizes "
            "shown; a fixed per-call overhead (Python, IPOPT's set-up) pulls them below the "
            "asymptotic order at the small sizes."]


BENCHES = {"cost_growth": BenchSection(
    title="## Cost growth: every method's time against its size",
    measure=measure,
    intro="Issue 12, item 5. Each time is the median of one call after an untimed warm-up "
          "call (which builds and caches the method's problem, so the rows time solves); "
          "p is the least-squares slope of log(time) against log(size) over the sizes "
          "shown (time ∝ size^p).",
    columns=(Column("model", "model"), Column("method", "method"), Column("size", "size"),
             Column("sizes", "sizes_text"), Column("times (ms)", "times_text"),
             Column("p", "exponent", ".2f"), Column("what is timed", "note")),
    notes=_notes,
)}
