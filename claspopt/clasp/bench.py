"""Benchmark: ideal clasp shooting against a plain SciPy baseline, in one process.

Baseline: the paper's EQT ODE in arc length with a NumPy right-hand side, integrated by
``scipy.integrate.solve_ivp`` (DOP853) with the stopping event, at rtol 1e-4 ... 1e-12.
Ours: the event-free angle parametrisation (CasADi-generated closed-form integrands and
Chebyshev quadrature), the quadrature core and the full ``solve`` with all arrays.
Error: in ``contact_halflength_A`` against a tight reference. Exposes :data:`BENCHES` and
:func:`growth_cases` (the ideal clasp's rows of the ``cost_growth`` section,
:mod:`claspopt.bench_growth`).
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


# ------------------------------------------------- speed of the default solve and the batch
#: issue 12: solve() with arrays >= 20x DOP853 with dense output, scalars >= 40x DOP853 with
#: the event; the batch over the 1 deg grid of [1, 179]^2 in <= 1 s
GOALS = {"arrays": 20.0, "scalars": 40.0, "grid_s": 1.0}


def _baseline_rtol(thA: float, thB: float, ref: float) -> float:
    """The loosest DOP853 rtol whose L_A is within 1e-10 of the reference (measured here)."""
    from .ode import solve_arclength

    for tol in (1e-8, 1e-10, 1e-11, 1e-12, 1e-13):
        if abs(float(solve_arclength(thA, thB, tol, dense=False).t_events[0][0]) - ref) <= FAST:
            return tol
    return 1e-13


def _speed_rows(a: float, b: float, repeat: int, min_time: float) -> list[Row]:
    """solve() with arrays and with scalars against DOP853 (dense output on the 201-point
    output grid; the event only), interleaved in one process."""
    from ..api import solve
    from ..scene import load_scene
    from .ode import solve_arclength
    from .shooting import quadrature

    thA, thB = np.radians(a), np.radians(b)
    tol = _baseline_rtol(thA, thB, float(quadrature(thA, thB, 1e-15).totals[0]))

    def dense() -> None:
        sol = solve_arclength(thA, thB, tol, dense=True)
        sol.sol(np.linspace(float(sol.t_events[0][0]), 0.0, 201))

    rows = []
    for work, arrays, base, label in (
            ("solve(), arrays", True, dense, "DOP853 + event + dense output on 201 points"),
            ("solve(), scalars", False, lambda: solve_arclength(thA, thB, tol, dense=False),
             "DOP853 + event")):
        scene = load_scene({"model": "ideal_clasp", "params": {"theta_A_deg": a,
                                                               "theta_B_deg": b},
                            "options": {"shooting": {"arrays": arrays}}})
        ours = median_time(lambda scene=scene: solve(scene), repeat, min_time=min_time)
        ref = median_time(base, repeat, min_time=min_time)
        rows.append({"work": work, "case": f"({a}, {b}) deg", "time_s": ours.seconds,
                     "base_s": ref.seconds, "ratio": ref.seconds / ours.seconds,
                     "baseline": f"{label}, rtol {tol:.0e}",
                     "goal": f">= {GOALS['arrays' if arrays else 'scalars']:.0f}x"})
    return rows


def _batch_rows(quick: bool) -> tuple[list[Row], dict]:
    """solve_batch against a loop of single solves on the same points, the full 1 deg grid,
    and the batch's cost against the number of points (fitted exponent)."""
    from ..api import solve
    from ..batch import solve_batch
    from ..scene import load_scene

    scene = load_scene({"model": "ideal_clasp", "params": {"theta_A_deg": 90.0,
                                                           "theta_B_deg": 90.0},
                        "options": {"shooting": {"arrays": False}}})
    pts = np.random.default_rng(1).uniform(1.0, 179.0, size=(100 if quick else 400, 2))
    batch = median_time(lambda: solve_batch(scene, theta_A_deg=pts[:, 0],
                                            theta_B_deg=pts[:, 1]), 3)
    loop = median_time(lambda: [solve(scene, theta_A_deg=float(x), theta_B_deg=float(y))
                                for x, y in pts], 3)
    rows = [{"work": "solve_batch vs loop of solve(), scalars", "case": f"{len(pts)} points",
             "time_s": batch.seconds, "base_s": loop.seconds,
             "ratio": loop.seconds / batch.seconds, "baseline": "loop of single solves",
             "goal": "-"}]
    sizes = (250, 1000, 4000) if quick else (500, 2000, 8000)
    times = []
    for k in sizes:
        g = np.random.default_rng(k).uniform(1.0, 179.0, size=(k, 2))
        times.append(median_time(lambda g=g: solve_batch(scene, theta_A_deg=g[:, 0],
                                                         theta_B_deg=g[:, 1]), 1).seconds)
    info = {"points_exponent": float(np.polyfit(np.log(sizes), np.log(times), 1)[0]),
            "sizes": sizes, "size_times": times}
    if not quick:
        a, b = np.meshgrid(np.arange(1.0, 180.0), np.arange(1.0, 180.0))
        t = median_time(lambda: solve_batch(scene, theta_A_deg=a, theta_B_deg=b), 1).seconds
        per_loop = loop.seconds / len(pts)
        rows.append({"work": "solve_batch, 1 deg grid of [1, 179]^2", "case": f"{a.size} points",
                     "time_s": t, "base_s": per_loop * a.size, "ratio": per_loop * a.size / t,
                     "baseline": "loop of single solves (extrapolated from the row above)",
                     "goal": f"<= {GOALS['grid_s']:.0f} s"})
    return rows, info


