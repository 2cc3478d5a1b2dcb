"""The elastic clasp's study in ``claspopt reproduce`` (the hook of
:mod:`claspopt.reporting.studies`): theta_A(f_z), theta_B(f_z) for configurations 1-4, one
curve per effect set, with the rod-on-cylinder curve beside them; h(f_z); the contact set of
configuration 3 over the ideal clasp's diamond.

One unit of work per (configuration, effect set) curve, plus the rod-on-cylinder curves and
the contact-set solve; ``finish`` writes ``elastic_curves.csv`` and the figures.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ["TITLE", "CAPTIONS", "units", "finish", "contact_set"]

TITLE = "elastic clasp: angles against load"

CAPTIONS = {
    "elastic_angles.png": "Elastic clasp (two elastic rods, model elastic_clasp): opening "
                          "angles theta_A (solid) and theta_B (dashed) against f_z for "
                          "configurations 1-4 of main text Fig. 2, one colour per effect set "
                          "(cumulative), the rod-on-cylinder prediction for rod A dotted.",
    "elastic_angles_eps01.png": "Elastic clasp: the same curves with the angle read where the "
                                "surface gap first exceeds 0.01 D (what an image shows as "
                                "touching; the claims use this angle).",
    "elastic_force_displacement.png": "Elastic clasp: wall distance h = H/D against the load "
                                      "f_z per configuration and effect set.",
    "elastic_contact_conf3.png": "Elastic clasp, configuration 3 at f_z = 0.05 (+ extensible): "
                                 "contact pairs (red, size by force) and the pairs within "
                                 "0.01 D of touching (blue) over the ideal clasp's diamond at "
                                 "the same opening angles.",
}


def units(quick: bool, full: bool = False) -> list[tuple[str, tuple, float]]:
    """The claims' grid of curves (the same tasks as the claims step plans, so that
    ``reproduce`` computes each curve once; all five effect sets with ``full``) and one
    contact set."""
    from .claims import reproduce_points

    out: list[tuple[str, tuple, float]] = [
        ("claspopt.reporting.claims:grid_point", ("claspopt.elastic.claims", "curve_point", p),
         3.0 if p[0] == "cylinder" else 20.0) for p in reproduce_points(quick, full)]
    out.append(("contact_set", (quick,), 5.0))
    return out


def contact_set(quick: bool = False) -> dict[str, Any]:
    """Configuration 3 at f_z = 0.05 with ``extensible``: values and arrays (``quick``: on the
    quick curves' mesh)."""
    from ..api import solve
    from .curves import QUICK_MESH, scene

    mesh = {"mesh": QUICK_MESH} if quick else {}
    res = solve(scene(3, ("bending", "extensible"), 0.05, check_mesh=False, **mesh),
                throw=False)
    return {"success": res.success, "status": str(res.status), "values": dict(res.values),
            "arrays": {k: v for k, v in res.arrays.items()}}


def finish(out: Path, quick: bool, values: list) -> str:
    """Write ``elastic_curves.csv`` and the three figures; return the summary line."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from .curves import CONFIGS, EFFECT_SETS, write_csv
    from .figures import plot_angles_vs_load, plot_contact_over_diamond, plot_force_displacement

    grid, cs = values[:-1], values[-1]
    rows = [r for v in grid if isinstance(v, list) for r in v]
    cylinders = {v["w_A"]: v for v in grid if isinstance(v, dict) and "w_A" in v}
    errors = [v["error"] for v in grid if isinstance(v, dict) and "error" in v]
    n = len(grid) - len(cylinders)
    write_csv(rows, Path(out) / "elastic_curves.csv")

    def curves_of(config: int) -> dict[str, dict[str, np.ndarray]]:
        out_c = {}
        for label, _ in EFFECT_SETS:
            ok = [r for r in rows if r["config"] == config and r["effects"] == label
                  and r["success"]]
            if ok:
                out_c[label] = {k: np.array([r[k] for r in ok], dtype=float)
                                for k in ("f_z", "theta_A_deg", "theta_B_deg", "h",
                                          "theta_A_eps01_deg", "theta_B_eps01_deg")}
        return out_c

    def draw(name: str, key: str, label: str) -> None:
        fig, axes = plt.subplots(2, 2, figsize=(12, 9), sharey=True)
        for ax, (config, geo) in zip(axes.flat, CONFIGS.items(), strict=True):
            cyl = cylinders.get(geo["w_A"])
            plot_angles_vs_load(ax, curves_of(config), key=key, cylinder=cyl and {
                "f_z": cyl["f_z"], "theta_A_deg": cyl["theta_deg"]}, title=(
                f"configuration {config}: A ({geo['l_A']:g}, {geo['w_A']:g}), "
                f"B ({geo['l_B']:g}, {geo['w_B']:g}); {label}"))
        fig.tight_layout()
        fig.savefig(Path(out) / name, dpi=110)
        plt.close(fig)

    draw("elastic_angles.png", "theta_{rod}_deg", "extreme contact")
    draw("elastic_angles_eps01.png", "theta_{rod}_eps01_deg", "gap > 0.01 D")
    fig2, axes2 = plt.subplots(2, 2, figsize=(12, 9))
    for ax2, (config, geo) in zip(axes2.flat, CONFIGS.items(), strict=True):
        plot_force_displacement(ax2, curves_of(config), title=(
            f"configuration {config}: A ({geo['l_A']:g}, {geo['w_A']:g}), "
            f"B ({geo['l_B']:g}, {geo['w_B']:g})"))
    fig2.tight_layout()
    fig2.savefig(Path(out) / "elastic_force_displacement.png", dpi=110)
    plt.close(fig2)
    cs = values[-1]
    fig3, ax3 = plt.subplots(figsize=(6.5, 6))
    if cs["success"]:
        plot_contact_over_diamond(ax3, cs, title="configuration 3, f_z = 0.05, + extensible")
    else:
        ax3.text(0.5, 0.5, f"solve failed: {cs['status']}", ha="center")
    fig3.tight_layout()
    fig3.savefig(Path(out) / "elastic_contact_conf3.png", dpi=110)
    plt.close(fig3)
    ok = sum(r["success"] for r in rows)
    text = (f"{len(rows)} elastic clasp equilibria on {n} curves, {ok} converged and checked; "
            "elastic_curves.csv, 4 figures")
    return text + (f"; {len(errors)} curves raised: {errors[0]}" if errors else "")
