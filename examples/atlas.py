"""Atlas over the opening angles: contact half-lengths and tip gap of the ideal clasp and the
maximal capstan tension ratio over (theta_A, theta_B) in [5, 175]^2, computed by resumable
sweeps and drawn as heat maps (``claspopt.reporting.figures.atlas``; also part of
`claspopt reproduce`).

Run:  python examples/atlas.py [OUTDIR] [N]      (N x N grid, default 35)

Re-running resumes the sweeps: only missing points are computed.
"""

from __future__ import annotations

import sys
from pathlib import Path

from claspopt.reporting.figures import atlas

if __name__ == "__main__":
    outdir = Path(sys.argv[1] if len(sys.argv) > 1 else "atlas")
    print(atlas(outdir, int(sys.argv[2]) if len(sys.argv) > 2 else 35))
