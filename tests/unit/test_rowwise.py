"""Row-by-row derivatives (claspopt.numerics.rowwise) against CasADi's own, and an NLP solved
with them against the same NLP with the automatic ones."""

import casadi as ca
import numpy as np
import pytest

from claspopt.numerics.rowwise import RowFamily, derivative_functions, rows


def _problem(seed: int = 0):
    rng = np.random.default_rng(seed)
    n = 12
    x, p = ca.SX.sym("x", n), ca.SX.sym("p", 2)
    f = p[0] * ca.sumsqr(x[1:] - x[:-1]) + ca.sum1(ca.exp(0.1 * x)) + p[1] * x[0] ** 3
    g_plain = ca.vertcat(x[0] + x[-1] - 1.0, x[3] * x[4])
    a, q = ca.SX.sym("a", 3), ca.SX.sym("q", 2)
    dist = ca.Function("dist", [a, q], [ca.sqrt(a[0] ** 2 + (a[1] - a[2]) ** 2 + q[0]) - 1.0])
    b = ca.SX.sym("b", 2)
    prod = ca.Function("prod", [b, q], [b[0] * b[1] * q[1] + ca.sin(b[0])])
    # repeated indices and rows sharing variables: the scatter must sum duplicates
    # the family rows sit between and after the plain ones in g (positions)
    fams = [RowFamily(dist, rng.integers(0, n, size=(20, 3)), np.r_[1, 3:22]),
            RowFamily(prod, np.array([[1, 1], [2, 5], [5, 2], [7, 8]]), np.r_[22:26])]
    return x, p, f, g_plain, fams


def _g(x, p, g_plain, fams):
    n = int(g_plain.numel()) + sum(f.n for f in fams)
    out = [None] * n
    for fam, r in zip(fams, rows(x, p, fams), strict=True):
        for m, pos in enumerate(fam.positions):
            out[pos] = r[m]
    free = [k for k in range(n) if out[k] is None]
    for k, pos in enumerate(free):
        out[pos] = g_plain[k]
    return ca.vertcat(*out)


def test_derivatives_equal_casadi_automatic_ones():
    x, p, f, g_plain, fams = _problem()
    g = _g(x, p, g_plain, fams)
    d = derivative_functions(x, p, f, g, fams)
    lam_f, lam_g = ca.SX.sym("lf"), ca.SX.sym("lg", g.numel())
    ref_h = ca.Function("h", [x, p, lam_f, lam_g],
                        [ca.triu(ca.hessian(lam_f * f + ca.dot(lam_g, g), x)[0])])
    ref_j = ca.Function("j", [x, p], [g, ca.jacobian(g, x)])
    rng = np.random.default_rng(3)
    for _ in range(3):
        xv, pv = rng.standard_normal(12), np.array([0.7, 1.3])
        lf, lg = 0.8, rng.standard_normal(g.numel())
        h1, h2 = ref_h(xv, pv, lf, lg), d["hess_lag"](xv, pv, lf, lg)
        assert np.max(np.abs(np.array(ca.densify(h1 - h2)))) < 1e-12
        g1, j1 = ref_j(xv, pv)
        g2, j2 = d["jac_g"](xv, pv)
        assert np.max(np.abs(np.array(g1 - g2))) < 1e-14
        assert np.max(np.abs(np.array(ca.densify(j1 - j2)))) < 1e-13


