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
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..reporting.bench import record_rows
from ..scene import load_scene
from . import collocation as colloc
from . import complementarity as comp
from . import shooting as shoot
from .model import Geometry, Terms

__all__ = ["BENCHES", "bench_rod"]

GEOM = Geometry(20.0, 2.0, math.pi / 2)
TERMS = Terms(False)
SINGLE_LOAD = 0.05
CURVE = np.geomspace(0.2, 0.035, 50)
TARGET = 1e-8  # degrees
BLOCK = 10  # loads per IPOPT call in the block continuation


def _scene(method: str, **options):
    return load_scene({"model": "rod_on_cylinder", "method": method, "effects": ["bending"],
                       "params": {"length": GEOM.length, "width": GEOM.width,
                                  "f_z": SINGLE_LOAD},
                       "options": {method: options}})


def _phi_colloc(col: colloc.ArcCollocation, sol: dict) -> float:
    return math.degrees(col.arc_solution(GEOM, sol).phi)


def _colloc_curve(n: int, d: int, repeats: int, block: int = 1, newton: bool = True,
                  ) -> tuple[np.ndarray, float, float]:
    t0 = time.perf_counter()
    # fresh build, timed separately
    col = colloc.ArcCollocation(n, d, "legendre", TERMS, newton=newton)
    col.solver(False), col.solver(True)
    if newton:
        col.rootfinder()
    if block > 1:
        col.block_solver(block)
    t_build = time.perf_counter() - t0
    best = math.inf
    for _ in range(repeats):  # the same built NLP: build once, solve many
        t0 = time.perf_counter()
        if block > 1:
            sols, _ = colloc.block_curve(col, GEOM, CURVE, block)
        else:
            sols, _ = colloc.continue_to(col, GEOM, CURVE)
        phis = np.array([_phi_colloc(col, s) for s in sols])
        best = min(best, time.perf_counter() - t0)
    return phis, best, t_build


def _bvp_curve(tol: float, repeats: int, predictor: bool = True) -> tuple[np.ndarray, float]:
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        sts = shoot.continuation(GEOM, TERMS, CURVE, tol=tol, predictor=predictor)
        phis = np.array([math.degrees(shoot.arc_solution(GEOM, TERMS, s).phi) for s in sts])
        best = min(best, time.perf_counter() - t0)
    return phis, best


def _comp_curve(n: int) -> tuple[np.ndarray, float]:
    nlp = comp.built(n, 2, False, 1e-10, 500)
    scene = _scene("complementarity")
    t0 = time.perf_counter()
    state, phis = None, []
    for q in CURVE:
        kw = {} if state is None else {"x0": state["x"], "lam_x0": state["lam_x"],
                                       "lam_g0": state["lam_g"]}
        state, st = nlp.solve(GEOM, float(q), "f_z", **kw)
        phis.append(comp.contact_result(scene, nlp, state, st).phi_deg)
    return np.array(phis), time.perf_counter() - t0


def _single(method: str, repeats: int, **options) -> tuple[float, float]:
    from ..api import solve

    sc = _scene(method, **options)
    solve(sc, throw=False)  # build / cache outside the timing
    best, phi = math.inf, math.nan
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = solve(sc, throw=False)
        best = min(best, time.perf_counter() - t0)
        phi = r.phi_deg
    return phi, best


