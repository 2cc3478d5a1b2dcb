"""Unit tests of the graded meshes of the clasp NLP (claspopt.clasp.nlp_mesh) and of the
non-uniform segment bookkeeping in the layout, post-processing and corner recovery."""

import casadi as ca
import numpy as np
import pytest

from claspopt.clasp.nlp_layout import Layout2D, Pairs
from claspopt.clasp.nlp_mesh import RHO_MIN, corner_ratios, graded_segments
from claspopt.clasp.nlp_post import dual_cells, touchdown_arclength
from claspopt.clasp.nlp_recovery import apex_value, cell_means, touchdown_value
from claspopt.clasp.nlp_terms import contact_rows
from claspopt.scene import SceneError, load_scene

BASE = {"model": "ideal_clasp", "method": "nlp",
        "params": {"theta_A_deg": 100.0, "theta_B_deg": 15.0}}


def test_graded_segments_follow_the_spacing_field():
    """Spacing h*rho at each corner, growing by at most rate*h*(step) per node, capped at h,
    covering the length; halving h halves every corner spacing (so orders are orders in h)."""
    h, rate, L = 0.01, 10.0, 1.2
    seg = graded_segments(1.5, L, (0.02, 0.5), h, rate)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    assert s[-1] >= 1.5 and s[-1] - seg[-1] < 1.5
    assert seg.max() <= h * (1 + 1e-12)
    assert seg[0] == pytest.approx(h * 0.02, rel=rate * h)  # midpoint rule: + O(rate h) rel.
    near_td = np.argmin(np.abs(s[:-1] - L))
    assert seg[near_td] <= h * 0.5 * (1 + 2 * rate * h) + 1e-15
    growth = np.abs(np.diff(seg)) / seg[:-1]
    assert growth.max() <= 1.1 * rate * h  # smooth: relative growth ~ rate*h per node
    fine = graded_segments(1.5, L, (0.02, 0.5), h / 2, rate)
    assert fine[0] == pytest.approx(seg[0] / 2, rel=2 * rate * h)


def test_corner_ratios_pair_apex_with_partner_force():
    """The apex spacing is the force ratio T_other sin^2(theta_other/2)/T_own over W, the
    touch-downs keep h; small ratios are floored."""
    a, b = np.radians(100.0), np.radians(15.0)
    tb = np.cos(a / 2) / np.cos(b / 2)
    r = corner_ratios(a, b, 0.3)
    assert r["A"] == pytest.approx((tb * np.sin(b / 2) ** 2 / 0.3, 1.0), rel=1e-14)
    assert r["B"] == pytest.approx((min(1.0, np.sin(a / 2) ** 2 / tb / 0.3), 1.0), rel=1e-14)
    tiny = corner_ratios(np.radians(1e-6), np.radians(1e-6), 0.3)
    assert tiny["A"][0] == RHO_MIN


def test_layout_links_use_each_segment_length():
    seg = np.array([0.01, 0.02, 0.04])
    lay = Layout2D(3, 2, seg, 0.05)
    np.testing.assert_array_equal(lay.sA, [0.0, 0.01, 0.03, 0.07])
    assert lay.hA == 0.04 and lay.hB == 0.05
    X = ca.SX.sym("x", lay.nx)
    g = ca.Function("g", [X], [lay.symbolic(X).inextensibility()[0].expr])
    rA = np.stack([lay.sA, 0 * lay.sA, 0 * lay.sA], 1)  # straight along x, exact lengths
    rB = np.stack([[0.0, 0.05, 0.1], [0, 0, 0], [1.0, 1.0, 1.0]], 1)
    assert np.max(np.abs(np.asarray(g(lay.from_positions(rA, rB))))) < 1e-15
    with pytest.raises(ValueError, match="segment lengths"):
        Layout2D(2, 2, np.array([0.1, 0.0]), 0.1)


