"""Resumable parameter sweeps through the ``concurrent.futures.Executor`` interface.

A sweep evaluates one scene over the Cartesian product of parameter grids. Points are
dispatched to any ``Executor`` (local processes by default; a Dask cluster through
``distributed.Client(...).get_executor()``), and each finished point is appended to a CSV file
at once, so an interrupted sweep loses only the points in flight. ``resume=True`` reads the
file back and evaluates only the points that are missing; failed points are rows too (their
``status`` and ``message`` are recorded), so they are not re-run unless ``retry_failed``.

A sidecar ``FILE.meta.json`` records the scene and the grid; resuming with another scene or
grid is refused.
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

__all__ = ["Grid", "parse_grid", "sweep_points", "run_sweep", "read_sweep", "evaluate_point"]

STATUS_COLUMNS = ("point", "success", "status", "message", "wall_time_s")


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
        Value columns to reserve in the header besides those of the first solved point.

    Returns
    -------
    Path
        The CSV file.
    """
    out = Path(out)
    data = _scene_data(scene, grids)
    points = sweep_points(grids)
    meta = {"scene": data, "grids": [g.__dict__ for g in grids], "n_points": len(points)}
    meta_path = out.with_name(out.name + ".meta.json")
    done: set[int] = set()
    if out.exists():
        if not resume:
            raise SceneError(f"--out: {str(out)!r} exists; pass --resume to complete it")
        if meta_path.exists() and json.loads(meta_path.read_text()) != meta:
            raise SceneError(f"--resume: {str(out)!r} was written for another scene or grid "
                             f"(see {meta_path.name})")
        _repair_tail(out)
        with open(out, newline="") as fh:
            raw = list(csv.reader(fh))
        header = raw[0] if raw else None
        if header is not None:
            ok_col, pt_col = header.index("success"), header.index("point")
            if retry_failed:  # drop the failed rows; they are evaluated again
                raw = [header] + [r for r in raw[1:] if r[ok_col] == "True"]
                with open(out, "w", newline="") as fh:
                    csv.writer(fh).writerows(raw)
            done = {int(r[pt_col]) for r in raw[1:]}
    else:
        header = None
        out.parent.mkdir(parents=True, exist_ok=True)
        meta_path.write_text(json.dumps(meta, indent=1))
    todo = [(i, p) for i, p in enumerate(points) if i not in done]
    if not todo:
        return out
    own = executor is None
    if own:
        executor = ProcessPoolExecutor(max_workers=workers or os.cpu_count())
    assert executor is not None
    try:
        futures: dict[Future, int] = {
            executor.submit(evaluate_point, data, i, p): i for i, p in todo}
        bar = tqdm(total=len(points), initial=len(points) - len(todo), desc="sweep",
                   unit="pt", disable=not progress)
        with open(out, "a", newline="") as fh:
            writer: csv.DictWriter | None = None
            if header is not None:
                writer = csv.DictWriter(fh, fieldnames=header, extrasaction="ignore")
            pending: list[dict[str, Any]] = []
            for fut in as_completed(futures):
                row = fut.result()
                if writer is None:
                    pending.append(row)
                    if not row["success"] and len(pending) < len(futures):
                        continue  # wait for a solved point to fix the value columns
                    keys = [g.key for g in grids]
                    values = [k for r in pending for k in r
                              if k not in STATUS_COLUMNS and k not in keys]
                    fields = list(STATUS_COLUMNS) + keys + list(dict.fromkeys(
                        [*values, *extra_columns]))
                    writer = csv.DictWriter(fh, fieldnames=fields, extrasaction="ignore")
                    writer.writeheader()
                    rows, pending = pending, []
                else:
                    rows = [row]
                for r in rows:
                    writer.writerow(r)
                    bar.update()
                fh.flush()
        bar.close()
    finally:
        if own:
            executor.shutdown(wait=True, cancel_futures=True)
    return out


def to_markdown(rows: Sequence[Mapping[str, Any]], columns: Sequence[str]) -> str:
    """A Markdown table of some columns of a sweep (for reports)."""
    buf = io.StringIO()
    buf.write("| " + " | ".join(columns) + " |\n|" + "---|" * len(columns) + "\n")
    for r in rows:
        cells = [f"{r[c]:.6g}" if isinstance(r.get(c), float) else str(r.get(c, ""))
                 for c in columns]
        buf.write("| " + " | ".join(cells) + " |\n")
    return buf.getvalue()
