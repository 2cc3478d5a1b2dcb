"""The contact rows of method nlp as row families (claspopt.elastic.nlp_rows): the rows equal
the NumPy expressions on the whole rods (not the local pieces the families use), and the
row-by-row derivatives equal CasADi's automatic ones of the same NLP."""

import casadi as ca
import numpy as np
import pytest

from claspopt.elastic.nlp_curve import apex_and_safeguard_rows
from claspopt.elastic.nlp_mesh import graded_mesh
from claspopt.elastic.nlp_model import COMPLIANT_FLOOR, ElasticNLP
from claspopt.elastic.nlp_pairs import Pairs
from claspopt.elastic.terms import ElasticTerms, point_segment

MA, MB = graded_mesh(1.2, 0.1, 0.6), graded_mesh(0.9, 0.1, 0.6)
# every kind and local piece: apex and other nodes against the first, interior and last
# segments of the other rod, in both directions, in no particular order
PAIRS = Pairs(a_nodes=((0, 0), (0, 3), (3, 0), (2, 4), (0, MB.n - 1), (5, MB.n - 1), (0, 1)),
              b_nodes=((0, 0), (4, 2), (0, MA.n - 1), (1, MA.n - 1), (0, 5), (3, 3)),
              nodes=((0, 0), (1, 2)))
OVERLAP = tuple((a, b) for a in range(0, 6) for b in range(0, 5))
CASES = [((), True), (("extensible",), True), (("extensible", "thinning"), True),
         (("extensible", "thinning"), False), ((), False),
         (("extensible", "thinning", "compliant_contact"), True)]


def _state(rng, squeeze=1.0):
    """A perturbed pair of arcs (positions off any solution, stretches off 1; ``squeeze`` <
    1 pushes them into overlap, where the compliant law is active)."""
    out = {}
    for name, m, sgn in (("A", MA, 1.0), ("B", MB, -1.0)):
        s = m.nodes
        out[name] = {"u": 0.8 * np.sin(s) + 0.02 * rng.standard_normal(len(s)),
                     "z": sgn * (0.6 * (1 - np.cos(s)) + 0.02 * rng.standard_normal(len(s)))
                     + (0.5 if name == "A" else -0.5),
                     "phi": rng.uniform(0, 1, m.n), "stretch": rng.uniform(0.9, 1.2, m.n)}
        out[name]["u"][0] = 0.03 * rng.standard_normal()
        out[name]["z"] = out[name]["z"] * squeeze
    out["h"] = 2.0
    return out


def _node_stretch(lam):
    return np.concatenate([lam[:1], (lam[:-1] + lam[1:]) / 2, lam[-1:]])


def _expected(terms, st, smooth, scale):
    """The contact rows by NumPy on the whole rods, in the problem's order."""
    out = []
    for p, q, pairs in (("A", "B", PAIRS.a_nodes), ("B", "A", PAIRS.b_nodes)):
        i, j = (np.asarray(v) for v in zip(*pairs, strict=True))
        P, Q = st[p], st[q]
        if smooth:
            d, relax = apex_and_safeguard_rows(P["u"], P["z"], Q["u"], Q["z"], i, j)
        else:
            d2, _ = point_segment(0.0, P["z"][i], Q["u"][j], Q["z"][j], Q["u"][j + 1],
                                  Q["z"][j + 1])
            d, relax = np.sqrt(P["u"][i] ** 2 + d2), 0.0
        dc = 1.0
        if terms.has("thinning"):
            dc = (terms.diameter(_node_stretch(P["stretch"])[i])
                  + terms.diameter(Q["stretch"][j])) / 2
        out.append(d - scale * dc + relax)
    return np.concatenate(out)


@pytest.mark.parametrize(("effects", "smooth"), CASES)
def test_family_rows_equal_the_whole_rod_expressions(effects, smooth):
    terms = ElasticTerms(["bending", *effects])
    nlp = ElasticNLP(terms, MA, MB, PAIRS, smooth=smooth)
    compliant = terms.has("compliant_contact")
    # every contact row is in a family (nothing of them left to CasADi's coloured Hessian)
    covered = np.unique(np.concatenate([f.positions for f in nlp.families]))
    assert np.array_equal(covered, np.arange(nlp.i_contact, nlp.n_g))
    rng = np.random.default_rng(5)
    g = ca.Function("g", [nlp.nlp["x"], nlp.nlp["p"]], [nlp.nlp["g"]])
    for _ in range(3):
        st = _state(rng)
        got = np.asarray(g(nlp.pack(st), np.ones(7))).ravel()[nlp.i_contact:]
        want = _expected(terms, st, smooth and not compliant,
                         COMPLIANT_FLOOR if compliant else 1.0)
        assert np.max(np.abs(got - want)) < 1e-12


@pytest.mark.parametrize(("effects", "smooth"), CASES[2:4] + CASES[5:])
def test_family_derivatives_equal_casadi_automatic_ones(effects, smooth):
    compliant = "compliant_contact" in effects
    pairs = Pairs(PAIRS.a_nodes, PAIRS.b_nodes, OVERLAP) if compliant else PAIRS
    nlp = ElasticNLP(ElasticTerms(["bending", *effects]), MA, MB, pairs, smooth=smooth)
    x, p, f, g = (nlp.nlp[k] for k in "xpfg")
    solver = nlp.solver(False)
    hess, jac = solver.get_function("nlp_hess_l"), solver.get_function("nlp_jac_g")
    lf, lg = ca.SX.sym("lf"), ca.SX.sym("lg", g.numel())
    ref_h = ca.Function("h", [x, p, lf, lg], [ca.triu(ca.hessian(lf * f + ca.dot(lg, g), x)[0])])
    ref_j = ca.Function("j", [x, p], [ca.jacobian(g, x)])
    rng = np.random.default_rng(2)
    for _ in range(2):
        xv, pv = nlp.pack(_state(rng, 0.2 if compliant else 1.0)), rng.uniform(0.5, 1.5, 7)
        lam = rng.standard_normal(int(g.numel()))
        dh = ca.densify(hess(xv, pv, 0.7, lam) - ref_h(xv, pv, 0.7, lam))
        assert np.max(np.abs(np.asarray(dh))) < 1e-9
        dj = ca.densify(jac(xv, pv)[1] - ref_j(xv, pv))
        assert np.max(np.abs(np.asarray(dj))) < 1e-11


