"""The start of the sliding clasp's solvers: the frictionless equilibrium of both rods.

1. A planar interlocked state: the ``elastic_clasp`` (method ``nlp`` through
   :func:`claspopt.api.solve`, another model's public entry point) with rod A clamped at the
   pulleys' guide points in the guides' direction, the wall distance ``h`` prescribed and a
   trial length ``l_A_start`` (default 20, the paper's l_A). Its half-rods are mirrored to
   whole rods (:func:`claspopt.elastic.nlp3d_start.mirror_planar`), A's strands shifted by
   ``x_A z / h`` (guides off centre), and resampled on the uniform meshes.
2. The frictionless equilibrium at the dead load ``t0`` by minimising the potential
   ``E(A, B, L) + c(t0) L`` (:mod:`claspopt.sliding_clasp.discrete`; ``c = t0 + t0^2/2`` is
   the work of the dead loads and the stored energy of the strands beyond the guides per
   reference length drawn in), subject to the node-to-segment gaps ``>= 0`` (rows windowed
   as in :mod:`claspopt.elastic.nlp3d_solver`, re-selected until they cover what the solution
   needs), inside a trust box of 0.5 D. The material length ``L`` of A is free.

The minimiser is a start, not an answer: method ``max_tension`` re-imposes the axial force
``t0`` at the guides through the discrete equilibrium itself.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from ..api import solve as api_solve
from ..elastic.nlp3d_model import Pairs3D
from ..elastic.nlp3d_solver import select_pairs_3d
from ..elastic.nlp3d_start import mirror_planar
from ..numerics.ipopt import ipopt_options, solve_checked
from ..result import SolverError, Status
from ..scene import Scene, load_scene
from .discrete import (
    Geometry,
    Symbols,
    energy,
    gather,
    gather_numeric,
    guide_potential,
    row_gaps,
)
from .spec import clamp_angle_B

__all__ = ["planar_start", "frictionless", "interior_pairs", "BUILD", "NEED", "TRUST"]

BUILD = {"cutoff": 0.4, "band": 4}
NEED = {"cutoff": 0.2, "band": 2}
TRUST = 0.5
_ROUNDS = 6


def interior_pairs(pairs: Pairs3D, geo: Geometry) -> Pairs3D:
    """The rows whose node is an interior node of its rod (the ends are held)."""
    nA, nB = geo.n
    return Pairs3D(tuple(r for r in pairs.a_nodes if 0 < r[0] < nA),
                   tuple(r for r in pairs.b_nodes if 0 < r[0] < nB))


def planar_start(scene: Scene, mesh: float) -> dict[str, Any]:
    """The mirrored planar ``elastic_clasp`` state (``A``, ``B``: nodes x 3 on the arrays'
    samples, ``s_A``, ``s_B``, ``L``)."""
    p = scene.params
    o = scene.method_options("max_tension")
    l_A = float(o["l_A_start"])
    d = {"model": "elastic_clasp", "method": "nlp", "effects": ["bending", "extensible"],
         "params": {"l_A": l_A, "w_A": p["w_A"], "l_B": p["l_B"], "w_B": p["w_B"],
                    "h": p["h"], "bending_ratio": p["bending_ratio"],
                    "clamp_angle_A_deg": p["guide_angle_A_deg"],
                    "clamp_angle_B_deg": clamp_angle_B(p),
                    "stiffness_ratio_B": p["stiffness_ratio_B"]},
         "options": {"nlp": {"mesh": mesh, "check_mesh": False, "branch_check": False}}}
    res = api_solve(load_scene(d))
    if not res.success:
        raise SolverError(f"sliding_clasp: the planar start (elastic_clasp at h = {p['h']:g}, "
                          f"l_A = {l_A:g}) failed: {res.message}", res.status)
    out = mirror_planar(res.arrays, res.values["h"])
    A = out["A"]  # guides off centre: shift the strands, not the contact (z <= 0)
    A[:, 0] += p["x_A"] * np.clip(A[:, 2] / p["h"], 0.0, 1.0)
    out["L"] = float(l_A)
    return out


def resample(start: dict[str, Any], geo: Geometry, L: float) -> dict[str, Any]:
    """``start``'s rods linearly interpolated in arc length onto ``geo``'s nodes."""
    out = {"L": float(L)}
    for rod, s_new, s_old in (("A", geo.s_A(L), start["s_A"] * L / start["L"]),
                              ("B", geo.s_B(), start["s_B"])):
        P = np.asarray(start[rod])
        out[rod] = np.column_stack([np.interp(s_new, s_old, P[:, c]) for c in range(3)])
    return out


class _Potential:
    """The frictionless potential's NLP for one row set."""

    def __init__(self, geo: Geometry, pairs: Pairs3D, tol: float, max_iter: int) -> None:
        sym = Symbols.make(geo)
        t0 = ca.SX.sym("t0")
        rows = len(pairs.a_nodes) + len(pairs.b_nodes)
        Z = ca.SX.sym("Z", 9, rows)
        x = ca.vertcat(sym.x, sym.L, ca.vec(Z), sym.ell)
        g = ca.vertcat(ca.vec(Z - gather(sym.A, sym.B, pairs)), sym.length_rows(geo),
                       row_gaps(Z)[0])
        self.i_gap = 9 * rows + geo.n[0]
        nlp = {"x": x, "p": t0, "f": energy(geo, sym) + guide_potential(t0) * sym.L, "g": g}
        self.solver = ca.nlpsol("sliding_start", "ipopt", nlp,
                                ipopt_options(tol=tol, max_iter=max_iter))
        self.n_g = int(g.numel())
        self.geo = geo


