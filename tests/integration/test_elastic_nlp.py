"""Method ``nlp`` of the elastic clasp: bad input, the rigid-B oracle (rod A on a rigid
cylinder, ``rod_on_cylinder``), the A/B swap, and the hard cases of issue 13.

Measured at mesh 0.05 (report of branch el-nlp): the wall distance h agrees with the
rod-on-cylinder's c_z to 1-4e-4 (O(h^2)); the opening angle agrees for the point contact
(180 deg both) but not to a mesh-order tolerance for the two-point and arc contacts.

Branch smooth (issue 13): the apex rows act on the other rod's C^1 curve
(:mod:`claspopt.elastic.nlp_curve`), which removed the vertex-pinning of the corner contacts
(configuration 3: theta_A, theta_B within 0.07 and 0.10 deg of bvp at mesh 0.05, from 0.5
and 0.75 deg) and of the rigid-B two-point contact at mesh 0.05 (0.053 deg, 164.353 against
164.405, from 3.45 deg; at mesh 0.1 it is 11.1 deg off: near the arc's onset the contact is
nearly conformal and its location ill-conditioned on coarse meshes), but not the arc-type
cases: the rigid-B arc is 0.53 deg off (125.19 against 125.72, from 0.85) and configuration
4's Kirchhoff case, rod A on a rigid cylinder too, 1.99 deg (170.50 against 168.51, arc).
There the rod leaves the cylinder at the end of a wrapped arc with a continuous curvature,
where the gap grows like the cube of the distance from the lift-off point: the discrete
minimum floats 2e-7 D off the arc and carries the whole arc's load at its end row, whose
location is ill-conditioned. They stayed strict expected failures carrying these numbers.

Branch el13b (issue 13): at the end of a wrapped arc theta is read from the rod's first
integral with curvature continuity there (claspopt.elastic.nlp_arc; the extreme row diverged:
126.11/125.19/124.72 on meshes 0.1/0.05/0.025): rigid-B arc 125.744 against 125.719 at mesh
0.05 (0.025 deg; 0.0076 at 0.025), configuration 4 168.495 against 168.506 (0.011 deg; the
two-point case 164.396 against 164.405, 0.009 deg, its apex gap below h^3 so read as an arc);
and the meshes are fine over 1.5 D at the clamps (configuration 4's h 5.85469 against c_z
5.85431, 3.8e-4 against 4.5e-3 on the old mesh). The two xfails pass.
"""

import pytest

from claspopt import solve
from claspopt.scene import load_scene
from claspopt.spec import SceneError


def scene(params, effects=("bending",), mesh=0.1, check_mesh=False, **opts):
    return load_scene({"model": "elastic_clasp", "effects": list(effects), "params": params,
                       "options": {"nlp": {"mesh": mesh, "check_mesh": check_mesh, **opts}}})


def rod(f_z, effects=("bending",), method="complementarity"):
    return solve(load_scene({"model": "rod_on_cylinder", "method": method,
                             "effects": list(effects),
                             "params": {"length": 20.0, "width": 2.0, "f_z": f_z}}))


RIGID_B = {"l_A": 20.0, "w_A": 2.0, "l_B": 7.5, "w_B": 7.5}


@pytest.mark.parametrize("params, effects, word", [
    ({"l_A": 20, "w_A": 21, "l_B": 7.5, "w_B": 2, "f_z": 0.05}, ["bending"], "w_A"),
    ({"l_A": 20, "w_A": 2, "l_B": 7.5, "w_B": 2, "f_z": 0.05, "h": 3.0}, ["bending"], "f_z"),
    ({"l_A": 20, "w_A": 2, "l_B": 7.5, "w_B": 2}, ["bending"], "neither"),
    ({"l_A": 20, "w_A": 2, "l_B": 7.5, "w_B": 2, "f_z": 0.05}, ["bending", "neo_hookean"],
     "extensible"),
    ({"l_A": 20, "w_A": 2, "l_B": 7.5, "w_B": 2, "h": 30.0}, ["bending"], "extensible"),
])
def test_bad_input_names_the_key(params, effects, word):
    with pytest.raises(SceneError, match=word):
        scene(params, effects)


def test_rigid_B_point_contact_is_the_rod_on_a_cylinder():
    # f_z = 0.01: rod A touches the (rigid, straight) rod B at its apex only
    r = solve(scene({**RIGID_B, "f_z": 0.01}, continuation_steps=3))
    o = rod(0.01)
    assert o.contact == "point" and r.contact_type == "apex"
    assert r.theta_A_deg == o.phi_deg == 180.0
    assert r.theta_B_deg == 180.0  # B stays straight
    # h (A's clamp above B's axis) = c_z to the O(h^2) of the polyline: 2.5e-3 at mesh 0.1
    assert abs(r.h - o.c_z) <= 0.25 * 0.1 ** 2
    assert r.values["min_gap_dense"] > -0.25 * 0.1 ** 2 * max(r.max_curvature_A, 1.0)


