"""Sweeps: executors, row-by-row output, resumption after a kill, failures recorded."""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

import pytest

from claspopt import SceneError, solve
from claspopt.result import Status
from claspopt.sweep import Grid, SweepError, parse_grid, read_sweep, run_sweep, sweep_points
from tests.conftest import clasp

SCENE = clasp(46.5, 27.0, options={"shooting": {"arrays": False}})


def test_parse_grid_and_points():
    g = parse_grid("theta_A_deg=10:30:3")
    assert g == Grid("theta_A_deg", 10.0, 30.0, 3)
    pts = sweep_points([g, parse_grid("theta_B_deg=20:40:2")])
    assert len(pts) == 6 and pts[1] == {"theta_A_deg": 10.0, "theta_B_deg": 40.0}
    for bad in ("theta_A_deg", "theta_A_deg=1:2", "theta_A_deg=1:2:x", "x=1:2:0"):
        with pytest.raises(SceneError, match="--grid"):
            parse_grid(bad)


def test_sweep_rows_match_direct_solves(tmp_path):
    out = tmp_path / "s.csv"
    grids = [parse_grid("theta_A_deg=20:160:3"), parse_grid("theta_B_deg=30:90:2")]
    with ThreadPoolExecutor(2) as ex:
        run_sweep(SCENE, grids, out, executor=ex, progress=False)
    rows = sorted(read_sweep(out), key=lambda r: r["point"])
    assert [r["point"] for r in rows] == list(range(6))
    for r in rows:
        direct = solve(clasp(r["theta_A_deg"], r["theta_B_deg"]))
        assert r["success"] and r["contact_halflength_A"] == direct.contact_halflength_A
    # file problems are not scene errors (issue 9): SweepError, an OSError
    with pytest.raises(SweepError, match="exists"):
        run_sweep(SCENE, grids, out, progress=False)
    with pytest.raises(SweepError, match="another scene or grid"):
        run_sweep(SCENE, grids[:1], out, resume=True, progress=False)


ROD = {"model": "rod_on_cylinder", "method": "collocation", "effects": ["bending"],
       "params": {"length": 20.0, "width": 2.0, "f_z": 0.1}}


def test_failed_points_are_recorded_not_dropped(tmp_path):
    out = tmp_path / "f.csv"
    # at f_z = 0.005 rod A touches at a point: the arc method fails for that point only
    # (inadmissible arc, or IPOPT infeasible, depending on the warm start it continues from)
    grids = [parse_grid("f_z=0.1:0.005:3")]
    with ThreadPoolExecutor(1) as ex:
        run_sweep(ROD, grids, out, executor=ex, progress=False)
    rows = {r["point"]: r for r in read_sweep(out)}
    assert sorted(rows) == [0, 1, 2]
    assert rows[0]["success"] and rows[1]["success"]
    assert not rows[2]["success"] and not Status(rows[2]["status"]).converged
    assert rows[2]["message"]
    # resume does not re-run recorded failures; retry_failed does (and replaces the row)
    run_sweep(ROD, grids, out, resume=True, progress=False)
    assert len(read_sweep(out)) == 3
    run_sweep(ROD, grids, out, resume=True, retry_failed=True, progress=False)
    assert sorted(r["point"] for r in read_sweep(out)) == [0, 1, 2]


def test_a_grid_outside_the_params_range_is_refused_before_anything_runs(tmp_path):
    out = tmp_path / "g.csv"
    for text, fragment in (("theta_A_deg=60:180:3", "theta_A_deg = 180.0"),
                           ("theta_A_deg=0:180:3", "theta_A_deg = 0.0"),
                           ("theta_A_deg=nan:nan:2", "non-finite")):
        with pytest.raises(SceneError, match=fragment):
            run_sweep(SCENE, [text], out, progress=False)
    assert not out.exists()  # nothing ran, nothing was written


