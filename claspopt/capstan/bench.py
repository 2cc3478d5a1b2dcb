"""Benchmarks of the capstan methods for ``claspopt bench``: accuracy versus wall time.

``BENCHES`` maps a name to ``(out_dir, quick) -> markdown section``. Goals (issue 4):
``tension_liftoff`` to 1e-6 relative in <= 0.2 s per OCP solve, <= 1 ms per shooting solve,
warm-started re-solves of a built problem with new (mu, alpha).
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..numerics.timing import median_time
from ..reporting.bench import record_rows

__all__ = ["BENCHES", "bench_ocp", "bench_shooting"]

THETA_A, THETA_B, MU, ALPHA = 46.5, 27.0, 0.32, 0.5
FULL = ("finite_radius", "friction", "groove")


def _reference(mu: float = MU, alpha: float = ALPHA, theta_B: float = THETA_B) -> float:
    from .geometry import capstan_geometry
    from .shooting import Shooter
    from .terms import build_terms

    sh = Shooter(capstan_geometry(np.radians(THETA_A), np.radians(theta_B)), build_terms(FULL),
                 rtol=1e-15, max_pieces=256)
    return float(sh.run(mu, alpha)["end"][0])


def _median_time(fn: Callable[[], object], reps: int) -> float:
    """Median of ``reps`` single calls (the shared timer with one call per sample)."""
    return median_time(fn, repeat=reps, min_time=0.0)


def bench_ocp(out_dir: Path, quick: bool) -> str:
    """Error of ``tension_liftoff`` versus solve time over mesh size and collocation degree."""
    from .geometry import capstan_geometry
    from .ocp import CapstanOCP, mesh
    from .terms import build_terms

    geom = capstan_geometry(np.radians(THETA_A), np.radians(THETA_B))
    model = build_terms(FULL)
    ref = _reference()
    ref_warm = _reference(0.35, 0.45)
    configs = ([("legendre", 2), ("legendre", 3), ("radau", 3)] if quick else
               [("legendre", 2), ("legendre", 3), ("legendre", 4), ("radau", 2), ("radau", 3)])
    sizes = (8, 16, 32, 64) if quick else (8, 16, 32, 64, 128)
    reps = 1 if quick else 3
    rows = [
        "| scheme | degree | intervals | variables | build (s) | cold solve (s) | iterations | "
        "rel. error T(L) | observed order | P(0+) | warm re-solve (s) | warm iterations | "
        "warm rel. error |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    curves: dict[str, list[tuple[float, float]]] = {}
    best: tuple[float, str, int, int, float] | None = None
    for scheme, d in configs:
        prev = None
        for N in sizes:
            t0 = time.perf_counter()
            ocp = CapstanOCP(geom, model, mesh(N), d, scheme)
            build = time.perf_counter() - t0

            def cold(ocp=ocp):
                ocp.last = None
                return ocp.solve(MU, ALPHA, warm=False)

            t_cold = _median_time(cold, reps)
            sol, st = cold()
            vals, _ = ocp.unpack(sol, MU, ALPHA, 1.0, 1.0)
            err = abs(vals["tension_liftoff"] / ref - 1)
            # warm re-solve with new parameters from the converged solution
            ocp.solve(MU, ALPHA, warm=False)
            t1 = time.perf_counter()
            sol_w, st_w = ocp.solve(0.35, 0.45, warm=True)
            t_warm = time.perf_counter() - t1
            vw, _ = ocp.unpack(sol_w, 0.35, 0.45, 1.0, 1.0)
            err_w = abs(vw["tension_liftoff"] / ref_warm - 1)
            p_order = f"{np.log2(prev / err):.2f}" if prev and err > 0 else "-"
            prev = err
            curves.setdefault(f"{scheme} d={d}", []).append((t_cold, err))
            rows.append(f"| {scheme} | {d} | {N} | {ocp.n_variables} | {build:.3f} | "
                        f"{t_cold:.4f} | "
                        f"{st['iterations']} | {err:.2e} | {p_order} | "
                        f"{vals['pressure_touchdown']:.2e} | {t_warm:.4f} | {st_w['iterations']} "
                        f"| {err_w:.2e} |")
            if err <= 1e-6 and (best is None or t_cold < best[0]):
                best = (t_cold, scheme, d, N, err)
    # a parameter sweep on one built problem (build once, solve many)
    ocp = CapstanOCP(geom, model, mesh(32), 3)
    ocp.solve(MU, ALPHA, warm=False)
    sweep = [(m, a) for m in np.linspace(0.1, 1.0, 4 if quick else 10)
             for a in (0.2, 0.5, 0.8)]
    t_sweep, errs, its = [], [], []
    for m, a in sweep:
        t0 = time.perf_counter()
        sol, st = ocp.solve(float(m), a, warm=True)
        t_sweep.append(time.perf_counter() - t0)
        its.append(st["iterations"])
        v, _ = ocp.unpack(sol, float(m), a, 1.0, 1.0)
        errs.append(abs(v["tension_liftoff"] / _reference(float(m), a) - 1))
    head = [
        "### capstan: `ocp` (paper example, theta_A = 46.5, theta_B = 27, mu = 0.32, "
        "alpha = 1/2)",
        "",
        f"Reference: spectral shooting T(L) = {ref:.12f} (rtol 1e-15). Collocation, "
        "l1-penalty MPCC, IPOPT tol 1e-10, cold start from T = 1, S = 0 (median of "
        f"{reps}). Warm re-solve: new (mu, alpha) = (0.35, 0.45) from the converged "
        "primal-dual point.",
        "",
        *rows,
        "",
    ]
    if best is not None:
        head.append(f"**Headline:** 1e-6 relative on `tension_liftoff` fastest with {best[1]} "
                    f"degree {best[2]}, {best[3]} intervals: error {best[4]:.1e} in "
                    f"{best[0]:.3f} s per cold solve (goal <= 0.2 s: "
                    f"{'met' if best[0] <= 0.2 else 'NOT met'}).")
    else:
        head.append("**Headline:** 1e-6 relative was not reached on these meshes.")
    head += [
        "",
        f"Sweep of {len(sweep)} warm-started re-solves (mu in [0.1, 1], alpha in "
        "{0.2, 0.5, 0.8}) of one built problem (Gauss-Legendre, 32 intervals, degree 3): median "
        f"{statistics.median(t_sweep):.4f} s, max {max(t_sweep):.4f} s per solve, max "
        f"relative error {max(errs):.1e}, {statistics.mean(its):.1f} IPOPT iterations on "
        "average.",
        "",
    ]
    record_rows(out_dir, "capstan_ocp", "capstan",
                [{"case": "paper example", "method": f"ocp {name}", "setting": f"point {i}",
                  "error": e, "time_s": t} for name, pts in curves.items()
                 for i, (t, e) in enumerate(pts)])
    fig = _plot(curves, out_dir / "capstan_ocp_error_vs_time.png")
    if fig:
        head += [f"![capstan OCP error versus time]({fig.name})", ""]
    return "\n".join(head)


def _plot(curves: dict[str, list[tuple[float, float]]], path: Path) -> Path | None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:  # pragma: no cover
        return None
    path.parent.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(6, 4))
    for name, pts in curves.items():
        t, e = zip(*pts, strict=True)
        ax.loglog(t, e, "o-", label=name)
    ax.axhline(1e-6, color="k", ls=":", lw=1)
    ax.axvline(0.2, color="k", ls=":", lw=1)
    ax.set_xlabel("cold OCP solve time (s)")
    ax.set_ylabel("relative error of T(L)")
    ax.set_title("capstan OCP, paper example (goal: 1e-6 in 0.2 s)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def bench_shooting(out_dir: Path, quick: bool) -> str:
    """Time per shooting solve (built problem) and its error against a 1e-15 reference."""
    from .geometry import capstan_geometry
    from .shooting import Shooter
    from .terms import build_terms

    reps = 20 if quick else 200
    cases = [("paper example", MU, ALPHA, THETA_B), ("alpha = 0.01", MU, 0.01, THETA_B),
             ("alpha = 1e-4", MU, 1e-4, THETA_B), ("mu = 2", 2.0, ALPHA, THETA_B),
             ("theta_B = 2", MU, ALPHA, 2.0)]
    rows = ["| case | rtol | time per solve (ms) | pieces | max degree | rel. error T(L) |",
            "|---|---|---|---|---|---|"]
    recorded = []
    headline = None
    for name, mu, alpha, thB in cases:
        ref = _reference(mu, alpha, thB)
        for rtol in (1e-6, 1e-10, 1e-13):
            sh = Shooter(capstan_geometry(np.radians(THETA_A), np.radians(thB)),
                         build_terms(FULL), rtol=rtol, max_pieces=256)
            out = sh.run(mu, alpha)  # warms the geometry cache and the degree choice
            t = _median_time(lambda sh=sh, mu=mu, alpha=alpha: sh.run(mu, alpha), reps)
            err = abs(out["end"][0] / ref - 1)
            rows.append(f"| {name} | {rtol:g} | {1e3 * t:.3f} | {out['pieces']} | "
                        f"{out['degree']} | {err:.1e} |")
            if name == "paper example":
                recorded.append({"case": "paper example", "method": "shooting",
                                 "setting": f"rtol={rtol:g}", "error": err, "time_s": t})
            if name == "paper example" and rtol == 1e-13:
                headline = (t, err)
    # the closed forms and the full API path
    from ..api import solve

    scene = {"model": "capstan", "effects": list(FULL),
             "params": {"theta_A_deg": THETA_A, "theta_B_deg": THETA_B, "mu": MU,
                        "alpha": ALPHA}}
    solve(scene)
    t_api = _median_time(lambda: solve(scene), max(5, reps // 10))
    record_rows(out_dir, "capstan_shooting", "capstan", recorded)
    out = ["### capstan: `shooting` (saturated IVP, Chebyshev spectral collocation)", "",
           f"Median over {reps} solves of a built problem (geometry cached); error against "
           "rtol = 1e-15.", "", *rows, ""]
    if headline:
        out.append(f"**Headline:** paper example {1e3 * headline[0]:.3f} ms per solve at "
                   f"relative error {headline[1]:.1e} (goal <= 1 ms: "
                   f"{'met' if headline[0] <= 1e-3 else 'NOT met'}); through `solve(scene)` "
                   f"(validation, closed forms, Result) {1e3 * t_api:.2f} ms.")
    out.append("")
    return "\n".join(out)


BENCHES: dict[str, Callable[[Path, bool], str]] = {
    "capstan_shooting": bench_shooting,
    "capstan_ocp": bench_ocp,
}
