"""The ideal clasp figures: 3D clasp and contact diamonds (also made by `claspopt reproduce`).

Run:  python examples/clasp_figures.py [OUTDIR]
"""

from __future__ import annotations

import sys
from pathlib import Path

from claspopt import solve
from claspopt.reporting import figures

out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
out.mkdir(parents=True, exist_ok=True)
print(figures.clasp_3d(out / "fig_clasp_3d.png"))
print(figures.contact_diamonds(out / "fig_contact_diamonds.png"))
r = solve("problems/clasp_friction_example.toml")
print(f"friction example: contact length {r.contact_length_A:.6f} D, T_B/T_A = "
      f"{r.tension_ratio:.6f}, tip gap {r.tip_gap:.6f} D")
