"""The atlas figure: ideal-clasp and capstan outputs over (theta_A, theta_B) in [5, 175]^2.

Its two sweeps are separate functions (:func:`atlas_clasp`, :func:`atlas_capstan`) so that
``claspopt reproduce`` can run them in two processes; :func:`draw_atlas` draws the figure
from their CSV files and :func:`atlas` does all three in order.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import Executor, Future
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["atlas", "atlas_clasp", "atlas_capstan", "draw_atlas", "InlineExecutor"]

CLASP_SCENE = {"model": "ideal_clasp", "params": {"theta_A_deg": 90.0, "theta_B_deg": 90.0},
               "options": {"shooting": {"arrays": False}}}
CAPSTAN_SCENE = {"model": "capstan", "method": "shooting",
                 "effects": ["friction", "groove", "finite_radius"],
                 "params": {"theta_A_deg": 46.5, "theta_B_deg": 27.0, "mu": 0.32,
                            "alpha": 0.5}}


class InlineExecutor(Executor):
    """Runs each submitted call at once in this process (a sweep inside a worker of
    ``claspopt reproduce``: the other cores are busy with other steps already)."""

    _max_workers = 1

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future:
        fut: Future = Future()
        try:
            fut.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # the caller sees it from fut.result()
            fut.set_exception(exc)
        return fut


def _grids(n: int) -> list:
    from ..sweep import Grid

    return [Grid("theta_A_deg", 5.0, 175.0, n), Grid("theta_B_deg", 5.0, 175.0, n)]


def atlas_clasp(out: Path, clasp_n: int = 171, workers: int | None = None,
                progress: bool = True) -> Path:
    """The ideal clasp's sweep of the atlas (``atlas_clasp_<n>.csv``: one vectorised batch,
    :func:`claspopt.solve_batch`); resumed if the file exists."""
    from ..sweep import run_sweep

    out.mkdir(parents=True, exist_ok=True)
    path = out / f"atlas_clasp_{clasp_n}.csv"
    run_sweep(CLASP_SCENE, _grids(clasp_n), path, workers=workers, resume=path.exists(),
              progress=progress)
    return path


def atlas_capstan(out: Path, n: int = 35, workers: int | None = None, progress: bool = True,
                  inline: bool = False) -> Path:
    """The capstan's sweep of the atlas (``atlas_capstan_<n>.csv``, one shooting per point;
    ``inline``: in this process, else in ``workers`` processes); resumed if the file exists."""
    from ..sweep import run_sweep

    out.mkdir(parents=True, exist_ok=True)
    path = out / f"atlas_capstan_{n}.csv"
    run_sweep(CAPSTAN_SCENE, _grids(n), path, workers=workers, resume=path.exists(),
              progress=progress, executor=InlineExecutor() if inline else None)
    return path


def draw_atlas(out: Path, n: int = 35, clasp_n: int = 171) -> Path:
    """``fig_atlas.png`` in ``out`` from the sweeps' CSV files there (the capstan panel if
    its file exists)."""
    from ..sweep import read_sweep

    rows = read_sweep(out / f"atlas_clasp_{clasp_n}.csv")
    panels = [(rows, clasp_n, "contact_halflength_A", "contact half-length of A / D"),
              (rows, clasp_n, "contact_halflength_B", "contact half-length of B / D"),
              (rows, clasp_n, "tip_gap", "tip gap / D (log10)")]
    cap = out / f"atlas_capstan_{n}.csv"
    if cap.exists():
        panels.append((read_sweep(cap), n, "tension_liftoff",
                       "maximal tension ratio T(L)/T(0), mu = 0.32, alpha = 1/2"))
    fig, axes = plt.subplots(1, len(panels), figsize=(4.6 * len(panels), 4.2))
    for ax, (rows, m, key, title) in zip(np.atleast_1d(axes), panels, strict=True):
        Z = np.full((m, m), np.nan)
        for r in rows:
            i, j = divmod(r["point"], m)
            if r["success"]:
                Z[j, i] = r[key]
        if key == "tip_gap":
            Z = np.log10(Z)
        h = 85.0 / (m - 1)  # pixel centres on the grid points
        im = ax.imshow(Z, origin="lower", extent=(5 - h, 175 + h, 5 - h, 175 + h),
                       aspect="equal")
        fig.colorbar(im, ax=ax, shrink=0.8)
        step = 170.0 / (m - 1)
        ax.set(title=f"{title}\n({m} x {m} grid, {step:.3g} deg)", xlabel="theta_A (deg)",
               ylabel="theta_B (deg)")
        ax.title.set_fontsize(9)
    fig.tight_layout()
    png = out / "fig_atlas.png"
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return png


def atlas(out: Path, n: int = 35, workers: int | None = None, progress: bool = True,
          clasp_n: int = 171) -> Path:
    """Atlas over (theta_A, theta_B) in [5, 175]^2: contact half-lengths and tip gap of the
    ideal clasp on a ``clasp_n`` x ``clasp_n`` grid (171: 1 deg, one vectorised batch,
    :func:`claspopt.solve_batch`) and the maximal capstan tension ratio (mu = 0.32,
    alpha = 1/2) on an n x n grid (one solve per point), computed by resumable sweeps (CSV
    files in ``out``) and drawn as heat maps."""
    from ..models import MODELS

    atlas_clasp(out, clasp_n, workers, progress)
    if "capstan" in MODELS:
        atlas_capstan(out, n, workers, progress)
    return draw_atlas(out, n, clasp_n)
