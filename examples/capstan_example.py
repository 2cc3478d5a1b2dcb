"""The frictional tubular capstan of SI Sec. 4.E-4.F (Fig. S5): paper example by both methods.

Solves theta_A = 46.5 deg, theta_B = 27 deg, mu = 0.32, alpha = 1/2 by shooting of the
saturated IVP and by the maximal-tension OCP (which is not told about saturation or where the
Dirac deltas go), prints the headline numbers and draws kappa, beta, T, S and P along the
contact, with the lift-off delta as a vertical line.

Usage::

    PYTHONPATH=. python examples/capstan_example.py [OUT.png]
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from claspopt import solve  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def main(out: Path) -> None:
    shoot = solve(ROOT / "problems" / "capstan_example.toml")
    ocp = solve(ROOT / "problems" / "capstan_example_ocp.toml")
    keys = ("tension_liftoff", "shear_liftoff", "liftoff_delta_weight", "pressure_touchdown",
            "touchdown_delta_weight", "max_interior_impulse", "contact_length",
            "tension_ratio_alpha0", "tension_ratio_classic")
    print(f"{'':26s} {'shooting':>16s} {'ocp':>16s}")
    for k in keys:
        print(f"{k:26s} {shoot.values[k]:16.10g} {ocp.values[k]:16.10g}")
    print(f"{'complementarity_residual':26s} {'':16s} {ocp.complementarity_residual:16.3g}")
    print(f"relative difference of tension_liftoff: "
          f"{ocp.tension_liftoff / shoot.tension_liftoff - 1:.2e}")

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
    print(f"figure: {out}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("capstan_example.png"))
