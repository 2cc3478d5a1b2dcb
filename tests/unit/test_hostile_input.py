"""Regression tests of issue 11's reproductions: each bad input a clear error, exit 2, no
traceback; nothing non-finite labelled success."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from claspopt import SceneError, load_scene, solve
from claspopt.cli import main
from claspopt.sweep import parse_grid, read_sweep, run_sweep

PROBLEMS = Path(__file__).resolve().parents[2] / "problems"
EXAMPLE = str(PROBLEMS / "clasp_friction_example.toml")
CLASP = {"model": "ideal_clasp", "params": {"theta_A_deg": 46.5, "theta_B_deg": 27.0}}


def _cli(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    return code, out, err


@pytest.mark.parametrize("key", ["diameter", "strand_length", "tension_A"])
def test_overflowing_magnitudes_are_scene_errors(capsys, key):
    code, out, err = _cli(capsys, "solve", EXAMPLE, "--set", f"{key}=1e308", "--json",
                          "--arrays")
    assert code == 2 and out == "" and f"{key} = 1e+308" in err and "1e+100" in err


def _write(path: Path, data: bytes) -> Path:
    path.write_bytes(data)
    return path


@pytest.mark.parametrize("name, make, fragment", [
    ("random.toml", lambda p: _write(p, bytes(range(128, 228))), "not UTF-8"),
    ("utf16.toml", lambda p: _write(p, 'model = "ideal_clasp"\n'.encode("utf-16")),
     "not UTF-8"),
    ("latin1.toml", lambda p: _write(p, 'description = "café"\n'.encode("latin-1")),
     "not UTF-8"),
    ("deep.toml", lambda p: _write(p, b"x = " + b"[" * 2000 + b"]" * 2000), "nested too deeply"),
    ("dir.toml", lambda p: p.mkdir() or p, "is a directory"),
    ("fifo.toml", lambda p: os.mkfifo(p) or p, "not a regular file"),
    ("params5.toml", lambda p: _write(p, b'model = "ideal_clasp"\nparams = 5\n'),
     "params: got 5"),
    ("options1.toml", lambda p: _write(p, b'model = "ideal_clasp"\noptions = 1\n'),
     "options: got 1"),
    ("shoot1.toml", lambda p: _write(p, b'model = "ideal_clasp"\n[options]\nshooting = 1\n'),
     "options.shooting: got 1"),
    ("bigint.toml", lambda p: _write(p, b'model = "ideal_clasp"\n[params]\ntheta_A_deg = '
                                     + b"9" * 400 + b"\ntheta_B_deg = 30\n"),
     "too large for a floating-point number"),
])
def test_bad_scene_files_are_one_line_scene_errors(tmp_path, capsys, name, make, fragment):
    path = make(tmp_path / name)
    code, out, err = _cli(capsys, "solve", str(path), "--json")
    assert code == 2 and out == "" and fragment in err and err.count("\n") == 1, err
    assert str(path) in err or name in err or "params" in err or "options" in err


def test_dev_null_is_not_a_scene(capsys):
    code, _, err = _cli(capsys, "solve", "/dev/null")
    assert code == 2 and "not a regular file" in err


def test_one_key_value_per_set(capsys):
    code, out, err = _cli(capsys, "solve", EXAMPLE, "--set", "theta_A_deg=30\ntheta_B_deg=1e9")
    assert code == 2 and "one KEY=VALUE per --set" in err
    code, _, err = _cli(capsys, "solve", EXAMPLE, "--set", "=3")
    assert code == 2 and "--set" in err


def test_api_types():
    sc = load_scene({"model": "ideal_clasp",
                     "params": {"theta_A_deg": np.float32(30), "theta_B_deg": np.int64(30)}})
    assert sc.params["theta_A_deg"] == 30.0 and isinstance(sc.params["theta_B_deg"], float)
    for bad in (123, None, 4.5):
        with pytest.raises(SceneError, match="expected a path"):
            load_scene(bad)
    with pytest.raises(SceneError, match="params: got"):
        load_scene({"model": "ideal_clasp", "params": [("theta_A_deg", 30)]})
    with pytest.raises(SceneError, match="expected a number"):
        load_scene({**CLASP, "params": {**CLASP["params"], "diameter": np.bool_(True)}})
    with pytest.raises(SceneError, match="--grid"):
        parse_grid(123)


def test_run_sweep_takes_grid_strings(tmp_path):
    scene = {**CLASP, "options": {"shooting": {"arrays": False}}}
    out = run_sweep(scene, ["theta_B_deg=20:40:2"], tmp_path / "s.csv", workers=1,
                    progress=False)
    assert [r["theta_B_deg"] for r in sorted(read_sweep(out), key=lambda r: r["point"])] \
        == [20.0, 40.0]


def test_interpolants_do_not_extrapolate():
    res = solve(CLASP)
    f = res.interp("curvature_A")
    assert np.isfinite(f(0.3)) and np.isnan(f(1e6)) and np.isnan(f(-1.0))


def test_underflowing_angle_is_refused(capsys):
    code, _, err = _cli(capsys, "solve", EXAMPLE, "--set", "theta_A_deg=5e-324")
    assert code == 2 and "usable range is 1e-10 <= theta_A_deg" in err


def test_version_and_broken_pipe():
    v = subprocess.run([sys.executable, "-m", "claspopt", "--version"], capture_output=True,
                       text=True)
    assert v.returncode == 0 and v.stdout.startswith("claspopt ")
    p = subprocess.run(f"{sys.executable} -m claspopt solve {EXAMPLE} --json --arrays "
                       "| head -c 100 > /dev/null", shell=True, capture_output=True, text=True)
    assert "Traceback" not in p.stderr and "BrokenPipe" not in p.stderr


def test_failed_solve_prints_one_json_object(capsys):
    """throw=False always returns a Result, so --json prints one object on failure too:
    the rod of the issue's probe (l = 5, w = 1, f_z = 0.002) fails on the arc branch."""
    rod = PROBLEMS / "rod_A_conf123.toml"
    code, out, err = _cli(capsys, "solve", str(rod), "--set", "length=5.0", "--set",
                          "width=1.0", "--set", "f_z=0.002", "--json")
    doc = json.loads(out)
    assert code == 1 and doc["success"] is False and doc["status"] != "success"
    res = solve({"model": "rod_on_cylinder", "effects": ["bending"],
                 "params": {"length": 5.0, "width": 1.0, "f_z": 0.002}}, throw=False)
    assert not res.success


def test_output_paths_and_dask_addresses_are_one_line_errors(tmp_path, capsys):
    from claspopt.cli import UsageError, _dask_executor

    afile = tmp_path / "F"
    afile.write_text("")
    code, _, err = _cli(capsys, "reproduce", "--out", str(afile))
    assert code == 2 and "is a file; expected a directory" in err
    code, _, err = _cli(capsys, "bench", "--out", str(afile), "--only", "clasp_shooting")
    assert code == 2 and "is a file" in err
    code, _, err = _cli(capsys, "sweep", EXAMPLE, "--grid", "theta_B_deg=10:20:2", "--out",
                        str(afile / "x.csv"))
    assert code == 2 and "sweep error" in err and not (afile / "x.csv").exists()
    code, _, err = _cli(capsys, "sweep", EXAMPLE, "--grid", "theta_B_deg=10:20:2", "--out",
                        str(tmp_path / "s.csv"), "--dask", "::::bad")
    assert code == 2 and "is not a scheduler address" in err
    with pytest.raises(UsageError, match="no scheduler reachable"):
        _dask_executor("tcp://127.0.0.1:1", timeout=1.0)
