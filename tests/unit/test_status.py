"""Typed statuses (issue 9): the enumeration, IPOPT's status map, no optimistic Result defaults,
the finiteness check under ``throw=False``, and a Result on every SolverError from solve()."""

from __future__ import annotations

import json

import casadi as ca
import numpy as np
import pytest

from claspopt import Result, SolverError, solve
from claspopt.numerics.ipopt import (
    IPOPT_STATUS,
    SUCCESS_STATUSES,
    ipopt_options,
    ipopt_status,
    solve_checked,
)
from claspopt.result import Status

CLASP = {"model": "ideal_clasp", "params": {"theta_A_deg": 46.5, "theta_B_deg": 27.0}}


def test_members_carry_message_and_remedy_and_serialise_as_strings():
    for s in Status:
        assert s.message, s
        assert s.converged or s.remedy, f"{s}: a failure must say what to change"
    assert Status("success") is Status.SUCCESS and Status.SUCCESS == "success"
    assert json.dumps({"status": Status.INFEASIBLE}) == '{"status": "infeasible_problem"}'
    assert f"{Status.NO_CONTACT}" == "no_contact"


def test_ipopt_status_map():
    assert ipopt_status("Solve_Succeeded") is Status.SUCCESS
    assert ipopt_status("Infeasible_Problem_Detected") is Status.INFEASIBLE
    assert ipopt_status("Maximum_Iterations_Exceeded") is Status.MAX_ITERATIONS
    assert ipopt_status("Solve_Succeeded", finite=False) is Status.NON_FINITE_OUTPUT
    assert ipopt_status("Something_New") is Status.SOLVER_ERROR  # unknown: a failure
    assert SUCCESS_STATUSES == {"Solve_Succeeded", "Solved_To_Acceptable_Level",
                                "Feasible_Point_Found"}
    assert all(isinstance(v, Status) for v in IPOPT_STATUS.values())


def _tiny(g_lb: float, max_iter: int = 100) -> tuple[ca.Function, dict]:
    x = ca.SX.sym("x", 2)
    nlp = {"x": x, "f": (x[0] - 0.5) ** 2 + x[1] ** 2, "g": x[0] + x[1]}
    solver = ca.nlpsol("tiny", "ipopt", nlp, ipopt_options(max_iter=max_iter))
    return solver, {"x0": [0.0, 0.0], "lbg": g_lb, "ubg": max(g_lb, 1.0), "lbx": -1.0,
                    "ubx": 1.0}


def test_solve_checked_maps_real_ipopt_outcomes():
    solver, args = _tiny(0.0)
    sol, st = solve_checked(solver, args, "tiny")
    assert st["status"] is Status.SUCCESS and st["return_status"] == "Solve_Succeeded"
    assert np.allclose(sol["x"], [0.5, 0.0], atol=1e-8)
    solver, args = _tiny(5.0)  # x0 + x1 >= 5 with |x| <= 1: infeasible
    with pytest.raises(SolverError) as err:
        solve_checked(solver, args, "tiny")
    assert err.value.status is Status.INFEASIBLE
    _, st = solve_checked(solver, args, "tiny", throw=False)
    assert not st["success"] and st["status"] is Status.INFEASIBLE
    solver, args = _tiny(0.0, max_iter=1)
    _, st = solve_checked(solver, args, "tiny", throw=False)
    assert st["status"] is Status.MAX_ITERATIONS and not st["success"]


def test_result_has_no_optimistic_defaults():
    with pytest.raises(TypeError):
        Result(model="m", method="x", effects=(), params={})  # success/status required
    with pytest.raises(ValueError):
        Result(model="m", method="x", effects=(), params={}, success=False, status="weird")
    with pytest.raises(ValueError, match="failure status"):
        Result(model="m", method="x", effects=(), params={}, success=True,
               status=Status.INFEASIBLE)
    r = Result(model="m", method="x", effects=(), params={}, success=False, status="failed")
    assert r.status is Status.FAILED


def test_non_finite_output_is_a_failure_also_without_throw(monkeypatch):
    """A method that reports success with a NaN output (simulated: the scene bounds keep the
    real methods finite) is turned into a failure by solve(), with or without throw."""
    import claspopt.clasp.shooting as method

    def nan_method(scene):
        return Result(model=scene.model, method=scene.method, effects=scene.effects,
                      params=dict(scene.params), success=True, status=Status.SUCCESS,
                      values={"contact_halflength_A": float("nan"), "tip_gap": 0.1},
                      arrays={"s_A": np.array([0.0, np.inf])})

    monkeypatch.setattr(method, "solve", nan_method)
    res = solve(CLASP, throw=False)
    assert not res.success and res.status is Status.NON_FINITE_OUTPUT
    assert "contact_halflength_A" in res.message and "s_A" in res.message
    text = json.dumps(res.to_dict(arrays=True), allow_nan=False)  # strict JSON, no NaN token
    assert json.loads(text)["arrays"]["s_A"] == [0.0, None]
    with pytest.raises(SolverError) as err:
        solve(CLASP)
    assert err.value.status is Status.NON_FINITE_OUTPUT and err.value.result is not None


def test_every_solver_error_from_solve_carries_a_result():
    """capstan shooting with one Chebyshev piece cannot resolve alpha = 1e-4: the method raises
    before it has a Result; solve() attaches a failed one."""
    sc = {"model": "capstan", "effects": ["friction", "finite_radius"],
          "params": {"theta_A_deg": 46.5, "theta_B_deg": 27.0, "mu": 0.32, "alpha": 1e-4},
          "options": {"shooting": {"max_pieces": 1}}}
    with pytest.raises(SolverError) as err:
        solve(sc)
    res = err.value.result
    assert isinstance(res, Result) and not res.success
    assert res.status is Status.NOT_CONVERGED and "max_pieces" in res.message
    back = solve(sc, throw=False)
    assert not back.success and back.status is Status.NOT_CONVERGED
    assert json.loads(json.dumps(back.to_dict()))["status"] == "not_converged"


def test_nlpsol_without_lam_p_solves_the_same_problem():
    """A parametrised NLP: the solver without nlp_grad returns the same x, f, lam_g as
    CasADi's default nlpsol, no lam_p, and passes solve_checked (the default solver's lam_p is
    finite, the other's would be NaN)."""
    import casadi as ca
    import numpy as np

    from claspopt.numerics.ipopt import ipopt_options, nlpsol_without_lam_p, solve_checked

    x, p = ca.SX.sym("x", 2), ca.SX.sym("p")
    nlp = {"x": x, "p": p, "f": (x[0] - p) ** 2 + x[1] ** 2, "g": x[0] + x[1]}
    args = {"x0": [0.0, 0.0], "p": 2.0, "lbg": 1.0, "ubg": ca.inf}
    ref = ca.nlpsol("ref", "ipopt", nlp, ipopt_options(tol=1e-12))(**args)
    fast = nlpsol_without_lam_p("fast", nlp, ipopt_options(tol=1e-12))
    sol, st = solve_checked(fast, args, "test")
    assert st["success"] and "lam_p" not in sol
    for k in ("x", "f", "lam_g"):
        assert np.array_equal(sol[k], np.asarray(ref[k]).ravel()), k
    with pytest.raises(RuntimeError):  # not built
        fast.get_function("nlp_grad")
