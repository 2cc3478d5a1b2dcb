"""The contact-set loop of method ``bvp``: solve with an assumed set of point contacts, check
(:mod:`claspopt.elastic.bvp_checks`), and change the set where a check says why it is wrong
(a pair with a negative force opens, a penetration next to an apex closes a pair there).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..result import Status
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
        c = replace(c, a=True, arc_B=False)
    if "b" in pairs:
        half = prob.half_B
        y[12:18], y[18:24] = ev.B(s * tau), ev.B(s + (half - s) * tau)
        p[IB], p[IFB] = s, 1e-3
        c = replace(c, b=True, arc_A=False)
    return State(tau, y, p, c)


def solve_checked(prob: Problem, start: State, control: tuple[str, float], tol: float,
                  max_nodes: int, auto: bool = True) -> tuple[State, Diagnosis]:
    """Solve and check; with ``auto`` change the contact set until the checks pass (at most
    :data:`MAX_ROUNDS` solves). Returns the last state and its diagnosis (which may fail)."""
    st, seen, tried = start, [], []
    for _ in range(MAX_ROUNDS):
        st = solve_state(prob, st, control, tol, max_nodes)
        d = diagnose(prob, st, tol)
        seen.append(st.contacts.name)
        tried.append((st, d))
        if d.status == Status.SUCCESS or not auto or d.suggest is None:
            break
        nxt = _changed(prob, st, d.suggest)
        if nxt.contacts.name in seen:
            st, d = _least_violating(tried)
            d.fail(Status.ACTIVE_SET_NOT_CONVERGED,
                   f"the contact set cycles ({' -> '.join(seen + [nxt.contacts.name])})")
            break
        st = nxt
    else:
        st, d = _least_violating(tried)
        d.fail(Status.ACTIVE_SET_NOT_CONVERGED, f"the contact set did not settle in "
               f"{MAX_ROUNDS} solves ({' -> '.join(seen)})")
    st.info["contact_sets"] = seen
    return st, d


def _least_violating(tried: list) -> tuple:
    """Of the solves of a contact-set loop that failed, the one with the least penetration
    (its diagnosis names the violated check): what a failed Result reports."""
    return max(tried, key=lambda sd: sd[1].checked.get("min_gap", -np.inf))


def _changed(prob: Problem, st: State, suggest: tuple) -> State:
    """The next contact set to try, from a diagnosis' suggestion."""
    kind, pair = suggest[0], suggest[1]
    if kind == "open":
        return _reopened(st, pair)
    if kind == "arc":  # the points next to the partner's apex merge into an arc
        c = st.contacts
        c = (replace(c, arc_A=True, apex_apex=False, b=False) if pair == "A"
             else replace(c, arc_B=True, apex_apex=False, a=False))
        return State(st.x, st.sol.sol(st.x), st.p, c)
    return _closed(prob, st, ("a", "b") if pair == "ab" else (pair,), suggest[2])
