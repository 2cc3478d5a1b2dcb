"""Hard cases: the whole square 0 < theta_A, theta_B < 180 deg, corners included."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from claspopt import SceneError, solve
from tests.conftest import clasp

ANGLES = [1.0, 2.0, 10.0, 46.5, 90.0, 150.0, 178.0, 179.0]


@pytest.mark.parametrize("angles", list(itertools.product(ANGLES, ANGLES)))
def test_grid_converges_with_invariants(angles):
    r = solve(clasp(*angles))
    assert r.success
    assert r.chord_length_error < 1e-12 and r.x_force_error < 1e-12
    assert r.contact_halflength_A > 0 and r.contact_halflength_B > 0
    assert r.tip_gap > 0  # the gap between the tips exists everywhere in the open square
    # curvatures and pressures are positive (tubes pushed together, never pulled), and the
    # curvature is largest at the apex: 1/sin(theta_B/2) >= 1 = kappa_A at touch-down. (It is
    # not monotone: it has an interior minimum below 1/D.)
    assert np.all(r.curvature_A > 0) and np.all(r.line_pressure_B > 0)
    assert np.max(r.curvature_A) <= r.curvature_A_apex * (1 + 1e-12)
    # ... and so is the line pressure: the peak sits at a corner of the diamond, with the
    # closed form Lambda_A(apex) = T_A / (2 D sin^2(theta_B/2))
    peak = r.tension_A / (2 * np.sin(np.radians(angles[1]) / 2) ** 2)
    assert r.max_line_pressure_A == pytest.approx(peak, rel=1e-9)


@pytest.mark.parametrize("angles", [(1.0, 179.0), (179.0, 1.0), (2.0, 2.0), (178.0, 178.0),
                                    (1.0, 1.0), (179.0, 179.0)])
def test_corners_agree_with_the_paper_ode(angles):
    a = solve(clasp(*angles))
    b = solve(clasp(*angles, options={"shooting": {"parametrisation": "arclength"}}))
    assert b.chord_length_error < 1e-10 and b.x_force_error < 1e-10
    for key in ("contact_halflength_A", "contact_halflength_B"):
        assert a[key] == pytest.approx(b[key], rel=1e-9), key


def test_limit_theta_to_zero_converges():
    """Near the degenerate limit theta -> 0 the apex curvature of the other tube grows like
    1/sin(theta/2); the half-lengths converge to a finite limit."""
    vals = [solve(clasp(t, t)).contact_halflength_A for t in (1e-2, 1e-4, 1e-6, 1e-8)]
    assert np.all(np.abs(np.diff(vals)) < 1e-4)
    r = solve(clasp(1e-6, 90.0))
    assert r.curvature_B_apex == pytest.approx(1 / np.sin(np.radians(1e-6) / 2), rel=1e-6)


@pytest.mark.parametrize("theta", [0.0, 180.0, -1.0, 200.0])
def test_degenerate_limits_are_scene_errors(theta):
    with pytest.raises(SceneError, match="0.0 < theta_A_deg < 180.0"):
        solve(clasp(theta, 90.0))
