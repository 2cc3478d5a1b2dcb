"""Corner refinement of the clasp NLP (claspopt.clasp.nlp_adapt; issue 10 item 1, stop 15).

Closed forms (SI Sec. 4.D, D = T_A = 1; not used by the method): kappa_A(apex) =
1/sin(theta_B/2), Lambda_A(apex) = 1/(2 sin^2(theta_B/2)), kappa(touch-down) = 1, Lambda_A
(touch-down) = 1/2; A <-> B (claspopt.clasp.bench_nlp.closed_corners).
"""

import numpy as np
import pytest

import claspopt
from claspopt import load_scene
from claspopt.clasp import nlp_adapt as ad
from claspopt.clasp.bench_nlp import closed_corners
from claspopt.clasp.nlp import solve_levels
from claspopt.clasp.nlp_model import Layout2D, Loads
from claspopt.result import Status


def _scene(a, b, h, **opts):
    return load_scene({"model": "ideal_clasp", "method": "nlp",
                       "params": {"theta_A_deg": a, "theta_B_deg": b},
                       "options": {"nlp": {"mesh_size": h, **opts}}})


def _errors(values, a, b):
    return {k: abs(values[k] - x) / x for k, x in closed_corners(a, b).items()}


def test_patches_halve_the_local_spacing_only():
    """Bisection touches only the patch segments, each split into two equal halves; the
    patch of a corner is longer on the side whose arc is longer (force ratio f)."""
    lay = Layout2D(40, 30, np.full(40, 0.01), np.full(30, 0.02))
    f = ad.force_ratios(np.radians(100.0), np.radians(15.0))
    assert f["A"] == pytest.approx(np.cos(np.radians(50)) / np.cos(np.radians(7.5))
                                   * np.sin(np.radians(7.5)) ** 2)
    mA, mB = ad.patch_masks(lay, (0.3, 0.4), np.radians(100.0), np.radians(15.0), 0.1)
    new = ad.bisect_patches(lay, (mA, mB))
    assert new.nA == 40 + mA.sum() and new.nB == 30 + mB.sum()
    assert new.sA[-1] == pytest.approx(lay.sA[-1]) and new.sB[-1] == pytest.approx(lay.sB[-1])
    assert np.all(np.isin(new.segA, (0.01, 0.005))) and np.all(np.isin(new.segB, (0.02, 0.01)))
    # A's apex (f_A = 0.011 < 1): max(0.1 f_A, two apex cells); A's touch-down faces B's
    # apex: radius 0.1 / max(f_B, 1)
    assert mA[:2].all() and not mA[2:10].any()
    midA = (lay.sA[1:] + lay.sA[:-1]) / 2
    assert np.array_equal(mA[10:], np.abs(midA[10:] - 0.3) < 0.1 / max(f["B"], 1.0))


def test_corner_rounds_certify_the_paper_example():
    """(46.5°, 27°) from the graded h = 0.0125 (266 nodes) with up to three rounds of corner
    bisection: success (the local sequence's estimate below 1 %) with all eight corner values
    within 1 % of the closed forms (measured: rounds -4.3, -0.89, -0.41 % on Lambda_A(apex),
    estimate 0.48 %, 515 nodes, 5.4-5.9 s CPU on the loaded machine). Today's default, the
    graded mesh alone, is not certified at any h <= 0.0015625 there (h = 0.00625, 530 nodes:
    -3.25 %; 0.003125: -1.12 %; 0.0015625: +0.17 % with estimate 2.3 %; the slow test below
    checks the first)."""
    res = claspopt.solve(_scene(46.5, 27.0, 0.0125, corner_rounds=3))  # the scene option
    err = _errors(res.values, 46.5, 27.0)
    assert res.success, res.message
    assert max(err.values()) <= 0.01, err
    assert res.values["corner_error_estimate"] <= 0.01
    assert 1 <= res.values["adaptive_rounds"] <= 3
    # integral outputs against shooting (1e-13 on lengths), within the cross-checks' K h^2
    # bounds (K = 1 half-lengths, 1.5 tip gap) with h the largest segment, 0.0125
    ref = claspopt.solve({"model": "ideal_clasp",
                          "params": {"theta_A_deg": 46.5, "theta_B_deg": 27.0}})
    h = res.values["mesh_size"]
    assert h == pytest.approx(0.0125)
    for key, k in (("contact_halflength_A", 1.0), ("contact_halflength_B", 1.0),
                   ("tip_gap", 1.5)):
        assert abs(res.values[key] - ref.values[key]) <= k * h**2, key
    nodes = res.stats["levels"][-1]["nodes"]
    graded = claspopt.solve({"model": "ideal_clasp", "method": "nlp",
                             "params": {"theta_A_deg": 46.5, "theta_B_deg": 27.0},
                             "options": {"nlp": {"mesh_size": 0.00625}}}, throw=False)
    assert graded.stats["levels"][-1]["nodes"] >= nodes
    assert max(_errors(graded.values, 46.5, 27.0).values()) > 0.01
    assert graded.status is Status.MESH_NOT_CONVERGED