def test_compliant_pair_energy_equals_the_whole_rod_expression():
    from claspopt.elastic.contact_law import HERTZ_K, pair_energy

    terms = ElasticTerms(["bending", "extensible", "thinning", "compliant_contact"])
    nodes = OVERLAP
    pairs = Pairs(a_nodes=PAIRS.a_nodes, b_nodes=PAIRS.b_nodes, nodes=nodes)
    nlp = ElasticNLP(terms, MA, MB, pairs)
    assert nlp.objective and sum(f.n for f in nlp.objective) == len(nodes)
    rng = np.random.default_rng(8)
    st = _state(rng, 0.2)  # in overlap: the law is active
    pv = np.array([1.0, 1.0, 0.3, 0.2, 0.05, 1 / 16, 1.7])
    got = float(nlp.energy(nlp.pack(st), pv))
    x = nlp.pack({**st, "A": {**st["A"], "u": 0 * st["A"]["u"] + 5.0},
                  "B": {**st["B"], "u": 0 * st["B"]["u"] + 5.0}})
    rods_only = float(nlp.energy(x, pv))  # the rods apart: no pair energy (same strains)
    i, j = (np.asarray(v) for v in zip(*nodes, strict=True))
    lamA, lamB = _node_stretch(st["A"]["stretch"]), _node_stretch(st["B"]["stretch"])
    wA = np.concatenate([[MA.h[0] / 2], (np.asarray(MA.h[:-1]) + MA.h[1:]) / 2]) * lamA[:-1]
    wB = np.concatenate([[MB.h[0] / 2], (np.asarray(MB.h[:-1]) + MB.h[1:]) / 2]) * lamB[:-1]
    d = np.sqrt(st["A"]["u"][i] ** 2 + st["B"]["u"][j] ** 2
                + (st["A"]["z"][i] - st["B"]["z"][j]) ** 2)
    dc = (terms.diameter(lamA[i]) + terms.diameter(lamB[j])) / 2
    k = HERTZ_K * 2 * 1.7 / 2.7
    want = 2 * np.sum(wA[i] * wB[j] * pair_energy(d, dc, np, k))
    assert want > 1e-4  # the test sees the law
    assert abs((got - rods_only) - want) < 1e-12


@pytest.mark.slow
def test_rowwise_and_casadi_derivatives_give_one_solve():
    """The same cold solve (configuration 3, extensible, mesh 0.1) with the row-by-row
    derivatives and with CasADi's own: the same iterates (iterations) and minimum; the
    session counts what it did (24 s CPU, most of it CasADi's Hessian)."""
    from claspopt.elastic import nlp
    from claspopt.scene import load_scene

    sc = load_scene({"model": "elastic_clasp", "method": "nlp",
                     "effects": ["bending", "extensible"],
                     "params": {"l_A": 20, "w_A": 2, "l_B": 7.5, "w_B": 2, "f_z": 0.002},
                     "options": {"nlp": {"mesh": 0.1, "check_mesh": False}}})
    out = []
    for rowwise in (True, False):
        s = nlp.session_of(sc, rowwise=rowwise)
        state, stats = s.solve_at(0.002, None)
        out.append((state, stats, s.counters))
    (a, sa, ca_), (b, sb, cb) = out
    assert sa["iterations"] == sb["iterations"]
    assert np.max(np.abs(a["x"] - b["x"])) < 1e-9
    assert abs(a["f"] - b["f"]) < 1e-12
    assert ca_["iterations"] == sa["iterations"] and ca_["solves"] >= 1
    assert ca_["problems"] >= 1 and ca_["solvers"] >= ca_["problems"]


def test_apex_row_parameters_are_the_local_closest_points_of_the_curve():
    """nlp_post's vectorised closest-point parameters of the apex rows against the closest
    point of the curve piece about each row's segment (closest_on_curve, one row at a
    time), including the rows of the first and the last segment."""
    from types import SimpleNamespace

    from claspopt.elastic.nlp_curve import closest_on_curve, node_tangents
    from claspopt.elastic.nlp_post import _row_parameters

    rng = np.random.default_rng(11)
    st = _state(rng)
    p, q = st["A"], st["B"]
    n_q = len(q["u"]) - 1
    j = np.array([0, 1, 2, 3, 4, n_q - 2, n_q - 1, 2, 5])
    i = np.array([0, 0, 0, 0, 0, 0, 0, 3, 0])
    t = _row_parameters(SimpleNamespace(compliant=False), p, q, i, j)
    tu, tz = node_tangents(q["u"], q["z"])
    for k in np.nonzero(i == 0)[0]:
        lo, hi = max(j[k] - 1, 0), min(j[k] + 2, n_q)
        _, jc, tc = closest_on_curve(np.array([0.0]), p["z"][:1], q["u"][lo:hi + 1],
                                     q["z"][lo:hi + 1], tangents=(tu[lo:hi + 1], tz[lo:hi + 1]))
        assert t[k] == jc[0] + lo + tc[0] - j[k]
