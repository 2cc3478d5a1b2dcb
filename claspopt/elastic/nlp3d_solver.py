"""Solving method ``nlp_3d``'s problem: windowed contact rows re-selected after each solve,
and a trust box re-centred while the solution presses against it.

Pairs (NUMERICS.md: all pairs grow as N^2): per node of one rod, the segments of the other
rod in a band of ``band`` segments either side of each local minimum (along the other rod)
of the node-to-segment distance whose gap is below ``cutoff``. They are read off a state
with NumPy over the whole rods; a problem is built with wide bands, and after a solve the
narrow bands the solution needs are read again: if one is missing, or a node sits on the
trust box, the problem is re-built (union of the rows) and re-solved from the solution,
warm: from its primal-dual point with a small barrier parameter (a cold IPOPT start from a
nearly converged point took 30-60 iterations at mesh 0.05), cold if the warm solve fails.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..numerics.ipopt import solve_checked
from ..result import SolverError, Status
from .nlp3d_model import (
    Pairs3D,
    Problem3D,
    Rods3D,
    extended,
    point_curve_3d,
    point_segment_3d,
)

__all__ = ["distance_table_3d", "select_pairs_3d", "solve_3d", "warm_multipliers",
           "window_trust", "BUILD", "NEED"]

BUILD = {"cutoff": 0.6, "band": 10}
NEED = {"cutoff": 0.3, "band": 4}
_MAX_ROUNDS = 8
#: the share of a window's reach that one solve's box may use
WINDOW_SAFETY = 0.8


def window_trust(rods: Rods3D) -> float:
    """The largest box half-width (D) whose motion the rows' windows cover: points of the
    two rods move relative to each other by at most twice the half-width, and a node's
    window reaches ``BUILD["band"]`` segments (of the finest, ``h_min``) either side of its
    nearest segment; ``WINDOW_SAFETY`` of that. A node that leaves its window can pass
    through the other rod where it has no rows (the distance rows are unsigned and IPOPT's
    iterates infeasible): configuration 2 at mesh 0.05, a 0.5 D window and a 0.72 D box,
    rod A's apex went up through rod B and h then rose by the box width every round."""
    h_min = float(min(np.min(rods.h_A), np.min(rods.h_B)))
    return WINDOW_SAFETY * BUILD["band"] * h_min / 2.0


