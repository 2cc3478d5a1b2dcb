"""The warm re-solves of method ``nlp_3d`` (claspopt/elastic/nlp3d_solver.py): the
multipliers it maps onto a problem are IPOPT's own at a solved point (the copies' from
stationarity, the rows by their pair), and a warm start reaches the minimum a cold start
reaches, in fewer iterations.

Configuration 3, extensible, f_z = 0.05, mesh 0.2 (the coarsest mesh the slow tests use),
from the unperturbed mirrored planar solution: a polyline solve, then the curve rows warm
and cold from its minimum. Tolerances: IPOPT's tol is 1e-9; the copies' multipliers
recomputed from stationarity differ from IPOPT's by the dual infeasibility (<= tol times
IPOPT's scaling), so 1e-6 relative; two solves of one NLP to tol 1e-9 from one start agree
to ~1e-8 D in the nodes, so 1e-6 D.
"""

import numpy as np
import pytest

from claspopt.elastic import nlp3d
from claspopt.elastic.nlp3d_solver import solve_3d, warm_multipliers
from claspopt.elastic.nlp3d_start import mirror_planar, node_distance
from claspopt.numerics.ipopt import solve_checked
from claspopt.scene import load_scene

SCENE = {"model": "elastic_clasp", "method": "nlp_3d", "effects": ["bending", "extensible"],
         "params": {"l_A": 20.0, "w_A": 2.0, "l_B": 7.5, "w_B": 2.0, "f_z": 0.05},
         "options": {"nlp_3d": {"mesh": 0.2}}}
F_Z = 0.05

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def polyline():
    scene = load_scene(SCENE)
    res = nlp3d.planar_solution(scene, 0.2)
    planar = mirror_planar(res.arrays, res.values["h"])
    rods = nlp3d._rods(scene, planar)
    cache: dict = {}
    state, _ = solve_3d(rods, planar, F_Z, None, 0.5, cache=cache)
    return rods, state, cache


def test_mapped_multipliers_are_ipopts_own_at_the_solution(polyline):
    _, state, _ = polyline
    prob = state["problem"]
    lam = warm_multipliers(prob, state["x"], state)
    ipopt = np.asarray(state["lam_g"])
    scale = float(np.max(np.abs(ipopt)))
    assert scale > 0.0
    head = prob.i_contact - prob.row_size * prob.n_rows
    copies = slice(head, prob.i_contact)
    # the copies' multipliers are not copied from the solve: recomputed from stationarity
    assert np.max(np.abs(ipopt[copies])) > 1e-3 * scale
    np.testing.assert_allclose(lam[copies], ipopt[copies], rtol=0, atol=1e-6 * scale)
    np.testing.assert_array_equal(lam[:head], ipopt[:head])
    np.testing.assert_array_equal(lam[prob.i_contact:], ipopt[prob.i_contact:])


def test_warm_curve_stage_reaches_the_cold_minimum(polyline):
    rods, state, cache = polyline
    warm, st_warm = solve_3d(rods, state["sol"], F_Z, None, 0.5, cache=cache, curve=True,
                             warm=state)
    cold, st_cold = solve_3d(rods, state["sol"], F_Z, None, 0.5, cache=cache, curve=True)
    assert st_warm["warm_failed"] == 0
    for r in ("A", "B"):
        assert node_distance(warm["sol"][r], cold["sol"][r]) < 1e-6
    assert warm["problem"].pairs == cold["problem"].pairs
    assert st_warm["iterations"] < st_cold["iterations"], (st_warm, st_cold)


def test_a_failed_warm_solve_is_repeated_cold(polyline, monkeypatch):
    """A warm start IPOPT cannot finish falls back to the cold solve of the same round."""
    rods, state, cache = polyline
    from claspopt.elastic import nlp3d_solver
    from claspopt.result import SolverError, Status

    def failing(solver, args, what, throw=True):
        if "lam_g0" in args:
            raise SolverError(f"{what}: forced", Status.STEP_FAILED)
        return solve_checked(solver, args, what, throw)

    monkeypatch.setattr(nlp3d_solver, "solve_checked", failing)
    again, st = solve_3d(rods, state["sol"], F_Z, None, 0.5, cache=cache, warm=state)
    assert st["warm_failed"] == 1
    for r in ("A", "B"):
        assert node_distance(again["sol"][r], state["sol"][r]) < 1e-6
