"""Complementarity against independent BVPs of the contact set it finds (point, two points).

The oracle BVPs (:mod:`claspopt.rod.contact_bvp`, SciPy ``solve_bvp``) assume the contact
type; they are started from the complementarity solution but converge on their own to
``tol = 1e-10``. The complementarity method enforces the gap at the mesh nodes, so an isolated
contact point is located at a node: its position is accurate to ``h/2`` in arc length (and
angle, on the unit circle); heights and forces converge faster.
"""

import math

import numpy as np
import pytest

from claspopt import load_scene, solve
from claspopt.rod.contact_bvp import point_contact, two_point_contact
from claspopt.rod.model import Geometry

N = 200


def comp(length, width, f_z):
    return solve(load_scene({"model": "rod_on_cylinder", "method": "complementarity",
                             "effects": ["bending"],
                             "params": {"length": length, "width": width, "f_z": f_z},
                             "options": {"complementarity": {"n_intervals": N}}}))


@pytest.mark.parametrize("length, width, f_z", [(7.5, 2.0, 0.01), (20.0, 2.0, 0.0305)])
def test_two_point_contact_oracle(length, width, f_z):
    r = comp(length, width, f_z)
    assert r.contact == "two_points"
    X = np.array([r.theta, r.curvature, r.y, r.z])
    o = two_point_contact(Geometry(length, width, math.pi / 2), f_z, r.s, X, r.c_z,
                          -r.clamp_force_y, r.s_touchdown, r.contact_half_angle)
    h = length / 2 / N
    assert o.point_force > 0 and o.min_gap > -1e-10  # the oracle solution is admissible
    assert abs(r.contact_half_angle - o.alpha) <= h / 2
    assert abs(r.s_touchdown - o.s_contact) <= h / 2
    assert abs(r.c_z - o.c_z) <= h**2
    # P = f_z / cos(beta): the node snapping of beta gives |dP|/P <= tan(beta) h/2
    assert abs(r.point_force_touchdown / o.point_force - 1) <= math.tan(o.alpha) * h / 2


@pytest.mark.parametrize("length, width, f_z", [(20.0, 14.0, 0.05), (20.0, 2.0, 0.01)])
def test_point_contact_oracle(length, width, f_z):
    r = comp(length, width, f_z)
    assert r.contact == "point"
    X = np.array([r.theta, r.curvature, r.y, r.z])
    o = point_contact(Geometry(length, width, math.pi / 2), f_z, r.s, X, r.c_z,
                      -r.clamp_force_y)
    h = length / 2 / N
    assert o.kappa_contact < 1 and o.min_gap > -1e-10  # admissible: flatter than the cylinder
    assert abs(r.c_z - o.c_z) <= h**2
    assert r.point_force_apex == pytest.approx(o.point_force, rel=1e-6)
