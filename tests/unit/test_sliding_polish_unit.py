"""The polish's switch and its refusals that need no solve
(:mod:`claspopt.sliding_clasp.polish`)."""

from __future__ import annotations

from claspopt.scene import bundled_scenes, load_scene
from claspopt.sliding_clasp import polish


def _scene():
    return load_scene(bundled_scenes()["sliding_clasp_conf1"])


def test_polish_is_on_by_default_and_the_argument_switches_it_off():
    assert polish.options(_scene(), None)["polish"] is True
    assert polish.options(_scene(), False)["polish"] is False
    assert polish.options(_scene(), True)["polish"] is True


def test_polish_off_returns_the_answer_itself():
    sol = {"K": 2.0}
    o = {**polish.options(_scene(), False)}
    assert polish.kept(None, o, {}, sol, ("anything",), 0.05, 0.32, 0.2) is sol


def test_no_seed_or_no_friction_keeps_the_answer_with_the_reason():
    sol = {"K": 2.0, "iterations": 3}
    o = polish.options(_scene(), None)
    kept, info = polish.polish(None, 0.2, o, {}, sol, None, 0.05, 0.32)
    assert kept is sol and not info["polished"] and info["polish_reason"] == "no path seed"
    kept, info = polish.polish(None, 0.2, o, {}, sol, (0.04, {"x": None}, "t0"), 0.05, 0.32)
    assert kept is sol and info["polish_reason"] == "no path seed"
    kept, info = polish.polish(None, 0.2, o, {}, sol, (0.04, {"x": [0.0]}, "t0"), 0.05, 0.0)
    assert kept is sol and info["polish_reason"].startswith("frictionless")
    assert info["tension_ratio_unpolished"] == 2.0 and info["polish_gain"] == 0.0
