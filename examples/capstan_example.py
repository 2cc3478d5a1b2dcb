"""The frictional tubular capstan of SI Sec. 4.E-4.F (Fig. S5): paper example by both methods.

Solves theta_A = 46.5 deg, theta_B = 27 deg, mu = 0.32, alpha = 1/2 by shooting of the
saturated IVP and by the maximal-tension OCP (which is not told about saturation or where the
Dirac deltas go), prints the headline numbers and draws kappa, beta, T, S and P along the
contact, with the lift-off delta as a vertical line.

Usage (from any directory; the scenes are the bundled ``capstan_example`` and
``capstan_example_ocp``)::

    python examples/capstan_example.py [OUT.png] [--quick]

``--quick`` is accepted for symmetry with the other examples and changes nothing: the OCP's
two-mesh self-check refuses coarser meshes than the scene's 32 intervals for this example
(on 24 intervals P(0+) still moves by more than 0.01 T0/D between meshes).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from claspopt import load_scene, solve
from claspopt.reporting import figures  # noqa: E402


def main(out: Path, quick: bool = False) -> None:
    shoot = solve("capstan_example")
    ocp = solve(load_scene("capstan_example_ocp"))
    keys = ("tension_liftoff", "shear_liftoff", "liftoff_delta_weight", "pressure_touchdown",
            "touchdown_delta_weight", "max_interior_impulse", "contact_length",
            "tension_ratio_alpha0", "tension_ratio_classic")
    print(f"{'':26s} {'shooting':>16s} {'ocp':>16s}")
    for k in keys:
        print(f"{k:26s} {shoot.values[k]:16.10g} {ocp.values[k]:16.10g}")
    print(f"{'complementarity_residual':26s} {'':16s} {ocp.complementarity_residual:16.3g}")
    print(f"relative difference of tension_liftoff: "
          f"{ocp.tension_liftoff / shoot.tension_liftoff - 1:.2e}")

    print(f"figure: {figures.capstan_example(out, shoot, ocp)}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", nargs="?", default="capstan_example.png", help="output PNG")
    ap.add_argument("--quick", action="store_true", help="a coarser OCP (smoke run)")
    args = ap.parse_args()
    main(Path(args.out), args.quick)
