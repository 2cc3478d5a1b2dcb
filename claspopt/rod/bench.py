"""Benchmark of the rod_on_cylinder methods against SciPy's ``solve_bvp`` (issue 5, item 6).

Same arc BVP (SI Sec. 4.C, rod A of Fig. 2: l = 20, w = 2), same process, same load path:

* single solve: the scene's load ``f_z = 0.05`` reached from the string guess at
  ``f_z = 0.2`` by the methods' default 12-step continuation;
* curve: 50 loads from 0.2 down to 0.035 (the admissible arc range of this rod), each
  warm-started from the previous one (CasADi/IPOPT: one built NLP, load as a parameter;
  ``solve_bvp``: previous mesh, states and parameters).

Error = max |phi - phi_ref| in degrees, with ``phi_ref`` from collocation on a much finer
mesh (120 intervals, degree 5), itself checked against ``solve_bvp`` at ``tol = 1e-11``.
Exposes :data:`BENCHES` for ``claspopt bench``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..benchcase import BenchSection, Column, Figure, Measured, Panel, Row, Series, fastest
from ..numerics.timing import median_time
from ..scene import load_scene
from . import collocation as colloc
from . import complementarity as comp
from . import shooting as shoot
from .model import Geometry, Terms

__all__ = ["BENCHES", "measure", "cost_exponent"]

GEOM = Geometry(20.0, 2.0, math.pi / 2)
TERMS = Terms(False)
SINGLE_LOAD = 0.05
CURVE = np.geomspace(0.2, 0.035, 50)
TARGET = 1e-8  # degrees
BLOCK = 10  # loads per IPOPT call in the block continuation
#: the baseline row of the ratio column: solve_bvp with the same secant predictor
BASELINE = "tol=1e-08"
#: method families with their marker in the figure
FAMILIES = {"collocation": "o", "solve_bvp": "s", "complementarity": "^"}


def _scene(method: str, **options):
    return load_scene({"model": "rod_on_cylinder", "method": method, "effects": ["bending"],
                       "params": {"length": GEOM.length, "width": GEOM.width,
                                  "f_z": SINGLE_LOAD},
                       "options": {method: options}})


def _phi_colloc(col: colloc.ArcCollocation, sol: dict) -> float:
    return math.degrees(col.arc_solution(GEOM, sol).phi)


def _references() -> dict[str, Any]:
    """phi_ref on the curve and at the single load, and its distance from solve_bvp."""
    ref_col = colloc.ArcCollocation(120, 5, "legendre", TERMS)
    sols, _ = colloc.continue_to(ref_col, GEOM, CURVE)
    curve = np.array([_phi_colloc(ref_col, s) for s in sols])
    i_single = int(np.argmin(np.abs(CURVE - SINGLE_LOAD)))
    single_sols, _ = colloc.continue_to(ref_col, GEOM, [SINGLE_LOAD], state=sols[i_single])
    single = _phi_colloc(ref_col, single_sols[-1])
    check = shoot.continuation(GEOM, TERMS, [0.2, 0.1, SINGLE_LOAD], tol=1e-9)[-1]
    check = shoot.bvp_solve(GEOM, TERMS, SINGLE_LOAD, "f_z", check, tol=1e-11,
                            max_nodes=10**6)
    check_err = abs(math.degrees(shoot.arc_solution(GEOM, TERMS, check).phi) - single)
    return {"curve": curve, "single": single, "ref_check": check_err}


def _single(method: str, repeats: int, **options) -> tuple[float, float]:
    """(phi in degrees, median time) of ``solve(scene)``; the warm-up call builds and caches
    the method's NLP, so that the time is that of a solve."""
    from ..api import solve

    sc = _scene(method, **options)
    t = median_time(lambda: solve(sc, throw=False).phi_deg, repeats)
    return t.value, t.seconds


