"""Atlas over the opening angles: contact half-lengths and tip gap of the ideal clasp (and,
where the capstan model is installed, the maximal tension ratio) over
(theta_A, theta_B) in [5, 175]^2, computed by resumable sweeps and drawn as heat maps.

Run:  python examples/atlas.py [OUTDIR] [N]      (N x N grid, default 35)

Re-running resumes the sweeps: only missing points are computed.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from claspopt.models import MODELS, get_model  # noqa: E402
from claspopt.sweep import Grid, read_sweep, run_sweep  # noqa: E402


def atlas(out: Path, n: int = 35, workers: int | None = None) -> Path:
    """Run the sweeps and draw the heat maps; returns the PNG path."""
    out.mkdir(parents=True, exist_ok=True)
    grids = [Grid("theta_A_deg", 5.0, 175.0, n), Grid("theta_B_deg", 5.0, 175.0, n)]
    panels = []
    clasp = {"model": "ideal_clasp", "params": {"theta_A_deg": 90.0, "theta_B_deg": 90.0},
             "options": {"shooting": {"arrays": False}}}
    path = out / f"atlas_clasp_{n}.csv"
    run_sweep(clasp, grids, path, workers=workers, resume=path.exists())
    rows = read_sweep(path)
    panels += [(rows, "contact_halflength_A", "contact half-length of A / D"),
               (rows, "contact_halflength_B", "contact half-length of B / D"),
               (rows, "tip_gap", "tip gap / D (log10)")]
    get_model("ideal_clasp")
    if "capstan" in MODELS:
        cap = {"model": "capstan", "method": "shooting",
               "effects": ["friction", "groove", "finite_radius"],
               "params": {"theta_A_deg": 46.5, "theta_B_deg": 27.0, "mu": 0.32, "alpha": 0.5}}
        path = out / f"atlas_capstan_{n}.csv"
        run_sweep(cap, grids, path, workers=workers, resume=path.exists())
        panels.append((read_sweep(path), "tension_liftoff",
                       "maximal tension ratio T(L)/T(0), mu = 0.32, alpha = 1/2"))
    fig, axes = plt.subplots(1, len(panels), figsize=(4.6 * len(panels), 4.2))
    for ax, (rows, key, title) in zip(np.atleast_1d(axes), panels, strict=True):
        Z = np.full((n, n), np.nan)
        for r in rows:
            i, j = divmod(r["point"], n)
            if r["success"]:
                Z[j, i] = r[key]
        if key == "tip_gap":
            Z = np.log10(Z)
        im = ax.imshow(Z, origin="lower", extent=(5, 175, 5, 175), aspect="equal")
        fig.colorbar(im, ax=ax, shrink=0.8)
        ax.set(title=title, xlabel="theta_A (deg)", ylabel="theta_B (deg)")
        ax.title.set_fontsize(9)
    fig.tight_layout()
    png = out / "fig_atlas.png"
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return png


if __name__ == "__main__":
    outdir = Path(sys.argv[1] if len(sys.argv) > 1 else "atlas")
    print(atlas(outdir, int(sys.argv[2]) if len(sys.argv) > 2 else 35))
