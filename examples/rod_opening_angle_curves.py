"""Opening angle versus load for the rods of Fig. 2 (configurations 1-4), rod on a cylinder.

Usage::

    python examples/rod_opening_angle_curves.py [OUT_DIR]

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

import sys
from pathlib import Path

from claspopt.reporting.figures import rod_curves

if __name__ == "__main__":
    rod_curves(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("rod-curves"))