def _colloc_curve(n: int, d: int, repeats: int, block: int = 1, newton: bool = True,
                  ) -> tuple[np.ndarray, float, float]:
    """(phi along the curve, its median time, the build time) of a fresh collocation NLP."""

    def build():
        col = colloc.ArcCollocation(n, d, "legendre", TERMS, newton=newton)
        col.solver(False), col.solver(True)
        if newton:
            col.rootfinder()
        if block > 1:
            col.block_solver(block)
        return col

    b = median_time(build, 1)
    col = b.value

    def curve():  # the same built NLP: build once, solve many
        if block > 1:
            sols, _ = colloc.block_curve(col, GEOM, CURVE, block)
        else:
            sols, _ = colloc.continue_to(col, GEOM, CURVE)
        return np.array([_phi_colloc(col, s) for s in sols])

    c = median_time(curve, repeats)
    return c.value, c.seconds, b.seconds


def _bvp_curve(tol: float, repeats: int, predictor: bool = True) -> tuple[np.ndarray, float]:
    def curve():
        sts = shoot.continuation(GEOM, TERMS, CURVE, tol=tol, predictor=predictor)
        return np.array([math.degrees(shoot.arc_solution(GEOM, TERMS, s).phi) for s in sts])

    t = median_time(curve, repeats)
    return t.value, t.seconds


def _comp_curve(n: int, repeats: int) -> tuple[np.ndarray, float]:
    nlp = comp.built(n, 2, False, 1e-10, 500)
    scene = _scene("complementarity")

    def curve():
        state, phis = None, []
        for q in CURVE:
            kw = {} if state is None else {"x0": state["x"], "lam_x0": state["lam_x"],
                                           "lam_g0": state["lam_g"]}
            state, st = nlp.solve(GEOM, float(q), "f_z", **kw)
            phis.append(comp.contact_result(scene, nlp, state, st).phi_deg)
        return np.array(phis)

    t = median_time(curve, repeats)
    return t.value, t.seconds


def _row(method: str, setting: str, ref: dict, phis: np.ndarray, tc: float,
         single: tuple[float, float] | None = None, build: float = 0.0) -> Row:
    """A table row; ``single`` (phi, time) of the single solve, if measured."""
    return {"method": method, "setting": setting,
            "err1": None if single is None else abs(single[0] - ref["single"]),
            "t1": None if single is None else single[1],
            "errc": float(np.max(np.abs(phis - ref["curve"]))), "tc": tc, "build": build}


#: the settings of each size of the study: collocation (N, d) rows (single solve, Newton and
#: IPOPT curves), collocation rows in blocks of loads, solve_bvp tolerances, complementarity
#: meshes; ``reproduce``: one setting per method, the rows the report's figures draw
LEVELS: dict[str, dict[str, list]] = {
    "full": {"colloc": [(10, 4), (20, 4), (30, 4), (40, 4), (40, 3), (80, 3), (10, 6), (12, 6),
                        (15, 6)], "blocks": [(10, 6), (12, 6), (30, 4)],
             "tols": [1e-6, 1e-8, 1e-9, 1e-10], "comp": [200, 400]},
    "quick": {"colloc": [(30, 4), (10, 6), (12, 6)], "blocks": [(10, 6)], "tols": [1e-8, 1e-9],
              "comp": [200]},
    "reproduce": {"colloc": [(10, 6)], "blocks": [], "tols": [1e-8], "comp": [100]},
}


def _colloc_rows(level: dict[str, list], reps: int, ref: dict) -> list[Row]:
    rows = []
    for n, d in level["colloc"]:
        single = _single("collocation", reps, n_intervals=n, degree=d)
        for newton, label in ((True, "collocation (Newton continuation)"),
                              (False, "collocation (IPOPT)")):
            phis, tc, tb = _colloc_curve(n, d, reps, newton=newton)
            rows.append(_row(label, f"N={n}, d={d}", ref, phis, tc,
                             single if newton else None, tb) | {"n": n, "d": d})
    for n, d in level["blocks"]:
        phis, tc, tb = _colloc_curve(n, d, reps, BLOCK, newton=False)
        rows.append(_row("collocation (IPOPT)", f"N={n}, d={d}, blocks of {BLOCK}", ref,
                         phis, tc, build=tb))
    return rows


