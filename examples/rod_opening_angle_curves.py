"""Opening angle versus load for the rods of Fig. 2 (configurations 1-4), rod on a cylinder.

Usage::

    python examples/rod_opening_angle_curves.py [OUT_DIR]

Writes into OUT_DIR (default ``rod-curves``):

* ``rod_opening_angle_curves.csv``: per rod and load, phi (deg), its source, the contact type
  from the complementarity method, the arc-BVP phi and status;
* ``rod_opening_angle_curves.png``: phi(f_z) with the contact type along each curve, and the
  arc-BVP curve of SI Sec. 4.C where it is not admissible;
* ``rod_boundary_layers.png``: touch-down layer length lambda1 (SI eq:boundary_layer_thickness_FEM)
  against |n|, with the paper's FEM fit 1/(2.63 sqrt n), the elastica length sqrt(Bbar/n) and
  the separatrix prediction of :mod:`claspopt.rod.layers`.

Prints the load ranges of each contact type per rod and the exact arc transition loads.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from claspopt.rod import BENDING_MODULUS  # noqa: E402
from claspopt.rod.curves import (  # noqa: E402
    DEFAULT_LOADS,
    FIG2_RODS,
    arc_transitions,
    contact_ranges,
    opening_angle_curve,
    write_csv,
)
from claspopt.rod.layers import separatrix_ratio  # noqa: E402
from claspopt.rod.results import boundary_layer_length  # noqa: E402

MARK = {"arc": "o", "point": "x", "two_points": "^"}


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    all_rows, layers = [], []
    fig, ax = plt.subplots(figsize=(7.5, 5))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for case, color in zip(FIG2_RODS, colors, strict=False):
        rows, stats = opening_angle_curve(case, DEFAULT_LOADS)
        trans = arc_transitions(case, rows)
        for r in rows:
            st = r.pop("_state", None)
            if st is not None and r["arc_status"] == "success":
                from claspopt.rod import collocation as colloc
                from claspopt.rod.model import Geometry, Terms

                col = colloc.built(40, 4, "legendre", Terms(case.extensible).extensible,
                                   1e-12, 500)
                arc = col.arc_solution(Geometry(case.length, case.width,
                                                math.radians(case.clamp_angle_deg)), st)
                try:
                    nn = math.hypot(arc.n_y, arc.f_z)
                    layers.append((case.name, nn, boundary_layer_length(arc)))
                except ValueError:
                    pass
        all_rows += rows
        f = np.array([r["f_z"] for r in rows])
        phi = np.array([r["phi_deg"] for r in rows])
        ax.plot(f, phi, "-", color=color, lw=1.2, label=case.name)
        for kind, m in MARK.items():
            sel = np.array([r["contact"] == kind for r in rows])
            if sel.any():
                ax.plot(f[sel], phi[sel], m, color=color, ms=4, mfc="none")
        bad = [(r["f_z"], r["phi_arc_deg"]) for r in rows
               if r["arc_status"] == "inadmissible_contact"]
        if bad:
            fb, pb = np.array(bad).T
            ax.plot(fb, pb, ":", color=color, lw=1)
        print(f"\n{case.name}: l = {case.length:g}, w = {case.width:g}, clamp angle "
              f"{case.clamp_angle_deg:g} deg, extensible = {case.extensible}  "
              f"(arc {stats['arc_time_s']:.1f} s, complementarity "
              f"{stats['complementarity_time_s']:.1f} s)")
        for kind, lo, hi in contact_ranges(rows):
            print(f"  {kind:<10} f_z in [{lo:.4g}, {hi:.4g}] (sampled)")
        for k, v in trans.items():
            what = "alpha = 0 (arc <-> point)" if k == "f_alpha" else "T = 0 (arc pressure)"
            print(f"  arc BVP {what} at f_z = {v:.6g}")
    for kind, m in MARK.items():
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
    write_csv(all_rows, out / "rod_opening_angle_curves.csv")

    fig, ax = plt.subplots(figsize=(6, 4.5))
    for (name, color) in zip([c.name for c in FIG2_RODS], colors, strict=False):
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
    fig.savefig(out / "rod_boundary_layers.png", dpi=130)
    plt.close(fig)
    print(f"\nwrote {out / 'rod_opening_angle_curves.csv'}, "
          f"{out / 'rod_opening_angle_curves.png'}, {out / 'rod_boundary_layers.png'}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("rod-curves"))
