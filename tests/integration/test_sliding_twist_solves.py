"""sliding_clasp with effect surface_moment (rod B's twist, the friction's moment about the
centrelines) against its oracles, configuration 1 (l_B = w_B = 7.5, straight B; h = 10.217)
at t0 = 0.05 on mesh 0.2. Slow: each solve builds and solves 3D NLPs of ~1300 variables
(1-4 min on 2 shared cores)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from claspopt.api import solve
from claspopt.scene import load_scene
from claspopt.sliding_clasp.twist import torsional_stiffness

pytestmark = pytest.mark.slow

MESH = 0.2


def _conf1(effects, mesh: float = MESH):
    return load_scene({"model": "sliding_clasp", "method": "max_tension",
                       "effects": list(effects),
                       "params": {"l_B": 7.5, "w_B": 7.5, "w_A": 2.0, "h": 10.217, "t0": 0.05},
                       "options": {"max_tension": {"mesh": mesh, "mesh_check": False}}})


@pytest.fixture(scope="module")
def with_moment():
    return solve(_conf1(("friction", "bending", "extensible", "surface_moment")))


def test_without_friction_the_twist_stays_zero():
    """Oracle (a): with surface_moment but no friction there is no moment: B stays in its
    plane untwisted and the equilibrium is the one without the effect (K = 1) to solver
    precision."""
    on = solve(_conf1(("bending", "extensible", "surface_moment")))
    off = solve(_conf1(("bending", "extensible")))
    assert on.success and off.success, (on.message, off.message)
    assert on.values["twist_B_max"] < 1e-8
    assert on.values["tension_ratio"] == pytest.approx(off.values["tension_ratio"], abs=1e-8)
    assert np.max(np.abs(on.arrays["r_B"] - off.arrays["r_B"])) < 1e-6
    assert np.max(np.abs(on.arrays["r_A"] - off.arrays["r_A"])) < 1e-6


def _contact_torque(res) -> float:
    """The axial torque on B (about +y, B's clamp axis in configuration 1) of the contacts'
    surface moments (D/2) n_AB x F_friction, from the result's arrays alone: contact points
    on cubic splines of the nodes, A's tangent of its spline (not the NLP's rows)."""
    a = res.arrays
    spl_A = CubicSpline(a["s_A"], a["r_A"], axis=0)
    spl_B = CubicSpline(a["s_B"], a["r_B"], axis=0)
    pa, pb = spl_A(a["contact_s_A"]), spl_B(a["contact_s_B"])
    n = (pb - pa) / np.linalg.norm(pb - pa, axis=1)[:, None]
    tau = spl_A(a["contact_s_A"], 1)
    tau /= np.linalg.norm(tau, axis=1)[:, None]
    tb = spl_B(a["contact_s_B"], 1)
    tb /= np.linalg.norm(tb, axis=1)[:, None]
    M = 0.5 * a["contact_friction"][:, None] * np.cross(n, tau)
    return float(np.sum(np.einsum("ij,ij->i", M, tb)))


def test_surface_moment_twists_B_as_a_clamped_shaft(with_moment):
    """Oracle (c), B's twist: the contacts' axial torque T (from the arrays) on the straight
    clamped B (length L = 7.5) twists it like a clamped-clamped shaft under a torque spread
    over the contact: the largest angle T s (L - s) / (GJ L) at the torque's centre s,
    reduced by at most the fraction c / L for a spread of half-width c (the contact's
    half-length on B); the twist has the torque's sign, and the solve's own checks (twist
    rows included in the equilibrium residual) pass."""
    v = with_moment.values
    assert with_moment.success, with_moment.message
    T = _contact_torque(with_moment)
    gj = torsional_stiffness(1 / 16)
    L = 7.5
    s = 0.5 * (v["contact_start_B"] + v["contact_end_B"]) + L / 2
    c = v["contact_halflength_B"]
    theta = with_moment.arrays["theta_B"]
    peak = theta[np.argmax(np.abs(theta))]
    shaft = T * s * (L - s) / (gj * L)
    assert np.sign(peak) == np.sign(T)
    # 2 %: B's out-of-plane bending (reference twist, twist-bend coupling) and the torque's
    # centre read from the contact rows; measured |peak| / |shaft| = 0.9946 (peak -0.9565
    # rad, shaft -0.9617, c = 0.05)
    assert abs(shaft) * (1 - c / L) * 0.98 <= abs(peak) <= abs(shaft) * 1.02, (peak, shaft, c)


def test_surface_moment_lowers_K_as_the_tubular_capstans_finite_radius(with_moment):
    """Oracle (c), K: the friction's moment on A's surface lowers the maximal tension ratio,
    the sign of the alpha D S terms of the tubular capstan (claspopt's capstan at
    configuration 1's opening angles theta_A = 101.9, theta_B = 174.6 deg, mu = 0.32:
    K = 1.2078 at alpha = 0.5 against 1.5459 at alpha = 0.001, ratio 0.781). Measured here
    (mesh 0.2): 1.4334 with the moment against 2.0718 without (ratio 0.692)."""
    off = solve(_conf1(("friction", "bending", "extensible")))
    assert off.success, off.message
    assert with_moment.values["tension_ratio"] < off.values["tension_ratio"]
