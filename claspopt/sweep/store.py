"""Sweep files: the CSV rows, the sidecar, the writer's lock, damaged lines on resume, Parquet.

* **Rows**: one CSV row per finished point, appended and flushed at once; the header is the
  union of the columns of all rows (a column a later row brings is added by rewriting the file
  once, atomically), so no column is dropped.
* **Sidecar** ``FILE.meta.json``: the scene and the grid. ``resume`` requires it and refuses a
  file written for another scene or grid, or whose sidecar is missing or damaged.
* **Lock** ``FILE.lock``: an exclusive ``fcntl`` lock held for the whole sweep, with the
  holder's PID in the file. A second writer on the same output stops at once (naming the
  holder); the kernel releases the lock when its holder dies, so a lock is never stale.
* **Damaged lines** (a garbage or blank line, non-UTF-8 bytes, a missing header, a duplicated
  point) found on ``resume`` are reported with their line numbers, set aside in
  ``FILE.rejected`` and their points computed again.
"""

from __future__ import annotations

import csv
import errno
import fcntl
import io
import json
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

__all__ = ["SweepError", "STATUS_COLUMNS", "RowWriter", "OutputLock", "read_sweep",
           "prepare_output", "write_parquet", "require_pyarrow"]

STATUS_COLUMNS = ("point", "success", "status", "message", "wall_time_s")


class SweepError(OSError):
    """A sweep's output cannot be used: it exists without ``resume``, it was written for
    another scene or grid, its sidecar is missing or damaged, another sweep holds it, or it
    cannot be written. (A bad grid or scene is a :class:`~claspopt.spec.SceneError`.)"""


def _sidecar(out: Path) -> Path:
    return out.with_name(out.name + ".meta.json")


class OutputLock:
    """Exclusive lock on a sweep output (``FILE.lock`` with the holder's PID)."""

    def __init__(self, out: Path):
        self.path = out.with_name(out.name + ".lock")
        self.fd: int | None = None

    def __enter__(self) -> OutputLock:
        try:
            self.fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise SweepError(f"--out: cannot create the lock {str(self.path)!r}: "
                             f"{exc.strerror or exc}") from None
        try:
            fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            holder = os.pread(self.fd, 64, 0).decode(errors="replace").strip() or "unknown"
            os.close(self.fd)
            self.fd = None
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise SweepError(f"--out: {str(self.path.with_suffix(''))!r} is being written "
                                 f"by another sweep (PID {holder}); wait for it or use "
                                 "another --out") from None
            raise
        os.ftruncate(self.fd, 0)
        os.pwrite(self.fd, f"{os.getpid()}\n".encode(), 0)
        return self

    def __exit__(self, *exc: object) -> None:
        if self.fd is not None:
            os.ftruncate(self.fd, 0)
            fcntl.flock(self.fd, fcntl.LOCK_UN)
            os.close(self.fd)
            self.fd = None


class RowWriter:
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
        csv.DictWriter(self.fh, fieldnames=self.fields).writerows(rows)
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
        _atomic_csv(self.path, self.fields, old)
        self.fh = open(self.path, "a", newline="")

    def close(self) -> None:
        """Close the file."""
        self.fh.close()


def _atomic_csv(path: Path, fields: Sequence[str], rows: Sequence[Mapping[str, Any]]) -> None:
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(fields))
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, path)


def _parse(v: str, k: str) -> Any:
    if k == "success":
        return v == "True"
    if k in ("status", "message"):
        return v
    if k == "point":
        return int(v)
    try:
        return float(v) if v != "" else math.nan
    except ValueError:
        return v


def read_sweep(path: str | Path) -> list[dict[str, Any]]:
    """Read a sweep CSV (or Parquet file) back: numbers as floats, ``success`` as bool."""
    path = Path(path)
    if path.suffix == ".parquet":
        import pyarrow.parquet as pq

        return pq.read_table(path).to_pylist()
    with open(path, newline="") as fh:
        return [{k: _parse(v, k) for k, v in r.items()} for r in csv.DictReader(fh)]


