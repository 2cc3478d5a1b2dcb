"""Why method ``bvp`` refuses ``shearable``: its point contacts kink a Timoshenko centreline
into the partner tube (issue 13; README, elastic clasp).

A point force F on a shearable rod makes the shear force n1 jump by F, hence the shear strain
g = n1/GA_s by F/GA_s: the centreline tangent r' = e d3 + g d1 gets a corner (at an apex the
two sides rise by +-F/(2 GA_s)), and both sides turn toward the partner, so near the contact
the centreline comes closer than D to the partner's. To first order the distance along the
side is 1 - g x + c x^2, with a minimum 1 - g^2/(4c): the overlap grows like (F/GA_s)^2 and
vanishes only in the Kirchhoff limit GA_s -> infinity. No equilibrium of point contacts
exists for a shearable rod; its contact is distributed (method ``nlp`` resolves it node by
node).

Measured here on the strong form itself: bvp's checked diamond of configuration 3
(extensible, f_z = 0.05) re-solved in the same contact set with the shear law at
GA_s/EA = 300, 100, 30, 10, 3, 1, 0.6, 0.3 gives the smallest surface gap -2.19e-7, -1.95e-6,
-1.98e-5, -1.47e-4, -1.12e-3, -5.84e-3, -1.18e-2, -2.81e-2 D, always next to A's apex
(s_A = 3e-4 ... 0.057) against B near its contact point: local exponents 1.99, 1.92, 1.83,
1.68 (-> 2 as GA_s -> infinity, the leading order above), and at the physical GA_s/EA = 0.3
(Cowper's kappa_s = 0.9, nu = 1/2) 28,000 times the check's tolerance of 1e-6 D.
"""

import math
from dataclasses import replace

import pytest

from claspopt import load_scene, solve
from claspopt.elastic import bvp
from claspopt.elastic.bvp_checks import diagnose
from claspopt.elastic.bvp_rod import SHEAR_RATIO
from claspopt.elastic.bvp_system import solve_state
from claspopt.spec import SceneError

CONF3 = {"l_A": 20.0, "w_A": 2.0, "l_B": 7.5, "w_B": 2.0, "f_z": 0.05}
TOL = 1e-6


def _scene(effects):
    return load_scene({"model": "elastic_clasp", "method": "bvp", "effects": effects,
                       "params": CONF3})


@pytest.fixture(scope="module")
def overlaps():
    """Smallest surface gap (D) and its location per GA_s/EA, from GA_s large to physical."""
    prob, st, d = bvp.checked_state(_scene(["bending", "extensible"]))
    assert d.status == "success" and st.contacts.name == "diamond"
    out = {math.inf: (d.checked["min_gap"], None)}
    for ga in (300.0, 100.0, 30.0, 10.0, 3.0, 1.0, SHEAR_RATIO):
        laws = {k: replace(getattr(prob, k), shearable=True, shear_ratio=ga)
                for k in ("law_A", "law_B")}
        sheared = replace(prob, **laws)
        st = solve_state(sheared, st, ("f_z", CONF3["f_z"]), TOL, 100000)
        dd = diagnose(sheared, st, TOL)
        out[ga] = (dd.checked["min_gap"], dd.minima[0])
    return out


@pytest.mark.slow
def test_point_contacts_of_a_shearable_rod_overlap_like_ga_to_minus_two(overlaps):
    assert overlaps[math.inf][0] >= -TOL  # Kirchhoff: the diamond is admissible
    g300, g100 = overlaps[300.0][0], overlaps[100.0][0]
    assert g300 < 0 and g100 < 0
    # leading order (F/GA_s)^2: the local exponent between GA_s = 100 and 300 is 2 up to the
    # next order, which is O(F/GA_s) ~ 1e-3 relative; measured 1.99
    exponent = math.log(g100 / g300) / math.log(3.0)
    assert 1.9 <= exponent <= 2.1, exponent
    gaps = [overlaps[ga][0] for ga in (300.0, 100.0, 30.0, 10.0, 3.0, 1.0, SHEAR_RATIO)]
    assert all(b < a for a, b in zip(gaps, gaps[1:], strict=False))  # deeper as GA_s falls
    gap, s_A, s_B = overlaps[SHEAR_RATIO][1]
    # the physical shear stiffness: far beyond the check's tolerance, next to A's apex
    assert gap < -1e4 * TOL, gap
    assert s_A < 0.1 and s_B > 0.5, (s_A, s_B)


def test_bvp_refuses_shearable_and_says_why():
    with pytest.raises(SceneError, match=r"shearable.*GA_s.*'nlp'"):
        solve(_scene(["bending", "extensible", "shearable"]))