def bench_rod(out_dir: Path, quick: bool = False) -> str:
    """Run the benchmark; return a markdown section and write ``rod_bench.png``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    reps = 1 if quick else 3
    ref_col = colloc.ArcCollocation(120, 5, "legendre", TERMS)
    sols, _ = colloc.continue_to(ref_col, GEOM, CURVE)
    ref_curve = np.array([_phi_colloc(ref_col, s) for s in sols])
    i_single = int(np.argmin(np.abs(CURVE - SINGLE_LOAD)))
    ref_single_sols, _ = colloc.continue_to(ref_col, GEOM, [SINGLE_LOAD], state=sols[i_single])
    ref_single = _phi_colloc(ref_col, ref_single_sols[-1])
    check = shoot.continuation(GEOM, TERMS, [0.2, 0.1, SINGLE_LOAD], tol=1e-9)[-1]
    check = shoot.bvp_solve(GEOM, TERMS, SINGLE_LOAD, "f_z", check, tol=1e-11,
                            max_nodes=10**6)
    ref_check = abs(math.degrees(shoot.arc_solution(GEOM, TERMS, check).phi) - ref_single)

    colloc_settings = [(30, 4), (10, 6), (12, 6)] if quick else [
        (10, 4), (20, 4), (30, 4), (40, 4), (40, 3), (80, 3), (10, 6), (12, 6), (15, 6)]
    block_settings = [(10, 6)] if quick else [(10, 6), (12, 6), (30, 4)]
    bvp_tols = [1e-8, 1e-9] if quick else [1e-6, 1e-8, 1e-9, 1e-10]
    rows = []
    for n, d in colloc_settings:
        phi1, t1 = _single("collocation", reps, n_intervals=n, degree=d)
        for newton, label in ((True, "collocation (Newton continuation)"),
                              (False, "collocation (IPOPT)")):
            phis, tc, tb = _colloc_curve(n, d, reps, newton=newton)
            rows.append({"method": label, "setting": f"N={n}, d={d}",
                         "err1": abs(phi1 - ref_single) if newton else math.inf,
                         "t1": t1 if newton else math.inf,
                         "errc": float(np.max(np.abs(phis - ref_curve))), "tc": tc,
                         "build": tb})
    for n, d in block_settings:
        phis, tc, tb = _colloc_curve(n, d, reps, BLOCK, newton=False)
        rows.append({"method": "collocation (IPOPT)", "setting": f"N={n}, d={d}, "
                     f"blocks of {BLOCK}", "err1": math.inf, "t1": math.inf,
                     "errc": float(np.max(np.abs(phis - ref_curve))), "tc": tc,
                     "build": tb})
    for tol in bvp_tols:
        phi1, t1 = _single("shooting", reps, tol=tol)
        phis, tc = _bvp_curve(tol, reps)
        rows.append({"method": "solve_bvp (SciPy)", "setting": f"tol={tol:g}",
                     "err1": abs(phi1 - ref_single), "t1": t1,
                     "errc": float(np.max(np.abs(phis - ref_curve))), "tc": tc, "build": 0.0})
    for tol in bvp_tols[1:]:
        phis, tc = _bvp_curve(tol, reps, predictor=False)
        rows.append({"method": "solve_bvp (SciPy)", "setting": f"tol={tol:g}, previous "
                     "solution as start", "err1": math.inf, "t1": math.inf,
                     "errc": float(np.max(np.abs(phis - ref_curve))), "tc": tc, "build": 0.0})
    for n in ([200] if quick else [200, 400]):
        phi1, t1 = _single("complementarity", 1, n_intervals=n)
        phis, tc = _comp_curve(n)
        rows.append({"method": "complementarity (IPOPT)", "setting": f"N={n}, d=2",
                     "err1": abs(phi1 - ref_single), "t1": t1,
                     "errc": float(np.max(np.abs(phis - ref_curve))), "tc": tc, "build": 0.0})

    def best(prefix: str, key_err: str, key_t: str, blocks: bool | None = None,
             key: str = "blocks"):
        ok = [r for r in rows if r["method"].startswith(prefix) and r[key_err] <= TARGET
              and (blocks is None or (key in r["setting"]) == blocks)]
        return min(ok, key=lambda r: r[key_t]) if ok else None

    lines = [
        "## rod_on_cylinder: arc BVP, accuracy versus wall time",
        "",
        f"Rod A of Fig. 2 (l = {GEOM.length:g}, w = {GEOM.width:g}). Single solve: f_z = "
        f"{SINGLE_LOAD} from the string guess at 0.2 (12-step continuation, warm starts). "
        f"Curve: {CURVE.size} loads {CURVE[0]:g} -> {CURVE[-1]:g}, warm-started. Error: max "
        "|phi - phi_ref| (degrees); phi_ref from collocation N=120, d=5 "
        f"(differs from solve_bvp at tol 1e-11 by {ref_check:.1e} deg: the conditioning floor "
        "of this BVP, errors below ~1e-9 deg are not resolved). Build time of the CasADi NLP "
        "(once per process) listed separately. Times include extracting phi; best of "
        f"{reps} runs (the machine may be shared).",
        "",
        "| method | setting | single: error (deg) | single: time (s) | curve: max error (deg) "
        "| curve: time (s) | build (s) |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        single = (f"{r['err1']:.1e} | {r['t1']:.3f}" if math.isfinite(r["t1"])
                  else "— | —")
        lines.append(f"| {r['method']} | {r['setting']} | {single} | "
                     f"{r['errc']:.1e} | {r['tc']:.3f} | {r['build']:.2f} |")
    lines.append("")
    for what, ke, kt, blk, pred in (
            ("single solve", "err1", "t1", None, None),
            ("50-point curve, load by load, both with secant predictor", "errc", "tc", False,
             True),
            ("50-point curve, blocks of loads vs solve_bvp with secant predictor", "errc",
             "tc", True, True),
            ("50-point curve, load by load vs solve_bvp from the previous solution", "errc",
             "tc", False, False)):
        a = best("collocation", ke, kt, blk)
        b = best("solve_bvp", ke, kt, None if pred is None else not pred, key="previous")
        if a and b:
            lines.append(f"* {what} at {TARGET:g} deg: collocation {a['setting']} "
                         f"{a[kt]:.3f} s vs solve_bvp {b['setting']} {b[kt]:.3f} s: "
                         f"**{b[kt] / a[kt]:.1f}x** faster")
        else:
            lines.append(f"* {what}: a method did not reach {TARGET:g} deg "
                         f"(collocation: {a is not None}, solve_bvp: {b is not None})")
    a = best("collocation", "errc", "tc", True)
    if a:  # include the one-off build in the comparison too
        b = best("solve_bvp", "errc", "tc")
        if b:
            lines.append(f"* curve including the one-off NLP build ({a['build']:.2f} s): "
                         f"**{b['tc'] / (a['tc'] + a['build']):.1f}x**")
    record_rows(out_dir, "rod_on_cylinder", "rod_on_cylinder",
                [{"case": f"rod A, {CURVE.size}-load curve", "method": r["method"],
                  "setting": r["setting"], "error": r["errc"], "time_s": r["tc"]}
                 for r in rows if math.isfinite(r["tc"])])
    _plot(rows, out_dir / "rod_bench.png")
    lines.append("")
    lines.append("![rod bench](rod_bench.png)")
    return "\n".join(lines) + "\n"


def _plot(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    marks = {"collocation": "o", "solve_bvp": "s", "complementarity": "^"}
    for ax, ke, kt, title in ((axes[0], "err1", "t1", "single solve"),
                              (axes[1], "errc", "tc", "50-point curve")):
        for key, m in marks.items():
            rr = [r for r in rows if r["method"].startswith(key) and math.isfinite(r[kt])]
            ax.loglog([r[kt] for r in rr], [max(r[ke], 1e-14) for r in rr], m, label=key)
            for r in rr:
                ax.annotate(r["setting"], (r[kt], max(r[ke], 1e-14)), fontsize=6)
        ax.axhline(TARGET, color="k", lw=0.5, ls="--")
        ax.set_xlabel("wall time (s)")
        ax.set_ylabel("error in phi (deg)")
        ax.set_title(f"rod on cylinder, {title}")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


BENCHES: dict[str, Callable[[Path, bool], str]] = {"rod_on_cylinder": bench_rod}