def test_node_segment_rows_use_the_segment_lengths():
    """The node-line distance of a graded polygon: |w|^2 - (w.e)^2/h_k^2 with each segment's
    own length (a wrong h would not give the exact squared distance)."""
    xs = np.array([0.0, 0.1, 0.4])
    pA = tuple(ca.DM(v) for v in (np.array([0.25]), np.array([0.7]), np.array([0.0])))
    pB = tuple(ca.DM(v) for v in (xs, 0 * xs, 0 * xs))
    pairs = Pairs(a_on_b=np.array([[0, 1]]))
    d2 = float(contact_rows(pA, pB, pairs, 0.1, np.diff(xs))[0])
    assert d2 == pytest.approx(0.49, rel=1e-14)


def test_dual_cells_and_touchdown_on_a_graded_polygon():
    seg = np.array([0.01, 0.02, 0.03, 0.05, 0.05])
    s, lo, hi = dual_cells(seg, 5)
    np.testing.assert_allclose(lo, [-0.005, 0.005, 0.02, 0.045, 0.085, 0.135])
    np.testing.assert_allclose(hi, [0.005, 0.02, 0.045, 0.085, 0.135, 0.16])
    r = np.stack([s, 0 * s, 0 * s], 1)  # straight strand along +x from the apex
    L, free = touchdown_arclength(r, seg, np.array([0.12, 1.0, 0.0]))
    assert L == pytest.approx(0.12, abs=1e-15) and free == 0
    L, free = touchdown_arclength(r, seg, np.array([0.05, 1.0, 0.0]))
    assert L == pytest.approx(0.05, abs=1e-15) and free == 2


def test_corner_fits_exact_on_a_graded_mesh():
    """Exact cell means of a + b s + c s^2 (apex) and of a line (touch-down) on a graded
    mesh are fitted exactly: the fits use each cell's own extent."""
    seg = graded_segments(0.5, 0.4, (0.05, 0.2), 0.02, 10.0)
    n = len(seg)
    s, lo, hi = dual_cells(seg, n)
    a, b = np.maximum(lo, 0.0), hi

    def mean(f_int):
        return (f_int(b) - f_int(a)) / (b - a)

    means = mean(lambda x: 3.0 * x - 2.0 * x**2 / 2 + 0.5 * x**3 / 3)
    assert apex_value(means, seg) == pytest.approx(3.0, rel=1e-12)
    L = 0.4
    means = 2.0 + 0.7 * (L - (a + b) / 2)
    assert touchdown_value(means, seg, L) == pytest.approx(2.0, rel=1e-12)


def test_graded_mesh_needs_planar():
    import claspopt

    with pytest.raises(SceneError, match="mesh.*graded.*3d"):
        claspopt.solve({**BASE, "options": {"nlp": {"mesh": "graded", "variant": "3d"}}})
    with pytest.raises(SceneError, match="mesh"):
        load_scene({**BASE, "options": {"nlp": {"mesh": "adaptive"}}})


def test_cell_means_divide_by_the_dual_cell():
    seg = np.array([0.01, 0.02, 0.04, 0.04])
    s, lo, hi = dual_cells(seg, 4)
    r = np.stack([s, 0 * s, 0 * s], 1)
    r[:, 0] = 0.0
    r[:, 1] = s  # straight along y from the apex: no turning
    lam, kap = cell_means(r, seg, np.array([0.01, 0.015, 0.03, 0.04, 0.0]))
    np.testing.assert_allclose(lam, [1.0, 1.0, 1.0, 1.0, 0.0])
    np.testing.assert_allclose(kap, 0.0, atol=1e-12)


def test_touchdown_fit_ignores_one_lattice_outlier():
    """Theil-Sen: a line through 8 cells with one cell 4 % low still gives the exact value
    (a least-squares line would move by about 1.5 %)."""
    seg = np.full(60, 0.01)
    L = 0.4737
    s, lo, hi = dual_cells(seg, 60)
    means = 0.5 + 0.2 * (L - (lo + hi) / 2)
    last = np.flatnonzero(hi <= L)[-1]
    means[last] *= 0.96
    assert touchdown_value(means, seg, L) == pytest.approx(0.5, rel=1e-12)