def bounds(geo: Geometry, x0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The trust box about ``x0`` (positions), the held ends, ``L`` within a factor 2, the
    copies unbounded."""
    nA, nB = geo.n
    lbx, ubx = x0 - TRUST, x0 + TRUST
    k = 3 * (nA + nB + 2)
    lbx[k + 1:], ubx[k + 1:] = -np.inf, np.inf
    lbx[k], ubx[k] = 0.5 * x0[k], 2.0 * x0[k]
    for off, n, ends in ((0, nA, geo.ends_A), (3 * (nA + 1), nB, geo.ends_B)):
        for node, pos in ((0, ends[0]), (n, ends[1])):
            j = off + 3 * node
            lbx[j:j + 3] = ubx[j:j + 3] = pos
    return lbx, ubx


def pack(state: dict[str, Any]) -> np.ndarray:
    """Positions (A, B node by node) and ``L``."""
    return np.concatenate([np.asarray(state["A"]).ravel(), np.asarray(state["B"]).ravel(),
                           [state["L"]]])


def unpack(geo: Geometry, x: np.ndarray) -> dict[str, Any]:
    """The inverse of :func:`pack` (extra entries after ``L`` are ignored)."""
    nA, nB = geo.n
    k = 3 * (nA + 1)
    return {"A": np.asarray(x[:k]).reshape(nA + 1, 3),
            "B": np.asarray(x[k:k + 3 * (nB + 1)]).reshape(nB + 1, 3),
            "L": float(x[k + 3 * (nB + 1)])}


def frictionless(geo: Geometry, state: dict[str, Any], t0: float, tol: float,
                 max_iter: int, cache: dict | None = None
                 ) -> tuple[dict[str, Any], Pairs3D, np.ndarray]:
    """Minimise the frictionless potential from ``state``; returns the state, its row set
    and the rows' contact forces (minus the multipliers). Raises :class:`SolverError`."""
    cache = {} if cache is None else cache
    pairs = interior_pairs(select_pairs_3d(state, **BUILD), geo)
    for _ in range(_ROUNDS):
        key = ("potential", pairs)
        if key not in cache:
            cache[key] = _Potential(geo, pairs, tol, max_iter)
        prob = cache[key]
        x0 = np.concatenate([pack(state),
                             gather_numeric(state["A"], state["B"], pairs).ravel(order="F"),
                             state["L"] * geo.frac_A])
        lbx, ubx = bounds(geo, x0)
        lbg, ubg = np.zeros(prob.n_g), np.zeros(prob.n_g)
        ubg[prob.i_gap:] = np.inf
        sol, _ = solve_checked(prob.solver, {"x0": x0, "p": t0, "lbx": lbx, "ubx": ubx,
                                             "lbg": lbg, "ubg": ubg},
                               f"sliding_clasp: frictionless start at t0 = {t0:g}")
        new = unpack(geo, sol["x"])
        k = 3 * sum(n + 1 for n in geo.n)
        free = (ubx > lbx)[:k]
        xs = sol["x"][:k]
        boxed = bool(np.any(free & ((xs - lbx[:k] < 1e-6) | (ubx[:k] - xs < 1e-6))))
        need = interior_pairs(select_pairs_3d(new, **NEED), geo)
        if pairs.covers(need) and not boxed:
            return new, pairs, -np.asarray(sol["lam_g"][prob.i_gap:], dtype=float)
        pairs = pairs.union(interior_pairs(select_pairs_3d(new, **BUILD), geo))
        state = new
    raise SolverError(f"sliding_clasp: the frictionless start's rows or trust box did not "
                      f"settle in {_ROUNDS} rounds", Status.ACTIVE_SET_NOT_CONVERGED)