def _baseline_rows(level: dict[str, list], reps: int, ref: dict) -> list[Row]:
    tols = level["tols"]
    rows = []
    for tol in tols:
        single = _single("shooting", reps, tol=tol)
        phis, tc = _bvp_curve(tol, reps)
        rows.append(_row("solve_bvp (SciPy)", f"tol={tol:g}", ref, phis, tc, single))
    for tol in tols[1:]:
        phis, tc = _bvp_curve(tol, reps, predictor=False)
        rows.append(_row("solve_bvp (SciPy)", f"tol={tol:g}, previous solution as start",
                         ref, phis, tc))
    for n in level["comp"]:
        single = _single("complementarity", 1, n_intervals=n)
        phis, tc = _comp_curve(n, 1)
        rows.append(_row("complementarity (IPOPT)", f"N={n}, d=2", ref, phis, tc, single))
    return rows


def cost_exponent(rows: list[Row], degree: int = 4) -> float | None:
    """Fitted exponent ``p`` of ``curve time ~ N^p`` over the Newton-continuation rows of one
    degree (issue 12 item 5; ``None`` with fewer than two mesh sizes)."""
    pts = [(r["n"], r["tc"]) for r in rows if r["method"].startswith("collocation (Newton")
           and r.get("d") == degree]
    if len({n for n, _ in pts}) < 2:
        return None
    n, t = np.log(np.array(pts, dtype=float)).T
    return float(np.polyfit(n, t, 1)[0])


def measure(quick: bool = False, level: str | None = None) -> Measured:
    """Errors and median times of every method and setting, single solve and curve;
    ``level`` (a key of :data:`LEVELS`) overrides ``quick``'s choice of settings."""
    reps = 1 if quick or level else 3
    sizes = LEVELS[level or ("quick" if quick else "full")]
    ref = _references()
    rows = _colloc_rows(sizes, reps, ref) + _baseline_rows(sizes, reps, ref)
    base = next(r["tc"] for r in rows if r["setting"] == BASELINE)
    for r in rows:  # the baseline was timed in this run, interleaved with the others
        r["ratio"] = base / r["tc"]
    return Measured(rows, {"reps": reps, "ref_check": ref["ref_check"],
                           "cost_exponent": cost_exponent(rows)})


def _best(rows: list[Row], prefix: str, err: str, t: str, flag: str = "blocks",
          has_flag: bool | None = None) -> Row | None:
    """The fastest row of a method family at error <= TARGET; ``has_flag`` selects the rows
    whose setting does (True) or does not (False) contain ``flag``."""
    return fastest(rows, TARGET, err, t, where=lambda r: r["method"].startswith(prefix) and (
        has_flag is None or (flag in r["setting"]) == has_flag))


def _measured(rows: list[Row], prefix: str, has_flag: bool | None,
              flag: str = "blocks") -> bool:
    """Whether the study measured a row of this family (with or without ``flag``)."""
    return any(r["method"].startswith(prefix)
               and (has_flag is None or (flag in r["setting"]) == has_flag) for r in rows)


#: (what, error key, time key, collocation with blocks?, solve_bvp with secant predictor?)
COMPARISONS = (
    ("single solve", "err1", "t1", None, None),
    ("50-point curve, load by load, both with secant predictor", "errc", "tc", False, True),
    ("50-point curve, blocks of loads vs solve_bvp with secant predictor", "errc", "tc", True,
     True),
    ("50-point curve, load by load vs solve_bvp from the previous solution", "errc", "tc",
     False, False))


def _notes(rows: list[Row], info: dict) -> list[str]:
    """Collocation against the solve_bvp baseline at the target error, both timed here."""
    lines = []
    for what, ke, kt, blocks, predictor in COMPARISONS:
        a = _best(rows, "collocation", ke, kt, has_flag=blocks)
        b = _best(rows, "solve_bvp", ke, kt, "previous",
                  None if predictor is None else not predictor)
        if not (_measured(rows, "collocation", blocks)
                and _measured(rows, "solve_bvp", None if predictor is None else not predictor,
                              "previous")):
            continue  # a reduced study (reproduce) without these rows
        if a and b:
            lines.append(f"* {what} at {TARGET:g} deg: collocation {a['setting']} "
                         f"{a[kt]:.3f} s vs solve_bvp {b['setting']} {b[kt]:.3f} s: "
                         f"**{b[kt] / a[kt]:.1f}x** faster")
        else:
            lines.append(f"* {what}: a method did not reach {TARGET:g} deg "
                         f"(collocation: {a is not None}, solve_bvp: {b is not None})")
    p = info.get("cost_exponent")
    if p is not None:
        lines.append(f"* cost growth: curve time ~ N^{p:.2f} over the Newton-continuation rows "
                     "of degree 4 (fitted in log-log)")
    a = _best(rows, "collocation", "errc", "tc", has_flag=True)
    b = _best(rows, "solve_bvp", "errc", "tc")
    if a and b:  # include the one-off build in the comparison too
        lines.append(f"* curve including the one-off NLP build ({a['build']:.2f} s): "
                     f"**{b['tc'] / (a['tc'] + a['build']):.1f}x**")
    return lines