def prepare_output(out: Path, meta: dict[str, Any], resume: bool, retry_failed: bool,
                   n_total: int) -> tuple[list[str] | None, set[int], str]:
    """Check (or create) the output and its sidecar before anything is solved. Returns the
    header (``None`` for a new file), the points already done, and a note on lines set
    aside (empty if none)."""
    meta_path = _sidecar(out)
    if out.is_dir():
        raise SweepError(f"--out: {str(out)!r} is a directory; expected a file name")
    if not out.exists():
        if resume and meta_path.exists():
            meta_path.unlink()
        try:
            out.parent.mkdir(parents=True, exist_ok=True)
            meta_path.write_text(json.dumps(meta, indent=1))
            out.touch()
        except OSError as exc:
            raise SweepError(f"--out: cannot write {str(out)!r}: {exc.strerror or exc}") from None
        return None, set(), ""
    if not resume:
        raise SweepError(f"--out: {str(out)!r} exists; pass --resume to complete it")
    _check_sidecar(out, meta_path, meta)
    if not os.access(out, os.W_OK):
        raise SweepError(f"--out: {str(out)!r} is not writable")
    header, rows, rejected = _clean_rows(out, n_total)
    if retry_failed:
        rows = [r for r in rows if r["success"] == "True"]
    note = _set_aside(out, rejected)
    if header is not None and (rejected or retry_failed):
        _atomic_csv(out, header, rows)
    elif header is None:
        out.write_text("")
    return header, {int(r["point"]) for r in rows}, note


def _check_sidecar(out: Path, meta_path: Path, meta: dict[str, Any]) -> None:
    if not meta_path.exists():
        raise SweepError(f"--resume: the sidecar {meta_path.name!r} of {str(out)!r} is "
                         "missing, so its scene and grid cannot be checked; restore it, or "
                         "start a new sweep with another --out")
    try:
        old = json.loads(meta_path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise SweepError(f"--resume: the sidecar {meta_path.name!r} is damaged ({exc}); "
                         "restore it, or start a new sweep with another --out") from None
    if old != meta:
        raise SweepError(f"--resume: {str(out)!r} was written for another scene or grid "
                         f"(see {meta_path.name})")


def _clean_rows(out: Path, n_total: int
                ) -> tuple[list[str] | None, list[dict[str, str]], list[tuple[int, str]]]:
    """The header, the good rows and the damaged lines ``(line number, text)`` of a sweep
    file: a row is good if it decodes as UTF-8, has the header's number of fields, a point
    index in range not seen before and a success flag."""
    data = out.read_bytes()
    if data and not data.endswith(b"\n"):  # a partly written last line: killed mid-write
        data = data[: data.rfind(b"\n") + 1]
        out.write_bytes(data)
    lines = data.splitlines(keepends=True)
    rejected: list[tuple[int, str]] = []
    header: list[str] | None = None
    rows: list[dict[str, str]] = []
    seen: set[int] = set()
    for no, raw in enumerate(lines, start=1):
        text = raw.decode("utf-8", errors="replace")
        try:
            fields = next(csv.reader(io.StringIO(text)), [])
        except csv.Error:
            fields = []
        if header is None:
            if {"point", "success"} <= set(fields):
                header = fields
            else:
                rejected.append((no, text))
            continue
        row = dict(zip(header, fields, strict=False))
        ok = ("\ufffd" not in text and len(fields) == len(header)
              and row["success"] in ("True", "False") and row["point"].isdigit()
              and int(row["point"]) < n_total and int(row["point"]) not in seen)
        if ok:
            seen.add(int(row["point"]))
            rows.append(row)
        else:
            rejected.append((no, text))
    return header, rows, rejected


def _set_aside(out: Path, rejected: list[tuple[int, str]]) -> str:
    if not rejected:
        return ""
    path = out.with_name(out.name + ".rejected")
    with open(path, "a", encoding="utf-8") as fh:
        for no, text in rejected:
            fh.write(f"{out.name}:{no}: {text.rstrip()}\n")
    nos = ", ".join(str(no) for no, _ in rejected[:20]) + (" ..." if len(rejected) > 20 else "")
    return (f"{len(rejected)} damaged line(s) of {out.name} (line {nos}) set aside in "
            f"{path.name}; their points are computed again")


def require_pyarrow() -> None:
    """:class:`SweepError` naming the extra to install if pyarrow is missing."""
    try:
        import pyarrow  # noqa: F401
    except ModuleNotFoundError:
        raise SweepError("--out: writing Parquet needs pyarrow; install the extra: "
                         "pip install 'claspopt[parquet]'") from None


def write_parquet(csv_path: Path, out: Path) -> None:
    """Convert a finished sweep CSV into a Parquet file (needs the ``parquet`` extra)."""
    require_pyarrow()
    import pyarrow as pa
    import pyarrow.parquet as pq

    rows = read_sweep(csv_path)
    columns = list(dict.fromkeys(k for r in rows for k in r))
    table = pa.table({c: [r.get(c) for r in rows] for c in columns})
    pq.write_table(table, out)
