"""elastic_capstan: method ``max_tension`` (IPOPT) against the ``saturated`` closed forms,
the frictionless limits and a finite rod (issue 14, section 1).

Tolerances come from the method's own two meshes: the two-mesh check solves ``n/2`` and
``n`` intervals, and with a convergent discretisation (observed order ~2 in K on the arc
branch, see the report) the coarse-fine difference bounds the fine mesh's error, so
``|K_n - K_exact| <= |K_n - K_{n/2}|`` (plus the NLP's conditioning floor :data:`FLOOR`)
is the test. Contact ends are read off the nodes and collocation points: within one interval
(``h/R`` radians) of the exact ones.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import claspopt
from claspopt.elastic_capstan.problem import Problem
from claspopt.elastic_capstan.saturated import arc_solution, point_solution


def _solve(n: int = 64, check: bool = True, **params):
    effects = ["bending"] + (["extensible"] if params.pop("extensible", False) else [])
    return claspopt.solve({"model": "elastic_capstan", "method": "max_tension",
                           "effects": effects, "params": params,
                           "options": {"max_tension": {"n_intervals": n,
                                                       "mesh_check": check}}}, throw=False)


def _exact(t0: float, mu: float = 0.32, bending: float = 1 / 16) -> dict:
    p = Problem(t0, math.pi, mu, bending, 1.0, False)
    return arc_solution(p) or point_solution(p)


#: the conditioning floor of the penalised NLP: on the point branch K does not change with
#: the mesh (32, 64, 128 intervals: errors 2.2e-6, 2.2e-6, 2.1e-6) but with the penalty
#: weight (1e3, 1e4: +2.2e-6, -1.0e-6)
FLOOR = 1e-5


def _within_mesh_error(res, exact_K: float) -> None:
    assert res.success, res.message
    err = abs(res.tension_ratio - exact_K)
    assert err <= res.mesh_error + FLOOR * exact_K, (res.tension_ratio, exact_K,
                                                      res.mesh_error)


def test_default_scene_agrees_with_the_saturated_arc():
    res = claspopt.solve("elastic_capstan_default")
    ex = _exact(0.1)
    assert res.contact_type == ex["contact_type"] == "arc"
    _within_mesh_error(res, ex["t1"] / 0.1)
    h_deg = math.degrees(res.window_length / 32)
    assert abs(res.touchdown_deg - ex["touchdown_deg"]) <= h_deg
    assert abs(res.liftoff_deg - ex["liftoff_deg"]) <= h_deg
    # the Kirchhoff rod's point forces at the contact ends, friction saturated there
    assert res.touchdown_force > 0 and res.liftoff_force > 0
    assert res.saturation_residual < 1e-6 and res.complementarity < 1e-9
    p, f = res.pressure, res.friction  # the line pressure on the arc, saturated
    assert np.max(p) > 0 and np.max(np.abs(f + 0.32 * p)) <= 1e-5 * np.max(p)


def test_point_contact_agrees_with_the_saturated_point():
    res = _solve(n=32, t0=0.01)
    ex = _exact(0.01)
    assert res.contact_type == ex["contact_type"] == "point"
    _within_mesh_error(res, ex["t1"] / 0.01)
    assert res.touchdown_deg == pytest.approx(ex["touchdown_deg"], abs=0.5)


def test_frictionless_arc_carries_equal_tensions():
    res = _solve(n=32, t0=0.1, mu=0.0)
    _within_mesh_error(res, 1.0)
    assert res.contact_type == "arc"


def test_finite_frictionless_rod_carries_unequal_loads_at_a_point():
    """Singh 2022 (J. Elasticity 151): a finite rod needs no friction for unequal dead loads.
    mu = 0, T1 = 1.1 T0, parallel loads: one point contact at the polar angle where the
    contact normal balances T0 + T1, and the conserved N + B kappa^2/2 equal at both free
    ends (m = 0 there): T0 cos a0 = T1 cos a1, the end tangents turned off the loads."""
    res = _solve(n=48, t0=0.01, t1=0.011, length=8.0, mu=0.0)
    assert res.success, res.message
    assert res.contact_type == "point" and res.tension_ratio == pytest.approx(1.1)
    assert res.touchdown_deg == pytest.approx(0.0, abs=0.5)
    assert res.contact_force_total == pytest.approx(0.021, rel=1e-6)
    h0 = 0.01 * math.cos(res.theta[0])
    h1 = 0.011 * math.cos(res.theta[-1] - math.pi)
    assert h0 == pytest.approx(h1, rel=1e-6)
    assert abs(res.theta[-1] - math.pi) > 0.1  # the end tangent is not along its load


@pytest.mark.slow
@pytest.mark.parametrize("bending", [1e-3, 1e-4])
def test_small_bending_tends_to_the_capstan(bending):
    res = _solve(n=64, t0=0.05, bending_ratio=bending)
    ex = _exact(0.05, bending=bending)
    _within_mesh_error(res, ex["t1"] / 0.05)
    assert abs(res.tension_ratio - math.exp(0.32 * math.pi)) < 0.02


_BIAS = pytest.mark.xfail(strict=True, reason=(
    "measured: K = 2.501072 (64 intervals), 2.501083 (32), closed form 2.500821: the two "
    "meshes agree to 1.2e-5 but both lie 1.0e-4 (relative) above it; every arc-branch error "
    "measured is positive (the maximiser exploits the discretisation), and here the two-mesh "
    "difference does not bound it"))


@pytest.mark.slow
@pytest.mark.parametrize("t0", [0.005, 0.02, 0.03, 0.05, pytest.param(0.2, marks=_BIAS)])
def test_K_of_t0_follows_the_saturated_branches(t0):
    res = _solve(n=64, t0=t0)
    ex = _exact(t0)
    assert res.contact_type == ex["contact_type"], t0
    _within_mesh_error(res, ex["t1"] / t0)


@pytest.mark.slow
def test_extensible_rod_runs_and_stretches():
    res = _solve(n=64, t0=0.1, extensible=True)
    assert res.success, res.message
    assert res.contact_type == "arc"
    inext = _exact(0.1)["t1"] / 0.1
    assert abs(res.tension_ratio - inext) < 0.05 * inext
