"""The ``claspopt`` command line.

``claspopt solve SCENE [--method M] [--set K=V ...] [--json]``  (SCENE: a path or a bundled name)
``claspopt list``  (the bundled scenes with their descriptions)
``claspopt describe SCENE [--method M] [--set K=V ...]``
``claspopt reproduce [--out DIR] [--quick | --full] [--jobs N] [--problems DIR]``
``claspopt sweep SCENE --grid KEY=START:STOP:N [...] --out FILE [--workers N] [--resume]``
``claspopt bench [--quick] [--out DIR] [--only NAME ...]``

Scene errors print one message and exit with status 2; failed solves exit with status 1.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Sequence
from pathlib import Path

from .result import SolverError
from .scene import SceneError, load_scene
from .sweep import SweepError

__all__ = ["main"]


def _scene_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("scene", help="path to a TOML scene, or the name of a bundled scene "
                   "(e.g. clasp_friction_example; see claspopt list)")
    p.add_argument("--method", help="override the scene's method")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a param (KEY) or a method option (METHOD.OPTION)")


def _parser() -> argparse.ArgumentParser:
    from . import __version__

    ap = argparse.ArgumentParser(prog="claspopt", description=__doc__.split("\n\n")[0])
    ap.add_argument("--version", action="version", version=f"claspopt {__version__}")
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("solve", help="solve one scene and print a summary")
    _scene_args(p)
    p.add_argument("--json", action="store_true", help="print exactly one JSON object")
    p.add_argument("--arrays", action="store_true", help="with --json: include the arrays")
    p = sub.add_parser("describe", help="print model, method, effects and every parameter")
    _scene_args(p)
    sub.add_parser("list", help="print the bundled scenes with their descriptions")
    p = sub.add_parser("reproduce", help="the main job: solve and summarise the bundled scenes")
    p.add_argument("--out", default="claspopt-report", help="output directory")
    level = p.add_mutually_exclusive_group()
    level.add_argument("--quick", action="store_true", help="a faster, coarser run")
    level.add_argument("--full", action="store_true",
                       help="also the scenes of tier full and the models' full grids (the "
                            "elastic clasp's five effect sets): about half an hour on 2 cores")
    p.add_argument("--jobs", type=int, default=None,
                   help="worker processes (default: one per core; 1: all in this process)")
    p.add_argument("--problems", default=None, help="directory of scenes (default: bundled)")
    p = sub.add_parser("sweep", help="evaluate a scene over a parameter grid (resumable)")
    p.add_argument("scene", help="path to a TOML scene or a bundled name")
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
    p.add_argument("--force", action="store_true",
                   help="run a grid of more than a million points")
    p = sub.add_parser("bench", help="accuracy versus wall time against baselines")
    p.add_argument("--quick", action="store_true", help="fewer repetitions")
    p.add_argument("--out", default="claspopt-bench", help="output directory")
    p.add_argument("--only", action="append", default=[], help="run only these benchmarks")
    return ap


class UsageError(ValueError):
    """A command-line argument is unusable (exit status 2, one line, no traceback)."""


def _output_dir(path: str, flag: str = "--out") -> Path:
    """An output directory that exists (created if needed) and is writable, checked before
    any work starts."""
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise UsageError(f"{flag}: {path!r} is a file; expected a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"{flag}: cannot create {path!r}: {exc.strerror or exc}") from None
    if not os.access(out, os.W_OK | os.X_OK):
        raise UsageError(f"{flag}: {path!r} is not writable")
    return out


def _dask_executor(address: str, timeout: float = 10.0):
    """A Dask client for ``--dask ADDRESS``; one-line errors for a missing extra, a malformed
    address or an unreachable scheduler."""
    try:
        from distributed import Client
    except ModuleNotFoundError:
        raise UsageError("--dask needs the distributed package; install the extra: "
                         "pip install 'claspopt[dask]'") from None
    try:
        return Client(address, timeout=timeout)
    except (ValueError, TypeError) as exc:
        raise UsageError(f"--dask: {address!r} is not a scheduler address "
                         f"(e.g. tcp://host:8786): {exc}") from None
    except (OSError, TimeoutError) as exc:
        raise UsageError(f"--dask: no scheduler reachable at {address!r} within "
                         f"{timeout:g} s ({type(exc).__name__})") from None


def _sweep(args: argparse.Namespace) -> int:
    from .sweep import parse_grid, run_sweep

    scene = load_scene(args.scene, overrides=args.overrides, method=args.method)
    grids = [parse_grid(g) for g in args.grid]
    common = {"resume": args.resume, "retry_failed": args.retry_failed, "force": args.force}
    if args.dask:
        with _dask_executor(args.dask) as client:
            path = run_sweep(scene, grids, args.out, executor=client.get_executor(), **common)
    else:
        path = run_sweep(scene, grids, args.out, workers=args.workers, **common)
    print(f"sweep written to {path}")
    return 0


def _solve(args: argparse.Namespace) -> int:
    scene = load_scene(args.scene, overrides=args.overrides, method=args.method)
    if args.command == "describe":
        print(scene.describe())
        return 0
    from .api import solve

    res = solve(scene, throw=False)  # always a Result: a failed solve is one too
    if args.json:
        print(json.dumps(res.to_dict(arrays=args.arrays), allow_nan=False))
    else:
        print(res.summary())
    return 0 if res.success else 1


def _list() -> int:
    from .scene import bundled_scenes, read_scene_file

    scenes = bundled_scenes()
    width = max(map(len, scenes))
    for name, path in scenes.items():
        data = read_scene_file(path)
        tier = {"full": "[tier full: reproduce --full] ",
                "default": "[tier default: not in --quick] "}.get(data.get("tier"), "")
        print(f"{name:<{width}}  {tier}{data.get('description', '')}")
    return 0


def _run(args: argparse.Namespace) -> int:
    if args.command in ("solve", "describe"):
        return _solve(args)
    if args.command == "list":
        return _list()
    if args.command == "reproduce":
        from .reporting.reproduce import reproduce

        if args.jobs is not None and args.jobs < 1:
            raise UsageError(f"--jobs: got {args.jobs}, expected a positive integer")
        return reproduce(_output_dir(args.out), quick=args.quick, jobs=args.jobs,
                         problems=Path(args.problems) if args.problems else None,
                         full=args.full)
    if args.command == "sweep":
        return _sweep(args)
    from .reporting.bench import run_bench

    return run_bench(_output_dir(args.out), quick=args.quick, only=args.only)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (0 success, 1 failed solve, 2 invalid
    scene or arguments)."""
    args = _parser().parse_args(argv)
    try:
        return _run(args)
    except SceneError as exc:
        print(f"claspopt: scene error: {exc}", file=sys.stderr)
    except (SweepError, UsageError) as exc:
        print(f"claspopt: {'sweep error' if isinstance(exc, SweepError) else 'error'}: "
              f"{exc}", file=sys.stderr)
    except SolverError as exc:
        print(f"claspopt: solver error [{exc.status}]: {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # e.g. `claspopt describe X | head`: the reader left; no noise
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 1
    return 2
