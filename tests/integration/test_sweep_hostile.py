"""Sweeps under hostile conditions (issue 11): damaged files, a missing sidecar, two writers,
orphaned workers, bad arguments, Parquet."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

import pytest

from claspopt import SceneError
from claspopt.sweep import MAX_POINTS, SweepError, parse_grid, read_sweep, run_sweep
from claspopt.sweep.store import OutputLock
from tests.conftest import clasp

SCENE = clasp(46.5, 27.0, options={"shooting": {"arrays": False}})
GRID = ["theta_A_deg=20:160:8"]


def _sweep(out, **kw):
    with ThreadPoolExecutor(2) as ex:
        return run_sweep(SCENE, GRID, out, executor=ex, progress=False, **kw)


def _points(out):
    return sorted(r["point"] for r in read_sweep(out))


@pytest.mark.parametrize("damage", ["garbage", "blank", "bytes", "header", "duplicate"])
def test_damaged_lines_are_set_aside_and_recomputed(tmp_path, damage, capsys):
    out = tmp_path / "s.csv"
    _sweep(out)
    good = {r["point"]: r["contact_halflength_A"] for r in read_sweep(out)}
    lines = out.read_bytes().splitlines(keepends=True)
    if damage == "garbage":
        lines[3] = b"this is not a row\n"
    elif damage == "blank":
        lines.insert(4, b"\n")
    elif damage == "bytes":
        lines[2] = lines[2][:10] + b"\xff\xfe" + lines[2][12:]
    elif damage == "header":
        lines = lines[1:]
    else:
        lines.append(lines[5])
    out.write_bytes(b"".join(lines))
    _sweep(out, resume=True)
    assert _points(out) == list(range(8))  # no point lost, none duplicated
    for r in read_sweep(out):
        assert r["success"] and r["contact_halflength_A"] == good[r["point"]]
    rejected = out.with_name("s.csv.rejected").read_text()
    assert rejected.startswith("s.csv:") and "line" in capsys.readouterr().err


def test_resume_needs_a_valid_sidecar(tmp_path):
    out = tmp_path / "s.csv"
    _sweep(out)
    meta = out.with_name("s.csv.meta.json")
    meta.write_text("{not json")
    with pytest.raises(SweepError, match="damaged"):
        _sweep(out, resume=True)
    meta.unlink()
    with pytest.raises(SweepError, match="missing"):
        _sweep(out, resume=True)
    assert len(read_sweep(out)) == 8  # refused before anything was touched


def test_a_second_writer_is_refused_naming_the_holder(tmp_path):
    out = tmp_path / "s.csv"
    with OutputLock(out):
        with pytest.raises(SweepError, match=f"another sweep \\(PID {os.getpid()}\\)"):
            _sweep(out)
    _sweep(out)  # the lock is gone with its holder's context
    assert _points(out) == list(range(8))


def _cli_sweep(problems, out, *extra):
    cmd = [sys.executable, "-m", "claspopt", "sweep", str(problems / "clasp_schematic.toml"),
           "--grid", "theta_A_deg=10:170:30", "--set", "shooting.parametrisation='arclength'",
           "--set", "shooting.n_points=4001", "--out", str(out), "--workers", "1", *extra]
    return subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


@pytest.mark.parametrize("second", [(), ("--resume",)])
def test_two_writers_on_one_file_neither_duplicate_nor_lose(tmp_path, problems, second):
    out = tmp_path / "two.csv"
    first = _cli_sweep(problems, out)
    deadline = time.time() + 60
    while not out.with_name("two.csv.lock").exists() and time.time() < deadline:
        time.sleep(0.01)
    time.sleep(0.3)
    other = _cli_sweep(problems, out, *second)
    err = other.communicate(timeout=120)[1]
    first.communicate(timeout=300)
    assert other.returncode == 2 and "another sweep (PID" in err
    assert first.returncode == 0
    assert _points(out) == list(range(30))


def test_workers_end_when_the_sweep_is_killed(tmp_path, problems):
    out = tmp_path / "k.csv"
    proc = _cli_sweep(problems, out)
    deadline = time.time() + 60
    while time.time() < deadline and not (out.exists() and out.read_text().count("\n") >= 2):
        time.sleep(0.02)
    children = subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True,
                              text=True).stdout.split()
    assert children, "the sweep should have started a worker process"
    os.kill(proc.pid, signal.SIGKILL)  # the parent only: workers are not signalled directly
    proc.wait()
    deadline = time.time() + 10
    alive = children
    while alive and time.time() < deadline:
        alive = [c for c in children if os.path.exists(f"/proc/{c}")
                 and "zombie" not in open(f"/proc/{c}/status").read()]
        time.sleep(0.1)
    assert alive == [], "workers outlived their sweep"


def test_bad_sweep_arguments_fail_before_anything_runs(tmp_path):
    out = tmp_path / "b.csv"
    with pytest.raises(SceneError, match="--workers"):
        run_sweep(SCENE, GRID, out, workers=0, progress=False)
    with pytest.raises(SceneError, match="exceed the limit"):
        run_sweep(SCENE, [f"theta_A_deg=10:20:{MAX_POINTS + 1}"], out, progress=False)
    with pytest.raises(SceneError, match="--grid"):
        run_sweep(SCENE, [123], out, progress=False)
    with pytest.raises(SceneError, match="--grid"):
        parse_grid(123)
    assert not out.exists()
    with pytest.raises(SweepError, match="is a directory"):
        run_sweep(SCENE, GRID, tmp_path, progress=False)


def test_parquet_output_is_parquet(tmp_path, monkeypatch):
    import pyarrow.parquet as pq  # in the test extra: a missing install is a failure

    out = tmp_path / "s.parquet"
    _sweep(out)
    table = pq.read_table(out)
    assert table.num_rows == 8 and "contact_halflength_A" in table.column_names
    assert json.loads(out.with_name("s.parquet.csv.meta.json").read_text())["n_points"] == 8
    monkeypatch.setitem(sys.modules, "pyarrow", None)  # as if the extra were missing
    with pytest.raises(SweepError, match=r"pip install 'claspopt\[parquet\]'"):
        _sweep(tmp_path / "t.parquet")
    assert not (tmp_path / "t.parquet.csv").exists()
