"""Atlas over the opening angles: contact half-lengths and tip gap of the ideal clasp and the
maximal capstan tension ratio over (theta_A, theta_B) in [5, 175]^2, computed by resumable
sweeps and drawn as heat maps (``claspopt.reporting.figures.atlas``; also part of
`claspopt reproduce`).

Run from any directory:  python examples/atlas.py [OUTDIR] [--n N] [--quick]
(N x N grid, default 35; ``--quick``: a 3 x 3 grid, a smoke run)

Re-running resumes the sweeps: only missing points are computed.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from claspopt.reporting.figures import atlas

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("outdir", nargs="?", default="atlas", help="output directory")
    ap.add_argument("--n", type=int, default=35, help="grid points per angle")
    ap.add_argument("--quick", action="store_true", help="a 3 x 3 grid (smoke run)")
    args = ap.parse_args()
    print(atlas(Path(args.outdir), 3 if args.quick else args.n, progress=not args.quick))
