"""Parts of method ``nlp`` checked without IPOPT: pair selection, the dense gap, the guess,
the monotonicity mark of a curve."""

import numpy as np
import pytest

from claspopt.elastic.nlp import _monotone
from claspopt.elastic.nlp_guess import initial_state, min_distance
from claspopt.elastic.nlp_mesh import graded_mesh
from claspopt.elastic.nlp_pairs import select_pairs, worst_gap
from claspopt.result import Result, Status


def crossing(lift):
    """Two straight half-rods crossing at right angles, B's axis ``lift`` above A's."""
    s = np.linspace(0.0, 2.0, 41)
    return {"h": 0.0, "A": {"u": s, "z": np.zeros_like(s)},
            "B": {"u": s, "z": np.full_like(s, lift)}}


def test_crossing_rods_gap_is_the_axis_distance_minus_one():
    for lift in (1.0, 1.2, 0.9):
        assert worst_gap(crossing(lift), refine=8)["gap"] == pytest.approx(lift - 1.0)


def test_pairs_only_near_the_other_rod_and_in_bands():
    st = crossing(1.1)
    p = select_pairs(st, (40, 40), False, cutoff=0.3, band=2)
    # A's nodes within 0.3 of B's surface: x^2 + 1.1^2 < 1.3^2, i.e. x < 0.69
    assert {i for i, _ in p.a_nodes} == set(range(14))
    # each node pairs with the segments about its nearest one (B's apex segment: 0..2)
    assert all(j <= 2 for _, j in p.a_nodes)
    assert p.covers(select_pairs(st, (40, 40), False, cutoff=0.2, band=1))
    assert not select_pairs(crossing(3.0), (40, 40), False).a_nodes


def test_guess_is_interlocked_and_does_not_penetrate():
    mA, mB = graded_mesh(10.0, 0.1, 3.0), graded_mesh(3.75, 0.1, 3.0)
    st = initial_state(mA, mB, {"w_A": 2.0, "w_B": 2.0}, (90.0, 90.0))
    assert min(min_distance(st["A"], st["B"])) >= 1.0 - 1e-9
    assert st["A"]["z"][0] < st["B"]["z"][0]  # A's apex below B's
    assert st["A"]["u"][-1] == pytest.approx(1.0) and st["B"]["z"][-1] == 0.0


def _res(theta_a, theta_b):
    return Result(model="elastic_clasp", method="nlp", effects=("bending",), params={},
                  success=True, status=Status.SUCCESS,
                  values={"theta_A_deg": theta_a, "theta_B_deg": theta_b})


def test_a_rising_angle_along_a_curve_is_marked_as_a_branch_jump():
    rs = [_res(150.0, 170.0), _res(140.0, 160.0), _res(141.0, 150.0)]
    _monotone(rs, [0.01, 0.02, 0.03])
    assert [r.success for r in rs] == [True, True, False]
    assert rs[2].status == Status.INVARIANT_VIOLATED and "theta_A" in rs[2].message


# the C^1 curve of the contact rows (claspopt.elastic.nlp_curve)

def _circle(h, R=1.25, length=2.0):
    """Nodes of a U-shaped half-rod on a circle of radius R (apex at the origin)."""
    s = np.arange(0.0, length + 1e-12, h)
    return s, R * np.sin(s / R), R - R * np.cos(s / R)


def test_curve_tangent_is_horizontal_at_the_apex_and_agrees_in_casadi():
    import casadi as ca

    from claspopt.elastic.nlp_curve import closest_on_segments, node_tangents

    s, u, z = _circle(0.1)
    tu, tz = node_tangents(u, z)
    assert tu[0] == pytest.approx(1.0) and tz[0] == pytest.approx(0.0, abs=1e-15)
    assert np.allclose(np.hypot(tu, tz), 1.0)
    U, Z, X = ca.SX.sym("u", u.size), ca.SX.sym("z", z.size), ca.SX.sym("x")
    j = np.arange(5, 9)
    d2s, ts = closest_on_segments(0.0, X, U, Z, node_tangents(U, Z, ca), j, ca)
    f = ca.Function("f", [U, Z, X], [d2s, ts])
    d2n, tn = closest_on_segments(0.0, 0.9, u, z, node_tangents(u, z), j)
    d2c, tc = (np.asarray(v).ravel() for v in f(u, z, 0.9))
    assert np.allclose(d2c, d2n, atol=1e-14) and np.allclose(tc, tn, atol=1e-14)


@pytest.mark.parametrize("R", [1.25, 2.0])
def test_curve_contact_location_and_tangent_converge_at_second_order(R):
    """A point one unit from a circle of radius R on its concave side: the closest point on
    the curve of the circle's nodes and the tangent there, at h and h/2 (a polyline would
    give the segment's angle: an O(h) error)."""
    from claspopt.elastic.nlp_curve import closest_on_curve, curve_tangent_angle

    a = 0.3713  # angle of the true contact point, not at a node
    errs = []
    for h in (0.1, 0.05, 0.025):
        s, u, z = _circle(h, R)
        pu = R * np.sin(a) - np.sin(a)
        pz = R - R * np.cos(a) + np.cos(a)
        d2, j, t = closest_on_curve(np.array([pu]), np.array([pz]), u, z)
        loc = s[j[0]] + t[0] * h
        ang = curve_tangent_angle(u, z, j, t)[0]
        assert np.sqrt(d2[0]) == pytest.approx(1.0, abs=1e-5)
        errs.append(max(abs(loc - R * a) / R, abs(ang - a)))
    assert errs[0] < 1e-3 * R
    assert errs[0] / errs[1] > 3.0 and errs[1] / errs[2] > 3.0, errs


def test_relaxed_polyline_rows_do_not_bind_before_the_curve_inside_the_u():
    """Nodes on the concave side: the polyline is nearer than the curve (the unrelaxed row
    would bind first) by at most the sagitta the safeguard rows are relaxed by."""
    from claspopt.elastic.nlp_curve import (
        apex_and_safeguard_rows,
        closest_on_segments,
        node_tangents,
    )

    s, u, z = _circle(0.1, R=1.1)
    rng = np.random.default_rng(1)
    pz, pu = rng.uniform(0.3, 1.0, 40), rng.uniform(0.0, 0.3, 40)
    i = np.arange(1, 41)  # non-apex nodes of the other rod
    P_u, P_z = np.concatenate([[0.0], pu]), np.concatenate([[0.0], pz])
    nearer = 0
    for jj in range(2, 12):
        j = np.full(40, jj)
        d, relax = apex_and_safeguard_rows(P_u, P_z, u, z, i, j)
        d2c, _ = closest_on_segments(0.0, pz, u, z, node_tangents(u, z), j, newton=8)
        curve = np.sqrt(pu ** 2 + d2c)
        nearer += int(np.sum(d < curve - 1e-6))
        assert np.all(d + relax >= curve - 1e-9)
    assert nearer >= 10  # 13 of these pairs: the test tells the two rows apart


def test_curve_gap_of_crossing_straight_rods_is_the_axis_distance_minus_one():
    from claspopt.elastic.nlp_pairs import worst_curve_gap

    for lift in (1.0, 1.2, 0.9):
        assert worst_curve_gap(crossing(lift))["gap"] == pytest.approx(lift - 1.0)
