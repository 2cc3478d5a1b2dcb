"""The C^1 curve of the ``node_curve`` contact rows (claspopt.clasp.nlp_curve).

Independent oracle: a circle of radius R sampled at equal arc lengths. The curve interpolates
the nodes; its midpoints' radial error is O(h^4) (cubic Hermite with O(h^2)-accurate tangents:
derived in the module docstring's terms, (L/8) sin(alpha) against the circle's sagitta
R(1 - cos(alpha/2)), alpha = h/R, a difference of ~h^4/(48 R^3)), against the chord's O(h^2)
sagitta h^2/(8R); the apex tangent is normal to the symmetry axis (the mirror half continues
the curve C^1).
"""

import casadi as ca
import numpy as np
import pytest

from claspopt.clasp.nlp_curve import SAMPLES, curve_rows, segment_point, tangents
from claspopt.clasp.nlp_layout import Layout2D, Pairs


def _arc(n: int, h: float, R: float):
    """Half tube from its apex (x = -R cos(s/R) + R, w = R sin(s/R)): apex tangent along w."""
    s = h * np.arange(n + 1)
    return R - R * np.cos(s / R), R * np.sin(s / R), np.full(n, 2 * R * np.sin(h / (2 * R)))


def _midpoint_error(h: float, R: float = 1.0) -> float:
    x, w, seg = _arc(12, h, R)
    m = tangents(x, w, seg)
    j = np.arange(10)
    cx, cw = segment_point(np.full(10, 0.5), x, w, m, seg, j)
    return float(np.max(np.abs(np.hypot(cx - R, cw) - R)))


def test_curve_interpolates_nodes_and_apex_tangent_is_normal_to_axis():
    x, w, seg = _arc(8, 0.1, 1.0)
    m = tangents(x, w, seg)
    j = np.arange(8)
    for t, nodes in ((0.0, j), (1.0, j + 1)):
        cx, cw = segment_point(np.full(8, t), x, w, m, seg, j)
        assert np.allclose(cx, x[nodes], atol=1e-15) and np.allclose(cw, w[nodes], atol=1e-15)
    assert m[0][0] == 0.0 and m[1][0] > 0  # apex tangent along w, normal to the x axis


def test_curve_midpoints_converge_at_fourth_order():
    """Radial error at the segment midpoints: <= h^4/(24 R^3) (twice the leading term) and
    order 4 +- 0.2 between h and h/2, while the chord's sagitta is h^2/(8R)."""
    e1, e2 = _midpoint_error(0.2), _midpoint_error(0.1)
    assert e1 <= 0.2**4 / 24 and e2 <= 0.1**4 / 24
    assert abs(np.log2(e1 / e2) - 4.0) < 0.2
    assert e2 < 1e-2 * 0.1**2 / 8


def test_rows_are_sample_distances():
    """The CasADi rows equal the NumPy distances from each node to the sample points."""
    lay = Layout2D(6, 6, 0.1, 0.1)
    xa, ya, _ = _arc(6, 0.1, 1.0)
    xb, zb, _ = _arc(6, 0.1, 1.3)
    rA = np.stack([xa - 1.5, ya, 0 * xa], 1)
    rB = np.stack([xb, 0 * xb, zb], 1)
    x = lay.from_positions(rA, rB)
    pairs = Pairs(a_on_b=np.array([[0, 2, k] for k in range(SAMPLES)]),
                  b_on_a=np.array([[1, 0, 1]]), curve=True)
    X = ca.SX.sym("x", lay.nx)
    rows = np.asarray(ca.Function("r", [X], [curve_rows(lay.symbolic(X), pairs)])(x)).ravel()
    mB = tangents(xb, zb, lay.segB)
    cx, cz = segment_point(np.arange(SAMPLES) / SAMPLES, xb, zb, mB, lay.segB,
                           np.full(SAMPLES, 2))
    expect = ya[0] ** 2 + (cx - rA[0, 0]) ** 2 + cz ** 2
    assert rows[:SAMPLES] == pytest.approx(expect, rel=1e-13)
    mA = tangents(rA[:, 0], ya, lay.segA)
    ax, ay = segment_point(np.array([1 / SAMPLES]), rA[:, 0], ya, mA, lay.segA, np.array([0]))
    assert rows[-1] == pytest.approx(zb[1] ** 2 + (ax[0] - xb[1]) ** 2 + ay[0] ** 2, rel=1e-13)