def _degree_exponent(quick: bool) -> dict:
    """Cost of one quadrature step (sampling + Chebyshev algebra) against its degree n."""
    from ..numerics.chebyshev import first_kind_operators
    from . import geometry as G

    degrees = (16, 32, 64, 128) if quick else (16, 32, 64, 128, 256)
    eA, eB = G.supplement(46.5), G.supplement(27.0)

    def step(n: int) -> None:
        v = G.samples(n, eA, eB)
        first_kind_operators(n)[0] @ v[:16 * (n + 1)].reshape(2, n + 1, 8)

    times = [median_time(lambda n=n: step(n), 5, min_time=0.01).seconds for n in degrees]
    return {"degree_exponent": float(np.polyfit(np.log(degrees), np.log(times), 1)[0]),
            "degrees": degrees, "degree_times": times}


def measure_speed(quick: bool) -> Measured:
    """The rows of :data:`BENCHES` ``clasp_shooting_speed``."""
    repeat, min_time = (3, 0.01) if quick else (7, 0.05)
    rows = [r for a, b in CASES for r in _speed_rows(a, b, repeat, min_time)]
    batch, info = _batch_rows(quick)
    return Measured(rows + batch, {**info, **_degree_exponent(quick)})


def _speed_notes(rows: list[Row], info: dict) -> list[str]:
    sizes = ", ".join(f"{k}: {t:.3g} s" for k, t in zip(info["sizes"], info["size_times"],
                                                          strict=True))
    degs = ", ".join(f"{n}: {1e3 * t:.3g} ms" for n, t in zip(info["degrees"],
                                                               info["degree_times"],
                                                               strict=True))
    return [f"Cost growth (fitted exponents, cost ∝ size^p): batch against the number of "
            f"points p = {info['points_exponent']:.2f} ({sizes}); one quadrature step against "
            f"the Chebyshev degree p = {info['degree_exponent']:.2f} ({degs})."]


BENCHES["clasp_shooting_speed"] = BenchSection(
    title="## Ideal clasp: the default solve and the batch against their baselines",
    measure=measure_speed,
    intro="Issue 12: each row's baseline is timed in the same process (medians of one call); "
          "the DOP853 baselines at the loosest rtol whose L_A error is <= 1e-10.",
    columns=(Column("work", "work"), Column("case", "case"),
             Column("time (ms)", "time_s", ".3f", scale=1e3),
             Column("baseline (ms)", "base_s", ".3f", scale=1e3), Column("baseline", "baseline"),
             Column("ratio", "ratio", ".1f"), Column("goal", "goal")),
    notes=_speed_notes,
)


# ------------------------------------------------------------- cost growth (issue 12, item 5)
def growth_cases(quick: bool) -> list:
    """The ideal clasp's :class:`~claspopt.numerics.growth.GrowthCase` rows of the
    ``cost_growth`` section: the shooting's quadrature step against the Chebyshev degree,
    ``solve()`` with arrays against the output points, the batch against the grid points,
    and the NLP's levels (nodes) from the scaling bench's one run."""
    from ..api import solve
    from ..batch import solve_batch
    from ..numerics.chebyshev import first_kind_operators
    from ..numerics.growth import GrowthCase
    from ..scene import load_scene
    from . import geometry as G
    from .bench_nlp import measure_scaling

    eA, eB = G.supplement(46.5), G.supplement(27.0)

    def step(n: int):
        def call() -> None:
            v = G.samples(n, eA, eB)
            first_kind_operators(n)[0] @ v[:16 * (n + 1)].reshape(2, n + 1, 8)
        return call

    def arrays(n: int):
        scene = load_scene({"model": "ideal_clasp", "params": {"theta_A_deg": 46.5,
                                                               "theta_B_deg": 27.0},
                            "options": {"shooting": {"n_points": n}}})
        return lambda: solve(scene)

    batch_scene = load_scene({"model": "ideal_clasp", "params": {"theta_A_deg": 90.0,
                                                                 "theta_B_deg": 90.0},
                              "options": {"shooting": {"arrays": False}}})
    sample = np.random.default_rng(12).uniform(1.0, 179.0, size=(8000, 2))

    def batch(n: int):
        return lambda: solve_batch(batch_scene, theta_A_deg=sample[:n, 0],
                                   theta_B_deg=sample[:n, 1])

    def nlp_levels(key: str):
        def measured():
            if "levels" not in cache:
                cache["levels"] = measure_scaling(True).rows
            lv = cache["levels"]
            return [r["nodes"] for r in lv], [r[key] for r in lv]
        return measured

    cache: dict = {}
    return [
        GrowthCase("ideal_clasp", "shooting: one quadrature step", "Chebyshev degree",
                   (16, 32, 64, 128, 256), step, repeat=7, min_time=0.02,
                   note="sampling (one CasADi call) + coefficients"),
        GrowthCase("ideal_clasp", "shooting: solve() with arrays", "output points",
                   (101, 201, 401, 801), arrays, repeat=7, min_time=0.02,
                   note="(46.5, 27) deg, degree fixed by rtol 1e-13"),
        GrowthCase("ideal_clasp", "shooting: solve_batch, scalars", "grid points",
                   (250, 1000, 4000) if quick else (500, 2000, 8000), batch, repeat=1,
                   note="random points in [1, 179]^2 deg, nested"),
        GrowthCase("ideal_clasp", "nlp: solve per mesh level", "nodes",
                   measured=nlp_levels("solve_time_s"),
                   note="levels of one node_node run (clasp_nlp_scaling, quick mesh)"),
        GrowthCase("ideal_clasp", "nlp: build per mesh level", "nodes",
                   measured=nlp_levels("build_time_s"), note="the same run"),
    ]
