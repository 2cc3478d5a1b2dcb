"""The rod figures of Fig. 2: opening angle versus load and the touch-down boundary layers.

Each rod's curve is computed by :func:`rod_case` (one rod, so that ``claspopt reproduce``
can compute the four rods in parallel processes) and :func:`draw_rods` draws the figures and
writes the CSV from the four; :func:`rod_curves` does both in order.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["rod_case", "draw_rods", "rod_curves"]

_ROD_MARK = {"arc": "o", "point": "x", "two_points": "^"}


def rod_case(index: int, loads: np.ndarray | None = None) -> dict[str, Any]:
    """The curve of rod ``FIG2_RODS[index]`` over ``loads`` (default ``DEFAULT_LOADS``, from
    high load down): its rows (without the solver states), its boundary-layer points and its
    report lines (geometry, timings, contact ranges, arc transition loads)."""
    from ..rod.curves import (
        DEFAULT_LOADS,
        FIG2_RODS,
        arc_transitions,
        layer_points,
        opening_angle_curve,
    )

    case = FIG2_RODS[index]
    loads = DEFAULT_LOADS if loads is None else loads
    rows, stats = opening_angle_curve(case, loads)
    trans = arc_transitions(case, rows)
    layers = [(case.name, n, lam1) for n, lam1 in layer_points(case, rows)]
    for r in rows:
        r.pop("_state", None)
    return {"name": case.name, "rows": rows, "layers": layers,
            "report": _rod_case_report(case, rows, stats, trans)}


def draw_rods(out: Path, cases: list[dict[str, Any]]) -> str:
    """``rod_opening_angle_curves.png``/``.csv`` and ``rod_boundary_layers.png`` in ``out``
    from the :func:`rod_case` results (in ``FIG2_RODS`` order); returns the report text."""
    from ..rod.curves import write_csv

    out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(7.5, 5))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for case, color in zip(cases, colors, strict=False):
        rows = case["rows"]
        f = np.array([r["f_z"] for r in rows])
        phi = np.array([r["phi_deg"] for r in rows])
        ax.plot(f, phi, "-", color=color, lw=1.2, label=case["name"])
        for kind, m in _ROD_MARK.items():
            sel = np.array([r["contact"] == kind for r in rows])
            if sel.any():
                ax.plot(f[sel], phi[sel], m, color=color, ms=4, mfc="none")
        bad = [(r["f_z"], r["phi_arc_deg"]) for r in rows
               if r["arc_status"] == "inadmissible_contact"]
        if bad:
            fb, pb = np.array(bad).T
            ax.plot(fb, pb, ":", color=color, lw=1)
    for kind, m in _ROD_MARK.items():
        ax.plot([], [], m, color="k", mfc="none", label=f"contact: {kind}")
    ax.plot([], [], ":", color="k", label="arc BVP where inadmissible")
    ax.set_xscale("log")
    ax.set_xlabel("f_z = F_z / EA")
    ax.set_ylabel("opening angle phi (deg)")
    ax.set_ylim(0, 190)
    ax.set_title("Kirchhoff rod on a rigid cylinder (SI Sec. 4.C)")
    ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(out / "rod_opening_angle_curves.png", dpi=130)
    plt.close(fig)
    write_csv([r for c in cases for r in c["rows"]], out / "rod_opening_angle_curves.csv")
    _rod_layers_figure(out / "rod_boundary_layers.png", [c["name"] for c in cases],
                       [p for c in cases for p in c["layers"]], colors)
    return "\n".join(line for c in cases for line in c["report"])


def rod_curves(out: Path, loads: np.ndarray | None = None, verbose: bool = True) -> str:
    """Opening angle versus load for the rods of Fig. 2 (configurations 1-4), with the contact
    type along each curve (complementarity) and the arc BVP where it is inadmissible, and the
    touch-down boundary-layer length against |n| with the elastica length sqrt(Bbar/|n|), the
    separatrix prediction and the paper's FEM fit. Writes ``rod_opening_angle_curves.png``,
    ``rod_opening_angle_curves.csv``, ``rod_boundary_layers.png`` into ``out``; returns the
    contact-type load ranges as text."""
    from ..rod.curves import FIG2_RODS

    text = draw_rods(out, [rod_case(i, loads) for i in range(len(FIG2_RODS))])
    if verbose:
        print(text)
    return text


def _rod_case_report(case, rows: list[dict], stats: dict, trans: dict) -> list[str]:
    """The text lines of one rod of :func:`rod_curves`: geometry, timings, contact ranges and
    the arc BVP's transition loads."""
    from ..rod.curves import contact_ranges

    report = [f"\n{case.name}: l = {case.length:g}, w = {case.width:g}, clamp angle "
              f"{case.clamp_angle_deg:g} deg, extensible = {case.extensible}  "
              f"(arc {stats['arc_time_s']:.1f} s, complementarity "
              f"{stats['complementarity_time_s']:.1f} s)"]
    for kind, lo, hi in contact_ranges(rows):
        report.append(f"  {kind:<10} f_z in [{lo:.4g}, {hi:.4g}] (sampled)")
    for k, v in trans.items():
        what = "alpha = 0 (arc <-> point)" if k == "f_alpha" else "T = 0 (arc pressure)"
        report.append(f"  arc BVP {what} at f_z = {v:.6g}")
    return report


def _rod_layers_figure(path: Path, names: list[str], layers: list[tuple[str, float, float]],
                       colors: list[str]) -> None:
    """Touch-down boundary-layer length against |n| with the elastica length sqrt(Bbar/|n|),
    the separatrix prediction and the paper's FEM fit."""
    from ..rod import BENDING_MODULUS
    from ..rod.layers import separatrix_ratio

    fig, ax = plt.subplots(figsize=(6, 4.5))
    for (name, color) in zip(names, colors, strict=False):
        pts = np.array([(n, lam1) for nm, n, lam1 in layers if nm == name])
        if pts.size:
            ax.plot(pts[:, 0], pts[:, 1], "o", ms=3, color=color, label=f"lambda1, {name}")
    n = np.geomspace(0.03, 0.3, 100)
    lam = np.sqrt(BENDING_MODULUS / n)
    ax.plot(n, 1 / (2.63 * np.sqrt(n)), "k-", label="FEM fit 1/(2.63 sqrt n) (paper)")
    ax.plot(n, lam, "k--", label="sqrt(Bbar/n) (SI eq:boundary_layer_thickness)")
    ax.plot(n, lam * separatrix_ratio(lam), "k:", label="separatrix, 5 % criterion")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("|n| / EA")
    ax.set_ylabel("touch-down boundary layer (D)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
