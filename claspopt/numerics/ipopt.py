"""Shared IPOPT plumbing: default options, a status map, and a checked solve.

Every IPOPT-based method (clasp ``nlp``, capstan ``ocp``, rod ``collocation`` and
``complementarity``) builds a CasADi ``nlpsol`` once and calls :func:`solve_checked`, which
maps IPOPT's ``return_status`` into a status string and raises
:class:`~claspopt.result.SolverError` on failure (unless ``throw=False``).

Settings from ``NUMERICS.md``: ``bound_relax_factor = 0`` where bounds carry physics
(pressures, impulses, gaps), ``mumps_permuting_scaling = 0`` / ``mumps_scaling = 0`` on the
contact NLPs, warm starts with primal+dual values and a small ``mu_init``.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import Any

import casadi as ca
import numpy as np

from ..result import SolverError, Status

__all__ = ["ipopt_options", "warm_start_options", "solve_checked", "ipopt_status",
           "nlpsol_without_lam_p", "NoLamP", "NO_NLP_GRAD", "IPOPT_STATUS", "SUCCESS_STATUSES"]

#: ``nlpsol`` options that skip ``nlp_grad``: the reverse derivative of the whole NLP, built
#: only for the multipliers of the parameters (``lam_p``), which no method reads. Measured
#: (CPU, loaded 2-core machine): 0.77 -> 0.003 s per solver of the elastic clasp (1,010
#: variables), 4.6 -> 1.9 s for the 6 solvers of one sliding-clasp solve (19.2 against
#: 23.0 s in all), the same solutions.
NO_NLP_GRAD = {"calc_lam_p": False, "no_nlp_grad": True}

#: IPOPT's ``return_status`` strings (IpReturnCodes) -> :class:`~claspopt.result.Status`
IPOPT_STATUS: dict[str, Status] = {
    "Solve_Succeeded": Status.SUCCESS,
    "Solved_To_Acceptable_Level": Status.ACCEPTABLE,
    "Feasible_Point_Found": Status.ACCEPTABLE,
    "Infeasible_Problem_Detected": Status.INFEASIBLE,
    "Maximum_Iterations_Exceeded": Status.MAX_ITERATIONS,
    "Maximum_CpuTime_Exceeded": Status.MAX_TIME,
    "Maximum_WallTime_Exceeded": Status.MAX_TIME,
    "Restoration_Failed": Status.RESTORATION_FAILED,
    "Search_Direction_Becomes_Too_Small": Status.STEP_FAILED,
    "Error_In_Step_Computation": Status.STEP_FAILED,
    "Diverging_Iterates": Status.DIVERGING,
    "Invalid_Number_Detected": Status.INVALID_NUMBER,
    "User_Requested_Stop": Status.SOLVER_ERROR,
    "Not_Enough_Degrees_Of_Freedom": Status.SOLVER_ERROR,
    "Invalid_Problem_Definition": Status.SOLVER_ERROR,
    "Invalid_Option": Status.SOLVER_ERROR,
    "Invalid_Number_Detected_In_Problem": Status.INVALID_NUMBER,
    "Unrecoverable_Exception": Status.SOLVER_ERROR,
    "NonIpopt_Exception_Thrown": Status.SOLVER_ERROR,
    "Insufficient_Memory": Status.SOLVER_ERROR,
    "Internal_Error": Status.SOLVER_ERROR,
}

#: IPOPT return statuses counted as converged
SUCCESS_STATUSES = frozenset(k for k, v in IPOPT_STATUS.items() if v.converged)


def ipopt_status(return_status: str, finite: bool = True) -> Status:
    """The :class:`~claspopt.result.Status` of an IPOPT ``return_status`` string; a
    non-finite solution is :attr:`Status.NON_FINITE_OUTPUT` whatever IPOPT said, and an
    unknown string is :attr:`Status.SOLVER_ERROR`."""
    if not finite:
        return Status.NON_FINITE_OUTPUT
    return IPOPT_STATUS.get(return_status, Status.SOLVER_ERROR)


def ipopt_options(tol: float = 1e-10, max_iter: int = 3000, exact_bounds: bool = True,
                  **extra: Any) -> dict[str, Any]:
    """Quiet IPOPT options for ``casadi.nlpsol`` (nothing is printed to stdout).

    ``exact_bounds`` sets ``bound_relax_factor = 0`` so that bounds that carry physics
    (nonnegative pressures, impulses, gaps) are honoured exactly.
    """
    opts: dict[str, Any] = {
        "ipopt.print_level": 0,
        "ipopt.sb": "yes",
        "print_time": False,
        "ipopt.tol": tol,
        "ipopt.max_iter": max_iter,
        "ipopt.mumps_permuting_scaling": 0,
        "ipopt.mumps_scaling": 0,
    }
    if exact_bounds:
        opts["ipopt.bound_relax_factor"] = 0.0
    for k, v in extra.items():
        opts[k if "." in k or k in ("print_time", "expand", "jit") else f"ipopt.{k}"] = v
    return opts


def warm_start_options(mu_init: float = 1e-6) -> dict[str, Any]:
    """IPOPT options for a warm start from a previous primal-dual solution."""
    return {
        "ipopt.warm_start_init_point": "yes",
        "ipopt.mu_init": mu_init,
        "ipopt.warm_start_bound_push": 1e-9,
        "ipopt.warm_start_bound_frac": 1e-9,
        "ipopt.warm_start_slack_bound_push": 1e-9,
        "ipopt.warm_start_slack_bound_frac": 1e-9,
        "ipopt.warm_start_mult_bound_push": 1e-9,
    }


def solve_checked(solver: ca.Function, args: Mapping[str, Any], what: str,
                  throw: bool = True) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Call an ``nlpsol`` and check its status.

    Returns ``(solution, stats)``: the solution as NumPy arrays (``x``, ``f``, ``g``,
    ``lam_x``, ``lam_g``) and stats with ``return_status`` (IPOPT's string), ``status`` (its
    :class:`~claspopt.result.Status`), ``iterations``, ``solve_time_s`` and ``success``.
    Raises :class:`SolverError` with that status if the solve failed or the solution is not
    finite (unless ``throw=False``).
    """
    t0 = time.perf_counter()
    sol = solver(**args)
    elapsed = time.perf_counter() - t0
    st = solver.stats()
    out = {k: np.asarray(v, dtype=float).ravel() for k, v in sol.items()}
    status = str(st.get("return_status", "unknown"))
    finite = all(np.all(np.isfinite(v)) for v in out.values())
    typed = ipopt_status(status, finite)
    stats = {
        "return_status": status,
        "status": typed,
        "iterations": int(st.get("iter_count", -1)),
        "solve_time_s": elapsed,
        "success": typed.converged,
    }
    if not stats["success"] and throw:
        why = status if finite else f"{status} (non-finite solution)"
        raise SolverError(f"{what}: IPOPT failed with status {why} after "
                          f"{stats['iterations']} iterations ({typed.remedy})", typed)
    return out, stats


class NoLamP:
    """An IPOPT ``nlpsol`` built with :data:`NO_NLP_GRAD`, whose ``lam_p`` output is not
    computed (NaN, which :func:`solve_checked`'s finiteness check would reject): called like
    the solver, it returns every other output; ``stats`` and ``get_function`` are the
    solver's."""

    def __init__(self, solver: ca.Function) -> None:
        self.solver = solver

    def __call__(self, **args: Any) -> dict[str, Any]:
        out = self.solver(**args)
        out.pop("lam_p", None)
        return out

    def stats(self) -> dict[str, Any]:
        """The solver's stats of its last call."""
        return self.solver.stats()

    def get_function(self, name: str) -> ca.Function:
        """The solver's function of that name (``nlp_hess_l``, ...)."""
        return self.solver.get_function(name)


def nlpsol_without_lam_p(name: str, problem: Mapping[str, Any],
                         opts: Mapping[str, Any]) -> NoLamP:
    """``casadi.nlpsol(name, "ipopt", problem, opts)`` without ``nlp_grad``
    (:data:`NO_NLP_GRAD`); the solution has no ``lam_p``."""
    return NoLamP(ca.nlpsol(name, "ipopt", dict(problem), {**opts, **NO_NLP_GRAD}))
