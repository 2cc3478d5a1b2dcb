"""Benchmarks of the capstan methods for ``claspopt bench``: accuracy versus wall time.

Exposes :data:`BENCHES` (``capstan_shooting``, ``capstan_ocp``; the latter with the table of
warm-started re-solves against their baseline, :func:`measure_ocp_warm`). Goals (issue 4):
``tension_liftoff`` to 1e-6 relative in <= 0.2 s per OCP solve, <= 1 ms per shooting solve,
warm-started re-solves of a built problem with new (mu, alpha).
"""

from __future__ import annotations

import statistics
from typing import Any

import numpy as np

from ..benchcase import BenchSection, Column, Figure, Measured, Panel, Row, Series, fastest
from ..numerics.timing import median_time

__all__ = ["BENCHES", "measure_ocp", "measure_ocp_warm", "measure_shooting"]

THETA_A, THETA_B, MU, ALPHA = 46.5, 27.0, 0.32, 0.5
FULL = ("finite_radius", "friction", "groove")
WARM = (0.35, 0.45)  # (mu, alpha) of the warm re-solve
OCP_GOAL_ERROR, OCP_GOAL_TIME, SHOOTING_GOAL_TIME = 1e-6, 0.2, 1e-3
SHOOTING_CASES = (("paper example", MU, ALPHA, THETA_B), ("alpha = 0.01", MU, 0.01, THETA_B),
                  ("alpha = 1e-4", MU, 1e-4, THETA_B), ("mu = 2", 2.0, ALPHA, THETA_B),
                  ("theta_B = 2", MU, ALPHA, 2.0))


def _reference(mu: float = MU, alpha: float = ALPHA, theta_B: float = THETA_B) -> float:
    from .geometry import capstan_geometry
    from .shooting import Shooter
    from .terms import build_terms

    sh = Shooter(capstan_geometry(np.radians(THETA_A), np.radians(theta_B)), build_terms(FULL),
                 rtol=1e-15, max_pieces=256)
    return float(sh.run(mu, alpha)["end"][0])


