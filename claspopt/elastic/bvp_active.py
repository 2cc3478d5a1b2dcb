"""The contact-set loop of method ``bvp``: solve with an assumed set of point contacts, check
(:mod:`claspopt.elastic.bvp_checks`), and change the set where a check says why it is wrong
(a pair with a negative force opens, a penetration next to an apex closes a pair there).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..result import SolverError, Status
from .bvp_checks import Diagnosis, diagnose
from .bvp_system import IA, IB, IFA, IFB, Problem, State, solve_state

__all__ = ["solve_checked", "MAX_ROUNDS"]

MAX_ROUNDS = 8


def _reopened(st: State, pair: str) -> State:
    c = st.contacts
    if pair == "apex_apex":
        return st.with_contacts(replace(c, apex_apex=False))
    if pair == "a":
        return st.with_contacts(replace(c, a=False, a_fixed=float(st.p[IA])))
    return st.with_contacts(replace(c, b=False, b_fixed=float(st.p[IB])))


def _closed(prob: Problem, st: State, pairs: tuple[str, ...], s: float) -> State:
    """``st`` with the pairs ``pairs`` (``a`` and/or ``b``) closed at arc length ``s``: the
    solution resampled onto segments split at ``s``, the new forces started small."""
    from .bvp_checks import Evaluator
    ev = Evaluator(prob, st)
    tau = st.x
    y = st.sol.sol(tau).copy()
    p = np.array(st.p, dtype=float)
    c = st.contacts
    if "a" in pairs:
        half = prob.half_A
        y[0:6], y[6:12] = ev.A(s * tau), ev.A(s + (half - s) * tau)
        p[IA], p[IFA] = s, 1e-3
        c = replace(c, a=True)
    if "b" in pairs:
        half = prob.half_B
        y[12:18], y[18:24] = ev.B(s * tau), ev.B(s + (half - s) * tau)
        p[IB], p[IFB] = s, 1e-3
        c = replace(c, b=True)
    return State(tau, y, p, c)


def solve_checked(prob: Problem, start: State, control: tuple[str, float], tol: float,
                  max_nodes: int, auto: bool = True) -> tuple[State, Diagnosis]:
    """Solve and check; with ``auto`` change the contact set until the checks pass (at most
    :data:`MAX_ROUNDS` solves). Returns the last state and its diagnosis (which may fail)."""
    st, seen = start, []
    for _ in range(MAX_ROUNDS):
        st = solve_state(prob, st, control, tol, max_nodes)
        d = diagnose(prob, st, tol)
        seen.append(st.contacts.name)
        if d.status == Status.SUCCESS or not auto or d.suggest is None:
            break
        kind, pair = d.suggest[0], d.suggest[1]
        if kind == "open":
            st = _reopened(st, pair)
        else:
            st = _closed(prob, st, ("a", "b") if pair == "ab" else (pair,), d.suggest[2])
        if st.contacts.name in seen[:-1] and seen.count(st.contacts.name) > 1:
            d.fail(Status.ACTIVE_SET_NOT_CONVERGED,
                   f"the contact set cycles ({' -> '.join(seen)})")
            break
    else:
        raise SolverError(f"elastic_clasp/bvp: the contact set did not settle in "
                          f"{MAX_ROUNDS} solves ({' -> '.join(seen)})",
                          Status.ACTIVE_SET_NOT_CONVERGED)
    st.info["contact_sets"] = seen
    return st, d
