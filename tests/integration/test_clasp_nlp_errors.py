"""Error paths and units of the clasp NLP."""

import numpy as np
import pytest

import claspopt
from claspopt.result import SolverError

BASE = {"model": "ideal_clasp", "method": "nlp"}

#: these tests check integral outputs; the corner values have their own tests
#: (test_clasp_nlp_corners.py), so the two-mesh corner check is off here
NOCHECK = {"mesh_check": False}


def test_chain_too_short_is_a_clear_error():
    scene = {**BASE, "params": {"theta_A_deg": 20.0, "theta_B_deg": 20.0},
             "options": {"nlp": {"chain_halflength": 0.5, "mesh_size": 0.025, **NOCHECK}}}
    with pytest.raises(SolverError, match="contact reaches the end") as info:
        claspopt.solve(scene)
    assert info.value.status == "chain_too_short"


def test_units_scale_with_diameter_and_tension():
    opts = {"nlp": {"mesh_size": 0.025, **NOCHECK}}
    one = claspopt.solve({**BASE, "params": {"theta_A_deg": 90.0, "theta_B_deg": 60.0},
                          "options": opts}).values
    D, T = 2.0, 3.0
    big = claspopt.solve({**BASE, "params": {"theta_A_deg": 90.0, "theta_B_deg": 60.0,
                                             "diameter": D, "tension_A": T},
                          "options": opts}).values
    for key in ("contact_halflength_A", "contact_halflength_B", "tip_gap"):
        assert big[key] == pytest.approx(D * one[key], rel=1e-9)
    assert big["curvature_A_apex"] == pytest.approx(one["curvature_A_apex"] / D, rel=1e-9)
    assert big["max_line_pressure_B"] == pytest.approx(T * one["max_line_pressure_B"] / D,
                                                       rel=1e-9)
    assert big["total_contact_force"] == pytest.approx(T * one["total_contact_force"], rel=1e-9)
    assert big["tension_B"] == pytest.approx(T * one["tension_B"], rel=1e-14)


def test_chain_too_short_hands_back_the_iterate():
    scene = {**BASE, "params": {"theta_A_deg": 20.0, "theta_B_deg": 20.0},
             "options": {"nlp": {"chain_halflength": 0.5, "mesh_size": 0.025, **NOCHECK}}}
    res = claspopt.solve(scene, throw=False)
    assert not res.success and res.status == "chain_too_short"
    assert "contact reaches the end" in res.message
    assert res.nodes_A.shape[1] == 3 and res.nodes_B.shape[1] == 3
    assert res.stats["levels"]


def test_active_set_not_settled_hands_back_the_iterate(monkeypatch):
    """A round limit the loop cannot meet: the error names it and carries the last round."""
    from functools import partial

    from claspopt.clasp import nlp

    monkeypatch.setattr(nlp, "solve_level", partial(nlp.solve_level, max_rounds=1))
    scene = {**BASE, "params": {"theta_A_deg": 46.5, "theta_B_deg": 27.0},
             "options": {"nlp": {"mesh_size": 0.05, **NOCHECK}}}
    with pytest.raises(SolverError, match="did not settle in 1 rounds") as info:
        claspopt.solve(scene)
    assert info.value.status == "active_set_not_converged"
    res = info.value.result
    assert not res.success and res.status == "active_set_not_converged"
    assert res.mesh_size == res.stats["levels"][-1]["mesh_size"]
    assert np.all(np.isfinite(res.nodes_A)) and np.all(np.isfinite(res.nodes_B))
    assert res.stats["levels"][-1]["rounds"] == 1
