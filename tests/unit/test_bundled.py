"""Bundled scenes as package data (issue 15): found through ``claspopt.problems`` and by name."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import pytest
from setuptools import find_packages

from claspopt.cli import main
from claspopt.scene import SceneError, bundled_problems, bundled_scenes, load_scene

ROOT = Path(__file__).resolve().parents[2]


def test_pyproject_lists_every_subpackage():
    """The package list is explicit (a mapped folder defeats discovery): a new subpackage of
    claspopt/ missing from it would be left out of the wheel."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    found = set(find_packages(str(ROOT), include=["claspopt*"]))
    assert set(config["packages"]) == found | {"claspopt.problems"}
    assert config["package-dir"]["claspopt.problems"] == "problems"
    assert config["package-data"]["claspopt.problems"] == ["*.toml"]


def test_bundled_problems_are_the_checkout_scenes():
    assert {p.name for p in bundled_problems().glob("*.toml")} == {
        p.name for p in (ROOT / "problems").glob("*.toml")}
    assert "clasp_friction_example" in bundled_scenes()


@pytest.mark.parametrize("name", ["clasp_friction_example", "clasp_friction_example.toml"])
def test_load_by_name_is_load_by_path(name):
    by_name = load_scene(name)
    by_path = load_scene(ROOT / "problems" / "clasp_friction_example.toml")
    assert by_name.to_dict() == by_path.to_dict()
    assert Path(by_name.source).name == "clasp_friction_example.toml"


def test_existing_path_wins_over_bundled_name(tmp_path, monkeypatch):
    (tmp_path / "clasp_friction_example.toml").write_text(
        'model = "ideal_clasp"\n[params]\ntheta_A_deg = 80.0\ntheta_B_deg = 70.0\n')
    monkeypatch.chdir(tmp_path)
    assert load_scene("clasp_friction_example.toml").params["theta_A_deg"] == 80.0
    assert load_scene("clasp_friction_example").params["theta_A_deg"] != 80.0


def test_unknown_name_lists_close_matches():
    with pytest.raises(SceneError) as err:
        load_scene("clasp_frictoin_example")
    msg = str(err.value)
    assert "\n" not in msg and "clasp_friction_example" in msg and "claspopt list" in msg


def test_path_with_folder_is_not_a_name(tmp_path):
    with pytest.raises(SceneError, match="does not exist"):
        load_scene(tmp_path / "clasp_friction_example.toml")


def test_cli_list_prints_every_scene_with_its_description(capsys):
    assert main(["list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    scenes = bundled_scenes()
    assert [ln.split()[0] for ln in lines] == list(scenes)
    for line, path in zip(lines, scenes.values(), strict=True):
        description = tomllib.loads(path.read_text())["description"]
        assert description and line.endswith(description)


def test_cli_solve_and_describe_by_name(capsys):
    assert main(["solve", "clasp_schematic", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["model"] == "ideal_clasp"
    assert main(["describe", "clasp_schematic"]) == 0
    assert "clasp_schematic.toml" in capsys.readouterr().out
    assert main(["solve", "no_such_scene"]) == 2
    assert "no bundled scene" in capsys.readouterr().err
