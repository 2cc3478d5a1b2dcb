"""The sliding clasp's equilibrium NLP with derivatives assembled term by term
(claspopt.sliding_clasp.families / vector_rows) against the same quantities written
directly: the rows against CasADi's gradient of the whole discrete energy minus the row
forces of claspopt.sliding_clasp.discrete (one SX expression, no families), the assembled
Jacobian and Hessian of the Lagrangian against CasADi's own derivatives of the NLP's f and
g. A random point (not an equilibrium), both rods bent, rows of both kinds; agreement to
rounding (1e-10 relative)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from sliding_nlp_checks import (
    assert_derivatives_are_casadis,
    assert_equilibrium_rows,
    evaluate,
    random_point,
)

from claspopt.elastic.nlp3d_model import Pairs3D
from claspopt.sliding_clasp.discrete import (
    Geometry,
    Symbols,
    energy,
    gather,
    row_forces,
    row_gaps,
)
from claspopt.sliding_clasp.equilibrium import MaxTension

T0, PAR = 0.05, [0.05, 0.3, 10.0]


@pytest.fixture(scope="module")
def problem():
    geo = Geometry.build(2.0, 3.0, 70.0, 4.0, 3.5, 40.0, 1 / 16, 12, 10, 3.0, x_A=0.3)
    pairs = Pairs3D(((3, 4), (5, 5), (6, 6), (7, 0)), ((4, 5), (5, 6), (8, 11)))
    nlp = MaxTension(geo, pairs, 1e-9, 100)
    rng = np.random.default_rng(1)
    x = random_point(nlp, geo, rng)
    return geo, pairs, nlp, x, rng


def _eval(expr, nlp, x):
    return evaluate(expr, nlp, x, PAR)


def test_rows_are_the_direct_expressions(problem):
    geo, pairs, nlp, x, _ = problem
    nA, nB = geo.n
    lay, m, k = nlp.lay, nlp.rows, nlp.n_pos
    g = _eval(nlp.nlp["g"], nlp, x).ravel()
    sym = Symbols.make(geo)
    p, f = ca.SX.sym("p", m), ca.SX.sym("f", m)
    Z = gather(sym.A, sym.B, pairs)
    resid = (ca.gradient(energy(geo, sym), sym.x) - T0 * row_forces(geo, sym, Z, pairs, p, f)
             ) / T0
    direct = ca.Function("d", [sym.x, sym.L, p, f, sym.ell],
                         [resid, row_gaps(Z)[0], -x[k + 1] + PAR[2] * ca.dot(p, row_gaps(Z)[0])])
    args = (x[:k], x[k], x[lay["p"]:lay["p"] + m], x[lay["f"]:lay["f"] + m],
            x[lay["ell_A"]:lay["ell_A"] + nA])
    res, gap, obj = (np.asarray(v).ravel() for v in direct(*args))
    assert_equilibrium_rows(res, x, g, lay, nA, nB)
    assert np.max(np.abs(gap - g[lay["gap"]:lay["gap"] + m])) <= 1e-14
    assert _eval(nlp.nlp["f"], nlp, x).item() == pytest.approx(obj[0], rel=1e-13)


def test_assembled_derivatives_are_casadis(problem):
    _, _, nlp, x, rng = problem
    assert_derivatives_are_casadis(nlp, x, rng, PAR)