def test_nlp_with_rowwise_derivatives_matches_the_automatic_one():
    x, p, f, g_plain, fams = _problem(1)
    fams = [RowFamily(fams[0].fun, fams[0].idx, np.r_[2:22])]  # d >= 0 after the plain rows
    g = _g(x, p, g_plain, fams)
    n_g = int(g.numel())
    lbg = np.r_[0.0, -np.inf, np.zeros(n_g - 2)]
    ubg = np.r_[0.0, np.inf, np.full(n_g - 2, np.inf)]
    opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.tol": 1e-10}
    auto = ca.nlpsol("a", "ipopt", {"x": x, "p": p, "f": f, "g": g}, opts)
    mine = ca.nlpsol("m", "ipopt", {"x": x, "p": p, "f": f, "g": g},
                     {**opts, **derivative_functions(x, p, f, g, fams)})
    args = {"x0": np.full(12, 2.0), "p": [0.7, 1.3], "lbg": lbg, "ubg": ubg}
    r1, r2 = auto(**args), mine(**args)
    assert auto.stats()["success"] and mine.stats()["success"]
    assert np.max(np.abs(np.array(r1["x"] - r2["x"]))) < 1e-8
    assert auto.stats()["iter_count"] == mine.stats()["iter_count"]


def test_bad_index_shape_is_refused():
    a, q = ca.SX.sym("a", 3), ca.SX.sym("q", 1)
    fun = ca.Function("f", [a, q], [a[0]])
    with pytest.raises(ValueError, match="idx"):
        RowFamily(fun, np.zeros((4, 2), dtype=int), np.arange(4))
    with pytest.raises(ValueError, match="positions"):
        RowFamily(fun, np.zeros((4, 3), dtype=int), np.arange(3))


def test_shared_evaluations_and_rows_summed_from_two_families():
    """Rows that share one evaluation (``of``) and rows that are the sum of two families'
    terms (a distance plus a term of its segment) against CasADi's automatic derivatives of
    the same g."""
    rng = np.random.default_rng(4)
    n = 10
    x, p = ca.SX.sym("x", n), ca.SX.sym("p", 2)
    f = ca.sumsqr(x) * p[0]
    a, q = ca.SX.sym("a", 3), ca.SX.sym("q", 2)
    dist = ca.Function("dist", [a, q], [ca.sqrt(a[0] ** 2 + (a[1] - a[2]) ** 2) * q[1]])
    b = ca.SX.sym("b", 2)
    seg = ca.Function("seg", [b, q], [ca.sin(b[0]) * b[1] ** 2 + q[0] * b[0] * b[1]])
    # rows 1..12: dist terms; rows 1..12 also get one of four segment terms (shared)
    seg_idx = np.array([[0, 1], [2, 3], [4, 4], [8, 9]])  # a repeated index too
    of = rng.integers(0, 4, size=12)
    fams = [RowFamily(dist, rng.integers(0, n, size=(12, 3)), np.arange(1, 13)),
            RowFamily(seg, seg_idx, np.arange(1, 13), of)]
    d_rows, s_rows = rows(x, p, fams)
    g = ca.vertcat(x[0] * x[5], d_rows + s_rows, x[2] - x[7] ** 3)
    with pytest.raises(ValueError, match="of"):
        RowFamily(seg, seg_idx, np.arange(1, 13), np.full(12, 4))
    d = derivative_functions(x, p, f, g, fams)
    lam_f, lam_g = ca.SX.sym("lf"), ca.SX.sym("lg", g.numel())
    ref_h = ca.Function("h", [x, p, lam_f, lam_g],
                        [ca.triu(ca.hessian(lam_f * f + ca.dot(lam_g, g), x)[0])])
    ref_j = ca.Function("j", [x, p], [ca.jacobian(g, x)])
    for _ in range(3):
        xv, pv = rng.standard_normal(n) + 2.0, np.array([0.7, 1.3])
        lg = rng.standard_normal(g.numel())
        dh = ca.densify(ref_h(xv, pv, 0.8, lg) - d["hess_lag"](xv, pv, 0.8, lg))
        assert np.max(np.abs(np.array(dh))) < 1e-12
        dj = ca.densify(ref_j(xv, pv) - d["jac_g"](xv, pv)[1])
        assert np.max(np.abs(np.array(dj))) < 1e-13


