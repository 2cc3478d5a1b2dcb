"""elastic_capstan without IPOPT: scene validation, the closed-form pieces and the
``saturated`` method's limits (issue 14, section 1)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import claspopt
from claspopt.elastic_capstan.problem import CapstanRodTerms, Problem, tail_moment
from claspopt.elastic_capstan.results import contact_set
from claspopt.elastic_capstan.saturated import arc_solution, point_solution
from claspopt.scene import SceneError, load_scene

MU, W, B = 0.32, math.pi, 1.0 / 16.0


def _scene(method: str = "saturated", effects=("bending",), **params):
    return {"model": "elastic_capstan", "method": method, "effects": list(effects),
            "params": params}


def _K(t0: float, bending: float = B, mu: float = MU, wrap: float = W) -> tuple[float, dict]:
    p = Problem(t0, wrap, mu, bending, 1.0, False)
    sol = arc_solution(p) or point_solution(p)
    return sol["t1"] / t0, sol


@pytest.mark.parametrize("params, key", [
    ({"t0": 0.0}, "t0"), ({"t0": -0.1}, "t0"), ({"mu": -0.1}, "mu"),
    ({"bending_ratio": 0.0}, "bending_ratio"), ({"contact_radius": 0.0}, "contact_radius"),
    ({"wrap_deg": 0.0}, "wrap_deg"), ({"wrap_deg": 350.0}, "wrap_deg"),
    ({"length": 8.0}, "length"), ({"t1": 0.1}, "t1"),
])
def test_bad_params_name_the_key(params, key):
    with pytest.raises(SceneError, match=key):
        load_scene(_scene("max_tension", **params))


def test_saturated_refuses_what_it_does_not_cover():
    with pytest.raises(SceneError, match="effects"):
        load_scene(_scene("saturated", effects=("bending", "extensible")))
    with pytest.raises(SceneError, match="length"):
        load_scene(_scene("saturated", length=8.0, t1=0.02))
    with pytest.raises(SceneError, match="window_deg"):
        load_scene({**_scene("max_tension", wrap_deg=280.0),
                    "options": {"max_tension": {"window_deg": 45.0}}})


def test_tail_moment_is_on_the_hamiltonian_level_of_infinity():
    """B kappa^2/2 + N (+ N^2/2) of the rod model's terms equals its value at infinity
    (kappa = 0, N = T) on the homoclinic tail, for both signs and both effects."""
    phi, T = np.linspace(-3.0, 3.0, 41), 0.07
    for ext in (False, True):
        terms = CapstanRodTerms(B, ext)
        for sign in (1.0, -1.0):
            kappa = tail_moment(phi, T, B, ext, sign) / B
            h = terms.hamiltonian(kappa, T * np.cos(phi))
            np.testing.assert_allclose(h, terms.hamiltonian(0.0, T), rtol=0, atol=1e-15)
            assert np.all(sign * kappa * phi >= 0)  # the branch that decays away


@pytest.mark.parametrize("t0, kind", [(0.1, "arc"), (0.01, "point")])
def test_frictionless_strands_carry_equal_tensions(t0, kind):
    """mu = 0: N + B kappa^2/2 is conserved across normal forces, so K = 1 for
    semi-infinite strands, arc or point (the unequal loads of Singh 2022 need a finite rod:
    tests/integration/test_elastic_capstan_ocp.py)."""
    K, sol = _K(t0, mu=0.0)
    assert sol["contact_type"] == kind
    assert K == pytest.approx(1.0, abs=1e-12)


def test_bending_to_zero_gives_the_capstan_ratio_and_its_order():
    """K -> exp(mu W) like B (the strands' angles theta ~ sqrt(B/T) enter squared: cos theta
    + mu sin theta = exp(mu theta) + O(theta^2)), and against exp(mu phi) of the contact's
    own wrap like sqrt(B) (phi = W - theta_a - theta_b)."""
    Bs = np.array([1e-3, 1e-4, 1e-5, 1e-6])
    res = [_K(0.05, b) for b in Bs]
    err_w = np.array([K - math.exp(MU * W) for K, _ in res])
    err_phi = np.array([K - math.exp(MU * s["wrap_contact"]) for K, s in res])
    order_w = np.diff(np.log(np.abs(err_w))) / np.diff(np.log(Bs))
    order_phi = np.diff(np.log(np.abs(err_phi))) / np.diff(np.log(Bs))
    assert np.all(np.abs(order_w - 1.0) < 0.05), order_w
    assert np.all(np.abs(order_phi - 0.5) < 0.05), order_phi
    assert abs(err_w[-1]) < 1e-4


def test_K_against_t0_has_no_interior_minimum():
    """Finding for issue 14 (Grandgeorge, Sano & Reis 2022 report a minimum of K at the
    point-to-arc switch): in this model K(t0) is flat on the point branch (the semi-infinite
    strands have no length scale there) and increases on the arc branch; the switch is where
    the point's curvature reaches 1/R. No interior minimum."""
    t0s = np.geomspace(0.002, 0.3, 200)
    out = [_K(t) for t in t0s]
    K = np.array([k for k, _ in out])
    kinds = [s["contact_type"] for _, s in out]
    assert np.all(np.diff(K) >= -1e-12)
    point = np.array([k == "point" for k in kinds])
    assert point[0] and not point[-1] and np.all(np.diff(point.astype(int)) <= 0)
    np.testing.assert_allclose(K[point], K[0], rtol=1e-12)
    switch = t0s[np.argmin(point)]
    _, s = _K(t0s[np.argmin(point) - 1])
    assert s["contact_curvature"] == pytest.approx(1.0, abs=0.03)
    assert 0.02 < switch < 0.03


def test_saturated_result_and_the_two_point_gap():
    res = claspopt.solve(_scene(t0=0.1))
    assert res.success and res.contact_type == "arc"
    assert res.tension_ratio < res.capstan_ratio
    assert res.touchdown_force > 0 and res.liftoff_force > 0
    # wrap 240 deg at t0 = 0.02: the one-point strands would cut the cylinder and no arc
    # exists (a two-point contact, not covered by this method)
    bad = claspopt.solve(_scene(t0=0.02, wrap_deg=240.0), throw=False)
    assert not bad.success and bad.status == "inadmissible_contact"


def test_contact_set_types():
    s = np.linspace(0.0, 1.0, 101)
    gap = np.full(101, 0.1)
    force = np.zeros(101)
    assert contact_set(s, force, gap, 1.0, 1e-7, 0.01)[0] == "none"
    gap[50], force[50] = 0.0, 1.0
    assert contact_set(s, force, gap, 1.0, 1e-7, 0.01)[0] == "point"
    gap[20], force[20] = 0.0, 1.0
    assert contact_set(s, force, gap, 1.0, 1e-7, 0.01)[0] == "two_points"
    gap[30:45], force[30:45] = 0.0, 0.1
    assert contact_set(s, force, gap, 1.0, 1e-7, 0.01)[0] == "arc_and_points"
    gap[21:30], gap[45:50] = 1e-8, 1e-8  # lift-off by far less than h^3 between them
    kind, clusters = contact_set(s, force, gap, 1.0, 1e-7, 0.01)
    assert kind == "arc" and clusters[0][0] == 20 and clusters[0][-1] == 50
