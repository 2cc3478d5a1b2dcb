"""The arc-end read-out of method ``nlp`` (:mod:`claspopt.elastic.nlp_arc`) against an
independent solution: ``rod_on_cylinder``'s arc BVP (collocation, its own discretisation),
sampled like the nlp's half-rod (segment angles at the midpoints of segments of length h,
turning rates at the nodes). The read-out fits ``n_u`` and the first integral ``H`` on the
free strand and solves the curvature-continuity condition at the arc's end for the tangent
angle there; it must return the BVP's touch-down angle to the sampling's O(h^2).
"""

import math

import numpy as np
import pytest

from claspopt import solve
from claspopt.elastic.nlp_arc import END_MARGIN, MIN_FREE_NODES, end_from_first_integral
from claspopt.scene import load_scene

BBAR = 1.0 / 16.0


@pytest.fixture(scope="module")
def arc():
    r = solve(load_scene({"model": "rod_on_cylinder", "method": "collocation",
                          "effects": ["bending"],
                          "params": {"length": 20.0, "width": 2.0, "f_z": 0.05}}))
    assert r.contact == "arc"
    a = r.arrays
    # rod_on_cylinder runs from the clamp (s = 0, theta = 90 deg) to the apex (s = L/2):
    # in the nlp's frame the half-rod rises from its apex, s' = L/2 - s, phi = theta
    half = float(a["s"][-1])
    return {"s": half - a["s"][::-1], "phi": a["theta"][::-1], "half": half,
            "s_end": half - r.values["s_touchdown"], "phi_deg": r.phi_deg,
            "point_force": r.values["point_force_touchdown"]}


def _sampled(arc, h):
    nodes = np.arange(0.0, arc["half"] + 1e-9, h)
    mid = 0.5 * (nodes[1:] + nodes[:-1])
    phi = np.interp(mid, arc["s"], arc["phi"])
    s, dphi, ph = nodes[1:-1], np.diff(phi) / h, 0.5 * (phi[1:] + phi[:-1])
    free = s > arc["s_end"] + END_MARGIN * h
    assert np.sum(free) >= MIN_FREE_NODES
    return {"phi": ph[free], "dphi": dphi[free], "lam": np.ones(int(np.sum(free)))}


def test_arc_end_from_the_first_integral_of_an_independent_solution(arc):
    errors = []
    for h in (0.1, 0.05):
        raw = 180.0 - 2.0 * math.degrees(arc["s_end"]) + 1.0  # a start a degree off
        out = end_from_first_integral(_sampled(arc, h), BBAR, 0.05, raw)
        assert out is not None
        errors.append(abs(out["theta_deg"] - arc["phi_deg"]))
        # the shear of the free strand at the end is the BVP's point force
        assert out["point_force"] == pytest.approx(arc["point_force"], rel=1e-2)
    # O(h^2): halving h divides the error by about 4 (3 allows for the fit's mixing)
    assert errors[1] < 0.05 and errors[0] / errors[1] > 3.0, errors


def test_no_root_is_none():
    # a first integral below the arc's bending energy: no end of an arc exists
    free = {"phi": np.linspace(0.5, 1.5, 10), "dphi": np.zeros(10), "lam": np.ones(10)}
    assert end_from_first_integral(free, 10.0, 0.05, 120.0) is None
