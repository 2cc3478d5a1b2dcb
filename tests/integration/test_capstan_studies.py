"""Longer capstan studies (``pytest -m slow``): monotonicity over geometries, OCP convergence
on hard cases."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from claspopt import solve
from claspopt.capstan.geometry import capstan_geometry
from claspopt.capstan.shooting import Shooter
from claspopt.capstan.terms import build_terms

FULL = ("finite_radius", "friction", "groove")
pytestmark = pytest.mark.slow


@pytest.mark.parametrize("thA,thB", list(itertools.product([5.0, 46.5, 175.0],
                                                           [2.0, 27.0, 178.0])))
def test_monotone_in_alpha_and_mu_over_geometries(thA: float, thB: float) -> None:
    sh = Shooter(capstan_geometry(np.radians(thA), np.radians(thB)), build_terms(FULL), 1e-12,
                 256)
    alphas = np.linspace(0.005, 0.995, 60)
    for mu in (0.05, 0.32, 2.0):
        T = np.array([sh.run(mu, a)["end"][0] for a in alphas])
        assert np.all(np.diff(T) < 0)
    mus = np.linspace(0.01, 3.0, 40)
    for a in (0.05, 0.5, 0.95):
        T = np.array([sh.run(m, a)["end"][0] for m in mus])
        assert np.all(np.diff(T) > 0)


@pytest.mark.parametrize("params,options", [
    (dict(alpha=0.99), {}),
    (dict(mu=2.0), {}),
    (dict(theta_B_deg=2.0), {"apex_grading": 2.0}),
    (dict(alpha=0.01), {"grading": 3.0}),
])
def test_ocp_converges_on_hard_cases(params: dict, options: dict) -> None:
    base = {"theta_A_deg": 46.5, "theta_B_deg": 27.0, "mu": 0.32, "alpha": 0.5, **params}
    ref = solve({"model": "capstan", "effects": list(FULL), "params": base}).tension_liftoff
    errs = []
    for N in (16, 32, 64):
        r = solve({"model": "capstan", "method": "ocp", "effects": list(FULL), "params": base,
                   "options": {"ocp": {"intervals": N, **options}}})
        errs.append(abs(r.tension_liftoff / ref - 1))
        assert r.max_interior_impulse < 1e-7
    assert errs[2] < 1e-7
    assert errs[1] < errs[0]
