"""Resumable parameter sweeps through the ``concurrent.futures.Executor`` interface.

A sweep evaluates one scene over the Cartesian product of parameter grids. Points are
dispatched to any ``Executor`` (local processes by default; a Dask cluster through
``distributed.Client(...).get_executor()``), and each finished point is appended to a CSV file
at once, so an interrupted sweep loses only the points in flight. ``resume=True`` reads the
file back and evaluates only the points that are missing; failed points are rows too (their
``status`` and ``message`` are recorded), so they are not re-run unless ``retry_failed``.

The package: :mod:`.grid` (grids, validation, lazy points), :mod:`.store` (rows, sidecar,
lock, damaged lines, Parquet) and :mod:`.run` (dispatch to an executor).

A sidecar ``FILE.meta.json`` records the scene and the grid; resuming with another scene or
grid is refused (:class:`SweepError`, an ``OSError``: file problems are not scene errors).
The header is the union of the columns of all rows: a column that only a later row has is
added to the header when that row arrives (the file is rewritten once), never dropped.
"""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence
from typing import Any

from .grid import MAX_POINTS, Grid, check_grids, iter_points, n_points, parse_grid, sweep_points
from .run import evaluate_point, run_sweep, worker_executor
from .store import STATUS_COLUMNS, SweepError, read_sweep
from .store import RowWriter as _RowWriter

__all__ = ["Grid", "parse_grid", "sweep_points", "iter_points", "n_points", "check_grids",
           "run_sweep", "read_sweep", "evaluate_point", "worker_executor", "SweepError",
           "STATUS_COLUMNS", "MAX_POINTS", "to_markdown", "_RowWriter"]


def to_markdown(rows: Sequence[Mapping[str, Any]], columns: Sequence[str]) -> str:
    """A Markdown table of some columns of a sweep (for reports)."""
    buf = io.StringIO()
    buf.write("| " + " | ".join(columns) + " |\n|" + "---|" * len(columns) + "\n")
    for r in rows:
        cells = [f"{r[c]:.6g}" if isinstance(r.get(c), float) else str(r.get(c, ""))
                 for c in columns]
        buf.write("| " + " | ".join(cells) + " |\n")
    return buf.getvalue()
