"""The pieces of issue 13's speed work on method nlp: the vectorised closest point of
:class:`claspopt.elastic.centreline.Curve`, the solver built from the problem's own
derivative functions (no symbolic work in ``nlpsol``), and Newton's corrector carried onto a
problem with more contact pairs.

The closest point is checked against the former golden-section search (kept as
``Curve.closest_golden``) and against an independent brute force: the spline sampled at
2e5 points (spacing ~6e-5 D, so the sampled minimum lies within ~2e-9 D of the true one at
curvature radii >= 0.5 D).
"""

import casadi as ca
import numpy as np
import pytest
from scipy.spatial import cKDTree

from claspopt.elastic import nlp
from claspopt.elastic.centreline import Curve
from claspopt.numerics.ipopt import ipopt_options, warm_start_options
from claspopt.numerics.rowwise import derivative_functions
from claspopt.scene import load_scene

CONF3 = {"l_A": 20.0, "w_A": 2.0, "l_B": 7.5, "w_B": 2.0}


def _rod_curve():
    """A half-rod shaped like a clasp's: an arc of radius 0.8 D about the apex, then
    straight to a clamp 6 D out (a graded mesh, straight pieces with a zero cubic term)."""
    s = np.concatenate([np.linspace(0.0, 3.0, 61), np.linspace(3.2, 6.0, 15)])
    radius, end = 0.8, 2.0
    phi = np.minimum(s, end) / radius
    u = radius * np.sin(phi) + np.maximum(s - end, 0.0) * np.cos(end / radius)
    z = radius * (1 - np.cos(phi)) + np.maximum(s - end, 0.0) * np.sin(end / radius)
    return Curve(s, u, z, 0)


