"""Running a sweep: points to an ``Executor``, rows to the file as they finish."""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time
from collections.abc import Iterable, Iterator, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, wait
from pathlib import Path
from typing import Any

from tqdm import tqdm

from ..scene import Scene, SceneError, load_scene
from ..spec import show
from .batched import batch_supported, dispatch_batch
from .grid import Grid, check_grids, iter_points, n_points
from .store import (
    STATUS_COLUMNS,
    OutputLock,
    RowWriter,
    prepare_output,
    require_pyarrow,
    write_parquet,
)

__all__ = ["run_sweep", "evaluate_point", "worker_executor"]


def evaluate_point(scene: Mapping[str, Any], index: int, overrides: Mapping[str, Any]
                   ) -> dict[str, Any]:
    """Solve one sweep point; never raises for a failed solve (the row records it)."""
    from ..api import solve

    row: dict[str, Any] = {"point": index, **overrides}
    try:
        res = solve(load_scene(scene, **overrides), throw=False)
    except Exception as exc:  # a failed point is a row, not a lost point
        row.update(success=False, status=type(exc).__name__, message=str(exc),
                   wall_time_s=float("nan"))
        return row
    d = res.to_dict()
    row.update(success=d["success"], status=d["status"], message=d["message"],
               wall_time_s=d["wall_time_s"])
    for k, v in res.values.items():
        if isinstance(v, bool | int | float | str) and k not in row:
            row[k] = v
    return row


def _die_with_parent(parent: int) -> None:
    """Worker initializer: end this worker when the sweep that started it dies (SIGKILL
    included), so no orphan keeps computing. Linux delivers SIGKILL on the parent's death
    (``prctl(PR_SET_PDEATHSIG)``); elsewhere, and as a second line, a thread polls the
    parent's PID."""
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
        except OSError:
            pass
    if os.getppid() != parent:  # the parent died before the prctl took effect
        os._exit(1)

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, daemon=True, name="claspopt-parent-watch").start()


def worker_executor(workers: int | None) -> ProcessPoolExecutor:
    """The default executor: local processes that end with the sweep that started them."""
    if workers is not None and (not isinstance(workers, int) or isinstance(workers, bool)
                                or workers < 1):
        raise SceneError(f"--workers: got {show(workers)}, expected a positive integer "
                         f"(this machine has {os.cpu_count()} cores)")
    return ProcessPoolExecutor(max_workers=workers or os.cpu_count(),
                               initializer=_die_with_parent, initargs=(os.getpid(),))


def _scene_of(scene: Scene | str | Path | Mapping[str, Any]) -> Scene:
    return scene if isinstance(scene, Scene) else load_scene(scene)


def run_sweep(
    scene: Scene | str | Path | Mapping[str, Any],
    grids: Sequence[Grid | str],
    out: str | Path,
    *,
    workers: int | None = None,
    executor: Executor | None = None,
    resume: bool = False,
    retry_failed: bool = False,
    progress: bool = True,
    extra_columns: Iterable[str] = (),
    force: bool = False,
    batch: bool | None = None,
) -> Path:
    """Evaluate ``scene`` over the grid and append one CSV row per finished point.

    Parameters
    ----------
    scene:
        Scene, scene path or mapping; each point overrides the grid's params.
    grids:
        The grids (:class:`Grid` or ``"KEY=START:STOP:N"`` strings, see ``parse_grid``).
    out:
        CSV file (or ``.parquet``: the rows are kept in ``FILE.csv`` beside it and converted
        at the end; needs the ``parquet`` extra). Must not exist unless ``resume``.
    workers:
        Processes of the default ``ProcessPoolExecutor`` (default: CPU count); they end when
        the sweep's process dies.
    executor:
        Any ``concurrent.futures.Executor``, e.g. ``distributed.Client(addr).get_executor()``;
        it is not shut down here.
    resume:
        Evaluate only the points missing from ``out`` (damaged lines are set aside in
        ``FILE.rejected`` and their points evaluated again).
    retry_failed:
        With ``resume``: also re-run the points recorded as failed (their rows are replaced).
    extra_columns:
        Value columns to reserve in the header from the start (any column a later row brings
        is added to the header then; none is dropped).
    force:
        Run a grid of more than ``MAX_POINTS`` points.
    batch:
        Evaluate blocks of points vectorised in this process (:mod:`claspopt.sweep.batched`)
        instead of one solve per point. Default: when no ``executor`` is given and the scene
        supports it (ideal clasp shooting with ``arrays = false``); ``False``: never.

    Returns
    -------
    Path
        The output file.

    Raises
    ------
    SceneError
        The scene, a grid or ``workers`` is invalid (before anything runs).
    SweepError
        The output cannot be used (see :mod:`claspopt.sweep.store`).
    """
    from .grid import parse_grid

    out = Path(out)
    sc = _scene_of(scene)
    grids = [parse_grid(g) if isinstance(g, str) else g for g in grids]
    check_grids(sc, grids, force)
    data = sc.to_dict(defaults=False)
    total = n_points(grids)
    meta = {"scene": data, "grids": [g.__dict__ for g in grids], "n_points": total}
    rows_path = out.with_name(out.name + ".csv") if out.suffix == ".parquet" else out
    if out.suffix == ".parquet":
        require_pyarrow()  # a missing extra fails before anything runs
    use_batch = batch_supported(sc, grids) and executor is None and batch is not False
    own = executor is None and not use_batch
    if use_batch and workers is not None:
        worker_executor(workers).shutdown()  # the same check of --workers (no process starts)
    pool = worker_executor(workers) if own else executor
    try:
        with OutputLock(rows_path):
            header, done, note = prepare_output(rows_path, meta, resume, retry_failed, total)
            if note:
                print(f"claspopt: sweep: {note}", file=sys.stderr)
            todo = ((i, p) for i, p in enumerate(iter_points(grids)) if i not in done)
            leading = [*STATUS_COLUMNS, *(g.key for g in grids), *extra_columns]
            writer = RowWriter(rows_path, header, leading)
            if use_batch:
                dispatch_batch(sc, grids, todo, writer, total, len(done), progress)
            else:
                _dispatch(pool, data, todo, writer, total, len(done), progress)
    finally:
        if own:
            pool.shutdown(wait=True, cancel_futures=True)
    if out.suffix == ".parquet":
        write_parquet(rows_path, out)
    return out


def _dispatch(pool: Executor, data: dict[str, Any], todo: Iterator[tuple[int, dict]],
              writer: RowWriter, total: int, n_done: int, progress: bool) -> None:
    """Keep a bounded number of points in flight (a large grid is never submitted at once)
    and write each row as it finishes."""
    window = 4 * (getattr(pool, "_max_workers", None) or os.cpu_count() or 1)
    running: set[Future] = set()
    try:
        with tqdm(total=total, initial=n_done, desc="sweep", unit="pt",
                  disable=not progress) as bar:
            for i, p in todo:
                running.add(pool.submit(evaluate_point, data, i, p))
                if len(running) >= window:
                    finished, running = wait(running, return_when=FIRST_COMPLETED)
                    _write(finished, writer, bar)
            while running:
                finished, running = wait(running, return_when=FIRST_COMPLETED)
                _write(finished, writer, bar)
    finally:
        writer.close()


def _write(finished: set[Future], writer: RowWriter, bar: tqdm) -> None:
    rows = sorted((f.result() for f in finished), key=lambda r: r["point"])
    writer.write(rows)
    bar.update(len(rows))
