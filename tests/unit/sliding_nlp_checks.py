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


def random_point(nlp, geo, rng):
    """A random point of ``nlp``'s decision vector (not an equilibrium): normal entries, A's
    reference lengths in [0.3, 1.3), B's fixed at ``geo.h_B``."""
    x = rng.normal(size=nlp.n_x)
    nA = geo.n[0]
    x[nlp.lay["ell_A"]:nlp.lay["ell_A"] + nA] = 0.3 + rng.random(nA)
    x[nlp.i_ell_B:nlp.i_ell_B + len(geo.h_B)] = geo.h_B
    return x


def bent_state(geo, rng) -> dict:
    """Both rods bent between their ends (A sagging, B bulging, interior nodes perturbed by
    0.05 D), A's material length 9."""
    nA, nB = geo.n
    a = np.linspace(0.0, 1.0, nA + 1)[:, None]
    A = (1 - a) * geo.ends_A[0] + a * geo.ends_A[1] + np.c_[0 * a, 0 * a, -3 * a * (1 - a)]
    b = np.linspace(0.0, 1.0, nB + 1)[:, None]
    B = (1 - b) * geo.ends_B[0] + b * geo.ends_B[1] + np.c_[0 * b, 0 * b, 2 * b * (1 - b)]
    A[1:-1] += 0.05 * rng.standard_normal((nA - 1, 3))
    B[1:-1] += 0.05 * rng.standard_normal((nB - 1, 3))
    return {"A": A, "B": B, "L": 9.0}


def assert_equilibrium_rows(res, x, g, lay, nA, nB):
    """The NLP's equilibrium rows ``g[eq]`` against ``res``, the energy gradient minus the
    contact forces computed directly: rod A's clamp rows carry the reactions ``R`` (its first
    and last three rows), rod B's rows follow two rows later; relative 1e-12. Returns the
    rows' scale (their largest magnitude)."""
    R = x[lay["R"]:lay["R"] + 6]
    rows_A = res[:3 * (nA + 1)].copy()
    rows_A[:3] -= R[:3]
    rows_A[-3:] -= R[3:]
    rows_B = res[3 * (nA + 2):3 * (nA + nB + 1)]
    eq = g[lay["eq"]:lay["eq"] + 3 * (nA + nB)]
    scale = np.max(np.abs(eq))
    assert np.max(np.abs(np.r_[rows_A, rows_B] - eq)) <= 1e-12 * scale
    return scale
