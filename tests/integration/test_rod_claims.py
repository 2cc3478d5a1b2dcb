"""The rod's claims (issue 10 item 6): the verdict follows from numbers checked here."""

from __future__ import annotations

from claspopt import load_scene, solve
from claspopt.claim import ASSUMPTION_VIOLATED
from claspopt.rod.claims import claim_rod_b_straight, claim_rod_circular_arc


def test_circular_arc_is_an_assumption_violated_at_low_load():
    c = claim_rod_circular_arc(quick=True)
    assert c.verdict == ASSUMPTION_VIOLATED
    assert c.checked and c.by_construction
    # the numbers behind it: rod A at f_z = 0.005, arc BVP inadmissible (alpha < 0) or lost,
    # complementarity finds a point contact at the symmetry plane carrying 2 f_z
    p = {"length": 20.0, "width": 2.0, "f_z": 0.005}
    comp = solve(load_scene({"model": "rod_on_cylinder", "method": "complementarity",
                             "effects": ["bending"], "params": p}))
    assert comp.contact == "point" and comp.phi_deg == 180.0
    assert abs(comp.point_force_apex - 2 * p["f_z"]) < 1e-6 * p["f_z"]
    assert "20.0" not in c.computed and "point" in c.computed["A (conf. 1-3) = B (conf. 2)"]


def test_straight_rod_b_says_what_it_checks():
    c = claim_rod_b_straight()
    assert c.checked and c.by_construction
