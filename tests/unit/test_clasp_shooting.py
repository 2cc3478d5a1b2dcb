"""Ideal clasp by shooting: invariants, closed forms, the paper's numbers, symmetries.

The two parametrisations (event-free 'angle' and the paper's ODE in arc length) share no
code beyond the scene; their agreement is the first oracle. The closed forms at the corners
of the diamond are derived by hand in :mod:`claspopt.clasp.geometry`'s docstring.
"""

from __future__ import annotations

import numpy as np
import pytest

from claspopt import solve
from tests.conftest import clasp

ARCLENGTH = {"shooting": {"parametrisation": "arclength"}}
SWAP = [("contact_halflength_A", "contact_halflength_B"),
        ("curvature_A_apex", "curvature_B_apex"),
        ("curvature_A_touchdown", "curvature_B_touchdown")]


def test_paper_contact_length_friction_example():
    # SI Sec. 4.F: "0 < s < L = 2.362" along the flexible tube A for (46.5 deg, 27.0 deg)
    r = solve(clasp(46.5, 27.0))
    assert abs(r.contact_length_A - 2.362) < 5e-4
    assert r.contact_length_A == pytest.approx(2 * r.contact_halflength_A)


def test_paper_tension_ratio_schematic():
    # SI Sec. 4.D schematic: T_A = 1, T_B = 1.732 for opening angles 60 and 120 degrees
    r = solve(clasp(60.0, 120.0))
    assert abs(r.tension_B - 1.732) < 5e-4
    assert r.tension_B == pytest.approx(np.cos(np.radians(30)) / np.cos(np.radians(60)),
                                        rel=1e-15)


@pytest.mark.parametrize("angles", [(46.5, 27.0), (60.0, 120.0), (90.0, 90.0), (10.0, 170.0),
                                    (2.0, 2.0), (178.0, 178.0)])
def test_two_parametrisations_agree(angles):
    a = solve(clasp(*angles))
    b = solve(clasp(*angles, options=ARCLENGTH))
    for key in ("contact_halflength_A", "contact_halflength_B", "tip_gap", "curvature_A_apex",
                "curvature_B_apex", "max_line_pressure_A", "max_line_pressure_B"):
        scale = max(abs(a[key]), 1e-3)
        assert abs(a[key] - b[key]) <= 1e-9 * scale, key


@pytest.mark.parametrize("angles", [(46.5, 27.0), (60.0, 120.0), (5.0, 150.0), (2.0, 2.0)])
def test_invariants_along_the_paper_ode(angles):
    """Chord length D and the x-force integral are conserved along the integrated ODE, and the
    end angle at the stopping event reproduces theta_B."""
    r = solve(clasp(*angles, options=ARCLENGTH))
    assert r.chord_length_error < 1e-10
    assert r.x_force_error < 1e-10
    assert r.theta_B_end_deg == pytest.approx(angles[1], abs=1e-8)
    a = solve(clasp(*angles))  # the integrated x-coordinates of the angle parametrisation
    assert a.chord_length_error < 1e-12 and a.x_force_error < 1e-12


@pytest.mark.parametrize("angles", [(46.5, 27.0), (60.0, 120.0), (3.0, 100.0), (170.0, 20.0)])
@pytest.mark.parametrize("parametrisation", ["angle", "arclength"])
def test_corner_closed_forms(angles, parametrisation):
    """kappa_A = 1/D, Lambda_A = T_A/(2D) at A's touch-down; kappa_A = 1/(D sin(theta_B/2)),
    beta_A = pi - theta_B, Lambda_A = T_A/(2 D sin^2(theta_B/2)) at A's apex; same for B."""
    D, TA = 1.7, 2.3
    r = solve(clasp(*angles, diameter=D, tension_A=TA,
                    options={"shooting": {"parametrisation": parametrisation}}))
    thA, thB = np.radians(angles)
    TB = r.tension_B
    rel = 1e-10 if parametrisation == "angle" else 1e-7
    # arrays run by increasing u: index 0 is A's apex / B's touch-down
    assert r.curvature_A[-1] == pytest.approx(1 / D, rel=rel)
    assert r.curvature_B[0] == pytest.approx(1 / D, rel=rel)
    assert r.line_pressure_A[-1] == pytest.approx(TA / (2 * D), rel=rel)
    assert r.line_pressure_B[0] == pytest.approx(TB / (2 * D), rel=rel)
    assert r.curvature_A_apex == pytest.approx(1 / (D * np.sin(thB / 2)), rel=rel)
    assert r.curvature_B_apex == pytest.approx(1 / (D * np.sin(thA / 2)), rel=rel)
    assert r.beta_A[0] == pytest.approx(np.pi - thB, rel=rel)
    assert r.beta_B[-1] == pytest.approx(np.pi - thA, rel=rel)
    assert r.beta_A[-1] == pytest.approx(0.0, abs=1e-12)
    assert r.beta_B[0] == pytest.approx(0.0, abs=1e-12)
    assert r.line_pressure_A[0] == pytest.approx(TA / (2 * D * np.sin(thB / 2) ** 2), rel=rel)
    assert r.line_pressure_B[-1] == pytest.approx(TB / (2 * D * np.sin(thA / 2) ** 2), rel=rel)


