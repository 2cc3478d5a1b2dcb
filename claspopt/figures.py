"""Matplotlib figures of the paper's 1D theory (written as PNG files).

Each function takes the solved results it draws (or solves the bundled cases itself) and an
output path, and returns the path. They use the non-interactive Agg backend.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .api import solve  # noqa: E402
from .result import Result  # noqa: E402

__all__ = ["tube_surface", "clasp_3d", "contact_diamonds"]


def tube_surface(centreline: np.ndarray, radius: float, plane_normal: np.ndarray,
                 n_around: int = 28) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Surface of the tube of ``radius`` around a planar centreline (meshgrid X, Y, Z).

    Cross-sections are circles orthogonal to the centreline, spanned by the in-plane normal and
    ``plane_normal`` (the normal of the centreline's plane).
    """
    tangent = np.gradient(centreline, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    normal = np.cross(plane_normal, tangent)
    phi = np.linspace(0, 2 * np.pi, n_around)
    pts = (centreline[:, None, :]
           + radius * (np.cos(phi)[None, :, None] * normal[:, None, :]
                       + np.sin(phi)[None, :, None] * plane_normal[None, None, :]))
    return pts[..., 0], pts[..., 1], pts[..., 2]


def clasp_3d(out: Path, cases: Sequence[tuple[float, float]] = ((60.0, 120.0), (46.5, 27.0)),
             results: Sequence[Result] | None = None) -> Path:
    """The ideal clasp in 3D: both tubes (surfaces), centrelines and the contact line."""
    if results is None:
        results = [solve({"model": "ideal_clasp",
                          "params": {"theta_A_deg": a, "theta_B_deg": b,
                                     "strand_length": 1.2}}) for a, b in cases]
    fig = plt.figure(figsize=(6.0 * len(results), 5.6))
    for k, r in enumerate(results):
        ax = fig.add_subplot(1, len(results), k + 1, projection="3d")
        D, rho = r.params["diameter"], r.params["radius_ratio_A"]
        for cl, R, nrm, col in ((r.centreline_A, rho * D, np.array([0, 0, 1.0]), "tab:red"),
                                (r.centreline_B, (1 - rho) * D, np.array([0, 1.0, 0]),
                                 "tab:blue")):
            X, Y, Z = tube_surface(cl[::2], R, nrm)
            ax.plot_surface(X, Y, Z, color=col, alpha=0.18, linewidth=0, shade=True)
            ax.plot(*cl.T, color=col, lw=2)
        ax.plot(*r.contact_line.T, color="green", lw=2.5, label="contact line")
        a, b = r.params["theta_A_deg"], r.params["theta_B_deg"]
        kA = r.curvature_A_apex * D
        note = ("" if kA <= 2 else
                f"\ntube A self-intersects at its apex: kappa_A D = {kA:.2f} > 2")
        ax.set_title(f"theta_A = {a} deg (red), theta_B = {b} deg (blue)\n"
                     f"T_B/T_A = {r.tension_B / r.tension_A:.4f}, tip gap = "
                     f"{r.tip_gap / D:.4f} D{note}", fontsize=9)
        ax.set_xlabel("x / D")
        ax.set_ylabel("y / D")
        ax.set_zlabel("z / D")
        pts = np.vstack([r.centreline_A, r.centreline_B])
        c, h = pts.mean(axis=0), np.ptp(pts, axis=0).max() / 2 + 0.5 * D
        ax.set(xlim=(c[0] - h, c[0] + h), ylim=(c[1] - h, c[1] + h), zlim=(c[2] - h, c[2] + h))
        ax.view_init(elev=22, azim=-62)
        ax.legend(loc="upper left", fontsize=8)
    fig.suptitle("Ideal orthogonal clasp (SI Sec. 4.D): tubes, centrelines, contact line")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


DIAMOND_FAMILIES = {
    "symmetric (theta_A = theta_B)": [(20.0, 20.0), (60.0, 60.0), (90.0, 90.0), (120.0, 120.0),
                                      (160.0, 160.0)],
    "asymmetric": [(46.5, 27.0), (60.0, 120.0), (30.0, 150.0), (120.0, 40.0), (10.0, 80.0)],
}


def contact_diamonds(out: Path) -> Path:
    """Contact sets in the (s_A, s_B) plane for families of angle pairs, with the tip gap."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.6))
    for ax, (title, pairs) in zip(axes, DIAMOND_FAMILIES.items(), strict=True):
        for a, b in pairs:
            r = solve({"model": "ideal_clasp", "params": {"theta_A_deg": a, "theta_B_deg": b}})
            cs = r.contact_set
            line, = ax.plot(cs[:, 0], cs[:, 1], lw=1.8,
                            label=f"({a:g}, {b:g}) deg: tip gap {r.tip_gap:.3g} D")
            ax.fill(cs[:, 0], cs[:, 1], color=line.get_color(), alpha=0.06)
        ax.plot(0, 0, "k+", ms=12, mew=1.5)
        ax.annotate("apices s_A = s_B = 0:\nno contact (gap between the tips)", (0, 0),
                    xytext=(0.25, -0.35), fontsize=8, arrowprops={"arrowstyle": "->"})
        ax.set_title(f"{title}: contact line in the (s_A, s_B) plane", fontsize=10)
        ax.set_xlabel("s_A / D (arc length from the apex of A)")
        ax.set_ylabel("s_B / D (arc length from the apex of B)")
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7.5, loc="lower left")
    fig.suptitle("Curvilinear diamonds: each closed curve is the contact set; the interior, "
                 "around the apices, is the tip gap")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out
