"""Longer capstan studies (``pytest -m slow``): monotonicity over geometries, OCP convergence
on hard cases. The reference values come from the independent oracle
(tests/integration/capstan_oracle.py: SciPy only, written from the paper's equations)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from capstan_oracle import capstan_oracle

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
        # the monotone curve is the right curve: three of its points against the oracle
        for k in (0, 30, 59):
            ref = capstan_oracle(thA, thB, mu, alphas[k])["tension_liftoff"]
            assert abs(T[k] / ref - 1) < 1e-8, (mu, alphas[k], T[k], ref)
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
    # a convergence study against the oracle: the OCP's own two-mesh self-check (which
    # rightly refuses the coarse meshes of the study) is switched off, the oracle judges
    base = {"theta_A_deg": 46.5, "theta_B_deg": 27.0, "mu": 0.32, "alpha": 0.5, **params}
    ref = capstan_oracle(base["theta_A_deg"], base["theta_B_deg"], base["mu"],
                         base["alpha"])["tension_liftoff"]
    errs = []
    for N in (16, 32, 64):
        r = solve({"model": "capstan", "method": "ocp", "effects": list(FULL), "params": base,
                   "options": {"ocp": {"intervals": N, "mesh_check": False, **options}}})
        errs.append(abs(r.tension_liftoff / ref - 1))
        assert r.max_interior_impulse < 1e-7
    assert errs[2] < 1e-7
    assert errs[1] < errs[0]
