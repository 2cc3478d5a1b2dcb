"""Apex and touch-down values of the contact NLP against the closed forms, and its two-mesh
self-check (issue 10 item 1 and 3 for the NLP).

Closed forms (SI Sec. 4.D, D = T_A = 1): kappa_A(apex) = 1/sin(theta_B/2), Lambda_A(apex) =
1/(2 sin^2(theta_B/2)), kappa(touch-down) = 1/D, Lambda_A(touch-down) = T_A/(2D); A <-> B.
They are not used by the method (its values come from the nodes' forces and turning angles).
"""

import pytest

import claspopt
from claspopt.clasp.bench_nlp import closed_corners
from claspopt.result import Status

KEYS = tuple(closed_corners(90.0, 90.0))


def _nlp(a, b, h):
    return claspopt.solve({"model": "ideal_clasp", "method": "nlp",
                           "params": {"theta_A_deg": a, "theta_B_deg": b},
                           "options": {"nlp": {"mesh_size": h}}}, throw=False)


def _errors(res, a, b):
    return {k: abs(res.values[k] - x) / x for k, x in closed_corners(a, b).items()}


def test_resolved_corners_within_one_percent():
    """(60°, 120°) at h = 0.00625: tube A's apex (a layer of width ~sin^2(60°) D) and both
    touch-downs within 1 % (the start commit: kappa_A apex +2.1 %, kappa_B touch-down -1.5 %)."""
    err = _errors(_nlp(60.0, 120.0, 0.00625), 60.0, 120.0)
    for key in ("curvature_A_apex", "line_pressure_A_apex", "curvature_A_touchdown",
                "curvature_B_touchdown", "line_pressure_A_touchdown",
                "line_pressure_B_touchdown"):
        assert err[key] <= 0.01, (key, err[key])


def test_unresolved_apex_is_reported_not_claimed():
    """(100°, 15°): tube A's apex layer (~sin^2(7.5°) D = 0.017 D) is not resolved at h =
    0.00625 (Lambda_A apex 39 % low): the method must fail its two-mesh check and say which
    value (the start commit returned success with Lambda_A 85 % low)."""
    res = _nlp(100.0, 15.0, 0.00625)
    err = _errors(res, 100.0, 15.0)
    assert max(err.values()) > 0.01  # the case is genuinely unresolved
    assert not res.success and res.status is Status.MESH_NOT_CONVERGED
    assert "apex" in res.message and "mesh_size" in res.message
    assert res.values["mesh_indicator"] > 0.01
    with pytest.raises(claspopt.SolverError, match="mesh_not_converged"):
        claspopt.solve({"model": "ideal_clasp", "method": "nlp",
                        "params": {"theta_A_deg": 100.0, "theta_B_deg": 15.0},
                        "options": {"nlp": {"mesh_size": 0.00625}}})


@pytest.mark.slow
@pytest.mark.parametrize("pair", [(90.0, 90.0), (60.0, 120.0), (100.0, 15.0), (20.0, 20.0)])
def test_success_implies_corners_within_one_percent(pair):
    """Whenever the method reports success its corner values are within 1 %, and a failed
    check is the mesh check with an indicator above its tolerance. (No order is asserted: on
    uniform meshes it is 0.2-2.5 and not monotone, see the README table.)"""
    for h in (0.0125, 0.00625, 0.003125):
        res = _nlp(*pair, h)
        err = _errors(res, *pair)
        if res.success:
            assert max(err.values()) <= 0.01, (h, err)
        else:
            assert res.status is Status.MESH_NOT_CONVERGED, res.message
            assert res.values["mesh_indicator"] > 0.01
