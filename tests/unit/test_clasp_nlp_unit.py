"""Unit tests of the clasp NLP: scene validation, problem size, pair pruning, post-processing."""

import numpy as np
import pytest

from claspopt.clasp.nlp_model import Layout2D, Layout3D, Loads, build, max_turning, nlp_terms
from claspopt.clasp.nlp_post import local_slope, touchdown_arclength
from claspopt.clasp.nlp_recovery import (
    COMPL_TOL,
    CORNER_KEYS,
    MAX_ORDER,
    MIN_ORDER,
    apex_value,
    error_estimates,
    mesh_indicator,
    observed_orders,
    self_checks,
    touchdown_value,
)
from claspopt.clasp.nlp_solver import find_pairs, initial_guess
from claspopt.result import Status
from claspopt.scene import SceneError, load_scene

BASE = {"model": "ideal_clasp", "params": {"theta_A_deg": 46.5, "theta_B_deg": 27.0}}


def test_thickness_requires_nlp():
    with pytest.raises(SceneError, match="got 'thickness'.*expected method 'nlp'"):
        load_scene({**BASE, "effects": ["thickness"], "method": "shooting"})
    scene = load_scene({**BASE, "effects": ["thickness"], "method": "nlp"})
    assert scene.effects == ("thickness",)


def test_nlp_options_validated():
    with pytest.raises(SceneError, match="distance"):
        load_scene({**BASE, "method": "nlp", "options": {"nlp": {"distance": "segment"}}})
    with pytest.raises(SceneError, match="did you mean 'mesh_size'"):
        load_scene({**BASE, "method": "nlp", "options": {"nlp": {"mesh_sise": 0.01}}})
    with pytest.raises(SceneError, match="mesh_size"):
        load_scene({**BASE, "method": "nlp", "options": {"nlp": {"mesh_size": 0.0}}})
    text = load_scene({**BASE, "method": "nlp"}).describe()
    assert "distance" in text and "extrapolation" in text


@pytest.mark.parametrize("Lay", [Layout2D, Layout3D])
def test_thickness_adds_only_its_rows(Lay):
    """The effect adds exactly one row per interior node (and apex) and no variables."""
    lay = Lay(20, 24, 0.1, 0.1)
    loads = Loads(np.radians(46.5), np.radians(27.0))
    x = initial_guess(lay, loads)
    rA, rB = lay.positions(x)
    pairs = find_pairs(rA, rB, "node_node", 1.5, 3)
    plain = build(lay, nlp_terms(lay, loads, pairs))
    thick = build(lay, nlp_terms(lay, loads, pairs, ["thickness"]))
    assert plain.solver.size_in(0) == thick.solver.size_in(0) == (lay.nx, 1)
    assert "thickness" not in plain.rows
    n_extra = len(thick.lbg) - len(plain.lbg)
    expected = (20 + 24) if Lay is Layout2D else (2 * 20 - 1) + (2 * 24 - 1)
    assert n_extra == expected
    assert thick.rows["thickness"].stop - thick.rows["thickness"].start == expected


@pytest.mark.parametrize("Lay", [Layout2D, Layout3D])
def test_terms_build_only_their_rows(Lay):
    """The problem is the sum of its terms: each term's rows in the term order, the base rows
    identical with or without the effect, and no term but the string declares variables."""
    lay = Lay(10, 12, 0.2, 0.2)
    loads = Loads(np.radians(46.5), np.radians(27.0))
    rA, rB = lay.positions(initial_guess(lay, loads))
    pairs = find_pairs(rA, rB, "node_segment", 1.5, 3)
    plain, thick = nlp_terms(lay, loads, pairs), nlp_terms(lay, loads, pairs, ["thickness"])
    assert plain.names == ("string", "gauge", "contact")
    assert thick.names == ("string", "gauge", "contact", "thickness")
    assert plain.variables == thick.variables == dict(lay.variables)
    assert all(not t.variables for t in thick if t.name != "string")
    bp, bt = build(lay, plain), build(lay, thick)
    base = ["links", "unit", "pin", "contact"] if Lay is Layout3D else ["links", "pin", "contact"]
    assert list(bp.rows) == base and list(bt.rows) == base + ["thickness"]
    assert all(bp.rows[k] == bt.rows[k] for k in base)
    assert bp.rows["contact"].stop - bp.rows["contact"].start == pairs.count
    assert bp.thickness is None and bt.thickness is not None
    np.testing.assert_array_equal(bt.lbg[:len(bp.lbg)], bp.lbg)
    with pytest.raises(ValueError, match="no term"):
        nlp_terms(lay, loads, pairs, ["friction"])