def test_one_row_cache_gives_the_same_functions_as_a_fresh_derivation():
    from claspopt.numerics import rowwise

    x, p, f, g_plain, fams = _problem(2)
    g = _g(x, p, g_plain, fams)
    rowwise._ONE_ROW.clear()
    first = rowwise._one_row(fams[0])
    # another family of the same row function (other rows and indices): the cached objects
    again = rowwise._one_row(RowFamily(fams[0].fun, fams[0].idx[:5] + 1, np.r_[0:5]))
    assert all(a is b for a, b in zip(first, again, strict=True))
    fresh = rowwise._derive_one_row(fams[0].fun)
    rng = np.random.default_rng(5)
    for _ in range(3):
        a, q, lam = rng.standard_normal(3), np.array([0.7, 1.3]), rng.standard_normal()
        assert np.array_equal(np.asarray(first[0](a, q)), np.asarray(fresh[0](a, q)))
        assert np.array_equal(np.asarray(first[1](a, q, lam)), np.asarray(fresh[1](a, q, lam)))
    assert np.array_equal(first[2], fresh[2]) and np.array_equal(first[3], fresh[3])
    # the assembled derivatives built from the cache equal those of a cold cache, bit for bit
    d_cached = derivative_functions(x, p, f, g, fams)
    rowwise._ONE_ROW.clear()
    d_cold = derivative_functions(x, p, f, g, fams)
    xv, pv, lg = rng.standard_normal(12), np.array([0.7, 1.3]), rng.standard_normal(g.numel())
    h1, h2 = d_cached["hess_lag"](xv, pv, 0.8, lg), d_cold["hess_lag"](xv, pv, 0.8, lg)
    assert h1.sparsity() == h2.sparsity() and np.array_equal(np.asarray(h1.nonzeros()),
                                                               np.asarray(h2.nonzeros()))
    j1, j2 = d_cached["jac_g"](xv, pv)[1], d_cold["jac_g"](xv, pv)[1]
    assert np.array_equal(np.asarray(j1.nonzeros()), np.asarray(j2.nonzeros()))


def test_one_row_cache_tells_row_functions_apart():
    # two functions of one shape but different expressions: each gets its own derivatives
    from claspopt.numerics import rowwise

    a, q = ca.SX.sym("a", 2), ca.SX.sym("q", 1)
    f1 = ca.Function("r", [a, q], [a[0] * a[1]])
    f2 = ca.Function("r", [a, q], [a[0] ** 2])
    g1 = rowwise._one_row(RowFamily(f1, np.array([[0, 1]]), np.r_[0]))[0]
    g2 = rowwise._one_row(RowFamily(f2, np.array([[0, 1]]), np.r_[0]))[0]
    assert np.allclose(np.asarray(g1([2.0, 3.0], 0.0)).ravel(), [3.0, 2.0])
    assert np.allclose(np.asarray(g2([2.0, 3.0], 0.0)).ravel(), [4.0, 0.0])


def test_objective_gradient_equals_casadis():
    from claspopt.numerics.rowwise import objective_gradient

    x, p, f, _, fams = _problem(3)
    # objective families with repeated indices (a variable twice in one term) and two terms
    # on the same variables: their gradients must sum
    objective = [RowFamily(fams[0].fun, fams[0].idx, np.arange(fams[0].n)),
                 RowFamily(fams[1].fun, fams[1].idx, np.arange(fams[1].n))]
    terms = rows(x, p, objective)
    full = f + ca.sum1(ca.vertcat(*terms))
    grad = objective_gradient(x, p, f, objective)
    ref = ca.Function("ref", [x, p], [full, ca.gradient(full, x)])
    rng = np.random.default_rng(6)
    for _ in range(3):
        xv, pv = rng.standard_normal(12) + 2.0, np.array([0.7, 1.3])
        (f1, g1), (f2, g2) = grad(xv, pv), ref(xv, pv)
        assert abs(float(f1) - float(f2)) < 1e-12 * max(1.0, abs(float(f2)))
        assert float(ca.norm_inf(g1 - g2)) < 1e-12 * float(ca.norm_inf(g2))
    assert grad.name_out() == ["f", "grad_f_x"]
