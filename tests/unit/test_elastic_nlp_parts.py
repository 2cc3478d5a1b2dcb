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
