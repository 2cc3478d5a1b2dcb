"""The command line: JSON output, error exit codes, describe."""

from __future__ import annotations

import json
import subprocess
import sys

from claspopt.cli import main

REQUIRED = ["success", "status", "message", "model", "method", "effects", "wall_time_s",
            "tension_A", "tension_B", "contact_halflength_A", "contact_halflength_B", "tip_gap",
            "curvature_A_apex", "curvature_B_apex", "max_line_pressure_A",
            "max_line_pressure_B"]


def test_solve_json_is_one_object(problems, capsys):
    assert main(["solve", str(problems / "clasp_schematic.toml"), "--json"]) == 0
    out = capsys.readouterr().out
    data = json.loads(out)  # exactly one JSON document
    for key in REQUIRED:
        assert key in data, key
    assert data["success"] is True and data["model"] == "ideal_clasp"


def test_solve_summary_and_set(problems, capsys):
    assert main(["solve", str(problems / "clasp_schematic.toml"), "--set", "theta_A_deg=90",
                 "--set", "theta_B_deg=90"]) == 0
    out = capsys.readouterr().out
    assert "contact_halflength_A" in out and "converged" in out


def test_scene_error_exit_2_without_traceback(problems):
    proc = subprocess.run(
        [sys.executable, "-m", "claspopt", "solve", str(problems / "clasp_schematic.toml"),
         "--set", "theta_A_dg=3"], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "did you mean 'theta_A_deg'" in proc.stderr
    assert "Traceback" not in proc.stderr and proc.stdout == ""


def test_describe(problems, capsys):
    assert main(["describe", str(problems / "clasp_friction_example.toml")]) == 0
    out = capsys.readouterr().out
    assert "radius_ratio_A" in out and "[default]" in out and "shooting" in out


def test_unknown_method_on_cli(problems, capsys):
    assert main(["solve", str(problems / "clasp_schematic.toml"), "--method", "foo"]) == 2
    assert "got 'foo'" in capsys.readouterr().err


def test_bench_unknown_name_is_exit_2(tmp_path, capsys):
    assert main(["bench", "--only", "nope", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "--only: got 'nope'" in err and "clasp_shooting" in err


def test_reproduce_without_scenes_is_exit_2(tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["reproduce", "--out", str(tmp_path / "out"), "--problems", str(empty)]) == 2
    assert "no scenes" in capsys.readouterr().err


def test_sweep_unknown_grid_key_is_exit_2(tmp_path, problems, capsys):
    assert main(["sweep", str(problems / "clasp_schematic.toml"), "--grid", "theta=1:2:2",
                 "--out", str(tmp_path / "s.csv")]) == 2
    assert "unknown key 'theta'" in capsys.readouterr().err
    assert not (tmp_path / "s.csv").exists()