# ---------------------------------------------------------------------------- shooting
def measure_shooting(quick: bool) -> Measured:
    """Time per shooting solve of a built problem (geometry cached by the warm-up call) and
    its error against a 1e-15 reference; the time through ``solve(scene)``."""
    from ..api import solve
    from .geometry import capstan_geometry
    from .shooting import Shooter
    from .terms import build_terms

    reps = 20 if quick else 200
    rows = []
    for name, mu, alpha, thB in SHOOTING_CASES:
        ref = _reference(mu, alpha, thB)
        for rtol in (1e-6, 1e-10, 1e-13):
            sh = Shooter(capstan_geometry(np.radians(THETA_A), np.radians(thB)),
                         build_terms(FULL), rtol=rtol, max_pieces=256)
            t = median_time(lambda sh=sh, mu=mu, alpha=alpha: sh.run(mu, alpha), reps)
            rows.append({"case": name, "rtol": rtol, "time_s": t.seconds,
                         "pieces": t.value["pieces"], "degree": t.value["degree"],
                         "error": abs(t.value["end"][0] / ref - 1)})
    scene = {"model": "capstan", "effects": list(FULL),
             "params": {"theta_A_deg": THETA_A, "theta_B_deg": THETA_B, "mu": MU,
                        "alpha": ALPHA}}
    api = median_time(lambda: solve(scene), max(5, reps // 10))
    return Measured(rows, {"reps": reps, "api_s": api.seconds})


def _shooting_headline(rows: list[Row], info: dict) -> list[str]:
    head = [r for r in rows if r["case"] == "paper example" and r["rtol"] == 1e-13]
    if not head:
        return []
    t, err = head[0]["time_s"], head[0]["error"]
    return [f"**Headline:** paper example {1e3 * t:.3f} ms per solve at relative error "
            f"{err:.1e} (goal <= 1 ms: {'met' if t <= SHOOTING_GOAL_TIME else 'NOT met'}); "
            f"through `solve(scene)` (validation, closed forms, Result) "
            f"{1e3 * info['api_s']:.2f} ms."]


def _shooting_accuracy(m: Measured) -> list[Row]:
    return [{"case": "paper example", "method": "shooting", "setting": f"rtol={r['rtol']:g}",
             "error": r["error"], "time_s": r["time_s"]}
            for r in m.rows if r["case"] == "paper example"]


# ---------------------------------------------------------------------------- OCP
def _ocp_row(geom: Any, model: Any, scheme: str, d: int, N: int, reps: int,
             refs: tuple[float, float]) -> Row:
    """Build, cold solve and warm re-solve of one mesh, each timed by the one timer."""
    from .ocp import CapstanOCP, mesh

    built = median_time(lambda: CapstanOCP(geom, model, mesh(N), d, scheme), 1)
    ocp = built.value

    def cold():
        ocp.last = None
        return ocp.solve(MU, ALPHA, warm=False)

    c = median_time(cold, reps)
    sol, st = c.value
    vals, _ = ocp.unpack(sol, MU, ALPHA, 1.0, 1.0)
    converged = ocp.last

    def from_converged():  # every warm re-solve starts from the cold solution
        ocp.last = converged

    w = median_time(lambda: ocp.solve(*WARM, warm=True), reps, setup=from_converged)
    sol_w, st_w = w.value
    vw, _ = ocp.unpack(sol_w, *WARM, 1.0, 1.0)
    return {"scheme": scheme, "degree": d, "intervals": N, "variables": ocp.n_variables,
            "build_s": built.seconds, "cold_s": c.seconds, "iterations": st["iterations"],
            "error": abs(vals["tension_liftoff"] / refs[0] - 1),
            "pressure_touchdown": vals["pressure_touchdown"], "warm_s": w.seconds,
            "warm_iterations": st_w["iterations"],
            "warm_error": abs(vw["tension_liftoff"] / refs[1] - 1)}


def _ocp_sweep(geom: Any, model: Any, quick: bool, reps: int) -> dict[str, float]:
    """Warm-started re-solves of one built problem over a (mu, alpha) grid, each starting
    from the previous point's solution (build once, solve many)."""
    from .ocp import CapstanOCP, mesh

    ocp = CapstanOCP(geom, model, mesh(32), 3)
    ocp.solve(MU, ALPHA, warm=False)
    times, errs, its = [], [], []
    for m in np.linspace(0.1, 1.0, 4 if quick else 10):
        for a in (0.2, 0.5, 0.8):
            start = ocp.last

            def from_previous(start=start):
                ocp.last = start

            t = median_time(lambda m=float(m), a=a: ocp.solve(m, a, warm=True), reps,
                            setup=from_previous)
            sol, st = t.value
            v, _ = ocp.unpack(sol, float(m), a, 1.0, 1.0)
            times.append(t.seconds)
            its.append(st["iterations"])
            errs.append(abs(v["tension_liftoff"] / _reference(float(m), a) - 1))
    return {"sweep_n": len(times), "sweep_median_s": statistics.median(times),
            "sweep_max_s": max(times), "sweep_error": max(errs),
            "sweep_iterations": statistics.mean(its)}


def measure_ocp(quick: bool, warm: bool = True) -> Measured:
    """Error of ``tension_liftoff`` versus solve time over mesh size and collocation degree,
    and (``warm``) a warm-started parameter sweep and the warm re-solve table; ``reproduce``
    draws the first only, up to 32 intervals (``warm = False``: the rows its figure needs;
    one build at 64 intervals takes seconds)."""
    from .geometry import capstan_geometry
    from .terms import build_terms

    geom = capstan_geometry(np.radians(THETA_A), np.radians(THETA_B))
    model = build_terms(FULL)
    refs = (_reference(), _reference(*WARM))
    configs = ([("legendre", 2), ("legendre", 3), ("radau", 3)] if quick else
               [("legendre", 2), ("legendre", 3), ("legendre", 4), ("radau", 2), ("radau", 3)])
    reps = 1 if quick else 3
    rows = []
    for scheme, d in configs:
        prev = None
        for N in (8, 16, 32) + ((64,) if warm else ()) if quick else (8, 16, 32, 64, 128):
            row = _ocp_row(geom, model, scheme, d, N, reps, refs)
            err = row["error"]
            row["order"] = float(np.log2(prev / err)) if prev and err > 0 else None
            prev = err
            rows.append(row)
    if not warm:
        return Measured(rows, {"ref": refs[0], "reps": reps})
    table = measure_ocp_warm(quick)
    return Measured(rows, {"ref": refs[0], "reps": reps,
                           **_ocp_sweep(geom, model, quick, reps),
                           "warm_rows": table.rows, "warm_info": table.info})


def _ocp_notes(rows: list[Row], info: dict) -> list[str]:
    best = fastest(rows, OCP_GOAL_ERROR, time="cold_s")
    if best is None:
        head = "**Headline:** 1e-6 relative was not reached on these meshes."
    else:
        met = "met" if best["cold_s"] <= OCP_GOAL_TIME else "NOT met"
        head = (f"**Headline:** 1e-6 relative on `tension_liftoff` fastest with "
                f"{best['scheme']} degree {best['degree']}, {best['intervals']} intervals: "
                f"error {best['error']:.1e} in {best['cold_s']:.3f} s per cold solve "
                f"(goal <= 0.2 s: {met}).")
    if "sweep_n" not in info:  # reproduce's size: the cold rows only
        return [head, "", "(The warm-started sweep and re-solve table: `claspopt bench`.)"]
    sweep = (f"Sweep of {info['sweep_n']} warm-started re-solves (mu in [0.1, 1], alpha in "
             "{0.2, 0.5, 0.8}) of one built problem (Gauss-Legendre, 32 intervals, degree 3): "
             f"median {info['sweep_median_s']:.4f} s, max {info['sweep_max_s']:.4f} s per "
             f"solve, max relative error {info['sweep_error']:.1e}, "
             f"{info['sweep_iterations']:.1f} IPOPT iterations on average.")
    warm = _warm_notes(info["warm_rows"], info["warm_info"]) if "warm_rows" in info else []
    return [head, "", sweep, "", *warm]


def _ocp_curves(rows: list[Row]) -> dict[str, list[Row]]:
    """The rows of each scheme and degree, in mesh order."""
    names = dict.fromkeys(f"{r['scheme']} d={r['degree']}" for r in rows)
    return {n: [r for r in rows if f"{r['scheme']} d={r['degree']}" == n] for n in names}


def _ocp_panels(m: Measured) -> list[Panel]:
    series = [Series(name, [(r["cold_s"], r["error"]) for r in rr])
              for name, rr in _ocp_curves(m.rows).items()]
    return [Panel("capstan OCP, paper example (goal: 1e-6 in 0.2 s)",
                  "cold OCP solve time (s)", "relative error of T(L)", series,
                  hlines=(OCP_GOAL_ERROR,), vlines=(OCP_GOAL_TIME,))]


def _ocp_accuracy(m: Measured) -> list[Row]:
    return [{"case": "paper example", "method": f"ocp {name}", "setting": f"point {i}",
             "error": r["error"], "time_s": r["cold_s"]}
            for name, rr in _ocp_curves(m.rows).items() for i, r in enumerate(rr)]


# ---------------------------------------------------------------------------- OCP, warm
WARM_GOAL_TIME = 5e-3  # issue 12 item 3: <= 5 ms per warm-started solve at 1e-6 relative
WARM_MESHES = (8, 12, 16, 24, 32, 48, 64)


def _warm_row(geom: Any, model: Any, N: int, reps: int, ref: float) -> Row:
    """One mesh: the warm re-solve as ``solve(scene)`` does it (last MPCC step only, tol 1e-8)
    against the baseline of the start commit (every MPCC step warm-started, tol 1e-10), both
    from the same converged point, interleaved in this process."""
    from .ocp import RELAXED, CapstanOCP, mesh

    new = CapstanOCP(geom, model, mesh(N), 3, "legendre", 1, 1e-8)
    base = CapstanOCP(geom, model, mesh(N), 3, "legendre", 1, 1e-10)
    new.solve(MU, ALPHA, warm=False)
    base.solve(MU, ALPHA, warm=False)
    start_new, start_base = new.last, base.last
    steps = ((RELAXED, 0.0), (RELAXED, 1.0))

    def put_back() -> None:
        new.last, base.last = start_new, start_base

    b = median_time(lambda: base._steps(steps, (start_base["x"], start_base["lam_x"],
                                                start_base["lam_g"]), *WARM, 1.0, 1.0,
                                        1e-6, False), reps, setup=put_back)
    w = median_time(lambda: new.solve(*WARM, warm=True), reps, setup=put_back)
    vals, _ = new.unpack(w.value[0], *WARM, 1.0, 1.0)
    return {"intervals": N, "variables": new.n_variables, "warm_s": w.seconds,
            "iterations": w.value[1]["iterations"], "baseline_s": b.seconds,
            "baseline_iterations": b.value[1]["iterations"], "ratio": b.seconds / w.seconds,
            "error": abs(vals["tension_liftoff"] / ref - 1)}


def measure_ocp_warm(quick: bool) -> Measured:
    """Warm-started OCP re-solves over the mesh size, with the baseline in the same run and
    the fitted cost-growth exponent d log(time) / d log(intervals) (issue 12 items 3, 5)."""
    from .geometry import capstan_geometry
    from .terms import build_terms

    geom = capstan_geometry(np.radians(THETA_A), np.radians(THETA_B))
    model = build_terms(FULL)
    ref = _reference(*WARM)
    reps = 5 if quick else 21
    rows = [_warm_row(geom, model, N, reps, ref) for N in (WARM_MESHES[:5] if quick
                                                            else WARM_MESHES)]
    n, t = np.log([r["intervals"] for r in rows]), np.log([r["warm_s"] for r in rows])
    tb = np.log([r["baseline_s"] for r in rows])
    return Measured(rows, {"reps": reps, "exponent": float(np.polyfit(n, t, 1)[0]),
                           "baseline_exponent": float(np.polyfit(n, tb, 1)[0])})


def _warm_notes(rows: list[Row], info: dict) -> list[str]:
    """The warm-solve table (markdown) and its headline."""
    table = ["Warm-started re-solves: new (mu, alpha) = (0.35, 0.45) from the converged point "
             "at (0.32, 0.5). Warm: the last MPCC step only, IPOPT tol 1e-8; baseline (start "
             "commit): every MPCC step warm-started, tol 1e-10; median of "
             f"{info['reps']}, interleaved in one process.", "",
             "| intervals | variables | warm (ms) | iterations | baseline (ms) | baseline "
             "iterations | speed-up | rel. error T(L) |", "|---|---|---|---|---|---|---|---|"]
    table += [f"| {r['intervals']} | {r['variables']} | {1e3 * r['warm_s']:.2f} | "
              f"{r['iterations']} | {1e3 * r['baseline_s']:.2f} | {r['baseline_iterations']} | "
              f"{r['ratio']:.1f} | {r['error']:.1e} |" for r in rows]
    table.append("")
    best = fastest(rows, OCP_GOAL_ERROR, time="warm_s")
    if best is None:
        return [*table, "**Warm headline:** 1e-6 relative was not reached on these meshes."]
    met = "met" if best["warm_s"] <= WARM_GOAL_TIME else "NOT met"
    return [*table,
            f"**Warm headline:** 1e-6 relative on `tension_liftoff` in "
            f"{1e3 * best['warm_s']:.2f} ms "
            f"per warm-started solve ({best['intervals']} intervals, error "
            f"{best['error']:.1e}; goal <= 5 ms: {met}), {best['ratio']:.1f}x faster than the "
            f"baseline ({1e3 * best['baseline_s']:.2f} ms) in the same run. Cost growth: time "
            f"~ intervals^{info['exponent']:.2f} (baseline ^{info['baseline_exponent']:.2f})."]


BENCHES: dict[str, BenchSection] = {
    "capstan_shooting": BenchSection(
        title="### capstan: `shooting` (saturated IVP, Chebyshev spectral collocation)",
        measure=measure_shooting,
        intro="Median over {reps} solves of a built problem (geometry cached, after a warm-up "
              "solve); error against rtol = 1e-15.",
        columns=(Column("case", "case"), Column("rtol", "rtol", "g"),
                 Column("time per solve (ms)", "time_s", ".3f", scale=1e3),
                 Column("pieces", "pieces"), Column("max degree", "degree"),
                 Column("rel. error T(L)", "error", ".1e")),
        notes=_shooting_headline,
        accuracy=_shooting_accuracy),
    "capstan_ocp": BenchSection(
        title="### capstan: `ocp` (paper example, theta_A = 46.5, theta_B = 27, mu = 0.32, "
              "alpha = 1/2)",
        measure=measure_ocp,
        reproduce=lambda: measure_ocp(True, warm=False),
        intro="Reference: spectral shooting T(L) = {ref:.12f} (rtol 1e-15). Collocation, "
              "l1-penalty MPCC, IPOPT tol 1e-10, cold start from T = 1, S = 0 (median of "
              "{reps} after a warm-up solve; build: one after a warm-up build). Warm "
              "re-solve: new (mu, alpha) = (0.35, 0.45) from the converged primal-dual point.",
        columns=(Column("scheme", "scheme"), Column("degree", "degree"),
                 Column("intervals", "intervals"), Column("variables", "variables"),
                 Column("build (s)", "build_s", ".3f"),
                 Column("cold solve (s)", "cold_s", ".4f"),
                 Column("iterations", "iterations"),
                 Column("rel. error T(L)", "error", ".2e"),
                 Column("observed order", "order", ".2f", missing="-"),
                 Column("P(0+)", "pressure_touchdown", ".2e"),
                 Column("warm re-solve (s)", "warm_s", ".4f"),
                 Column("warm iterations", "warm_iterations"),
                 Column("warm rel. error", "warm_error", ".2e")),
        notes=_ocp_notes,
        figures=(Figure("capstan_ocp_error_vs_time.png", "capstan OCP error versus time",
                        panels=_ocp_panels, size=(6.0, 4.0)),),
        accuracy=_ocp_accuracy),
}


# ------------------------------------------------------------ shooting: batch (issue 12)
#: the capstan's T(L) over the 1 deg grid of (theta_A, theta_B) in [1, 179]^2 in <= 10 s
BATCH_GRID_GOAL_S, BATCH_GRID_POINTS = 10.0, 179 * 179


def measure_shooting_batch(quick: bool) -> Measured:
    """solve_batch of the capstan shooting (a loop of single solves: not vectorised) against
    the loop of ``solve()`` on the same points, and the 1 deg grid extrapolated from it; the
    cost against the number of points (fitted exponent)."""
    from ..api import solve
    from ..batch import solve_batch
    from ..scene import load_scene

    scene = load_scene({"model": "capstan", "effects": list(FULL),
                        "params": {"theta_A_deg": THETA_A, "theta_B_deg": THETA_B, "mu": MU,
                                   "alpha": ALPHA}})
    sizes = (5, 10, 20) if quick else (10, 20, 40)
    rows = []
    sample = np.random.default_rng(4).uniform(1.0, 179.0, size=(sizes[-1], 2))
    for k in sizes:
        pts = sample[:k]  # nested samples: the exponent compares like with like
        batch = median_time(lambda pts=pts: solve_batch(scene, theta_A_deg=pts[:, 0],
                                                        theta_B_deg=pts[:, 1]), 1)
        loop = median_time(lambda pts=pts: [solve(scene, throw=False, theta_A_deg=float(a),
                                                  theta_B_deg=float(b)) for a, b in pts], 1)
        rows.append({"points": k, "time_s": batch.seconds, "base_s": loop.seconds,
                     "ratio": loop.seconds / batch.seconds,
                     "grid_s": batch.seconds / k * BATCH_GRID_POINTS})
    exponent = float(np.polyfit(np.log(sizes), np.log([r["time_s"] for r in rows]), 1)[0])
    return Measured(rows, {"exponent": exponent})


def _batch_notes(rows: list[Row], info: dict) -> list[str]:
    grid = rows[-1]["grid_s"]
    return [f"1 deg grid ({BATCH_GRID_POINTS} points) extrapolated: {grid:.0f} s (goal <= "
            f"{BATCH_GRID_GOAL_S:.0f} s: {'met' if grid <= BATCH_GRID_GOAL_S else 'NOT met'}: "
            f"the capstan batch is a loop of single solves); cost ∝ points^p with "
            f"p = {info['exponent']:.2f}."]


BENCHES["capstan_shooting_batch"] = BenchSection(
    title="## Capstan shooting: solve_batch against a loop of single solves",
    measure=measure_shooting_batch,
    intro="Random (theta_A, theta_B) in [1, 179]^2 at the paper's (mu, alpha); both timed "
          "in the same process, once each.",
    columns=(Column("points", "points"), Column("solve_batch (s)", "time_s", ".3f"),
             Column("loop of solve() (s)", "base_s", ".3f"), Column("ratio", "ratio", ".2f"),
             Column("1 deg grid, extrapolated (s)", "grid_s", ".0f")),
    notes=_batch_notes,
)