def _panels(m: Measured) -> list[Panel]:
    panels = []
    for ke, kt, title in (("err1", "t1", "single solve"), ("errc", "tc", "50-point curve")):
        series = []
        for family, marker in FAMILIES.items():
            rr = [r for r in m.rows if r["method"].startswith(family) and r[kt] is not None]
            series.append(Series(family, [(r[kt], r[ke]) for r in rr], marker,
                                 [r["setting"] for r in rr]))
        panels.append(Panel(f"rod on cylinder, {title}", "wall time (s)", "error in phi (deg)",
                            series, floor=1e-14, hlines=(TARGET,)))
    return panels


def _accuracy(m: Measured) -> list[Row]:
    return [{"case": f"rod A, {CURVE.size}-load curve", "method": r["method"],
             "setting": r["setting"], "error": r["errc"], "time_s": r["tc"]} for r in m.rows]


BENCHES: dict[str, BenchSection] = {"rod_on_cylinder": BenchSection(
    title="## rod_on_cylinder: arc BVP, accuracy versus wall time",
    measure=measure,
    reproduce=lambda: measure(level="reproduce"),
    # constants filled in here; {ref_check} and {reps} are filled from Measured.info
    intro=f"Rod A of Fig. 2 (l = {GEOM.length:g}, w = {GEOM.width:g}). Single solve: f_z = "
          f"{SINGLE_LOAD} from the string guess at 0.2 (12-step continuation, warm starts). "
          f"Curve: {CURVE.size} loads {CURVE[0]:g} -> {CURVE[-1]:g}, warm-started. Error: max "
          "|phi - phi_ref| (degrees); phi_ref from collocation N=120, d=5 (differs from "
          "solve_bvp at tol 1e-11 by {ref_check:.1e} deg: the conditioning floor of this BVP, "
          "errors below ~1e-9 deg are not resolved). Build time of the CasADi NLP (once per "
          "process) listed separately. Times include extracting phi; median of {reps} runs "
          "after a warm-up run (the machine may be shared).",
    columns=(Column("method", "method"), Column("setting", "setting"),
             Column("single: error (deg)", "err1", ".1e"),
             Column("single: time (s)", "t1", ".3f"),
             Column("curve: max error (deg)", "errc", ".1e"),
             Column("curve: time (s)", "tc", ".3f"),
             Column("curve: solve_bvp tol=1e-8 time / this", "ratio", ".1f"),
             Column("build (s)", "build", ".2f")),
    notes=_notes,
    figures=(Figure("rod_bench.png", "rod bench", panels=_panels),),
    accuracy=_accuracy,
)}


# ------------------------------------------------------------- cost growth (issue 12, item 5)
def growth_cases(quick: bool) -> list:
    """The rod's rows of the ``cost_growth`` section: ``solve()`` of a cached build at the
    single load against the mesh intervals, for the collocation and the complementarity."""
    from ..api import solve
    from ..numerics.growth import GrowthCase

    def call(method: str):
        def make(n: int):
            sc = _scene(method, n_intervals=n)
            return lambda: solve(sc, throw=False)
        return make

    return [
        GrowthCase("rod_on_cylinder", "collocation: solve() of a cached build",
                   "collocation intervals", (10, 20, 40, 80), call("collocation"), repeat=1,
                   note=f"f_z = {SINGLE_LOAD}, d = 4"),
        GrowthCase("rod_on_cylinder", "complementarity: solve() of a cached build",
                   "intervals", (50, 100, 200), call("complementarity"), repeat=1,
                   note=f"f_z = {SINGLE_LOAD}, d = 2"),
    ]
