"""Thinning: method bvp's line contact against method nlp on two meshes (configuration 3,
f_z = 0.05), for the linear axial law (bending + extensible + thinning) and the neo-Hookean
one (bending + extensible + neo_hookean + thinning).

The two methods share no discretisation: bvp collocates the strong form with the contact
curve and its pressure as unknowns (claspopt/elastic/lc_*.py), started from its own
point-contact solution without thinning; nlp minimises the energy on nodes with contact rows.

Measured, linear law (lcbvp): line theta(0.01 D) A 74.9501, B 47.7340, h 12.387672, max strain
0.133428, contact ends a 0.75124, b 0.97271 (self-converged: 16 -> 32 contact elements change
theta(eps) by 7.7e-4 deg, h by 2.7e-8). nlp at meshes 0.1 / 0.05 / 0.025: theta_A(eps)
75.600 / 75.246 / 75.034 (off by 0.650 / 0.296 / 0.084), theta_B(eps) 48.376 / 48.140 /
47.939 (0.642 / 0.406 / 0.205), max strain 0.1293 / 0.1310 / 0.1323 (4.1e-3 / 2.4e-3 /
1.15e-3), a 0.60 / 0.65 / 0.70, b 0.80 / 0.90 / 0.925 (node-quantised extreme rows), h
12.387523 / 12.387068 / 12.387284 (not monotone; off by 1.5e-4 / 6.0e-4 / 3.9e-4).
Energy (lcnh): line 0.190108, nlp 0.190050 / 0.190088 at 0.05 / 0.025 (off by 5.8e-5 /
2.1e-5).

Measured, neo-Hookean law (lcnh): line theta(0.01 D) A 74.6421, B 47.8350, h 12.445913, max
strain 0.148346, energy 0.193625, contact ends a 0.75167, b 0.96677 (16 -> 32 elements:
theta(eps) 7.7e-4 deg, h 2.5e-8). nlp at meshes 0.05 / 0.025: theta_A(eps) 74.9446 / 74.7204
(off by 0.302 / 0.078), theta_B(eps) 48.2450 / 48.0298 (0.410 / 0.195), max strain 0.145853 /
0.147158 (2.5e-3 / 1.19e-3), energy 0.193567 / 0.193602 (5.8e-5 / 2.3e-5), h 12.445261 /
12.445475 (6.5e-4 / 4.4e-4), a 0.65 / 0.70, b 0.90 / 0.925. nlp's first-order Richardson
estimate of its fine error, |Q(0.05) - Q(0.025)|: 0.224 deg (A), 0.215 deg (B), 1.3e-3
(strain), 3.6e-5 (energy), 2.1e-4 (h; its error 4.4e-4 is 2.1x that: h has no order).

Tolerance from nlp's observed order: its theta(eps) and strain errors against the line fall
by 2.2-3.9x (A), 1.6-2.1x (B), 1.7-2.1x (strain), 2.5-2.8x (energy) per halving, order
>= 0.66, about 1 on the finer pair. With order p = 1 the Richardson estimate of nlp's error
at the fine mesh is its change between the two meshes, |Q(0.05) - Q(0.025)|; the test asks
the line's value to lie within 1.5x that estimate of nlp's fine value, and nlp's error to
fall under refinement. h has no order (nlp's h is not monotone in the mesh, linear law): it
keeps the bvp - nlp bound of the point-contact crosscheck, 1e-3. The extreme-contact angles
are not compared: nlp's do not converge (A 102.19 / 96.76 / 91.67, line 86.81, linear law).
"""

import numpy as np
import pytest

from claspopt import load_scene, solve

pytestmark = pytest.mark.slow

PARAMS = {"l_A": 20.0, "w_A": 2.0, "l_B": 7.5, "w_B": 2.0, "f_z": 0.05}
LAWS = {"linear": ["bending", "extensible", "thinning"],
        "neo_hookean": ["bending", "extensible", "neo_hookean", "thinning"]}
MESHES = (0.05, 0.025)
ORDERED = ("theta_A_eps01_deg", "theta_B_eps01_deg", "max_strain", "energy")


def _scene(effects, method, options=None):
    return load_scene({"model": "elastic_clasp", "method": method, "effects": effects,
                       "params": PARAMS, "options": options or {}})


@pytest.fixture(scope="module", params=list(LAWS))
def effects(request):
    return LAWS[request.param]


@pytest.fixture(scope="module")
def line(effects):
    return solve(_scene(effects, "bvp"))


@pytest.fixture(scope="module")
def nlp(effects):
    return [solve(_scene(effects, "nlp", {"nlp": {"mesh": m, "check_mesh": False}}))
            for m in MESHES]


def test_line_contact_solves_and_checks(line):
    v = line.values
    assert line.success, line.message
    assert v["contact_type"] == "line"
    assert v["theta_mesh_error_deg"] < 0.01 and v["h_mesh_error"] < 1e-5
    assert v["min_gap"] > -1e-5
    # rho(0) = 0 is a boundary condition (B's contact end): rounding reads -7e-13 there
    assert np.min(line.arrays["curve_rho"]) >= 0.0
    assert np.min(line.arrays["line_pressure_A"]) >= -1e-10
    assert np.min(line.arrays["line_pressure_B"]) >= -1e-10
    assert v["contact_force_apex_A"] == 0.0 == v["contact_force_apex_B"]


@pytest.mark.parametrize("key", ORDERED)
def test_line_within_nlp_richardson_band(line, nlp, key):
    coarse, fine = (r.values[key] for r in nlp)
    ref = line.values[key]
    assert all(r.success for r in nlp)
    assert abs(fine - ref) < abs(coarse - ref), (coarse, fine, ref)
    assert abs(fine - ref) <= 1.5 * abs(coarse - fine), (coarse, fine, ref)


@pytest.mark.parametrize("key", ["contact_halflength_A", "contact_halflength_B"])
def test_nlp_contact_ends_move_toward_the_line_ends(line, nlp, key):
    coarse, fine = (r.values[key] for r in nlp)
    ref = line.values[key]
    assert abs(fine - ref) < abs(coarse - ref), (coarse, fine, ref)


def test_wall_distance_agrees(line, nlp):
    for r in nlp:
        assert abs(r.values["h"] - line.values["h"]) < 1e-3