def test_killed_sweep_resumes_without_loss_or_duplicates(tmp_path, problems):
    """Kill a running CLI sweep (SIGKILL to its process group), then resume it."""
    out = tmp_path / "k.csv"
    cmd = [sys.executable, "-m", "claspopt", "sweep", str(problems / "clasp_schematic.toml"),
           "--grid", "theta_A_deg=10:170:40", "--set", "shooting.parametrisation='arclength'",
           "--set", "shooting.n_points=2001", "--out", str(out), "--workers", "1"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    deadline = time.time() + 60
    while time.time() < deadline:
        if out.exists() and out.read_text().count("\n") >= 6:
            break
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    partial = read_sweep(out) if out.exists() else []
    assert 0 < len(partial) < 40, "the sweep should have been killed midway"
    subprocess.run(cmd + ["--resume"], check=True, capture_output=True)
    rows = read_sweep(out)
    points = [r["point"] for r in rows]
    assert sorted(points) == list(range(40))  # none lost, none duplicated
    assert all(r["success"] for r in rows)
    first = {r["point"]: r for r in partial}
    again = {r["point"]: r for r in rows}
    for i, r in first.items():  # rows written before the kill are kept as they were
        assert again[i]["contact_halflength_A"] == r["contact_halflength_A"]


def test_dask_distributed_executor(tmp_path):
    import distributed  # in the test extra: a missing install is a failure, not a skip
    out = tmp_path / "d.csv"
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        run_sweep(SCENE, [parse_grid("theta_B_deg=30:150:4")], out,
                  executor=client.get_executor(), progress=False)
    rows = read_sweep(out)
    assert sorted(r["point"] for r in rows) == [0, 1, 2, 3]
    assert all(r["success"] for r in rows)


def test_unknown_grid_key_fails_before_anything_runs(tmp_path):
    out = tmp_path / "u.csv"
    with pytest.raises(SceneError, match="did you mean 'theta_A_deg'"):
        run_sweep(SCENE, [parse_grid("theta_A_dg=10:20:2")], out, progress=False)
    assert not out.exists() and not out.with_name(out.name + ".meta.json").exists()


def test_a_column_that_only_a_later_row_has_is_kept(tmp_path):
    """Issue 9: the header is the union of the columns; rows come in point order with one
    worker. At f_z = 0.005 rod A of configuration 1 touches at a point, so the arc solution is
    inadmissible and has no boundary-layer length ``lambda1``; at f_z = 0.1 it has one."""
    out = tmp_path / "rod.csv"
    with ThreadPoolExecutor(1) as ex:
        run_sweep(ROD, [parse_grid("f_z=0.005:0.1:2")], out, executor=ex, progress=False)
    rows = sorted(read_sweep(out), key=lambda r: r["point"])
    assert [r["success"] for r in rows] == [False, True]
    direct = solve(ROD)
    # the later column survived (equal up to the solver tolerance: the cached problem's
    # warm-start history differs between the sweep and this solve)
    assert rows[1]["lambda1"] == pytest.approx(direct.lambda1, rel=1e-10)
    assert math.isnan(rows[0]["lambda1"])  # and the earlier row has it empty
    assert out.read_text().splitlines()[0].split(",").count("lambda1") == 1


def test_row_writer_extends_the_header_without_losing_rows(tmp_path):
    from claspopt.sweep import _RowWriter

    path = tmp_path / "w.csv"
    w = _RowWriter(path, None, ["point", "success"])
    w.write([{"point": 0, "success": False}])
    w.write([{"point": 1, "success": True, "a": 1.5}])
    w.write([{"point": 2, "success": True, "b": "x", "a": 2.5}])
    w.close()
    rows = read_sweep(path)
    assert [r["point"] for r in rows] == [0, 1, 2]
    assert rows[1]["a"] == 1.5 and rows[2]["a"] == 2.5 and rows[2]["b"] == "x"
    assert math.isnan(rows[0]["a"]) and math.isnan(rows[1]["b"])


def test_batch_path_writes_the_rows_of_the_point_path(tmp_path):
    """The batch path (ideal clasp, arrays = false, no executor) writes the same columns and
    the same numbers as one solve per point; resume fills the missing points."""
    from claspopt.sweep.batched import batch_supported

    grids = [parse_grid("theta_A_deg=1:179:5"), parse_grid("theta_B_deg=1:179:4")]
    with ThreadPoolExecutor(2) as ex:
        run_sweep(SCENE, grids, tmp_path / "loop.csv", executor=ex, progress=False)
    run_sweep(SCENE, grids, tmp_path / "batch.csv", progress=False)
    run_sweep(SCENE, grids, tmp_path / "never.csv", progress=False, batch=False, workers=1)
    from claspopt.scene import load_scene

    assert batch_supported(load_scene(SCENE), grids)
    assert not batch_supported(load_scene(clasp(46.5, 27.0)), grids)  # arrays wanted
    loop, batch = (sorted(read_sweep(tmp_path / f), key=lambda r: r["point"])
                   for f in ("loop.csv", "batch.csv"))
    assert len(batch) == 20 and set(batch[0]) == set(loop[0])
    for a, b in zip(loop, batch, strict=True):
        assert a["status"] == b["status"] and a["success"] == b["success"]
        for k in ("contact_halflength_A", "contact_halflength_B", "max_line_pressure_A",
                  "tip_gap"):
            assert b[k] == pytest.approx(a[k], rel=1e-14, abs=1e-300), k
    # a resumed batch sweep evaluates only the missing points
    lines = (tmp_path / "batch.csv").read_text().splitlines()
    (tmp_path / "batch.csv").write_text("\n".join(lines[:-5]) + "\n")
    run_sweep(SCENE, grids, tmp_path / "batch.csv", resume=True, progress=False)
    again = sorted(read_sweep(tmp_path / "batch.csv"), key=lambda r: r["point"])
    assert [r["point"] for r in again] == list(range(20))
    assert again[-1]["contact_halflength_A"] == batch[-1]["contact_halflength_A"]
