"""The rigid ideal-clasp rod B of the sliding clasp (claspopt.sliding_clasp.rigid_b) against
an independent closed form: the EQT chord in u (SI Sec. 4.D, written out here), u recovered
from each node by root finding, the x-coordinate by SciPy's adaptive quadrature of
``tan(psi_B) |dz/du|`` (dz/du by complex step), not the model's Chebyshev series."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from claspopt.sliding_clasp.rigid_b import ideal_curves, rigid_setup
from claspopt.spec import SceneError

ANGLES = [(90.0, 90.0), (120.0, 45.0), (60.0, 150.0)]


class ClosedForm:
    """The EQT chord (d, y, z) = (cA cB, sA cB, cA sB) / Q, sA = p u, sB = q (1 - u)."""

    def __init__(self, thA_deg: float, thB_deg: float) -> None:
        self.p = math.cos(math.radians(thA_deg) / 2)
        self.q = math.cos(math.radians(thB_deg) / 2)

    def chord(self, u):
        sA, sB = self.p * u, self.q * (1 - u)
        cA, cB = np.sqrt(1 - sA ** 2), np.sqrt(1 - sB ** 2)
        Q = np.sqrt(1 - sA ** 2 * sB ** 2)
        return cA * cB / Q, sA * cB / Q, cA * sB / Q

    def dz(self, u: float) -> float:
        return abs(self.chord(complex(u, 1e-30))[2].imag / 1e-30)

    def x_B(self, u: float) -> float:
        """x_B(u) - x_B(1): B's apex at u = 1, x growing towards B's touch-down."""
        def f(v):
            sB = self.q * (1 - v)
            return sB / math.sqrt(1 - sB ** 2) * self.dz(v)
        return quad(f, u, 1.0, epsabs=1e-14, epsrel=1e-13, limit=200)[0]

    def u_of(self, k: int, value: float) -> float:
        return brentq(lambda u: float(self.chord(u)[k]) - value, 0.0, 1.0, xtol=1e-15,
                      rtol=1e-15)


@pytest.mark.parametrize("angles", ANGLES)
def test_rigid_B_nodes_on_the_ideal_tube_B(angles):
    """Every node of B's contact curve lies on the ideal tube-B centreline to 1e-10 D (X = 0,
    Z = -x_B(u) for the u of its |Y| = z(u)); the strands are straight along theta_B/2 from the
    axis, tangent at the touch-down (z(0), x_B(0)); segments at most the mesh."""
    cf = ClosedForm(*angles)
    cur = ideal_curves(*angles, mesh=0.05, strand_A=4.0, strand_B=2.0)
    B = cur["B"]
    z_td, x_td = float(cf.chord(0.0)[2]), cf.x_B(0.0)
    assert np.max(np.abs(B[:, 0])) == 0.0
    assert np.max(np.linalg.norm(np.diff(B, axis=0), axis=1)) <= 0.05 + 1e-12
    on_curve = np.abs(B[:, 1]) <= z_td * (1 + 1e-12)
    assert on_curve.sum() > 20
    err = [abs(Z + cf.x_B(cf.u_of(2, abs(Y)))) for _, Y, Z in B[on_curve]]
    assert max(err) < 1e-10, max(err)
    half = math.radians(angles[1]) / 2
    for side in (-1.0, 1.0):
        tail = B[~on_curve & (np.sign(B[:, 1]) == side)]
        along = (tail - np.array([0.0, side * z_td, -x_td])) @ np.array(
            [0.0, side * math.sin(half), -math.cos(half)])
        off = tail - np.array([0.0, side * z_td, -x_td]) - np.outer(
            along, [0.0, side * math.sin(half), -math.cos(half)])
        assert np.max(np.linalg.norm(off, axis=1)) < 1e-10
        assert along.min() > 0 and along.max() == pytest.approx(2.0, abs=1e-10)
    assert cur["L_B"] > 0


@pytest.mark.parametrize("angles", ANGLES)
def test_rigid_A_start_and_guides_on_the_ideal_tube_A(angles):
    """A's ideal centreline: contact points at X = y(u), Z = -(x_B(u) + d(u)) to 1e-10 D; the
    guides on the ideal strands ``strand_A`` beyond the touch-down (sin, cos of theta_A/2 in
    closed form, D = 1), the guide tangents along the strands; the start's end nodes on the
    guides and B's fixed nodes those of :func:`ideal_curves`."""
    cf = ClosedForm(*angles)
    cur = ideal_curves(*angles, mesh=0.05, strand_A=4.0, strand_B=2.0)
    A = cur["A_dense"]
    y_td = float(cf.chord(1.0)[1])
    on = (np.abs(A[:, 0]) <= y_td * (1 - 1e-9)) & (A[:, 0] >= 0)
    err = []
    for X, _, Z in A[on][::5]:
        u = cf.u_of(1, X)
        err.append(abs(Z + cf.x_B(u) + float(cf.chord(u)[0])))
    assert max(err) < 1e-10, max(err)
    a = math.radians(angles[0]) / 2
    guide = np.array([math.cos(a) + 4.0 * math.sin(a), 0.0, 4.0 * math.cos(a) - math.sin(a)])
    low, high = cur["guides"]
    assert np.allclose(high, guide, atol=1e-12, rtol=0)
    assert np.allclose(low, guide * [-1, 1, 1], atol=1e-12, rtol=0)
    t_low, t_high = cur["guide_tangents"]
    assert np.allclose(t_high, [math.sin(a), 0.0, math.cos(a)], atol=1e-14)
    assert np.allclose(t_low, [math.sin(a), 0.0, -math.cos(a)], atol=1e-14)
    params = {"theta_A_deg": angles[0], "theta_B_deg": angles[1], "l_B": 2 * cur["L_B"] + 4.0,
              "strand_A": 4.0, "bending_ratio": 1e-2}
    geo, state = rigid_setup(params, 0.05)
    assert np.allclose(state["B"], cur["B"], atol=1e-14, rtol=0)
    assert np.allclose(state["A"][[0, -1]], [low, high], atol=1e-14, rtol=0)
    assert state["L"] == pytest.approx(2 * (cur["L_A"] + 4.0), rel=1e-14)
    assert geo.ratio_B == 0.0


def test_rigid_B_bad_input_names_the_key():
    """No angles, or a rod B shorter than its ideal contact: SceneError naming the key."""
    base = {"theta_A_deg": 90.0, "theta_B_deg": 90.0, "l_B": 8.0, "strand_A": 4.0,
            "bending_ratio": 1e-2}
    with pytest.raises(SceneError, match="theta_B_deg"):
        rigid_setup({**base, "theta_B_deg": None}, 0.1)
    with pytest.raises(SceneError, match="l_B"):
        rigid_setup({**base, "l_B": 1.0}, 0.1)


@pytest.mark.parametrize("method, effect", [("max_tension", "surface_moment"),
                                            ("max_tension", "neo_hookean"),
                                            ("saturated", None)])
def test_rigid_B_refuses_what_it_does_not_model(method, effect):
    from claspopt.scene import load_scene

    fx = ["friction", "bending", "extensible"] + ([effect] if effect else [])
    with pytest.raises(SceneError, match="rigid_B"):
        load_scene({"model": "sliding_clasp", "method": method, "effects": fx,
                    "params": {"l_B": 8.0, "w_B": 7.5, "rigid_B": "ideal_clasp",
                               "theta_A_deg": 90.0, "theta_B_deg": 90.0}})
