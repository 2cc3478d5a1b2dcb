"""Benchmark: ideal clasp shooting against a plain SciPy baseline, in one process.

Baseline: the paper's EQT ODE in arc length with a NumPy right-hand side, integrated by
``scipy.integrate.solve_ivp`` (DOP853) with the stopping event, at rtol 1e-4 ... 1e-12.
Ours: the event-free angle parametrisation (CasADi-generated closed-form integrands and
Chebyshev quadrature), the quadrature core and the full ``solve`` with all arrays.
Error: in ``contact_halflength_A`` against a tight reference.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..numerics.timing import median_time
from ..reporting.bench import record_rows

__all__ = ["BENCHES", "bench_shooting"]

CASES = ((46.5, 27.0), (60.0, 120.0), (5.0, 170.0))


def bench_shooting(out: Path, quick: bool = False) -> str:
    """Error versus median wall time, baseline versus ours; returns a Markdown section."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..api import solve
    from ..scene import load_scene
    from .ode import solve_arclength
    from .shooting import quadrature

    repeat = 3 if quick else 7
    min_time = 0.01 if quick else 0.05
    lines = ["## Ideal clasp: shooting versus SciPy DOP853 baseline", "",
             "Error in `contact_halflength_A` (D = 1) against the angle parametrisation at "
             "rtol 1e-15 (which agrees with DOP853 at rtol 1e-13 to the 'reference check' "
             "column); times are medians of one call.", ""]
    recorded: list[dict] = []
    fig, axes = plt.subplots(1, len(CASES), figsize=(4.2 * len(CASES), 3.6), sharey=True)
    for ax, (a, b) in zip(axes, CASES, strict=True):
        thA, thB = np.radians(a), np.radians(b)
        ref = float(quadrature(thA, thB, 1e-15).totals[0])
        check = abs(float(solve_arclength(thA, thB, 1e-13, dense=False).t_events[0][0]) - ref)
        rows = []
        for tol in (1e-4, 1e-6, 1e-8, 1e-10, 1e-12):
            L = float(solve_arclength(thA, thB, tol, dense=False).t_events[0][0])
            t = median_time(
                lambda tol=tol, a_=thA, b_=thB: solve_arclength(a_, b_, tol, dense=False),
                repeat=repeat, min_time=min_time)
            rows.append(("baseline DOP853", tol, abs(L - ref), t))
        for tol in (1e-6, 1e-10, 1e-13):
            L = float(quadrature(thA, thB, tol).totals[0])
            t = median_time(lambda tol=tol, a_=thA, b_=thB: quadrature(a_, b_, tol),
                            repeat=repeat, min_time=min_time)
            rows.append(("shooting: quadrature", tol, abs(L - ref), t))
        for arrays, label in ((False, "shooting: solve(), scalars"),
                              (True, "shooting: solve(), arrays")):
            for tol in (1e-10, 1e-13):
                scene = load_scene({"model": "ideal_clasp",
                                    "params": {"theta_A_deg": a, "theta_B_deg": b},
                                    "options": {"shooting": {"rtol": tol, "arrays": arrays}}})
                r = solve(scene)
                t = median_time(lambda scene=scene: solve(scene), repeat=repeat,
                                min_time=min_time)
                rows.append((label, tol, abs(r.contact_halflength_A - ref), t))
        lines += [f"### (theta_A, theta_B) = ({a}, {b}) deg; reference check {check:.1e}", "",
                  "| method | rtol | error | median time (ms) |", "|---|---|---|---|"]
        lines += [f"| {m} | {tol:.0e} | {e:.1e} | {t * 1e3:.3f} |" for m, tol, e, t in rows]
        recorded += [{"case": f"({a}, {b}) deg", "method": m, "setting": f"rtol={tol:.0e}",
                      "error": e, "time_s": t} for m, tol, e, t in rows]
        best = {}
        for m, _, e, t in rows:
            if e <= 1e-10:
                best[m] = min(best.get(m, np.inf), t)
        if "baseline DOP853" in best:
            base = best.pop("baseline DOP853")
            parts = [f"{m} {t * 1e3:.3f} ms (**{base / t:.1f}x**)" for m, t in best.items()]
            lines += ["", f"Fastest at error <= 1e-10: baseline {base * 1e3:.3f} ms; "
                      + "; ".join(parts) + "."]
        lines.append("")
        for label, marker in (("baseline DOP853", "o-"), ("shooting: quadrature", "s-"),
                              ("shooting: solve(), scalars", "^-"),
                              ("shooting: solve(), arrays", "v-")):
            pts = [(t, max(e, 1e-17)) for m, _, e, t in rows if m == label]
            ax.loglog([p[0] * 1e3 for p in pts], [p[1] for p in pts], marker, label=label)
        ax.set_title(f"theta = ({a}, {b}) deg")
        ax.set_xlabel("median wall time per solve (ms)")
        ax.axhline(1e-10, color="grey", lw=0.8, ls=":")
    axes[0].set_ylabel("error in contact_halflength_A")
    axes[0].legend(fontsize=8)
    fig.suptitle("Ideal clasp shooting: accuracy versus time (dotted: 1e-10; errors of 0 "
                 "drawn at 1e-17)")
    fig.tight_layout()
    fig.savefig(out / "bench_clasp_shooting.png", dpi=120)
    plt.close(fig)
    lines.append("![accuracy versus time](bench_clasp_shooting.png)")
    record_rows(out, "clasp_shooting", "ideal_clasp", recorded)
    return "\n".join(lines)


BENCHES = {"clasp_shooting": bench_shooting}
