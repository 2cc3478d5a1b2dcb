"""Shooting of the saturated IVP (SI Sec. 4.F) against independent integrations and the closed
forms of the reduced models."""

from __future__ import annotations

import numpy as np
import pytest
from capstan_oracle import capstan_oracle

from claspopt import SolverError, solve
from claspopt.capstan.shooting import _shooter

FULL = ("friction", "groove", "finite_radius")


def scene(effects=FULL, options=None, **params) -> dict:
    prm = {"theta_A_deg": 46.5, "theta_B_deg": 27.0, "mu": 0.32, "alpha": 0.5, **params}
    return {"model": "capstan", "method": "shooting", "effects": list(effects), "params": prm,
            "options": {"shooting": options or {}}}


@pytest.mark.parametrize("mu,alpha", [(0.32, 0.5), (1.0, 0.9), (0.1, 0.05)])
def test_spectral_shooting_matches_the_independent_oracle(mu: float, alpha: float) -> None:
    """Against tests' own EQT geometry + DOP853 in arc length (capstan_oracle.py), which
    shares no code with claspopt."""
    r = solve(scene(mu=mu, alpha=alpha))
    o = capstan_oracle(46.5, 27.0, mu, alpha)
    assert r.contact_length == pytest.approx(o["contact_length"], rel=1e-12)
    assert r.tension_liftoff == pytest.approx(o["tension_liftoff"], rel=1e-11)
    assert r.shear_liftoff == pytest.approx(o["shear_liftoff"], rel=1e-10)
    assert r.liftoff_delta_weight == pytest.approx(o["liftoff_delta_weight"], rel=1e-10)


def test_paper_example_profiles_against_the_oracle() -> None:
    """The arrays (not the values the method imposes, P(0+) = S(0)/mu = 0 and S = mu P) are
    checked: T, S, kappa and P = kappa T - alpha D S' [eq:normal_force_balance] along the
    contact against the independent solution, S' from the oracle's own ODE."""
    r = solve(scene())
    o = capstan_oracle(46.5, 27.0, 0.32, 0.5, s_eval=r.s)
    assert r.contact_length == pytest.approx(2.36194, abs=1e-5)  # the paper's L = 2.362
    np.testing.assert_allclose(r.tension, o["tension"], rtol=1e-10)
    np.testing.assert_allclose(r.shear, o["shear"], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(r.curvature, o["curvature"], rtol=1e-10)
    dS = (o["curvature"] * o["tension"] - o["shear"] / 0.32) / 0.5
    np.testing.assert_allclose(r.pressure, o["curvature"] * o["tension"] - 0.5 * dS,
                               rtol=1e-9, atol=1e-12)
    # the friction-law ordering: finite radius < grooved alpha->0, and groove > classic
    assert 1.0 < r.tension_liftoff < r.tension_ratio_alpha0
    assert r.tension_ratio_classic < r.tension_ratio_alpha0
    assert r.tension_ratio_classic == pytest.approx(np.exp(0.32 * (np.pi - np.radians(46.5))),
                                                    rel=1e-14)


def test_reduced_models_integrate_to_their_closed_forms() -> None:
    """The ODE of the reduced models, integrated spectrally, against the quadratures."""
    grooved = solve(scene(effects=("friction", "groove")))
    classic = solve(scene(effects=("friction",)))
    assert grooved.tension_liftoff == pytest.approx(grooved.tension_ratio_alpha0, rel=1e-12)
    assert classic.tension_liftoff == pytest.approx(classic.tension_ratio_classic, rel=1e-12)
    assert solve(scene(effects=())).tension_liftoff == pytest.approx(1.0, rel=1e-13)
    # alpha -> 0 reduced model: P = kappa T, so P(0+) = kappa(0) T(0) = T0 / D, not 0
    assert grooved.pressure_touchdown == pytest.approx(1.0, rel=1e-12)


def test_alpha_to_zero_recovers_the_reduced_model_at_first_order() -> None:
    """T(L; alpha) -> T_alpha0 linearly in alpha: the same limit as dropping finite_radius."""
    reduced = solve(scene(effects=("friction", "groove"))).tension_liftoff
    errs = [reduced - solve(scene(alpha=a)).tension_liftoff for a in (1e-3, 1e-4)]
    assert errs[0] > 0 and errs[1] > 0
    assert errs[0] / errs[1] == pytest.approx(10.0, rel=0.02)  # O(alpha)
    assert errs[1] < 1e-3 * reduced


def test_reverse_sliding_gives_the_mirrored_solution() -> None:
    f, r = solve(scene()), solve(scene(options={"reverse": True}))
    for key in ("tension_liftoff", "shear_liftoff", "liftoff_delta_weight"):
        assert r.values[key] == pytest.approx(f.values[key], rel=1e-12)
    assert r.tension[0] == pytest.approx(f.tension[-1], rel=1e-12)  # max tension at s = 0
    # profiles: the reversed run's Chebyshev series at the mirrored parameters 4 - tau
    sh = _shooter(float(np.radians(46.5)), float(np.radians(27.0)), tuple(sorted(FULL)),
                  1e-13, 64)
    rev = sh.run(0.32, 0.5, direction=-1)
    T, S = sh.interpolate(rev, 4.0 - f.tau)
    np.testing.assert_allclose(T, f.tension, rtol=1e-12)
    np.testing.assert_allclose(S, -f.shear, rtol=1e-10, atol=1e-13)


def test_monotone_in_mu_and_in_alpha() -> None:
    """Reported claim: on the paper geometry T(L) increases with mu and decreases with alpha."""
    mus = np.linspace(0.01, 2.0, 25)
    T_mu = [solve(scene(mu=m)).tension_liftoff for m in mus]
    assert np.all(np.diff(T_mu) > 0)
    alphas = np.linspace(0.02, 0.98, 25)
    T_alpha = [solve(scene(alpha=a)).tension_liftoff for a in alphas]
    assert np.all(np.diff(T_alpha) < 0)


def test_capstan_coefficient_minimum_is_one_minus_alpha() -> None:
    for a in (0.3, 0.5, 0.99):
        assert solve(scene(alpha=a)).min_capstan_coefficient == pytest.approx(1 - a, rel=1e-10)


@pytest.mark.parametrize("params", [dict(alpha=1e-5), dict(mu=2.0, alpha=0.999),
                                    dict(mu=0.01), dict(theta_B_deg=1.0),
                                    dict(theta_A_deg=2.0, theta_B_deg=178.0)])
def test_hard_cases_converge_to_rtol(params: dict) -> None:
    r = solve(scene(**params))
    assert r.success and np.isfinite(r.tension_liftoff) and r.tension_liftoff > 1.0
    # the adaptive spectral solution satisfies the IVP: compare with half the tolerance budget
    r2 = solve(scene(options={"rtol": 1e-11}, **params))
    assert r2.tension_liftoff == pytest.approx(r.tension_liftoff, rel=1e-9)


def test_thin_layer_beyond_max_pieces_fails_clearly() -> None:
    with pytest.raises(SolverError, match="touch-down layer"):
        solve(scene(alpha=1e-7, options={"max_pieces": 2}))
