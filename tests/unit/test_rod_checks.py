"""The complementarity method's a-posteriori arc check (issue 10 item 4): two estimates of
the touch-down that disagree by more than two intervals make the result fail."""

import math

from claspopt.rod.contact import _arc_extent_check


def test_arc_extent_check_passes_within_two_intervals():
    h = 0.025
    v = {"contact_half_angle": 0.158, "contact_half_angle_nodes": 0.158 + 1.9 * h}
    assert _arc_extent_check("arc", v, h) is None
    assert _arc_extent_check("point", {}, h) is None  # only arcs have two estimates


def test_arc_extent_check_fails_beyond_two_intervals_and_names_remedies():
    h = 0.025
    # the start commit's (l, w, f_z) = (20, 19.5, 5): Hamiltonian 2.67 deg, nodes 10.0 deg
    v = {"contact_half_angle": math.radians(2.67), "contact_half_angle_nodes": 0.175}
    msg = _arc_extent_check("arc", v, h)
    assert msg is not None and "n_intervals" in msg and "collocation" in msg


def test_bench_cost_exponent_fits_the_degree_4_newton_rows():
    from claspopt.rod.bench import cost_exponent

    rows = [{"method": "collocation (Newton continuation)", "d": 4, "n": n, "tc": 1e-3 * n**1.5}
            for n in (10, 20, 40)]
    rows += [{"method": "collocation (IPOPT)", "d": 4, "n": 10, "tc": 9.0},
             {"method": "collocation (Newton continuation)", "d": 6, "n": 10, "tc": 9.0}]
    assert abs(cost_exponent(rows) - 1.5) < 1e-12
    assert cost_exponent(rows[:1]) is None  # one mesh size: no fit