def _queries(n=600, seed=3):
    """Points about one diameter from the curve (where the surface gap is read) and near
    the mirror axis (the other rod's apex: the non-convex case)."""
    rng = np.random.default_rng(seed)
    q = np.zeros((n, 3))
    q[:, 0] = rng.uniform(-0.5, 4.0, n)
    q[:, 1] = rng.uniform(-1.2, 1.2, n)
    q[:, 2] = rng.uniform(-1.0, 3.0, n)
    q[: n // 6, 0] = rng.uniform(-0.05, 0.05, n // 6)
    return q


def test_closest_point_matches_the_golden_search_and_brute_force():
    c, q = _rod_curve(), _queries()
    s_new, d_new = c.closest(q)
    s_old, d_old = c.closest_golden(q)
    # never farther than the former search; equal to rounding where that found the minimum
    # (it misses it where the distance is not unimodal on its bracket: 2 of 600 here)
    assert np.all(d_new <= d_old + 1e-12)
    same = d_new >= d_old - 1e-12
    assert same.mean() > 0.95
    assert np.max(np.abs(d_new - d_old)[same]) < 1e-12
    # the arc length where the minimum is well conditioned (a distance change of 1e-16
    # moves a flat minimum's s by ~1e-8): measured 1e-13 here
    sharp = same & (d_new > 0.05) & (np.abs(s_new) > 1e-3)
    assert np.max(np.abs(s_new - s_old)[sharp]) < 1e-7
    # and against the sampled spline (an independent method); only where the global
    # minimum lies beside the nearest sample, the search's stated domain
    fine = np.linspace(0.0, c.s[-1], 200_001)
    brute, at = cKDTree(c.spline(fine)).query(q)
    local = np.abs(s_new - fine[at]) < 0.3
    assert local.mean() > 0.9
    assert np.all(d_new[local] <= brute[local] + 1e-12)
    assert np.max(np.abs(d_new - brute)[local]) < 1e-8


@pytest.fixture(scope="module")
def solved():
    """Configuration 3, extensible, mesh 0.1: a session and its IPOPT state at f_z = 0.02."""
    sc = load_scene({"model": "elastic_clasp", "method": "nlp",
                     "effects": ["bending", "extensible"], "params": {**CONF3, "f_z": 0.02},
                     "options": {"nlp": {"mesh": 0.1, "check_mesh": False}}})
    session = nlp.session_of(sc)
    state, _ = session.solve_at(0.02, None)
    return session, state


def test_solver_from_the_problems_functions_gives_the_same_solution(solved):
    session, state = solved
    problem = session.problem(state["pairs"])
    args = session._args(problem, state, 0.021, None)
    new = problem.solver(True)
    # the former construction: nlpsol of the SX expressions given the derivative functions
    der = derivative_functions(problem.nlp["x"], problem.nlp["p"], problem.nlp["f"],
                               problem.nlp["g"], problem.families, problem.objective,
                               problem._f_rest)
    old = ca.nlpsol("old", "ipopt", problem.nlp, {**ipopt_options(
        tol=problem.tol, **warm_start_options()), **der})
    a, b = new(**args), old(**args)
    assert new.stats()["return_status"] == old.stats()["return_status"] == "Solve_Succeeded"
    assert new.stats()["iter_count"] == old.stats()["iter_count"] >= 1
    for k in ("x", "lam_g", "f"):
        assert float(ca.norm_inf(a[k] - b[k])) <= 1e-12 * max(1.0, float(ca.norm_inf(b[k])))
    # Newton reads the very functions the solvers are given, without a solver of its own
    fns = problem.functions()
    x, p = np.asarray(a["x"]).ravel(), session.parameters(0.021)
    lam = np.asarray(a["lam_g"]).ravel()
    h_new = fns["hess_lag"](x, p, 1.0, lam)
    h_old = old.get_function("nlp_hess_l")(x, p, 1.0, lam)
    assert float(ca.norm_inf(h_new - h_old)) < 1e-12 * float(ca.norm_inf(h_old))
    j_new, j_old = fns["jac_g"](x, p)[1], old.get_function("nlp_jac_g")(x, p)[1]
    assert float(ca.norm_inf(j_new - j_old)) == 0.0
    g_new, g_old = fns["grad_f"](x, p)[1], old.get_function("nlp_grad_f")(x, p)[1]
    assert float(ca.norm_inf(g_new - g_old)) < 1e-12 * float(ca.norm_inf(g_old))


def test_newton_carried_onto_more_pairs_is_the_same_point(solved):
    session, state = solved
    new, st = session.correct_at(0.021, state)
    assert new is not None, st["newton_why"]
    wide = new["pairs"].union(session.pairs_for(new["sol"], {"cutoff": 0.9, "band": 14}))
    assert wide.size > new["pairs"].size
    onto, why, steps = session._onto(wide, new, 0.021)
    assert onto is not None, why
    assert onto["pairs"] == wide and steps <= 1
    assert np.max(np.abs(onto["x"] - new["x"])) < 1e-12
    # the extra rows are inactive at zero force; the old rows keep their forces
    problem = session.problem(wide)
    assert abs(np.sum(onto["lam_g"]) - np.sum(new["lam_g"])) < 1e-10
    assert np.min(onto["g"][problem.i_contact:]) > -1e-9


def test_gap_edge_crossing_matches_the_spline_through_all_points():
    # the former crossing (not-a-knot spline through the 33 grid points) against the cubic
    # through the four about the sign change, on smooth gap-like data (h/32 spacing)
    from scipy.interpolate import CubicSpline

    from claspopt.elastic.geometry import _SUB, _cubic_crossing

    worst = 0.0
    for shift in np.linspace(0.013, 0.987, 37):
        x = np.linspace(1.0, 1.05, _SUB)
        y = 0.3 * (x - 1.0 - 0.05 * shift) + 0.5 * (x - 1.0) ** 2 + 0.05 * np.sin(5.0 * (x - 1.0))
        j = int(np.argmax(y > 0.0))
        ref = CubicSpline(x, y).solve(0.0, extrapolate=False)
        ref = ref[(ref >= x[j - 1]) & (ref <= x[j])][0]
        worst = max(worst, abs(_cubic_crossing(x, y, j) - ref))
    # both are O(dx^4) interpolants (dx = 1.6e-3) of data with a fourth derivative ~30:
    # measured 8.3e-13
    assert worst < 1e-11


def _kkt_inputs(solved):
    """The solved state's Newton evaluators, active rows, parameters at f_z = 0.02 and the
    active rows' Jacobian."""
    from claspopt.elastic.nlp_newton import active_rows, evaluators

    session, state = solved
    problem = session.problem(state["pairs"])
    fns, rows = evaluators(problem), active_rows(problem, state)
    p = session.parameters(0.02)
    return state, fns, rows, p, fns.residual_parts(state["x"], p)[3][rows]


def test_kkt_assembled_by_index_equals_scipys(solved):
    from claspopt.elastic.nlp_newton import _KKT, _kkt

    state, fns, rows, p, jac = _kkt_inputs(solved)
    template = None
    for lam in (state["lam_g"], 0.5 * state["lam_g"]):
        h = fns.hessian_upper(state["x"], p, lam)
        template = template or _KKT(h, jac)
        ref = _kkt(fns.hessian(state["x"], p, lam), jac)
        assert abs(template(h, jac) - ref).max() == 0.0


def test_solver_without_nlp_grad_gives_the_same_solution(solved):
    # nlpsol's default builds nlp_grad (the NLP's adjoint, for the parameters' multipliers)
    # at 0.77 s per solver; the problem's solvers skip it (NO_NLP_GRAD): same solve
    from claspopt.elastic.nlp_model import NO_NLP_GRAD

    session, state = solved
    problem = session.problem(state["pairs"])
    args = session._args(problem, state, 0.021, None)
    ours = problem.solver(True)
    with pytest.raises(RuntimeError):
        ours.get_function("nlp_grad")
    opts = {**ipopt_options(tol=problem.tol, **warm_start_options()), **problem.functions()}
    default = ca.nlpsol("default", "ipopt", problem._mx_nlp(), opts)
    default.get_function("nlp_grad")  # built by the default options
    a, b = ours(**args), default(**args)
    assert "lam_p" not in a and set(a) == set(b) - {"lam_p"}
    assert ours.stats()["iter_count"] == default.stats()["iter_count"] >= 1
    assert ours.stats()["return_status"] == default.stats()["return_status"]
    for k in ("x", "lam_x", "lam_g", "f", "g"):
        assert np.array_equal(np.asarray(a[k]), np.asarray(b[k])), k
    assert set(NO_NLP_GRAD) == {"calc_lam_p", "no_nlp_grad"}


def test_kkt_template_is_found_once_per_problem_and_row_set(solved):
    from claspopt.elastic.nlp_newton import _kkt, _kkt_template

    state, fns, rows, p, jac = _kkt_inputs(solved)
    h = fns.hessian_upper(state["x"], p, state["lam_g"])
    first = _kkt_template(fns, rows, h, jac)
    assert _kkt_template(fns, rows.copy(), h, jac) is first  # the same pattern, reused
    other = _kkt_template(fns, rows[:-1], h, fns.residual_parts(state["x"], p)[3][rows[:-1]])
    assert other is not first
    h2 = fns.hessian_upper(state["x"], p, 0.5 * state["lam_g"])  # other values, one pattern
    assert abs(first(h2, jac) - _kkt(fns.hessian(state["x"], p, 0.5 * state["lam_g"]),
                                     jac)).max() == 0.0
