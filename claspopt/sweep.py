"""Resumable parameter sweeps through the ``concurrent.futures.Executor`` interface.

A sweep evaluates one scene over the Cartesian product of parameter grids. Points are
dispatched to any ``Executor`` (local processes by default; a Dask cluster through
``distributed.Client(...).get_executor()``), and each finished point is appended to a CSV file
at once, so an interrupted sweep loses only the points in flight. ``resume=True`` reads the
file back and evaluates only the points that are missing; failed points are rows too (their
``status`` and ``message`` are recorded), so they are not re-run unless ``retry_failed``.

A sidecar ``FILE.meta.json`` records the scene and the grid; resuming with another scene or
grid is refused (:class:`SweepError`, an ``OSError``: file problems are not scene errors).
The header is the union of the columns of all rows: a column that only a later row has is
added to the header when that row arrives (the file is rewritten once), never dropped.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from .scene import Scene, SceneError, load_scene

__all__ = ["Grid", "parse_grid", "sweep_points", "run_sweep", "read_sweep", "evaluate_point",
           "SweepError"]

STATUS_COLUMNS = ("point", "success", "status", "message", "wall_time_s")


class SweepError(OSError):
    """A sweep's output file cannot be used: it exists without ``resume``, or it was written
    for another scene or grid. (A bad grid or scene is a :class:`SceneError`.)"""


class _RowWriter:
    """Appends sweep rows to a CSV file whose header is the union of the columns seen so far.

    The header grows when a row brings a column the file does not have yet (the value columns
    of a model can depend on the point: the rod's ``lambda1`` exists only for admissible
    arcs): the file is then rewritten once with the extended header (to a temporary file,
    then atomically replaced), so no later column is ever dropped.
    """

    def __init__(self, path: Path, header: list[str] | None, leading: Sequence[str]):
        self.path = path
        self.leading = list(leading)  # status columns and grid keys, always first
        self.fields: list[str] | None = header
        self.fh = open(path, "a", newline="")

    def write(self, rows: Sequence[Mapping[str, Any]]) -> None:
        """Append rows (extending the header first if they bring new columns) and flush."""
        new = [k for r in rows for k in r if self.fields is None or k not in self.fields]
        if self.fields is None or new:
            self._extend(list(dict.fromkeys(new)))
        writer = csv.DictWriter(self.fh, fieldnames=self.fields)
        writer.writerows(rows)
        self.fh.flush()

    def _extend(self, new: list[str]) -> None:
        if self.fields is None:
            self.fields = self.leading + [k for k in new if k not in self.leading]
            csv.DictWriter(self.fh, fieldnames=self.fields).writeheader()
            return
        self.fields = self.fields + new
        self.fh.close()
        with open(self.path, newline="") as fh:
            old = list(csv.DictReader(fh))
        tmp = self.path.with_name(self.path.name + ".tmp")
        with open(tmp, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=self.fields)
            w.writeheader()
            w.writerows(old)
        os.replace(tmp, self.path)
        self.fh = open(self.path, "a", newline="")

    def close(self) -> None:
        self.fh.close()


@dataclass(frozen=True)
class Grid:
    """``num`` values of param ``key`` from ``start`` to ``stop`` (inclusive, linear)."""

    key: str
    start: float
    stop: float
    num: int

    def values(self) -> np.ndarray:
        return np.linspace(self.start, self.stop, self.num)


def parse_grid(text: str) -> Grid:
    """Parse ``KEY=START:STOP:N`` (the CLI's ``--grid``)."""
    try:
        key, rng = text.split("=", 1)
        start, stop, num = rng.split(":")
        grid = Grid(key.strip(), float(start), float(stop), int(num))
    except ValueError:
        raise SceneError(f"--grid: got {text!r}, expected KEY=START:STOP:N, "
                         "e.g. theta_A_deg=5:175:35") from None
    if grid.num < 1:
        raise SceneError(f"--grid: N = {grid.num} in {text!r} must be >= 1")
    return grid


def sweep_points(grids: Sequence[Grid]) -> list[dict[str, float]]:
    """The Cartesian product of the grids, in a fixed order (the last grid varies fastest)."""
    keys = [g.key for g in grids]
    if len(set(keys)) != len(keys):
        raise SceneError(f"--grid: a key appears twice in {keys}")
    return [dict(zip(keys, map(float, vals), strict=True))
            for vals in itertools.product(*(g.values() for g in grids))]


def _scene_data(scene: Scene | str | Path | Mapping[str, Any],
                grids: Sequence[Grid]) -> dict[str, Any]:
    """The scene as plain data (picklable, JSON-able), validated, with the grid keys checked
    against the model's params before anything runs."""
    sc = scene if isinstance(scene, Scene) else load_scene(scene)
    for g in grids:
        sc.spec.param(g.key)  # SceneError naming the key, with a close match
    return sc.to_dict(defaults=False)


def evaluate_point(scene: Mapping[str, Any], index: int, overrides: Mapping[str, Any]
                   ) -> dict[str, Any]:
    """Solve one sweep point; never raises for a failed solve (the row records it)."""
    from .api import solve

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


def read_sweep(path: str | Path) -> list[dict[str, Any]]:
    """Read a sweep CSV back (numbers as floats, ``success`` as bool)."""
    rows = []
    with open(path, newline="") as fh:
        for r in csv.DictReader(fh):
            out: dict[str, Any] = {}
            for k, v in r.items():
                if k == "success":
                    out[k] = v == "True"
                elif k in ("status", "message"):
                    out[k] = v
                elif k == "point":
                    out[k] = int(v)
                else:
                    try:
                        out[k] = float(v) if v != "" else math.nan
                    except ValueError:
                        out[k] = v
            rows.append(out)
    return rows


def _repair_tail(path: Path) -> None:
    """Drop a partly written last line (a sweep killed in the middle of a write)."""
    data = path.read_bytes()
    if data and not data.endswith(b"\n"):
        path.write_bytes(data[: data.rfind(b"\n") + 1])


def run_sweep(
    scene: Scene | str | Path | Mapping[str, Any],
    grids: Sequence[Grid],
    out: str | Path,
    *,
    workers: int | None = None,
    executor: Executor | None = None,
    resume: bool = False,
    retry_failed: bool = False,
    progress: bool = True,
    extra_columns: Iterable[str] = (),
) -> Path:
    """Evaluate ``scene`` over the grid and append one CSV row per finished point.

    Parameters
    ----------
    scene:
        Scene, scene path or mapping; each point overrides the grid's params.
    grids:
        The grids (see :func:`parse_grid`).
    out:
        CSV file. Must not exist unless ``resume``.
    workers:
        Processes of the default ``ProcessPoolExecutor`` (default: CPU count).
    executor:
        Any ``concurrent.futures.Executor``, e.g. ``distributed.Client(addr).get_executor()``;
        it is not shut down here.
    resume:
        Evaluate only the points missing from ``out``.
    retry_failed:
        With ``resume``: also re-run the points recorded as failed (their rows are replaced).
    extra_columns:
        Value columns to reserve in the header from the start (any column a later row brings
        is added to the header then; none is dropped).

    Returns
    -------
    Path
        The CSV file.

    Raises
    ------
    SceneError
        The scene or a grid key is invalid (before anything runs).
    SweepError
        ``out`` exists without ``resume``, or was written for another scene or grid.
    """
    out = Path(out)
    data = _scene_data(scene, grids)
    points = sweep_points(grids)
    meta = {"scene": data, "grids": [g.__dict__ for g in grids], "n_points": len(points)}
    header, done = _open_output(out, meta, resume, retry_failed)
    todo = [(i, p) for i, p in enumerate(points) if i not in done]
    if not todo:
        return out
    leading = [*STATUS_COLUMNS, *(g.key for g in grids), *extra_columns]
    own = executor is None
    if own:
        executor = ProcessPoolExecutor(max_workers=workers or os.cpu_count())
    assert executor is not None
    writer = _RowWriter(out, header, leading)
    try:
        futures: dict[Future, int] = {
            executor.submit(evaluate_point, data, i, p): i for i, p in todo}
        with tqdm(total=len(points), initial=len(points) - len(todo), desc="sweep",
                  unit="pt", disable=not progress) as bar:
            for fut in as_completed(futures):
                writer.write([fut.result()])
                bar.update()
    finally:
        writer.close()
        if own:
            executor.shutdown(wait=True, cancel_futures=True)
    return out


def _open_output(out: Path, meta: dict[str, Any], resume: bool, retry_failed: bool
                 ) -> tuple[list[str] | None, set[int]]:
    """Check (or create) the output and its sidecar; return the existing header (``None`` for
    a new file) and the points already done."""
    meta_path = out.with_name(out.name + ".meta.json")
    if not out.exists():
        out.parent.mkdir(parents=True, exist_ok=True)
        meta_path.write_text(json.dumps(meta, indent=1))
        return None, set()
    if not resume:
        raise SweepError(f"--out: {str(out)!r} exists; pass --resume to complete it")
    if meta_path.exists() and json.loads(meta_path.read_text()) != meta:
        raise SweepError(f"--resume: {str(out)!r} was written for another scene or grid "
                         f"(see {meta_path.name})")
    _repair_tail(out)
    with open(out, newline="") as fh:
        raw = list(csv.reader(fh))
    if not raw:
        return None, set()
    header = raw[0]
    ok_col, pt_col = header.index("success"), header.index("point")
    if retry_failed:  # drop the failed rows; they are evaluated again
        raw = [header] + [r for r in raw[1:] if r[ok_col] == "True"]
        with open(out, "w", newline="") as fh:
            csv.writer(fh).writerows(raw)
    return header, {int(r[pt_col]) for r in raw[1:]}


def to_markdown(rows: Sequence[Mapping[str, Any]], columns: Sequence[str]) -> str:
    """A Markdown table of some columns of a sweep (for reports)."""
    buf = io.StringIO()
    buf.write("| " + " | ".join(columns) + " |\n|" + "---|" * len(columns) + "\n")
    for r in rows:
        cells = [f"{r[c]:.6g}" if isinstance(r.get(c), float) else str(r.get(c, ""))
                 for c in columns]
        buf.write("| " + " | ".join(cells) + " |\n")
    return buf.getvalue()