def test_normal_force_balance_defines_the_pressure():
    r = solve(clasp(46.5, 27.0, tension_A=1.3))
    lhs = -r.tension_A * r.curvature_A + 2 * r.line_pressure_A * np.cos(r.beta_A / 2)
    assert np.max(np.abs(lhs)) < 1e-12 * np.max(r.tension_A * r.curvature_A)
    assert r.max_line_pressure_A >= np.max(r.line_pressure_A) - 1e-12


@pytest.mark.parametrize("angles", [(46.5, 27.0), (1.0, 179.0), (20.0, 90.0)])
def test_swapping_tubes_swaps_outputs(angles):
    a = solve(clasp(*angles))
    b = solve(clasp(*angles[::-1]))
    for ka, kb in SWAP:
        assert a[ka] == pytest.approx(b[kb], rel=1e-11), ka
    assert a.tip_gap == pytest.approx(b.tip_gap, rel=1e-9, abs=1e-15)
    # pressures scale with each tube's own tension, which the swap does not carry over
    assert a.max_line_pressure_A / a.tension_A == pytest.approx(
        b.max_line_pressure_B / b.tension_B, rel=1e-11)
    assert a.tension_B / a.tension_A == pytest.approx(b.tension_A / b.tension_B, rel=1e-14)
    np.testing.assert_allclose(a.s_A, b.s_B[::-1], rtol=1e-11, atol=1e-14)
    np.testing.assert_allclose(a.curvature_A, b.curvature_B[::-1], rtol=1e-10)


@pytest.mark.parametrize("theta", [2.0, 30.0, 90.0, 150.0, 178.0])
def test_equal_angles_four_fold_symmetry(theta):
    r = solve(clasp(theta, theta))
    assert r.tension_B == pytest.approx(r.tension_A, rel=1e-15)
    assert r.contact_halflength_A == pytest.approx(r.contact_halflength_B, rel=1e-12)
    np.testing.assert_allclose(r.curvature_A, r.curvature_B[::-1], rtol=1e-10)
    np.testing.assert_allclose(r.s_A, r.s_B[::-1], rtol=1e-11, atol=1e-15)


def test_scaling_with_diameter_and_tension():
    a = solve(clasp(46.5, 27.0))
    b = solve(clasp(46.5, 27.0, diameter=3.0, tension_A=5.0))
    assert b.contact_halflength_A == pytest.approx(3 * a.contact_halflength_A, rel=1e-13)
    assert b.tip_gap == pytest.approx(3 * a.tip_gap, rel=1e-12)
    assert b.curvature_A_apex == pytest.approx(a.curvature_A_apex / 3, rel=1e-13)
    assert b.max_line_pressure_B == pytest.approx(a.max_line_pressure_B * 5 / 3, rel=1e-12)