def test_max_turning_is_the_radius_bound():
    h = 0.05
    a = max_turning(h)
    # circle through three nodes at spacing h turning by a has radius h / (2 sin(a/2)) = 1/2
    assert h / (2 * np.sin(a / 2)) == pytest.approx(0.5, rel=1e-14)


def test_candidate_pairs_grow_linearly():
    """Windowed candidate pairs: the count per node stays bounded as the mesh is refined."""
    loads = Loads(np.radians(46.5), np.radians(27.0))
    per_node = []
    for n in (25, 50, 100, 200):
        lay = Layout2D(n, n, 2.5 / n, 2.5 / n)
        rA, rB = lay.positions(initial_guess(lay, loads))
        pairs = find_pairs(rA, rB, "node_node", 10.0, 3)
        per_node.append(pairs.count / (2 * n + 2))
    assert max(per_node) <= 2 * 7  # at most 2 x (2 window + 1) per node, any N


def test_local_slope_exact_for_quadratics():
    s = np.linspace(0.0, 1.0, 101)
    f = 3.0 + 2.0 * s - 5.0 * s**2
    x = np.array([0.0, 0.03, 0.5, 0.97, 1.0])
    np.testing.assert_allclose(local_slope(s, f, x, 0.1, 0.0, 1.0), 2.0 - 10.0 * x,
                               atol=1e-10)


def test_touchdown_is_foot_of_perpendicular():
    """A uniform polygon on a unit quarter circle, then a straight strand along -x: the foot of
    the perpendicular from the centre onto the strand is the last arc node."""
    M, S = 40, 25
    delta = (np.pi / 2) / M
    h = 2 * np.sin(delta / 2)
    phi = delta * np.arange(M + 1)
    arc = np.stack([np.cos(phi), np.sin(phi), 0 * phi], 1)
    strand = arc[-1] + np.outer(h * np.arange(1, S + 1), [-1.0, 0.0, 0.0])
    r = np.vstack([arc, strand])
    s_td, free = touchdown_arclength(r, h, np.zeros(3))
    assert s_td == pytest.approx(M * h, abs=1e-12)
    assert free == S


def test_local_slope_cusp_fit_exact_for_sqrt_profiles():
    """With ``cusp_at_lo`` a pressure a + b sqrt(s) (cumulative a s + 2b/3 s^1.5) is exact."""
    s = np.linspace(0.0, 1.0, 201)
    F = 2.0 * s - (2 / 3) * 3.0 * s**1.5
    x = np.array([0.0, 0.01, 0.05])
    np.testing.assert_allclose(local_slope(s, F, x, 0.1, 0.0, 1.0, cusp_at_lo=True),
                               2.0 - 3.0 * np.sqrt(x), atol=1e-9)
    # the plain quadratic fit is biased there: the option matters
    assert abs(local_slope(s, F, x[:1], 0.1, 0.0, 1.0)[0] - 2.0) > 0.1


def _cell_means_of(f_int, h: float, n: int) -> np.ndarray:
    """Exact cell means of a function with antiderivative f_int over the nodal cells."""
    a = np.maximum(h * (np.arange(n) - 0.5), 0.0)
    b = h * (np.arange(n) + 0.5)
    return (f_int(b) - f_int(a)) / (b - a)


def test_apex_fit_is_exact_for_its_basis():
    # Lambda = 3 - 50 s + 200 s^2 on the apex's side (a slope jump at the apex itself)
    h = 0.01
    means = _cell_means_of(lambda s: 3 * s - 25 * s**2 + (200 / 3) * s**3, h, 20)
    assert apex_value(means, h) == pytest.approx(3.0, abs=1e-12)
    # the apex cell's own mean is off by the slope over its half cell
    assert abs(means[0] - 3.0) > 0.1


def test_touchdown_fit_skips_the_straddling_cell():
    h, L = 0.01, 0.3737
    s = h * np.arange(60)
    means = 0.5 + 0.2 * (L - s)
    means[s > L - h / 2] = 0.123  # the straddling cell and the free strand: arbitrary
    assert touchdown_value(means, h, L) == pytest.approx(0.5, abs=1e-12)


