"""The sliding clasp's NLP with effect ``surface_moment``: an absent effect adds nothing
(variable and constraint counts); the equilibrium rows with B's twist and the surface
moments against the same quantities written directly (CasADi's gradient of the whole-rod
energies, the moments summed row by row, no families); the assembled Jacobian and Hessian
against CasADi's own derivatives of the NLP (1e-10 relative). A random point (not an
equilibrium), both rods bent, rows of both kinds."""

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
from claspopt.sliding_clasp import twist
from claspopt.sliding_clasp.discrete import (
    Geometry,
    Symbols,
    energy,
    gather,
    row_forces,
    row_gaps,
    tangent_at_rows,
)
from claspopt.sliding_clasp.equilibrium import MaxTension

T0, PAR = 0.05, [0.05, 0.3, 10.0]
PAIRS = Pairs3D(((3, 4), (5, 5), (6, 6), (7, 0)), ((4, 5), (5, 6), (8, 11)))


def _geo(moment: bool) -> Geometry:
    return Geometry.build(2.0, 3.0, 70.0, 4.0, 3.5, 40.0, 1 / 16, 12, 10, 3.0, x_A=0.3,
                          surface_moment=moment)


@pytest.fixture(scope="module")
def problem():
    geo = _geo(True)
    nlp = MaxTension(geo, PAIRS, 1e-9, 100)
    rng = np.random.default_rng(1)
    x = random_point(nlp, geo, rng)
    return geo, nlp, x, rng


def test_absent_effect_adds_no_variables_or_rows():
    """Without surface_moment the NLP is the one without twist (its layout formula); with
    it, one material angle per edge of B and one twist row per angle, appended."""
    off, on = MaxTension(_geo(False), PAIRS, 1e-9, 10), MaxTension(_geo(True), PAIRS, 1e-9, 10)
    nA, nB = off.geo.n
    m = off.rows
    assert off.n_x == 3 * (nA + nB + 2) + 2 + 2 * m + nA + 6 + nB
    assert off.n_g == nA + 3 * (nA + nB) + 2 + 3 * m
    assert (on.n_x - off.n_x, on.n_g - off.n_g) == (nB, nB)
    assert not any("twist" in fam.fun.name() or fam.fun.name() == "moment"
                   for fam in off.families)
    assert on.lay["theta"] == off.n_x and on.lay["twist"] == off.n_g


def _eval(expr, nlp, x):
    return evaluate(expr, nlp, x, PAR)


def _direct_moments(geo, sym, Z, f, nodes_B_theta):
    """Generalised forces over t0 of the rows' surface moments (node positions A then B,
    and B's angles), summed row by row from the module's per-edge formulas."""
    nA, nB = geo.n
    FA, FB = [ca.SX.zeros(3, 1) for _ in range(nA + 1)], [ca.SX.zeros(3, 1) for _ in
                                                            range(nB + 1)]
    Q = [ca.SX(0) for _ in range(nB)]
    _, t = row_gaps(Z)
    tau = tangent_at_rows(sym.A, PAIRS)
    A, B = sym.A, sym.B
    rows = [("a", r) for r in PAIRS.a_nodes] + [("b", r) for r in PAIRS.b_nodes]
    for r, (side, (i, j)) in enumerate(rows):
        n = Z[0:3, r] - Z[3:6, r] - t[r] * (Z[6:9, r] - Z[3:6, r])
        n = n / ca.norm_2(n)
        n_ab = -n if side == "a" else n
        M = 0.5 * f[r] * ca.cross(n_ab, tau[:, r])
        if side == "a":  # A's node i (segments i-1, i), B's segment j
            for k in (i - 1, i):
                c = twist.segment_couple(A[:, k], A[:, k + 1], M / 2)
                FA[k], FA[k + 1] = FA[k] - c, FA[k + 1] + c
            fb, mt = twist.edge_moment_forces(B[:, j], B[:, j + 1], M)
            FB[j], FB[j + 1] = FB[j] - fb, FB[j + 1] + fb
            Q[j] += mt
        else:  # B's node i (edges i-1, i), A's segment j
            for k in (i - 1, i):
                fb, mt = twist.edge_moment_forces(B[:, k], B[:, k + 1], M / 2)
                FB[k], FB[k + 1] = FB[k] - fb, FB[k + 1] + fb
                Q[k] += mt
            c = twist.segment_couple(A[:, j], A[:, j + 1], M)
            FA[j], FA[j + 1] = FA[j] - c, FA[j + 1] + c
    return ca.vertcat(*FA, *FB), ca.vertcat(*Q)


def test_rows_are_the_direct_expressions(problem):
    geo, nlp, x, _ = problem
    nA, nB = geo.n
    lay, m, k = nlp.lay, nlp.rows, nlp.n_pos
    g = _eval(nlp.nlp["g"], nlp, x).ravel()
    sym = Symbols.make(geo)
    p, f, th = ca.SX.sym("p", m), ca.SX.sym("f", m), ca.SX.sym("th", nB)
    Z = gather(sym.A, sym.B, PAIRS)
    gj = twist.torsional_stiffness(geo.bending, geo.ratio_B)
    E = energy(geo, sym) + twist.twist_energy(sym.B, th, geo.h_B, geo.tangents_B, gj)
    F_mom, Q_mom = _direct_moments(geo, sym, Z, f, None)
    resid = (ca.gradient(E, sym.x) - T0 * row_forces(geo, sym, Z, PAIRS, p, f)) / T0 - F_mom
    twist_rows = ca.gradient(E, th) / T0 - Q_mom
    direct = ca.Function("d", [sym.x, sym.L, p, f, sym.ell, th], [resid, twist_rows])
    args = (x[:k], x[k], x[lay["p"]:lay["p"] + m], x[lay["f"]:lay["f"] + m],
            x[lay["ell_A"]:lay["ell_A"] + nA], x[lay["theta"]:lay["theta"] + nB])
    res, tw = (np.asarray(v).ravel() for v in direct(*args))
    assert_equilibrium_rows(res, x, g, lay, nA, nB)
    twr = g[lay["twist"]:lay["twist"] + nB]
    assert np.max(np.abs(tw - twr)) <= 1e-12 * np.max(np.abs(twr))
    assert np.max(np.abs(twr)) > 1e-3  # the twist rows are not trivially zero here


def test_assembled_derivatives_are_casadis(problem):
    """Oracle (d): the rowwise Jacobian and Hessian of the Lagrangian with twist and the
    surface moments against CasADi's own (1e-10 relative)."""
    _, nlp, x, rng = problem
    assert_derivatives_are_casadis(nlp, x, rng, PAR)


@pytest.mark.parametrize("effects", [("friction", "bending", "extensible"),
                                     ("friction", "bending", "extensible", "surface_moment")])
def test_the_scene_effect_reaches_the_geometry(effects):
    """The effect is in the model's vocabulary and switches the discretisation's flag."""
    from claspopt.scene import load_scene
    from claspopt.sliding_clasp.max_tension import geometry

    sc = load_scene({"model": "sliding_clasp", "method": "max_tension",
                     "effects": list(effects), "params": {"l_B": 7.5, "w_B": 7.5}})
    assert geometry(sc, 0.2, 20.0).surface_moment is ("surface_moment" in effects)
