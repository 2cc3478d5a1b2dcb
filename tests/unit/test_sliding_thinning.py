"""Effect ``thinning`` of the sliding clasp (the discretisation both methods share): scene
validation and refusals; the effect adds no variable and no row (counts); the stored energy
scales each bending term by lambda^-2 (a uniformly stretched polyline, checked against the
unthinned energy); the contact distance against the law written here in NumPy; the row forces
against CasADi's gradient of p . gap (the constraint force of d >= dc(lambda)); max_tension's
term-by-term rows against the direct expressions and its assembled derivatives against
CasADi's (a random point, rounding-level agreement)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from sliding_nlp_checks import (
    assert_derivatives_are_casadis,
    assert_equilibrium_rows,
    bent_state,
    evaluate,
    random_point,
)

from claspopt.elastic.nlp3d_model import Pairs3D
from claspopt.scene import SceneError, load_scene
from claspopt.sliding_clasp.discrete import (
    Geometry,
    Symbols,
    contact_gaps,
    energy,
    gather,
    row_forces,
)
from claspopt.sliding_clasp.equilibrium import MaxTension

T0, PAR = 0.05, [0.05, 0.3, 10.0]
PAIRS = Pairs3D(((3, 4), (5, 5), (6, 6), (7, 0)), ((4, 5), (5, 6), (8, 9)))
BASE = ["friction", "bending", "extensible"]


def _geo(thin: bool, neo: bool = False) -> Geometry:
    return Geometry.build(2.0, 3.0, 70.0, 4.0, 3.5, 40.0, 1 / 16, 12, 10, 3.0, x_A=0.3,
                          neo_hookean=neo, thinning=thin)


def _scene(effects, **params):
    return {"model": "sliding_clasp", "method": "max_tension", "effects": list(effects),
            "params": {"l_B": 7.5, "w_B": 7.5, **params}}


def test_thinning_requires_extensible_and_reaches_the_geometry():
    from claspopt.sliding_clasp.max_tension import geometry

    with pytest.raises(SceneError, match="effects: .*'thinning'.*'extensible'"):
        load_scene(_scene(["friction", "bending", "thinning"]))
    sc = load_scene(_scene(BASE + ["thinning"]))
    assert geometry(sc, 0.2, 20.0).thinning
    assert not geometry(load_scene(_scene(BASE)), 0.2, 20.0).thinning


@pytest.mark.parametrize("extra, params, words", [
    (["thinning", "surface_moment"], {}, "'thinning' with 'surface_moment'"),
    (["thinning"], {"rigid_B": "ideal_clasp", "theta_A_deg": 90.0, "theta_B_deg": 90.0},
     "rigid_B = 'ideal_clasp' is not allowed with effect 'thinning'"),
    (["shearable"], {}, "'shearable' is not modelled.*3D Timoshenko"),
    (["compliant_contact"], {}, "'compliant_contact' is not implemented"),
])
def test_what_is_not_modelled_is_refused_naming_both_keys(extra, params, words):
    with pytest.raises(SceneError, match=words):
        load_scene(_scene(BASE + extra, **params))


def test_saturated_takes_thinning():
    d = _scene(BASE + ["thinning"])
    d["method"] = "saturated"
    assert "thinning" in load_scene(d).effects


def test_thinning_adds_no_variables_or_rows():
    """The layout is the one without the effect; only the row families' arguments grow (the
    contact rows take the node's neighbours and three reference lengths: 26 arguments and
    15 outputs instead of 17 and 9; the gap rows 18 arguments instead of 9)."""
    off, on = MaxTension(_geo(False), PAIRS, 1e-9, 10), MaxTension(_geo(True), PAIRS, 1e-9, 10)
    assert (on.n_x, on.n_g, on.lay) == (off.n_x, off.n_g, off.lay)
    sizes = {(f.fun.name(), f.idx.shape[1], f.rows.shape[1]) for f in on.families}
    assert ("contact", 26, 15) in sizes and ("gap", 18, 1) in sizes
    assert ("contact", 17, 9) in {(f.fun.name(), f.idx.shape[1], f.rows.shape[1])
                                  for f in off.families}


def _polyline(rng, ell: np.ndarray, start: np.ndarray) -> np.ndarray:
    """Nodes (3 x n+1) whose segments have exactly the lengths ``ell`` (random turns)."""
    d = rng.normal(size=(len(ell), 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    return (start + np.vstack([np.zeros(3), np.cumsum(d * ell[:, None], axis=0)])).T


@pytest.mark.parametrize("neo", [False, True])
def test_bending_of_a_uniformly_stretched_rod_scales_as_lambda_to_minus_two(neo):
    """Both rods stretched uniformly by lambda (every segment; the turning angles do not
    change): E_thin(lambda) - E_stretch(lambda) = lambda^-2 (E(1) - 0), E(1) the unthinned
    energy at unit stretch (only bending), E_stretch = sum W(lambda) ell over both rods."""
    rng = np.random.default_rng(3)
    thin, plain = _geo(True, neo), _geo(False, neo)
    sym = Symbols.make(thin)
    ell = 0.4 + rng.random(thin.n[0]) * 0.3
    A, B = _polyline(rng, ell, np.zeros(3)), _polyline(rng, thin.h_B, np.ones(3))
    args = (sym.A, sym.B, sym.ell)
    e_thin, e_plain = (ca.Function("E", args, [energy(g, sym)]) for g in (thin, plain))
    lam = 1.3
    W = ((lam ** 2 / 2 + 1 / lam) / 3 - 0.5) if neo else (lam - 1) ** 2 / 2
    stretch = W * (np.sum(ell) + 3.0 * np.sum(thin.h_B))
    bend_1 = float(e_plain(A, B, ell))
    assert bend_1 == pytest.approx(float(e_thin(A, B, ell)), rel=1e-13)  # lambda = 1
    got = float(e_thin(lam * A, lam * B, ell)) - stretch
    assert got == pytest.approx(bend_1 / lam ** 2, rel=1e-12)
    assert float(e_plain(lam * A, lam * B, ell)) - stretch == pytest.approx(bend_1, rel=1e-12)


def test_contact_distance_is_the_mean_of_the_local_diameters():
    """gap = |node - segment| - (D(lambda_node) + D(lambda_seg))/2, D = lambda^-1/2, the node
    at the mean stretch of its two segments (the elastic_clasp's rule), written here in
    NumPy for every row."""
    rng = np.random.default_rng(5)
    geo = _geo(True)
    nA, nB = geo.n
    A, B = rng.normal(size=(3, nA + 1)), rng.normal(size=(3, nB + 1))
    ell = 0.3 + rng.random(nA)
    sym = Symbols.make(geo)
    plain = contact_gaps(_geo(False), sym, PAIRS)[0]
    fn = ca.Function("g", [sym.A, sym.B, sym.ell], [contact_gaps(geo, sym, PAIRS)[0], plain])
    gap, gap1 = (np.asarray(v).ravel() for v in fn(A, B, ell))

    def lam(P, h, k):
        return np.linalg.norm(P[:, k + 1] - P[:, k]) / h[k]

    ref = []
    for P, hp, Q, hq, rows in ((A, ell, B, geo.h_B, PAIRS.a_nodes),
                               (B, geo.h_B, A, ell, PAIRS.b_nodes)):
        for i, j in rows:
            node = (lam(P, hp, i - 1) + lam(P, hp, i)) / 2
            ref.append((node ** -0.5 + lam(Q, hq, j) ** -0.5) / 2)
    assert np.max(np.abs((gap1 + 1.0 - gap) - np.array(ref))) <= 1e-14
    assert np.ptp(ref) > 0.1  # the stretches differ from row to row here


@pytest.fixture(scope="module")
def problem():
    geo = _geo(True)
    nlp = MaxTension(geo, PAIRS, 1e-9, 100)
    rng = np.random.default_rng(1)
    x = random_point(nlp, geo, rng)
    return geo, nlp, x, rng


def test_row_forces_are_the_gradient_of_p_dot_gap(problem):
    """The normal row forces with thinning (the normal along the node and the segment, and
    -p grad dc on the five nodes that set dc) are CasADi's gradient of sum p_i gap_i."""
    geo, nlp, x, _ = problem
    m, k, lay, nA = nlp.rows, nlp.n_pos, nlp.lay, geo.n[0]
    sym = Symbols.make(geo)
    p = ca.SX.sym("p", m)
    gap = contact_gaps(geo, sym, PAIRS)[0]
    F = row_forces(geo, sym, gather(sym.A, sym.B, PAIRS), PAIRS, p, ca.SX.zeros(m))
    fn = ca.Function("c", [sym.x, p, sym.ell], [ca.gradient(ca.dot(p, gap), sym.x), F])
    ref, got = (np.asarray(v).ravel() for v in fn(x[:k], x[lay["p"]:lay["p"] + m],
                                                   x[lay["ell_A"]:lay["ell_A"] + nA]))
    assert np.max(np.abs(got - ref)) <= 1e-13 * np.max(np.abs(ref))
    plain = row_forces(_geo(False), sym, gather(sym.A, sym.B, PAIRS), PAIRS, p, ca.SX.zeros(m))
    diff = ca.Function("d", [sym.x, p, sym.ell], [F - plain])
    extra = np.asarray(diff(x[:k], x[lay["p"]:lay["p"] + m], x[lay["ell_A"]:lay["ell_A"] + nA]))
    assert np.max(np.abs(extra)) > 1e-2 * np.max(np.abs(ref))  # the -p grad dc part counts


def test_rows_are_the_direct_expressions(problem):
    geo, nlp, x, _ = problem
    nA, nB = geo.n
    lay, m, k = nlp.lay, nlp.rows, nlp.n_pos
    g = evaluate(nlp.nlp["g"], nlp, x, PAR).ravel()
    sym = Symbols.make(geo)
    p, f = ca.SX.sym("p", m), ca.SX.sym("f", m)
    Z = gather(sym.A, sym.B, PAIRS)
    resid = (ca.gradient(energy(geo, sym), sym.x) - T0 * row_forces(geo, sym, Z, PAIRS, p, f)
             ) / T0
    direct = ca.Function("d", [sym.x, p, f, sym.ell], [resid, contact_gaps(geo, sym, PAIRS)[0]])
    res, gap = (np.asarray(v).ravel() for v in direct(
        x[:k], x[lay["p"]:lay["p"] + m], x[lay["f"]:lay["f"] + m],
        x[lay["ell_A"]:lay["ell_A"] + nA]))
    assert_equilibrium_rows(res, x, g, lay, nA, nB)
    assert np.max(np.abs(gap - g[lay["gap"]:lay["gap"] + m])) <= 1e-14


def test_assembled_derivatives_are_casadis(problem):
    _, nlp, x, rng = problem
    assert_derivatives_are_casadis(nlp, x, rng, PAR)


def _np_gaps(A, B, ell, h_B, pairs):
    """Thinned surface gaps of node-to-segment rows in NumPy (nodes x 3 arrays)."""
    def lam(P, h, k):
        return np.linalg.norm(P[k + 1] - P[k]) / h[k]

    out = []
    for P, hp, Q, hq, rows in ((A, ell, B, h_B, pairs.a_nodes), (B, h_B, A, ell,
                                                                  pairs.b_nodes)):
        for i, j in rows:
            e = Q[j + 1] - Q[j]
            t = np.clip(np.dot(P[i] - Q[j], e) / np.dot(e, e), 0.0, 1.0)
            dc = (((lam(P, hp, i - 1) + lam(P, hp, i)) / 2) ** -0.5 + lam(Q, hq, j) ** -0.5) / 2
            out.append(np.linalg.norm(P[i] - Q[j] - t * e) - dc)
    return np.array(out)


def test_saturated_square_system_carries_the_thinned_rows():
    """Method saturated's square system with thinning: its gap equations are the thinned
    gaps (NumPy above), and a row's force in its nodal rows (residual with p minus without,
    mu = 0) is p times the gap's gradient by central differences of that NumPy gap."""
    from claspopt.sliding_clasp.saturated import SquareSystem

    geo = Geometry.build(2.0, 4.0, 90.0, 7.5, 7.5, 90.0, 1 / 16, 10, 9, thinning=True)
    nA = geo.n[0]
    st = bent_state(geo, np.random.default_rng(8))
    A, B = st["A"], st["B"]
    pairs = Pairs3D(((5, 4),), ((4, 5),))
    system = SquareSystem(geo, pairs, reverse=False)
    p = np.array([0.7, 0.4])
    ell = st["L"] * geo.frac_A
    res_p = np.asarray(system.residual(system.pack(st, 1.2, p), [T0, 0.0])).ravel()
    res_0 = np.asarray(system.residual(system.pack(st, 1.2, 0 * p), [T0, 0.0])).ravel()
    gaps = _np_gaps(A, B, ell, geo.h_B, pairs)
    assert res_p[-2:] == pytest.approx(gaps, abs=1e-13)
    x0 = np.concatenate([A.ravel(), B.ravel()])
    k = 3 * (nA + 1)

    def pg(x):
        return float(p @ _np_gaps(x[:k].reshape(-1, 3), x[k:].reshape(-1, 3), ell, geo.h_B,
                                  pairs))

    h = 1e-6
    fd = np.array([(pg(x0 + h * u) - pg(x0 - h * u)) / (2 * h) for u in np.eye(x0.size)])
    keep = np.r_[0:k, k + 3:x0.size - 3]  # A's nodes, B's interior nodes
    diff = (res_p - res_0)[:keep.size]
    assert np.max(np.abs(-diff - fd[keep])) < 1e-7
    assert np.max(np.abs(fd[keep])) > 0.1
