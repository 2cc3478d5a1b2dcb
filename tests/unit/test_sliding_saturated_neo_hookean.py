"""Effect ``neo_hookean`` of the sliding clasp (the discretisation both methods,
max_tension and saturated, share): scene validation, the stored energy against the
neo-Hookean law written here, and max_tension's term-by-term rows against CasADi's gradient
of that energy (a random point, rounding-level agreement)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from claspopt.elastic.nlp3d_model import Pairs3D
from claspopt.scene import SceneError, load_scene
from claspopt.sliding_clasp.discrete import Geometry, Symbols, energy, gather, row_forces
from claspopt.sliding_clasp.equilibrium import MaxTension


def test_neo_hookean_requires_extensible():
    d = {"model": "sliding_clasp", "method": "max_tension", "effects": ["friction", "bending",
                                                                        "neo_hookean"],
         "params": {"l_B": 7.5, "w_B": 7.5}}
    with pytest.raises(SceneError, match="effects.*neo_hookean.*extensible"):
        load_scene(d)
    d["effects"].append("extensible")
    assert "neo_hookean" in load_scene(d).effects


def _geo(neo: bool) -> Geometry:
    return Geometry.build(2.0, 3.0, 70.0, 4.0, 3.5, 40.0, 1 / 16, 12, 10, 3.0, x_A=0.3,
                          neo_hookean=neo)


def test_energy_differs_from_the_linear_law_by_the_stretch_terms():
    """E_neo - E_lin = sum (W_neo - W_lin)(lambda) ell over A's and (times EA_B/EA_A) B's
    segments, W_neo = (lambda^2/2 + 1/lambda)/3 - 1/2 (the paper's SI Sec. 1),
    W_lin = (lambda - 1)^2/2."""
    rng = np.random.default_rng(7)
    lin, neo = _geo(False), _geo(True)
    nA, nB = lin.n
    A = rng.normal(size=(nA + 1, 3))
    B = rng.normal(size=(nB + 1, 3))
    L = 9.0
    sym = Symbols.make(lin)
    args = (sym.A, sym.B, sym.ell)
    e_lin, e_neo = (ca.Function("E", args, [energy(g, sym)]) for g in (lin, neo))
    ell = L * lin.frac_A
    diff = float(e_neo(A.T, B.T, ell)) - float(e_lin(A.T, B.T, ell))

    def delta(lam):
        return (lam ** 2 / 2 + 1 / lam) / 3 - 0.5 - (lam - 1) ** 2 / 2

    lam_A = np.linalg.norm(np.diff(A, axis=0), axis=1) / ell
    lam_B = np.linalg.norm(np.diff(B, axis=0), axis=1) / lin.h_B
    ref = np.sum(delta(lam_A) * ell) + 3.0 * np.sum(delta(lam_B) * lin.h_B)
    assert diff == pytest.approx(ref, rel=1e-12)
    assert abs(ref) > 1e-2  # the laws differ at these stretches


def test_max_tension_rows_use_the_neo_hookean_law():
    """The equilibrium rows assembled term by term (families) equal CasADi's gradient of the
    neo-Hookean energy minus the rows' forces, divided by t0."""
    geo = _geo(True)
    pairs = Pairs3D(((3, 4), (5, 5)), ((4, 5),))
    nlp = MaxTension(geo, pairs, 1e-9, 100)
    rng = np.random.default_rng(2)
    x = rng.normal(size=nlp.n_x)
    nA, nB = geo.n
    lay, m, k = nlp.lay, nlp.rows, nlp.n_pos
    x[lay["ell_A"]:lay["ell_A"] + nA] = 0.3 + rng.random(nA)
    x[nlp.i_ell_B:] = geo.h_B
    par = [0.05, 0.3, 10.0]
    g = np.asarray(ca.Function("g", [nlp.nlp["x"], nlp.nlp["p"]], [nlp.nlp["g"]])(x, par)
                   ).ravel()
    sym = Symbols.make(geo)
    p, f = ca.SX.sym("p", m), ca.SX.sym("f", m)
    resid = (ca.gradient(energy(geo, sym), sym.x)
             - 0.05 * row_forces(geo, sym, gather(sym.A, sym.B, pairs), pairs, p, f)) / 0.05
    res = np.asarray(ca.Function("d", [sym.x, p, f, sym.ell], [resid])(
        x[:k], x[lay["p"]:lay["p"] + m], x[lay["f"]:lay["f"] + m],
        x[lay["ell_A"]:lay["ell_A"] + nA])).ravel()
    interior = np.r_[3:3 * nA, 3 * (nA + 2):3 * (nA + nB + 1)]
    eq = g[lay["eq"]:lay["eq"] + 3 * (nA + nB)]
    eq_interior = np.r_[eq[3:3 * nA], eq[3 * (nA + 1):]]
    assert np.max(np.abs(res[interior] - eq_interior)) <= 1e-12 * np.max(np.abs(eq))
