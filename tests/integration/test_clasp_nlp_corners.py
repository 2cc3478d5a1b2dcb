"""Apex and touch-down values of the contact NLP against the closed forms, and its two-mesh
self-check (issue 10 item 1 and 3 for the NLP).

Closed forms (SI Sec. 4.D, D = T_A = 1): kappa_A(apex) = 1/sin(theta_B/2), Lambda_A(apex) =
1/(2 sin^2(theta_B/2)), kappa(touch-down) = 1/D, Lambda_A(touch-down) = T_A/(2D); A <-> B.
They are not used by the method (its values come from the nodes' forces and turning angles).
"""

import numpy as np
import pytest

import claspopt
from claspopt import load_scene
from claspopt.clasp import nlp
from claspopt.clasp.bench_nlp import closed_corners
from claspopt.clasp.nlp import solve_levels
from claspopt.clasp.nlp_recovery import COMPL_TOL, MIN_ORDER, error_estimates
from claspopt.result import Status

KEYS = tuple(closed_corners(90.0, 90.0))
#: the two-mesh check's error estimate is the indicator times this
GAIN = 1 / (2**MIN_ORDER - 1)
HARD_PAIRS = ((100.0, 15.0), (46.5, 27.0))
HARD_REASON = ("measured at h = 0.00625, graded, node_node (the default), IPOPT tol 1e-14 on the "
               "fine levels: (100, 15) Lambda_A(apex) -7.0 %, (46.5, 27) Lambda_A(apex) -3.25 %, "
               "both mesh_not_converged. The apex values now converge monotonically from below "
               "(Lambda_A at (100, 15): -20.0, -7.0, -2.1, -0.67 % at h = 0.0125 ... 0.0015625, "
               "order 1.5-1.8; at (46.5, 27): -9.9, -3.25, -1.1, +0.08 %), so the goal is met "
               "from h = 0.0015625 at these pairs, not at h = 0.00625. With tol 1e-10 (before) "
               "they crossed the closed form and diverged: the barrier shared the apex force "
               "over the partner's touch-down fan")


def _nlp(a, b, h, **opts):
    return claspopt.solve({"model": "ideal_clasp", "method": "nlp",
                           "params": {"theta_A_deg": a, "theta_B_deg": b},
                           "options": {"nlp": {"mesh_size": h, **opts}}}, throw=False)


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
    0.00625 (Lambda_A apex 7.0 % low, kappa_A 4.2 % low, measured; 39 % low before the graded
    mesh): the method must fail its two-mesh check and say which value (the start commit
    returned success with Lambda_A 85 % low)."""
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


def test_hard_pair_apex_converges_from_below():
    """(20°, 20°), graded, h = 0.003125 (levels 0.0125, 0.00625, 0.003125): all eight corner
    values within 1 % (measured worst Lambda(apex) -0.69 %; -12.2, -3.6, -0.69 % over the
    levels), the apex values rise monotonically towards the closed form (observed order
    >= 1, measured 1.58-1.61) and the method's own error estimate is no smaller than the
    error of any corner value (it reads 2.9 %: mesh_not_converged, honestly). Before the fine
    levels were solved with IPOPT tol 1e-14 the barrier parameter (1e-11) shared the apex
    force over B's touch-down fan: kappa_A(apex) +5.9 % at this mesh, 'order' -0.05."""
    res = _nlp(20.0, 20.0, 0.003125)
    err = _errors(res, 20.0, 20.0)
    assert max(err.values()) <= 0.01, err
    assert res.values["complementarity_residual"] <= COMPL_TOL
    orders = res.stats["corner_orders"]
    for t in "AB":
        for q in ("curvature", "line_pressure"):
            k = f"{q}_{t}_apex"
            assert orders[k] >= 1.0, (k, orders[k])
            assert res.values[k] < closed_corners(20.0, 20.0)[k]  # from below
    est = error_estimates(res.stats["mesh_indicator"], orders)
    assert all(est[k] >= err[k] for k in KEYS), (est, err)
    assert res.values["corner_error_estimate"] == pytest.approx(max(est.values()))
    assert res.success is (res.values["corner_error_estimate"] <= 0.01)


def _apex_fan_share(h: float) -> float:
    """Share of A's apex-node contact force carried beyond its three largest pairs, (100°, 15°),
    graded, finest level h."""
    scene = load_scene({"model": "ideal_clasp", "method": "nlp",
                        "params": {"theta_A_deg": 100.0, "theta_B_deg": 15.0},
                        "options": {"nlp": {"mesh_size": h}}})
    level = solve_levels(np.radians(100.0), np.radians(15.0), scene.method_options("nlp"))[-1]
    lam = np.maximum(-level.lam_g[level.built.rows["contact"]], 0.0)
    nn = level.pairs.nn
    w = np.sort(lam[:len(nn)][nn[:, 0] == 0])[::-1]
    return float(w[3:].sum() / w.sum())


