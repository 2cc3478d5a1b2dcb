"""Benchmark: ideal clasp shooting against a plain SciPy baseline, in one process.

Baseline: the paper's EQT ODE in arc length with a NumPy right-hand side, integrated by
``scipy.integrate.solve_ivp`` (DOP853) with the stopping event, at rtol 1e-4 ... 1e-12.
Ours: the event-free angle parametrisation (CasADi-generated closed-form integrands and
Chebyshev quadrature), the quadrature core and the full ``solve`` with all arrays.
Error: in ``contact_halflength_A`` against a tight reference. Exposes :data:`BENCHES`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import numpy as np

from ..benchcase import BenchSection, Column, Figure, Measured, Panel, Row, Series, fastest
from ..numerics.timing import median_time

__all__ = ["BENCHES", "CASES", "measure"]

CASES = ((46.5, 27.0), (60.0, 120.0), (5.0, 170.0))
BASELINE = "baseline DOP853"
#: every method with its marker in the figure
METHODS = ((BASELINE, "o-"), ("shooting: quadrature", "s-"),
           ("shooting: solve(), scalars", "^-"), ("shooting: solve(), arrays", "v-"))
FAST = 1e-10  # the error at which the fastest setting of each method is compared


def _calls(a: float, b: float) -> Iterator[tuple[str, float, Callable[[], float]]]:
    """(method, rtol, call returning ``contact_halflength_A``) of every setting of a case."""
    from ..api import solve
    from ..scene import load_scene
    from .ode import solve_arclength
    from .shooting import quadrature

    thA, thB = np.radians(a), np.radians(b)
    for tol in (1e-4, 1e-6, 1e-8, 1e-10, 1e-12):
        yield BASELINE, tol, lambda tol=tol: float(
            solve_arclength(thA, thB, tol, dense=False).t_events[0][0])
    for tol in (1e-6, 1e-10, 1e-13):
        yield METHODS[1][0], tol, lambda tol=tol: float(quadrature(thA, thB, tol).totals[0])
    for (label, _), arrays in ((METHODS[2], False), (METHODS[3], True)):
        for tol in (1e-10, 1e-13):
            scene = load_scene({"model": "ideal_clasp",
                                "params": {"theta_A_deg": a, "theta_B_deg": b},
                                "options": {"shooting": {"rtol": tol, "arrays": arrays}}})
            yield label, tol, lambda scene=scene: solve(scene).contact_halflength_A


def measure(quick: bool) -> Measured:
    """Error and median time of every method and tolerance on each of :data:`CASES`."""
    from .ode import solve_arclength
    from .shooting import quadrature

    repeat, min_time = (3, 0.01) if quick else (7, 0.05)
    rows = []
    for a, b in CASES:
        thA, thB = np.radians(a), np.radians(b)
        ref = float(quadrature(thA, thB, 1e-15).totals[0])
        check = abs(float(solve_arclength(thA, thB, 1e-13, dense=False).t_events[0][0]) - ref)
        for method, tol, call in _calls(a, b):
            t = median_time(call, repeat, min_time=min_time)
            rows.append({"case": f"({a}, {b}) deg", "a": a, "b": b, "check": check,
                         "method": method, "rtol": tol, "error": abs(t.value - ref),
                         "time_s": t.seconds})
    return Measured(rows)


def _fastest(rows: list[Row], info: dict) -> list[str]:
    """Each method's fastest setting at error <= 1e-10 against the baseline's."""
    best = {m: fastest(rows, FAST, where=lambda r, m=m: r["method"] == m) for m, _ in METHODS}
    base = best.pop(BASELINE)
    if base is None:
        return []
    parts = [f"{m} {r['time_s'] * 1e3:.3f} ms (**{base['time_s'] / r['time_s']:.1f}x**)"
             for m, r in best.items() if r is not None]
    return [f"Fastest at error <= 1e-10: baseline {base['time_s'] * 1e3:.3f} ms; "
            + "; ".join(parts) + "."]


def _panels(m: Measured) -> list[Panel]:
    panels = []
    for k, (a, b) in enumerate(CASES):
        rows = [r for r in m.rows if (r["a"], r["b"]) == (a, b)]
        series = [Series(label, [(r["time_s"] * 1e3, r["error"]) for r in rows
                                 if r["method"] == label], style)
                  for label, style in METHODS]
        panels.append(Panel(f"theta = ({a}, {b}) deg", "median wall time per solve (ms)",
                            "error in contact_halflength_A" if k == 0 else "", series,
                            floor=1e-17, hlines=(FAST,), legend=k == 0))
    return panels


def _accuracy(m: Measured) -> list[Row]:
    return [{"case": r["case"], "method": r["method"], "setting": f"rtol={r['rtol']:.0e}",
             "error": r["error"], "time_s": r["time_s"]} for r in m.rows]


BENCHES = {"clasp_shooting": BenchSection(
    title="## Ideal clasp: shooting versus SciPy DOP853 baseline",
    measure=measure,
    intro="Error in `contact_halflength_A` (D = 1) against the angle parametrisation at rtol "
          "1e-15 (which agrees with DOP853 at rtol 1e-13 to the 'reference check' column); "
          "times are medians of one call, over samples after a warm-up call.",
    columns=(Column("method", "method"), Column("rtol", "rtol", ".0e"),
             Column("error", "error", ".1e"),
             Column("median time (ms)", "time_s", ".3f", scale=1e3)),
    group_by="case",
    group_title="### (theta_A, theta_B) = ({a}, {b}) deg; reference check {check:.1e}",
    notes=_fastest,
    figures=(Figure("bench_clasp_shooting.png", "accuracy versus time", panels=_panels,
                    title="Ideal clasp shooting: accuracy versus time (dotted: 1e-10; errors "
                          "of 0 drawn at 1e-17)", size=(4.2, 3.6), sharey=True),),
    accuracy=_accuracy,
)}