def distance_table_3d(P: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """Distance of every node of ``P`` (m x 3) to every segment of ``Q`` (k+1 x 3)."""
    p = P.T[:, :, None]
    q0, q1 = Q[:-1].T[:, None, :], Q[1:].T[:, None, :]
    e = q1 - q0
    t = np.clip(np.sum((p - q0) * e, axis=0) / np.sum(e * e, axis=0), 0.0, 1.0)
    r = p - q0 - t[None] * e
    return np.sqrt(np.sum(r * r, axis=0))


def _bands(d: np.ndarray, cutoff: float, band: int) -> list[tuple[int, int]]:
    out: set[tuple[int, int]] = set()
    m = d.shape[1]
    left = np.concatenate([np.full((d.shape[0], 1), np.inf), d[:, :-1]], axis=1)
    right = np.concatenate([d[:, 1:], np.full((d.shape[0], 1), np.inf)], axis=1)
    for i, j in zip(*np.nonzero((d <= left) & (d <= right) & (d - 1.0 < cutoff)),
                    strict=True):
        out.update((int(i), k) for k in range(max(0, j - band), min(m, j + band + 1)))
    return sorted(out)


def select_pairs_3d(sol: dict[str, Any], cutoff: float, band: int) -> Pairs3D:
    """The rows a state needs (module docstring)."""
    A, B = sol["A"], sol["B"]
    return Pairs3D(tuple(_bands(distance_table_3d(A, B), cutoff, band)),
                   tuple(_bands(distance_table_3d(B, A), cutoff, band)))


def _on_box(x: np.ndarray, lbx: np.ndarray, ubx: np.ndarray, trust: float) -> bool:
    free = ubx > lbx
    tight = 1e-6 * trust
    return bool(np.any(free & ((x - lbx < tight) | (ubx - x < tight))))


def _row_keys(pairs: Pairs3D) -> list[tuple[int, int, int]]:
    return [(0, i, j) for i, j in pairs.a_nodes] + [(1, i, j) for i, j in pairs.b_nodes]


def warm_multipliers(prob: Problem3D, x0: np.ndarray, prev: dict[str, Any]) -> np.ndarray:
    """``lam_g`` of ``prob`` at ``x0`` from a previous state's multipliers: the rows before
    the copies as they were (the same rows in every pair set), each contact row's by its
    pair (0 for a new row), the copies' from stationarity in the copied coordinates (no
    other term depends on them: ``lam_copy = -lam_row grad_Z row``)."""
    old: Problem3D = prev["problem"]
    lam_old = np.asarray(prev["lam_g"], dtype=float)
    head = prob.i_contact - prob.row_size * prob.n_rows
    lam = np.zeros(prob.n_g)
    lam[:head] = lam_old[:old.i_contact - old.row_size * old.n_rows]
    by_key = dict(zip(_row_keys(old.pairs), lam_old[old.i_contact:], strict=True))
    rows = np.array([by_key.get(k, 0.0) for k in _row_keys(prob.pairs)])
    lam[prob.i_contact:] = rows
    lam[head:prob.i_contact] = (-rows[:, None] * prob.row_gradients(x0)).ravel()
    return lam


def _solve_round(prob: Problem3D, args: dict, what: str, prev: dict | None
                 ) -> tuple[dict, dict, bool]:
    """One IPOPT solve: warm (primal-dual, small barrier) from ``prev``'s multipliers if
    given, cold if that fails or there is none. Returns the solution, its stats and whether
    a warm solve failed."""
    if prev is not None:
        warm = {**args, "lam_g0": warm_multipliers(prob, args["x0"], prev),
                "lam_x0": np.zeros_like(args["x0"])}
        try:
            sol, st = solve_checked(prob.solver(warm=True), warm, what)
            return sol, st, False
        except SolverError:
            pass
    sol, st = solve_checked(prob.solver(), args, what)
    return sol, st, prev is not None


def solve_3d(rods: Rods3D, start: dict[str, Any], f_z: float, fixed_h: float | None,
             trust: float, tol: float = 1e-9, max_iter: int = 3000,
             cache: dict | None = None, curve: bool = False,
             warm: dict[str, Any] | None = None) -> tuple[dict[str, Any], dict[str, Any]]:
    """Minimise from ``start`` (``A``, ``B``, ``h``) at the load ``f_z`` (or with ``h``
    fixed); returns the state (``sol``, ``x``, ``lam_g``, ``lam_x``, ``g``, ``problem``)
    and stats (iterations, rounds, IPOPT's return status, solve time, the box half-width
    ``trust``: the given one capped by :func:`window_trust`). ``warm``: a solved
    state near ``start`` (the polyline minimum for the curve rows) whose multipliers start
    the first solve; the later rounds start from the previous round's (a warm solve that
    fails is repeated cold). Raises :class:`SolverError` if IPOPT fails or the rows or the
    box do not settle."""
    cache = {} if cache is None else cache
    trust = min(trust, window_trust(rods))
    pairs = select_pairs_3d(start, **BUILD)
    nodes = {"A": start["A"], "B": start["B"], "h": start["h"]}
    iters, t, rounds, failed = 0, 0.0, 0, 0
    what = (f"elastic_clasp/nlp_3d at f_z = {f_z:g}" if fixed_h is None
            else f"elastic_clasp/nlp_3d at h = {fixed_h:g}")
    for rounds in range(1, _MAX_ROUNDS + 1):
        if (pairs, curve) not in cache:
            cache[pairs, curve] = Problem3D(rods, pairs, tol, max_iter, curve)
        prob = cache[pairs, curve]
        x_start = prob.pack(nodes)
        lbx, ubx, lbg, ubg = prob.bounds(x_start, trust, fixed_h)
        x0 = np.clip(x_start, lbx, ubx)
        sol, st, cold = _solve_round(prob, {"x0": x0, "p": f_z, "lbx": lbx, "ubx": ubx,
                                            "lbg": lbg, "ubg": ubg}, what, warm)
        iters += st["iterations"]
        t += st["solve_time_s"]
        failed += cold
        state = {"x": sol["x"], "lam_g": sol["lam_g"], "lam_x": sol["lam_x"], "g": sol["g"],
                 "sol": prob.unpack(sol["x"]), "problem": prob}
        need = select_pairs_3d(state["sol"], **NEED)
        boxed = _on_box(sol["x"], lbx, ubx, trust)
        if pairs.covers(need) and not boxed:
            return state, {"iterations": iters, "rounds": rounds, "solve_time_s": t,
                           "return_status": st["return_status"], "warm_failed": failed,
                           "trust": trust,
                           "n_variables": prob.n_x, "n_constraints": prob.n_g}
        pairs = pairs.union(select_pairs_3d(state["sol"], **BUILD))
        nodes, warm = state["sol"], state
    raise SolverError(f"{what}: the contact rows or the trust box did not settle in "
                      f"{_MAX_ROUNDS} rounds", Status.ACTIVE_SET_NOT_CONVERGED)


def contact_rows(state: dict[str, Any]) -> dict[str, np.ndarray]:
    """Per contact row: the node's rod (0: A, 1: B), node index, the partner segment, the
    projection parameter, the force (minus the multiplier) and the gap."""
    prob: Problem3D = state["problem"]
    sol = state["sol"]
    out: dict[str, list] = {"rod": [], "node": [], "seg": [], "t": []}
    for k, (P, Q, pairs) in enumerate(((sol["A"], sol["B"], prob.pairs.a_nodes),
                                       (sol["B"], sol["A"], prob.pairs.b_nodes))):
        if not pairs:
            continue
        i, j = (np.asarray(v, dtype=int) for v in zip(*pairs, strict=True))
        if prob.curve:
            Qe = extended(Q.T, np)
            _, t = point_curve_3d(P[i].T, *(Qe[:, j + d] for d in range(4)), lib=np)
        else:
            _, t = point_segment_3d(P[i].T, Q[j].T, Q[j + 1].T, lib=np)
        out["rod"] += [k] * len(i)
        out["node"] += list(i)
        out["seg"] += list(j)
        out["t"] += list(t)
    res = {key: np.asarray(v) for key, v in out.items()}
    res["force"] = -np.asarray(state["lam_g"][prob.i_contact:], dtype=float)
    res["gap"] = np.asarray(state["g"][prob.i_contact:], dtype=float)
    return res
