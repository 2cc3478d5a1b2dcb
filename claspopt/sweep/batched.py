"""The batch path of a sweep: blocks of points through :func:`claspopt.solve_batch`.

Used by :func:`claspopt.sweep.run_sweep` instead of one solve per point when the scene is
evaluated vectorised (:func:`claspopt.batch.vectorised`) with scalar outputs only
(``arrays = false``: the grid diagnostics of the arrays are not in the batch) and every grid
key is a parameter. The rows have the columns of :func:`claspopt.sweep.evaluate_point` and
go through the same writer (same CSV, sidecar and lock); ``wall_time_s`` is the block's time
per point.
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Sequence
from typing import Any

from tqdm import tqdm

from ..result import Status
from ..scene import Scene
from .grid import Grid
from .store import RowWriter

__all__ = ["batch_supported", "dispatch_batch"]

#: points per call of solve_batch (rows are written after each block)
BLOCK = 4096


def batch_supported(scene: Scene, grids: Sequence[Grid]) -> bool:
    """True if the sweep of ``scene`` over ``grids`` can use the batch path."""
    from ..batch import vectorised

    opts = scene.method_options()
    return (vectorised(scene) and opts.get("arrays") is False
            and all(g.key in scene.params for g in grids))


def _rows(scene: Scene, block: list[tuple[int, dict]], keys: list[str]) -> list[dict]:
    from ..batch import solve_batch

    t0 = time.perf_counter()
    table = solve_batch(scene, **{k: [p[k] for _, p in block] for k in keys})
    per_point = (time.perf_counter() - t0) / len(block)
    # the columns of the point path: values only (closure_error, chebyshev_degree are stats)
    values = [k for k in table
              if k not in (*keys, "success", "status", "chebyshev_degree", "closure_error")]
    ok_msg = f"EQT shooting ({scene.method_options()['parametrisation']} parametrisation)"
    rows = []
    for j, (i, point) in enumerate(block):
        status = str(table["status"][j])
        success = bool(table["success"][j])
        row: dict[str, Any] = {"point": i, **point, "success": success, "status": status,
                               "message": ok_msg if success else Status(status).message,
                               "wall_time_s": per_point}
        if success:
            row.update({k: float(table[k][j]) for k in values})
        rows.append(row)
    return rows


def dispatch_batch(scene: Scene, grids: Sequence[Grid], todo: Iterator[tuple[int, dict]],
                   writer: RowWriter, total: int, n_done: int, progress: bool) -> None:
    """Evaluate the points of ``todo`` in blocks of :data:`BLOCK` and write their rows."""
    keys = [g.key for g in grids]
    try:
        with tqdm(total=total, initial=n_done, desc="sweep (batch)", unit="pt",
                  disable=not progress) as bar:
            block: list[tuple[int, dict]] = []
            for item in todo:
                block.append(item)
                if len(block) == BLOCK:
                    writer.write(_rows(scene, block, keys))
                    bar.update(len(block))
                    block = []
            if block:
                writer.write(_rows(scene, block, keys))
                bar.update(len(block))
    finally:
        writer.close()
