"""The ``claspopt`` command line.

``claspopt solve SCENE [--method M] [--set K=V ...] [--json]``
``claspopt describe SCENE [--method M] [--set K=V ...]``
``claspopt reproduce [--out DIR] [--quick] [--problems DIR]``
``claspopt sweep SCENE --grid KEY=START:STOP:N [...] --out FILE [--workers N] [--resume]``
``claspopt bench [--quick] [--out DIR] [--only NAME ...]``

Scene errors print one message and exit with status 2; failed solves exit with status 1.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from .result import SolverError
from .scene import SceneError, load_scene
from .sweep import SweepError

__all__ = ["main"]


def _scene_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("scene", help="path to a TOML scene")
    p.add_argument("--method", help="override the scene's method")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a param (KEY) or a method option (METHOD.OPTION)")


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="claspopt", description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("solve", help="solve one scene and print a summary")
    _scene_args(p)
    p.add_argument("--json", action="store_true", help="print exactly one JSON object")
    p.add_argument("--arrays", action="store_true", help="with --json: include the arrays")
    p = sub.add_parser("describe", help="print model, method, effects and every parameter")
    _scene_args(p)
    p = sub.add_parser("reproduce", help="the main job: solve and summarise the bundled scenes")
    p.add_argument("--out", default="claspopt-report", help="output directory")
    p.add_argument("--quick", action="store_true", help="a faster, coarser run")
    p.add_argument("--problems", default=None, help="directory of scenes (default: bundled)")
    p = sub.add_parser("sweep", help="evaluate a scene over a parameter grid (resumable)")
    p.add_argument("scene", help="path to a TOML scene")
    p.add_argument("--grid", action="append", required=True, metavar="KEY=START:STOP:N",
                   help="a param grid; several give their Cartesian product")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a param or METHOD.OPTION of the scene")
    p.add_argument("--method", help="override the scene's method")
    p.add_argument("--out", required=True, help="CSV file, appended row by row")
    p.add_argument("--workers", type=int, default=None, help="local processes (default: all)")
    p.add_argument("--dask", metavar="ADDRESS", default=None,
                   help="run on a Dask distributed scheduler at ADDRESS")
    p.add_argument("--resume", action="store_true", help="complete an interrupted sweep")
    p.add_argument("--retry-failed", action="store_true", help="with --resume: re-run failures")
    p = sub.add_parser("bench", help="accuracy versus wall time against baselines")
    p.add_argument("--quick", action="store_true", help="fewer repetitions")
    p.add_argument("--out", default="claspopt-bench", help="output directory")
    p.add_argument("--only", action="append", default=[], help="run only these benchmarks")
    return ap


def _sweep(args: argparse.Namespace) -> int:
    from .sweep import parse_grid, run_sweep

    scene = load_scene(args.scene, overrides=args.overrides, method=args.method)
    grids = [parse_grid(g) for g in args.grid]
    if args.dask:
        from distributed import Client

        with Client(args.dask) as client:
            path = run_sweep(scene, grids, args.out, executor=client.get_executor(),
                             resume=args.resume, retry_failed=args.retry_failed)
    else:
        path = run_sweep(scene, grids, args.out, workers=args.workers, resume=args.resume,
                         retry_failed=args.retry_failed)
    print(f"sweep written to {path}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    args = _parser().parse_args(argv)
    try:
        if args.command in ("solve", "describe"):
            scene = load_scene(args.scene, overrides=args.overrides, method=args.method)
            if args.command == "describe":
                print(scene.describe())
                return 0
            from .api import solve

            res = solve(scene, throw=False)
            if args.json:
                print(json.dumps(res.to_dict(arrays=args.arrays), allow_nan=False))
            else:
                print(res.summary())
            return 0 if res.success else 1
        if args.command == "reproduce":
            from .reporting.reproduce import reproduce

            return reproduce(Path(args.out), quick=args.quick,
                             problems=Path(args.problems) if args.problems else None)
        if args.command == "sweep":
            return _sweep(args)
        if args.command == "bench":
            from .reporting.bench import run_bench

            return run_bench(Path(args.out), quick=args.quick, only=args.only)
    except SceneError as exc:
        print(f"claspopt: scene error: {exc}", file=sys.stderr)
        return 2
    except SweepError as exc:
        print(f"claspopt: sweep error: {exc}", file=sys.stderr)
        return 2
    except SolverError as exc:
        print(f"claspopt: solver error [{exc.status}]: {exc}", file=sys.stderr)
        return 1
    return 2
