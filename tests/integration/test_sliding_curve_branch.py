"""The triggered branch check of the sliding clasp's K(t0) curve catches the lower maximum of
configuration 4 (issue 14). Slow: three max_tension solves (about a minute of CPU)."""

from __future__ import annotations

import math

import pytest

from claspopt.scene import bundled_scenes, load_scene
from claspopt.sliding_clasp.max_tension import curve

pytestmark = pytest.mark.slow


def test_branch_trigger_catches_the_lower_maximum_of_configuration_4():
    """Configuration 4, mesh 0.2, continued from t0 = 0.02 to 0.05: max_tension continued
    from the 0.02 state ends on K = 1.15228 with two contact rows, a maximum that passes its
    checks; K dropped from 1.60101, so the trigger asks for the cold solve, and the larger
    maximum (cold, 1.38854) is kept. Measured on 2 shared cores; the cold maximum fails its friction
    reserve check (friction_reserve_violated, the closing table's entry of configuration 4
    at 0.05): the curve reports it, it does not hide it."""
    d = load_scene(bundled_scenes()["sliding_clasp_conf4"]).to_dict(defaults=False)
    d.setdefault("options", {})["max_tension"] = {"mesh": 0.2, "mesh_check": False}
    res = curve(load_scene(d), [0.02, 0.05])
    assert res[0].success, res[0].message
    v = res[1].values
    assert v["branch_trigger"].startswith("K dropped"), v["branch_trigger"]
    cont, cold = v["tension_ratio_continued"], v["tension_ratio_cold"]
    assert cont == pytest.approx(1.15228, rel=1e-4)  # the lower maximum is what was reached
    assert math.isfinite(cold) and cold > 1.1 * cont
    assert v["branch_switched"] and v["tension_ratio"] == cold
