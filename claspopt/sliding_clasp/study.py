"""The sliding clasp's study in ``claspopt reproduce`` (the hook of
:mod:`claspopt.reporting.studies`): K(t0) for configurations 1-4 beside the classic capstan
``exp(mu phi)`` (phi: rod A's winding angle between its straight strands) and the ``capstan``
model at the local opening angles, like main text Fig. 4d; the pressure along rod A and the
contact pairs over the ideal clasp's diamond for configuration 3 at t0 = 0.05, like Fig. 4e,f.

The units are the claims' grid (:func:`claspopt.sliding_clasp.claims.reproduce_points`: the
same tasks, so ``reproduce`` computes each curve once); ``finish`` writes
``sliding_clasp_curves.csv`` and the two figures.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

__all__ = ["TITLE", "CAPTIONS", "units", "finish"]

TITLE = "sliding clasp: tension ratio against dead load"

CAPTIONS = {
    "sliding_K_t0.png": "Sliding elastic clasp (model sliding_clasp, mu = 0.32, mesh 0.2): "
                        "K = T1/T0 against t0 = T0/EA for configurations 1-4 (markers, solid), "
                        "the classic capstan exp(mu phi) with phi rod A's winding angle between "
                        "its straight strands (dashed) and the capstan model (flexible tube on "
                        "the rigid ideal clasp, alpha = 1/2) at the local opening angles "
                        "(dotted), like main text Fig. 4d.",
    "sliding_pressure_conf3.png": "Sliding elastic clasp, configuration 3, t0 = 0.05: line "
                                  "pressure along rod A (contact forces binned per segment, "
                                  "EA/D; touch-down on the low-tension side at left) and the "
                                  "contact pairs (size and colour by force) over the ideal "
                                  "clasp's diamond at the same local opening angles, like "
                                  "main text Fig. 4e,f.",
}

_CSV = ("config", "t0", "success", "status", "tension_ratio", "capstan_exp", "capstan_model",
        "winding_deg", "theta_A_deg", "theta_B_deg", "pressure_touchdown", "pressure_liftoff",
        "pressure_peak", "s_pressure_peak", "out_of_plane_B", "n_contacts",
        "tension_ratio_continued", "tension_ratio_cold", "branch_switched")


def units(quick: bool, full: bool = False) -> list[tuple[str, tuple, float]]:
    """One unit per configuration's K(t0) curve (the claims' grid points)."""
    from .claims import reproduce_points

    return [("claspopt.reporting.claims:grid_point", ("claspopt.sliding_clasp.claims",
                                                      "curve_point", p), 80.0 * len(p[1]))
            for p in reproduce_points(quick, full)]


def _plot_K(ax, rows: list[dict[str, Any]]) -> None:
    import numpy as np

    for k, colour in zip((1, 2, 3, 4), ("tab:green", "tab:blue", "tab:red", "tab:orange"),
                         strict=True):
        ok = sorted((r for r in rows if r["config"] == k and r["success"]),
                    key=lambda r: r["t0"])
        if not ok:
            continue
        t = np.array([r["t0"] for r in ok])
        ax.plot(t, [r["tension_ratio"] for r in ok], "o-", color=colour,
                label=f"configuration {k}")
        # markers too: a configuration with one converged load has no line to draw
        ax.plot(t, [r["capstan_exp"] for r in ok], "x--", color=colour, lw=1)
        ax.plot(t, [r["capstan_model"] for r in ok], "+:", color=colour, lw=1.5, ms=9)
    ax.plot([], [], "kx--", lw=1, label="exp(mu phi), phi: winding of A's strands")
    ax.plot([], [], "k+:", lw=1.5, ms=9, label="capstan model at the local angles")
    ax.set_xlabel("t0 = T0/EA")
    ax.set_ylabel("K = T1/T0")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)


def _plot_map(axes, row: dict[str, Any]) -> None:
    from ..elastic.ideal_reference import diamond

    a = row["arrays"]
    # reference arc lengths, centred on the middle of each rod's contact
    s_mid = a["line_pressure_s"]
    line = a["line_pressure_A"]
    on = line > 0
    apex_A = 0.5 * (row["contact_start_A"] + row["contact_end_A"])
    ax1, ax2 = axes
    ax1.step(s_mid - apex_A, line, where="mid", color="k")
    ax1.plot(s_mid[on] - apex_A, line[on], "r.", ms=4)
    ax1.set_xlim(row["contact_start_A"] - apex_A - 1.0, row["contact_end_A"] - apex_A + 1.0)
    ax1.set_xlabel("s_A - (middle of A's contact) / D  (touch-down left, lift-off right)")
    ax1.set_ylabel("line pressure on A / (EA/D)")
    ax1.set_title(f"configuration 3, t0 = {row['t0']:g}: K = {row['tension_ratio']:.4f}")
    ax1.grid(alpha=0.3)
    cA = a["contact_s_A"] - apex_A
    cB = a["contact_s_B"]
    cB = cB - 0.5 * (cB.min() + cB.max())
    f = a["contact_force"]
    dA, dB = diamond(row["theta_A_deg"], row["theta_B_deg"])
    for sx in (1, -1):
        for sy in (1, -1):
            ax2.plot(sx * dA, sy * dB, "k-", lw=1)
    sc = ax2.scatter(cA, cB, s=10 + 200 * f / f.max(), c=f, cmap="viridis")
    ax2.figure.colorbar(sc, ax=ax2, label="contact force / EA")
    ax2.set_aspect("equal")
    ax2.set_xlabel("s_A / D (from the middle of A's contact)")
    ax2.set_ylabel("s_B / D (from the middle of B's contact)")
    ax2.set_title(f"contact pairs over the ideal diamond\nat theta = "
                  f"({row['theta_A_deg']:.1f}, {row['theta_B_deg']:.1f}) deg")


def finish(out: Path, quick: bool, values: list) -> str:
    """Write ``sliding_clasp_curves.csv`` and the two figures; return the summary line."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [r for v in values if isinstance(v, list) for r in v]
    with open(Path(out) / "sliding_clasp_curves.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=_CSV, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    fig, ax = plt.subplots(figsize=(7, 5))
    _plot_K(ax, rows)
    fig.tight_layout()
    fig.savefig(Path(out) / "sliding_K_t0.png", dpi=110)
    plt.close(fig)
    mapped = [r for r in rows if "arrays" in r and r["success"]]
    figs = 1
    if mapped:
        fig2, axes = plt.subplots(1, 2, figsize=(13, 5))
        _plot_map(axes, mapped[0])
        fig2.tight_layout()
        fig2.savefig(Path(out) / "sliding_pressure_conf3.png", dpi=110)
        plt.close(fig2)
        figs = 2
    ok = sum(r["success"] for r in rows)
    return (f"{len(rows)} sliding clasp equilibria on {len(values)} K(t0) curves, {ok} "
            f"converged and checked; sliding_clasp_curves.csv, {figs} figures")