@pytest.mark.slow
@pytest.mark.parametrize("f_z, kind", [(0.0305, "two_points"), (0.05, "arc")])
def test_rigid_B_wall_distance_matches_rod_on_cylinder(f_z, kind):
    r = solve(scene({**RIGID_B, "f_z": f_z}, mesh=0.05))
    o = rod(f_z)
    assert o.contact == kind
    assert abs(r.h - o.c_z) <= 0.25 * 0.05 ** 2


@pytest.mark.slow
@pytest.mark.parametrize("f_z, tol", [
    # two points: 0.053 deg at mesh 0.05 (164.353 against 164.405) but 11.1 deg at mesh 0.1
    # (175.54: the contact 0.039 D from the apex instead of 0.136): no order, so the bound is
    # the original test's 0.5 deg, not one set from a convergence rate
    (0.0305, 0.5),
    # arc: theta from the rod's first integral at the arc's end (claspopt.elastic.nlp_arc);
    # measured 125.744 against 125.719 at mesh 0.05 (the extreme row: 125.184)
    (0.05, 0.5),
])
def test_rigid_B_opening_angle_matches_rod_on_cylinder(f_z, tol):
    r = solve(scene({**RIGID_B, "f_z": f_z}, mesh=0.05))
    assert abs(r.theta_A_deg - rod(f_z).phi_deg) <= tol


@pytest.mark.slow
def test_rigid_B_arc_end_converges_at_second_order():
    # theta at the arc's end from the rod's first integral (claspopt.elastic.nlp_arc): errors
    # measured 0.094 and 0.025 deg at meshes 0.1 and 0.05 (0.0076 at 0.025); O(h^2) divides
    # by 4, the bound 3 leaves room for the fit's mixing (the extreme row diverged instead:
    # 126.10, 125.18, 124.63)
    ref = rod(0.05).phi_deg
    errs = []
    for mesh in (0.1, 0.05):
        r = solve(scene({**RIGID_B, "f_z": 0.05}, mesh=mesh))
        assert r.values["arc_end_A"] is True
        errs.append(abs(r.theta_A_deg - ref))
    assert errs[1] < errs[0] / 3.0, errs


CONF4 = {"l_A": 20.0, "w_A": 14.0, "l_B": 7.5, "w_B": 7.5}


@pytest.mark.slow
def test_conf4_kirchhoff_is_rod_A_on_a_rigid_cylinder():
    # inextensible straight rod B (l_B = w_B) cannot deflect: the clasp IS rod A on a rigid
    # cylinder of diameter D (B's axis at z = 0, so h is the cylinder's c_z)
    r = solve(scene({**CONF4, "f_z": 0.1}, mesh=0.05))
    o = solve(load_scene({"model": "rod_on_cylinder", "method": "complementarity",
                          "effects": ["bending"],
                          "params": {"length": 20.0, "width": 14.0, "f_z": 0.1}}))
    assert o.contact == "arc"
    assert r.theta_B_deg == 180.0  # B stays straight
    assert abs(r.h - o.c_z) <= 0.25 * 0.05 ** 2
    assert abs(r.theta_A_deg - o.phi_deg) <= 0.5


@pytest.mark.slow
def test_rigid_B_extensible_wall_distance():
    r = solve(scene({**RIGID_B, "f_z": 0.05, "stiffness_ratio_B": 1e6},
                    ("bending", "extensible"), mesh=0.05))
    # the arc BVP as the reference: rod_on_cylinder's complementarity method returned a
    # wrong minimum reported as success here (phi = 307 deg, c_z = 6.37 against 8.80005)
    o = rod(0.05, ("bending", "extensible"), method="collocation")
    assert o.contact == "arc"
    assert abs(r.h - o.c_z) <= 0.25 * 0.05 ** 2


@pytest.mark.slow
def test_swapping_A_and_B_swaps_the_outputs():
    a = solve(scene({"l_A": 7.5, "w_A": 2.0, "l_B": 7.5, "w_B": 7.5, "f_z": 0.05},
                    ("bending", "extensible")))
    b = solve(scene({"l_A": 7.5, "w_A": 7.5, "l_B": 7.5, "w_B": 2.0, "f_z": 0.05},
                    ("bending", "extensible")))
    assert b.theta_A_deg == pytest.approx(a.theta_B_deg, abs=1e-4)
    assert b.theta_B_deg == pytest.approx(a.theta_A_deg, abs=1e-4)
    assert b.energy == pytest.approx(a.energy, rel=1e-6)
    # B's clamps are the lower wall: swapping the rods keeps the wall distance
    assert b.h == pytest.approx(a.h, abs=1e-5)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["elastic_hard_onset", "elastic_hard_high_load",
                                  "elastic_hard_conf4_high_load", "elastic_hard_straight_B"])
def test_hard_cases_converge_or_fail_with_a_status(name):
    d = load_scene(name).to_dict(defaults=False)
    d["options"] = {"nlp": {"mesh": 0.1, "check_mesh": False}}
    r = solve(load_scene(d), throw=False)
    assert r.status is not None
    if r.success:
        assert 0.0 < r.theta_A_deg <= 180.0 and 0.0 < r.theta_B_deg <= 180.0
    else:
        assert r.message
