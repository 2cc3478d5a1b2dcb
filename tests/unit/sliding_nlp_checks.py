"""Shared checks of the sliding clasp's built NLP (``MaxTension``) for its unit tests: a
symbolic expression evaluated at a point, and the term-by-term derivatives against CasADi's
own (the oracle is CasADi's AD of the same NLP, not the assembly under test)."""

from __future__ import annotations

import casadi as ca
import numpy as np


def evaluate(expr, nlp, x, par):
    """``expr`` (in the NLP's ``x`` and ``p``) at ``x`` with parameters ``par``."""
    return np.asarray(ca.Function("e", [nlp.nlp["x"], nlp.nlp["p"]], [expr])(x, par))


def assert_derivatives_are_casadis(nlp, x, rng, par, rtol=1e-10):
    """The assembled Jacobian of the constraints and Hessian of the Lagrangian (objective
    weight 1.3, random multipliers) equal CasADi's to ``rtol`` of their largest entry."""
    nlp.solver(False)
    d = nlp._derivatives
    jac = d["jac_g"](x, par)[1]
    jac_ref = evaluate(ca.jacobian(nlp.nlp["g"], nlp.nlp["x"]), nlp, x, par)
    lam = rng.normal(size=nlp.n_g)
    hess = d["hess_lag"](x, par, 1.3, lam)
    lag = 1.3 * nlp.nlp["f"] + ca.dot(ca.DM(lam), nlp.nlp["g"])
    hess_ref = evaluate(ca.triu(ca.hessian(lag, nlp.nlp["x"])[0]), nlp, x, par)
    assert np.max(np.abs(np.asarray(ca.DM(jac)) - jac_ref)) <= rtol * np.max(np.abs(jac_ref))
    assert np.max(np.abs(np.asarray(ca.DM(hess)) - hess_ref)) <= rtol * np.max(
        np.abs(hess_ref))
