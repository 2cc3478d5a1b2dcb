"""The Newton continuation of the arc BVP gives the IPOPT solution (same square system)."""

from __future__ import annotations

import math

import numpy as np

from claspopt.rod import collocation as colloc
from claspopt.rod.model import Geometry, Terms


def test_newton_and_ipopt_continuations_agree():
    geom = Geometry(20.0, 2.0, math.radians(90.0))
    loads = np.geomspace(0.2, 0.05, 8)
    runs = {}
    for newton in (True, False):
        col = colloc.ArcCollocation(10, 6, "legendre", Terms(False), newton=newton)
        sols, stats = colloc.continue_to(col, geom, loads)
        runs[newton] = (sols, [s["return_status"] for s in stats])
    assert runs[True][1][0] == "Solve_Succeeded"  # the cold first load is IPOPT's
    assert set(runs[True][1][1:]) == {"Newton converged"}
    assert "Newton converged" not in runs[False][1]
    for a, b in zip(runs[True][0], runs[False][0], strict=True):
        assert abs(a["s1"] - b["s1"]) <= 1e-10 * a["s1"]
        assert abs(a["c_z"] - b["c_z"]) <= 1e-10 * abs(b["c_z"])
        assert np.max(np.abs(a["x"] - b["x"])) <= 1e-8