def test_apex_force_is_not_shared_by_the_barrier(monkeypatch):
    """The mechanism of the old apex errors: IPOPT's barrier (about tol/10) gives every pair
    within barrier/mu of contact a multiplier mu, and at A's apex (the focal point of B's
    touch-down arc) many B nodes are that close. (100°, 15°), h = 0.0125: with the fine levels
    at tol 1e-10 the apex node's pairs beyond its three largest carry 9.9 % of its force
    (measured; 43 % at h = 0.00625, 65 % at 0.003125), with FINE_TOL = 1e-14 none (< 1e-3)."""
    assert nlp.FINE_TOL <= 1e-14
    assert _apex_fan_share(0.0125) < 1e-3
    monkeypatch.setattr(nlp, "FINE_TOL", 1e-10)
    assert _apex_fan_share(0.0125) > 0.05


@pytest.mark.slow
def test_hard_pairs_at_the_finest_mesh():
    """Graded, h = 0.0015625 (seven levels; 12-15 s CPU, 40-55 s wall each on the loaded 2-core
    machine). (20°, 20°): certified (success; worst estimate 0.95 %, the indicator of Lambda(apex)
    at observed order 1.6 credited as 1) and all eight within 1 % (measured worst kappa(apex)
    +0.53 %). (10°, 90°): Lambda_B(apex) -1.96 % (-27.2, -11.5, -3.7, -1.96 % over the levels:
    the order drifts from 2.2 down to 0.9), which crediting the observed order 2.16 up to 1.5
    would have certified (estimate 0.97 %): it must say mesh_not_converged."""
    res = _nlp(20.0, 20.0, 0.0015625)
    err = _errors(res, 20.0, 20.0)
    assert res.success, res.message
    assert max(err.values()) <= 0.01, err
    res = _nlp(10.0, 90.0, 0.0015625)
    err = _errors(res, 10.0, 90.0)
    assert err["line_pressure_B_apex"] > 0.01  # the case is genuinely unresolved
    assert not res.success and res.status is Status.MESH_NOT_CONVERGED
    assert res.values["corner_error_estimate"] > 0.01


@pytest.mark.xfail(strict=True, reason=HARD_REASON)
def test_hard_pairs_corners_within_one_percent():
    """Issue 10's goal at two hard pairs, graded mesh (the default), h = 0.00625: all eight
    corner values within 1 % of the closed forms and success. Not met (measured numbers in
    HARD_REASON). A's apex sits at the focal point of B's touch-down arc; the node-node lattice
    error of B amplified by ~T_A/(T_B sin^2(theta_B/2)) was the suspected cause, but rows
    against the other tube's C^1 curve (lattice ripple 16x smaller, node_curve) leave the apex
    values as far off and as low: the error is not (only) the lattice."""
    for pair in HARD_PAIRS:
        res = _nlp(*pair, 0.00625)
        err = _errors(res, *pair)
        assert max(err.values()) <= 0.01 and res.success, (pair, err, res.status)


def test_graded_mesh_beats_uniform_at_an_apex():
    """(120°, 45°), h = 0.00625: A's apex (force ratio f_A = 0.079) is within 3 % on the graded
    mesh (measured -2.5 %) and 7.2 % off on the uniform one (measured): grading helps, and
    both runs say mesh_not_converged (estimated errors 2.0 % and 25 %)."""
    g, u = _nlp(120.0, 45.0, 0.00625), _nlp(120.0, 45.0, 0.00625, mesh="uniform")
    eg, eu = _errors(g, 120.0, 45.0), _errors(u, 120.0, 45.0)
    assert eg["line_pressure_A_apex"] <= 0.03 < 0.05 <= eu["line_pressure_A_apex"]
    assert max(eg.values()) < max(eu.values())
    assert g.values["mesh_size"] == u.values["mesh_size"] == pytest.approx(0.00625)
    for r in (g, u):
        assert r.status is Status.MESH_NOT_CONVERGED and r.values["corner_error_estimate"] > 0.01
        assert r.values["corner_error_estimate"] <= GAIN * r.values["mesh_indicator"]


#: issue 10's list: both angles in [10°, 170°], its corners included
SLOW_PAIRS = ((10.0, 90.0), (20.0, 20.0), (30.0, 160.0), (120.0, 45.0), (170.0, 170.0),
              (150.0, 150.0), (60.0, 120.0), (90.0, 90.0), (10.0, 10.0), (10.0, 170.0),
              (170.0, 10.0), (100.0, 15.0), (46.5, 27.0))
#: pairs whose eight corner values pass the method's own check at h = 0.003125 (measured)
RESOLVED = ((150.0, 150.0), (170.0, 170.0))


@pytest.mark.slow
@pytest.mark.parametrize("pair", SLOW_PAIRS)
def test_success_implies_corners_within_one_percent(pair):
    """Graded mesh (default), h = 0.0125 ... 0.003125: whenever the method reports success its
    eight corner values are within 1 % of the closed forms, and a failed check is the mesh
    check with an indicator above its tolerance; the pairs measured as resolved at
    h = 0.003125 do report success there."""
    for h in (0.0125, 0.00625, 0.003125):
        res = _nlp(*pair, h)
        err = _errors(res, *pair)
        if res.success:
            assert max(err.values()) <= 0.01, (h, err)
        else:
            assert res.status is Status.MESH_NOT_CONVERGED, res.message
            assert res.values["corner_error_estimate"] > 0.01
    assert res.success is (pair in RESOLVED), (pair, res.status, err)