def test_self_checks_fail_and_say_why():
    ok = {"kkt_residual": 1e-9, "complementarity_residual": 1e-15,
          "total_contact_force": 2.0, "min_contact_multiplier": 0.0}
    ind = {"curvature_A_apex": 0.002, "line_pressure_B_apex": 0.03}
    status, why = self_checks(ok, ind, 0.01, True)
    assert status == "MESH_NOT_CONVERGED" and "line_pressure_B_apex" in why
    assert "mesh_size" in why
    assert self_checks(ok, ind, 0.01, False) == (None, "")
    assert self_checks(ok, {"curvature_A_apex": 0.002}, 0.01, True) == (None, "")
    assert self_checks({**ok, "min_contact_multiplier": -1e-3}, ind, 1.0, True)[0] == \
        "MULTIPLIER_SIGN"
    assert self_checks({**ok, "kkt_residual": 1e-3}, ind, 1.0, True)[0] == "NOT_CONVERGED"
    assert self_checks({**ok, "complementarity_residual": 1e-3}, ind, 1.0, True)[0] == \
        "COMPLEMENTARITY_VIOLATED"
    # IPOPT's final barrier at tol = 1e-10 (1e-11) spread the apex force over the focal fan
    status, why = self_checks({**ok, "complementarity_residual": 1e-11}, ind, 1.0, True)
    assert status == "COMPLEMENTARITY_VIOLATED" and "barrier" in why and "tol" in why
    assert self_checks({**ok, "complementarity_residual": COMPL_TOL / 2}, ind, 1.0,
                       True) == (None, "")
    assert status in Status.__members__


def test_mesh_indicator_is_relative_and_handles_zero():
    keys = [k.format(t) for t in "AB" for k in CORNER_KEYS]
    fine = dict.fromkeys(keys, 1.0)
    coarse = {**fine, "curvature_A_apex": 1.1}
    ind = mesh_indicator(fine, coarse)
    assert ind["curvature_A_apex"] == pytest.approx(0.1 / 1.1)
    assert mesh_indicator(dict.fromkeys(keys, 0.0), dict.fromkeys(keys, 0.0))[keys[0]] == 0.0
    assert np.isnan(mesh_indicator(fine, None)[keys[0]])


def test_observed_order_and_error_estimate():
    """Three levels converging like c h^p give p; a sign change or missing level gives NaN and
    the estimate falls back to MIN_ORDER; credited orders are clipped to [MIN_ORDER,
    MAX_ORDER]."""
    keys = [k.format(t) for t in "AB" for k in CORNER_KEYS]

    def level(h, p=1.7):
        return {k: 1.0 - 3.0 * h**p for k in keys}

    fine, coarse, coarser = level(0.01), level(0.02), level(0.04)
    orders = observed_orders(fine, coarse, coarser)
    assert orders[keys[0]] == pytest.approx(1.7, rel=1e-12)
    wiggle = {**coarser, keys[1]: fine[keys[1]] - 1e-3}  # differences change sign
    assert np.isnan(observed_orders(fine, coarse, wiggle)[keys[1]])
    assert np.isnan(observed_orders(fine, coarse, None)[keys[0]])
    ind = mesh_indicator(fine, coarse)
    est = error_estimates(ind, orders)
    assert est[keys[0]] == pytest.approx(ind[keys[0]] / (2**MAX_ORDER - 1))  # 1.7 capped
    assert est[keys[0]] >= abs(fine[keys[0]] - 1.0) / fine[keys[0]]  # conservative for p >= cap
    slow = error_estimates(ind, {keys[0]: 0.2})
    assert slow[keys[0]] == pytest.approx(ind[keys[0]] / (2**MIN_ORDER - 1))
    assert error_estimates(ind, {})[keys[2]] == pytest.approx(ind[keys[2]] / (2**MIN_ORDER - 1))
    # self_checks credits the observed order: the same indicator passes with p, fails without
    ok = {"kkt_residual": 1e-9, "complementarity_residual": 1e-15,
          "total_contact_force": 2.0, "min_contact_multiplier": 0.0}
    tol = 1.2 * max(est.values())
    assert self_checks(ok, ind, tol, True, orders) == (None, "")
    status, why = self_checks(ok, ind, tol, True)
    assert status == "MESH_NOT_CONVERGED" and "observed order" in why
