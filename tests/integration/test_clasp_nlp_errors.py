"""Error paths and units of the clasp NLP."""

import pytest

import claspopt
from claspopt.result import SolverError

BASE = {"model": "ideal_clasp", "method": "nlp"}


def test_chain_too_short_is_a_clear_error():
    scene = {**BASE, "params": {"theta_A_deg": 20.0, "theta_B_deg": 20.0},
             "options": {"nlp": {"chain_halflength": 0.5, "mesh_size": 0.025}}}
    with pytest.raises(SolverError, match="contact reaches the end") as info:
        claspopt.solve(scene)
    assert info.value.status == "chain_too_short"


def test_units_scale_with_diameter_and_tension():
    opts = {"nlp": {"mesh_size": 0.025}}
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
