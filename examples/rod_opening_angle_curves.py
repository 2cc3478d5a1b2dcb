"""Opening angle versus load for the rods of Fig. 2 (configurations 1-4), rod on a cylinder.

Usage (from any directory)::

    python examples/rod_opening_angle_curves.py [OUT_DIR] [--quick]

``--quick`` follows each curve at 3 loads from f_z = 0.2 down to 0.02 (a smoke run) instead of
the full load range.

Writes into OUT_DIR (default ``rod-curves``), through
``claspopt.reporting.figures.rod_curves`` (also part of ``claspopt reproduce``):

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

import argparse
from pathlib import Path

import numpy as np

from claspopt.reporting.figures import rod_curves

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("outdir", nargs="?", default="rod-curves", help="output directory")
    ap.add_argument("--quick", action="store_true", help="3 loads per rod (smoke run)")
    args = ap.parse_args()
    # continuation runs from high load down, as in claspopt reproduce --quick
    loads = np.geomspace(0.2, 0.02, 3) if args.quick else None
    rod_curves(Path(args.outdir), loads=loads)
