"""The ideal clasp figures: 3D clasp and contact diamonds (also made by `claspopt reproduce`),
and the friction example of SI Sec. 4.F (the bundled scene ``clasp_friction_example``).

Run from any directory:  python examples/clasp_figures.py [OUTDIR] [--quick]
(``--quick``: the 3D clasp of the paper's example only, no contact diamonds)
"""

from __future__ import annotations

import argparse
from pathlib import Path

from claspopt import solve
from claspopt.reporting import figures

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("outdir", nargs="?", default=".", help="output directory")
    ap.add_argument("--quick", action="store_true", help="one 3D case, no diamonds")
    args = ap.parse_args()
    out = Path(args.outdir)
    out.mkdir(parents=True, exist_ok=True)
    if args.quick:
        print(figures.clasp_3d(out / "fig_clasp_3d.png", cases=((46.5, 27.0),)))
    else:
        print(figures.clasp_3d(out / "fig_clasp_3d.png"))
        print(figures.contact_diamonds(out / "fig_contact_diamonds.png"))
    r = solve("clasp_friction_example")  # a bundled scene, found by name from any directory
    print(f"friction example: contact length {r.contact_length_A:.6f} D, T_B/T_A = "
          f"{r.tension_ratio:.6f}, tip gap {r.tip_gap:.6f} D")