def test_geometry_arrays_diamond_and_contact_line():
    D, rho = 1.0, 0.3
    r = solve(clasp(46.5, 27.0, radius_ratio_A=rho))
    cs, cl = r.contact_set, r.contact_line
    np.testing.assert_allclose(cs[0], cs[-1], atol=1e-15)  # closed
    np.testing.assert_allclose(cl[0], cl[-1], atol=1e-15)
    # corners of the diamond at (+-L_A, 0) and (0, +-L_B)
    assert np.max(np.abs(cs[:, 0])) == pytest.approx(r.contact_halflength_A, rel=1e-14)
    assert np.max(np.abs(cs[:, 1])) == pytest.approx(r.contact_halflength_B, rel=1e-14)
    # every chord has length D; the contact line sits at R_A = rho D from tube A's chord end
    chords = r.chord_B - r.chord_A
    np.testing.assert_allclose(np.linalg.norm(chords, axis=1), D, rtol=1e-13)
    first = cl[: len(r.u)][::-1]  # A+B+ by increasing u
    np.testing.assert_allclose(np.linalg.norm(first - r.chord_A, axis=1), rho * D, rtol=1e-12)
    # the rebuilt centrelines are symmetric under the mirror planes and have straight strands
    cA, cB = r.centreline_A, r.centreline_B
    np.testing.assert_allclose(cA[::-1] * [1, -1, 1], cA, atol=1e-14)
    np.testing.assert_allclose(cB[::-1] * [1, 1, -1], cB, atol=1e-14)
    assert np.all(cA[:, 2] == 0) and np.all(cB[:, 1] == 0)
    seg = np.diff(cA, axis=0)
    lengths = np.linalg.norm(seg, axis=1)
    np.testing.assert_allclose(np.sum(lengths[:19]), r.params["strand_length"], rtol=1e-12)
    np.testing.assert_allclose(np.abs(np.diff(r.arc_A)), lengths, rtol=2e-3)  # polyline chords


def test_interpolants_match_arrays():
    r = solve(clasp(46.5, 27.0))
    s = r.s_A[::7]
    np.testing.assert_allclose(r.interp("curvature_A")(s), r.curvature_A[::7], rtol=1e-12)
    with pytest.raises(KeyError, match="available"):
        r.interp("nope")


def test_tip_gap_is_the_apex_distance_minus_D():
    r = solve(clasp(60.0, 120.0))
    apex_A = r.chord_A[0]
    apex_B = r.chord_B[-1]
    assert np.allclose(apex_B, 0.0)
    assert r.tip_gap == pytest.approx(np.linalg.norm(apex_A - apex_B) - 1.0, rel=1e-14)


def test_theta_close_to_180_keeps_its_digits():
    """Issue 10: at theta_A = 180 - 1e-13 deg the rounded radians lost the digits of
    cos(theta_A/2) (L_B 4.7 % off, as success). Oracle: the paper's ODE at 180 - 1e-6 deg,
    where the rounding costs < 1e-9, and L_B varies by far less than that up to 180 deg."""
    ref = solve(clasp(180 - 1e-6, 27.0, options=ARCLENGTH))
    for e in (1e-6, 1e-10, 1e-13):
        for arrays in (True, False):
            r = solve(clasp(180 - e, 27.0, options={"shooting": {"arrays": arrays}}))
            assert r.contact_halflength_B == pytest.approx(ref.contact_halflength_B, rel=1e-9)
            assert r.stats["closure_error"] < 1e-14
            if arrays:
                assert r.chord_length_error < 1e-13 and r.x_force_error < 1e-13


@pytest.mark.parametrize("arrays", [True, False])
def test_closure_invariant_fails_a_wrong_quadrature(monkeypatch, arrays):
    """The cheap closure invariant works without arrays: a quadrature that covers the wrong
    u-range (as the rounded cos(theta_A/2) did near 180 deg: closure 2e-3 at 180 - 1e-13 on
    the start commit) is a failure, not a wrong success. Simulated by the quadrature of a
    slightly different theta_A."""
    from claspopt.clasp import shooting

    real = shooting.quadrature
    monkeypatch.setattr(shooting, "quadrature",
                        lambda a, b, rtol, supplements: real(a + 1e-6, b, rtol))
    r = solve(clasp(150.0, 27.0, options={"shooting": {"arrays": arrays}}), throw=False)
    assert not r.success and r.status == "invariant_violated"
    assert r.stats["closure_error"] > 1e-8


@pytest.mark.parametrize("arrays", [True, False])
def test_arclength_wrong_apex_state_is_a_failure(arrays):
    """Issue 10: the paper's ODE at (178, 0.01) deg stops with an apex chord 3 % off
    (curvature_A_apex +3 %, max pressure +6 %) while chord length and x-force read 1e-14;
    the apex chord against its closed form sin(theta_B/2) flags it."""
    opts = {"shooting": {"parametrisation": "arclength", "arrays": arrays}}
    r = solve(clasp(178.0, 0.01, options=opts), throw=False)
    assert not r.success and r.status == "invariant_violated"
    assert "apex chord" in r.message
    good = solve(clasp(178.0, 0.01))  # the angle parametrisation: exact corner values
    assert good.curvature_A_apex == pytest.approx(1 / np.sin(np.radians(0.005)), rel=1e-12)
