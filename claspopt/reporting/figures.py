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

from ..api import solve  # noqa: E402
from ..result import Result  # noqa: E402

__all__ = ["tube_surface", "clasp_3d", "contact_diamonds", "capstan_example", "atlas",
           "rod_curves"]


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


CAPSTAN_EXAMPLE = {"model": "capstan", "effects": ["friction", "groove", "finite_radius"],
                   "params": {"theta_A_deg": 46.5, "theta_B_deg": 27.0, "mu": 0.32,
                              "alpha": 0.5}}


def capstan_example(out: Path, shoot: Result | None = None, ocp: Result | None = None) -> Path:
    """The capstan example of SI Sec. 4.F (theta = 46.5, 27 deg, mu = 0.32, alpha = 1/2):
    kappa(s) and beta(s) along the flexible tube, maximal tension growth, saturation, and the
    line pressure for the frictionless and the frictional case with the lift-off delta."""
    if shoot is None:
        shoot = solve({**CAPSTAN_EXAMPLE, "method": "shooting"})
    if ocp is None:
        ocp = solve({**CAPSTAN_EXAMPLE, "method": "ocp",
                     "options": {"ocp": {"intervals": 32, "degree": 3}}})
    s, L = shoot.s, shoot.contact_length
    fig, ax = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    ax[0, 0].plot(s, shoot.curvature, "k")
    ax[0, 0].set_ylabel(r"curvature $\kappa D$")
    ax[0, 0].set_title("(a) contact geometry of the flexible tube")
    b = ax[0, 0].twinx()
    b.plot(s, np.degrees(shoot.beta), "C2--")
    b.set_ylabel(r"groove angle $\beta$ (deg)", color="C2")
    ax[0, 1].plot(s, shoot.tension, "k", label="shooting (saturated IVP)")
    ax[0, 1].plot(ocp.s, ocp.tension, "C3.", ms=3, label="OCP (collocation points)")
    ax[0, 1].axhline(shoot.tension_ratio_alpha0, color="C0", ls=":",
                     label=r"$\alpha\to0$ grooved: $e^{\mu\int\kappa\sec(\beta/2)}$")
    ax[0, 1].axhline(shoot.tension_ratio_classic, color="C1", ls=":",
                     label=r"classic $e^{\mu\phi}$")
    ax[0, 1].set_ylabel(r"tension $T/T_0$")
    ax[0, 1].set_title("(b) maximal tension growth")
    ax[0, 1].legend(fontsize=8, loc="center left")
    ax[1, 0].plot(s, shoot.shear, "k", label=r"$S$ shooting")
    ax[1, 0].plot(ocp.s, ocp.shear, "C3.", ms=3, label=r"$S$ OCP")
    ax[1, 0].plot(ocp.s, 0.32 * ocp.pressure, "C0x", ms=3, label=r"$\mu P$ OCP")
    ax[1, 0].set_ylabel(r"shear $S$ (units $T_0/D$)")
    ax[1, 0].set_xlabel(r"arc length $s/D$ (touch-down 0, lift-off $L$)")
    ax[1, 0].set_title("(c) friction saturates: S = mu P")
    ax[1, 0].legend(fontsize=8)
    ax[1, 1].plot(s, shoot.curvature * 1.0, "C0", label=r"frictionless $P=\kappa T_0$")
    ax[1, 1].plot(s, shoot.pressure, "k", label="frictional, shooting")
    ax[1, 1].plot(ocp.s, ocp.pressure, "C3.", ms=3, label="frictional, OCP")
    top = 1.1 * max(shoot.curvature.max(), shoot.pressure.max())
    ax[1, 1].vlines(L, 0, top, color="C3", lw=2.5)
    ax[1, 1].annotate(f"lift-off delta,\nweight {ocp.liftoff_delta_weight:.4f} $T_0$",
                      (L, 0.8 * top), xytext=(L - 0.95, 0.8 * top), fontsize=8,
                      arrowprops={"arrowstyle": "->"})
    ax[1, 1].set_ylim(0, top)
    ax[1, 1].set_ylabel(r"line pressure $P$ (units $T_0/D$)")
    ax[1, 1].set_xlabel(r"arc length $s/D$")
    ax[1, 1].set_title("(d) pressure: zero at touch-down, delta at lift-off")
    ax[1, 1].legend(fontsize=8, loc="upper left")
    fig.suptitle(r"capstan, $\theta_A=46.5^\circ$, $\theta_B=27^\circ$, $\mu=0.32$, "
                 r"$\alpha=1/2$: $T(L)/T_0$ = " + f"{shoot.tension_liftoff:.6f}")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


# the sweep-based figures live in their own modules (re-exported: examples import them here)
from .figures_atlas import atlas  # noqa: E402
from .figures_rod import rod_curves  # noqa: E402