def test_refinement_refuses_what_it_is_not_written_for():
    with pytest.raises(claspopt.SceneError, match="node_node"):
        ad.solve_adaptive(_scene(46.5, 27.0, 0.0125, mesh="uniform"))


def _fan_share(level, col: int) -> float:
    """Share of an apex node's force (col 0: A's, 1: B's) beyond its three largest pairs."""
    lam = np.maximum(-level.lam_g[level.built.rows["contact"]], 0.0)[:len(level.pairs.nn)]
    w = np.sort(lam[level.pairs.nn[:, col] == 0])[::-1]
    return float(w[3:].sum() / w.sum())


@pytest.mark.slow
def test_graded_mesh_with_as_many_nodes_is_not_certified():
    """The default graded mesh at h = 0.00625 has more variables than the three corner rounds
    from h = 0.0125 and is 3.25 % off at (46.5°, 27°): mesh_not_converged (measured)."""
    res = ad.solve_adaptive(_scene(46.5, 27.0, 0.0125), rounds=3)
    graded = claspopt.solve({"model": "ideal_clasp", "method": "nlp",
                             "params": {"theta_A_deg": 46.5, "theta_B_deg": 27.0},
                             "options": {"nlp": {"mesh_size": 0.00625}}}, throw=False)
    assert graded.stats["levels"][-1]["nodes"] >= res.stats["levels"][-1]["nodes"]
    assert max(_errors(graded.values, 46.5, 27.0).values()) > 0.01
    assert graded.status is Status.MESH_NOT_CONVERGED and res.success


@pytest.mark.slow
def test_objective_scaling_keeps_the_barrier_off_the_refined_apex():
    """(10°, 90°), graded h = 0.00625, two rounds (local spacing h/4 at B's apex). IPOPT's
    final barrier mu_b gives each partner node within ~kappa h_loc^2 of contact a multiplier
    mu_b/slack, a share of the nodal force growing like h_loc^-3: with the plain tol 1e-14
    B's apex node shares 6.2 % of its force beyond its three largest pairs (measured; 0.04 %
    on the graded level), with obj_scaling_factor 1e3 (the physical barrier / 1e3) 0.006 %;
    and Lambda_B(apex) is then within 1.5 % (measured -1.33 %; -1.94 % unscaled)."""
    scene = _scene(10.0, 90.0, 0.00625)
    opts = scene.method_options("nlp")
    loads = Loads(np.radians(10.0), np.radians(90.0))
    base = solve_levels(loads.theta_A, loads.theta_B, opts)[-1]
    plain = ad.refine_corners(base, loads, opts, 2, obj_scale=1.0)[-1]
    scaled = ad.refine_corners(base, loads, opts, 2)[-1]
    assert _fan_share(plain, 1) > 0.02
    assert _fan_share(scaled, 1) < 1e-3
    v = ad.sequence_checks([scaled], loads, opts)["values"]
    assert _errors(v, 10.0, 90.0)["line_pressure_B_apex"] <= 0.015


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=(
    "measured, graded h = 0.0125 + 4 corner rounds (K = 1e3): (170, 10) Lambda_A(apex) "
    "-1.27 % (estimate 1.7 %, mesh_not_converged, 15.5 s CPU); with 6 rounds kappa_A(apex) "
    "+23 % (the rounds diverge at the stiffest corner, f_B = 6.7e-4; (10, 170) +56 %), so more "
    "rounds do not reach it either"))
def test_extreme_pair_within_one_percent():
    """Issue 10's goal at (170°, 10°) by corner refinement: all eight within 1 % and success."""
    res = ad.solve_adaptive(_scene(170.0, 10.0, 0.0125), rounds=4)
    err = _errors(res.values, 170.0, 10.0)
    assert res.success and max(err.values()) <= 0.01, (err, res.message)
