"""Method ``bvp`` of elastic_clasp against oracles and invariants.

Rod B straight and rigid (inextensible with ``l_B = w_B``, chord clamps) makes rod A a rod on
a rigid cylinder: the point and two-point contact types of ``rod_on_cylinder`` (its
contact-type BVPs, :mod:`claspopt.rod.contact_bvp`, converged to 1e-10 on their own from the
complementarity solution) must be reproduced to the accuracy of ``solve_bvp`` (tol 1e-6 on
the residual; the outputs agree to ~1e-7 deg and ~1e-9 D), and so must the arc type (its
arc BVP by ``shooting``; slow, the oracle takes 5-30 s on a loaded machine).
"""

import math

import numpy as np
import pytest

from claspopt import load_scene, solve
from claspopt.rod.contact_bvp import point_contact, two_point_contact
from claspopt.rod.model import Geometry


def clasp(effects=("bending",), steps=0, **params):
    return load_scene({"model": "elastic_clasp", "method": "bvp", "effects": list(effects),
                       "params": params, "options": {"bvp": {"continuation_steps": steps}}})


def rod_oracle(length, width, f_z):
    r = solve(load_scene({"model": "rod_on_cylinder", "method": "complementarity",
                          "effects": ["bending"],
                          "params": {"length": length, "width": width, "f_z": f_z},
                          "options": {"complementarity": {"n_intervals": 80}}}))
    X = np.array([r.theta, r.curvature, r.y, r.z])
    g = Geometry(length, width, math.pi / 2)
    if r.contact == "point":
        return r.contact, point_contact(g, f_z, r.s, X, r.c_z, -r.clamp_force_y)
    return r.contact, two_point_contact(g, f_z, r.s, X, r.c_z, -r.clamp_force_y,
                                        r.s_touchdown, r.contact_half_angle)


@pytest.mark.parametrize("length, width, f_z, kind", [
    (20.0, 14.0, 0.05, "point"),
    (7.5, 2.0, 0.01, "two_points"),
])
def test_rigid_B_reproduces_rod_on_cylinder(length, width, f_z, kind):
    contact, o = rod_oracle(length, width, f_z)
    assert contact == kind
    r = solve(clasp(l_A=length, w_A=width, l_B=7.5, w_B=7.5, f_z=f_z))
    assert r.success, r.message
    assert r.contact_type == {"point": "apex_apex", "two_points": "B_apex_on_A"}[kind]
    assert abs(r.theta_A_deg - o.phi_deg) < 1e-5
    assert abs(r.h - o.c_z) < 1e-7  # rigid B's axis is at z = 0: h is the cylinder height
    if kind == "point":
        assert r.contact_force_apex_A == pytest.approx(o.point_force, rel=1e-7)
    else:
        assert r.contact_halflength_A == pytest.approx(length / 2 - o.s_contact, abs=1e-7)
        assert r.contact_force_a == pytest.approx(o.point_force, rel=1e-7)
        assert abs(r.contact_force_apex_A) < 1e-12  # A's apex is lifted off the cylinder
    assert r.theta_B_deg == 180.0 and r.min_gap > -1e-6


@pytest.mark.slow
@pytest.mark.parametrize("length, width, f_z", [(20.0, 2.0, 0.05), (20.0, 2.0, 0.1),
                                                (7.5, 2.0, 0.05)])
def test_rigid_B_reproduces_the_wrapped_arc(length, width, f_z):
    """The arc type: rod A wraps the rigid B's apex (rod_on_cylinder's arc BVP, shooting)."""
    o = solve(load_scene({"model": "rod_on_cylinder", "method": "shooting",
                          "effects": ["bending"],
                          "params": {"length": length, "width": width, "f_z": f_z}}))
    r = solve(clasp(l_A=length, w_A=width, l_B=7.5, w_B=7.5, f_z=f_z))
    assert r.success, r.message
    assert r.contact_type == "A_wraps_B_apex"
    assert abs(r.theta_A_deg - o.phi_deg) < 1e-5
    assert abs(r.h - o.c_z) < 1e-7
    assert r.contact_halflength_A == pytest.approx(length / 2 - o.s_touchdown, abs=1e-7)
    assert r.contact_force_a == pytest.approx(o.point_force_touchdown, rel=1e-7)
    assert r.max_line_pressure_A == pytest.approx(o.arc_pressure, rel=1e-7)


def test_swapping_A_and_B_swaps_the_outputs():
    a = solve(clasp(l_A=20.0, w_A=2.0, l_B=7.5, w_B=2.0, f_z=0.02))
    b = solve(clasp(l_A=7.5, w_A=2.0, l_B=20.0, w_B=2.0, f_z=0.02))
    assert a.success and b.success
    for x, y in (("theta_A_deg", "theta_B_deg"), ("contact_halflength_A",
                                                  "contact_halflength_B"),
                 ("contact_force_apex_A", "contact_force_apex_B"),
                 ("max_curvature_A", "max_curvature_B")):
        assert a.values[x] == pytest.approx(b.values[y], abs=1e-6)
        assert a.values[y] == pytest.approx(b.values[x], abs=1e-6)
    for k in ("h", "energy", "tip_gap"):
        assert a.values[k] == pytest.approx(b.values[k], abs=1e-6)


@pytest.mark.slow
def test_prescribed_h_and_seeding_reproduce_the_load_controlled_solution():
    """h imposed (bracketed along f_z, then held) returns the f_z that gives it; a solve
    seeded with a Result (as from method nlp) lands on the same solution without
    continuation."""
    ref = solve(clasp(l_A=20.0, w_A=2.0, l_B=7.5, w_B=2.0, f_z=0.05))
    by_h = solve(clasp(l_A=20.0, w_A=2.0, l_B=7.5, w_B=2.0, h=ref.h))
    assert by_h.success and by_h.f_z == pytest.approx(0.05, rel=1e-6)
    assert by_h.theta_A_deg == pytest.approx(ref.theta_A_deg, abs=1e-4)
    from claspopt.elastic.bvp import solve_from
    seeded = solve_from(clasp(l_A=20.0, w_A=2.0, l_B=7.5, w_B=2.0, f_z=0.05), ref)
    assert seeded.success and seeded.contact_type == ref.contact_type
    assert seeded.theta_B_deg == pytest.approx(ref.theta_B_deg, abs=1e-4)
