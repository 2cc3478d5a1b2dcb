"""Method ``max_tension``: maximise T1 over the rod's equilibria on the cylinder with friction
in the Coulomb cone, by CasADi + IPOPT (transcription in
:mod:`claspopt.elastic_capstan.transcription`).

The NLP is not told where the contact is, whether it is a point, two points or an arc, nor
that friction saturates. Strategy: one cold solve from the flexible-string capstan
(:func:`claspopt.elastic_capstan.problem.guess_path`), with the complementarity penalty weight
raised x10 (warm-started, at most 3 times) while ``max_k w_k gap_k`` exceeds its tolerance.
Every number of the scene is an NLP parameter, so one built problem serves a whole sweep
(:func:`sweep`, warm-started along the sweep).

Self-checks deciding ``success`` (:mod:`claspopt.elastic_capstan.results`): IPOPT converged;
complementarity residual; friction saturated (``v_k = -mu w_k``) wherever a contact force acts
(at maximal tension; not required for a prescribed-T1 finite rod); the contact forces are
nonnegative; and a second mesh (``n_intervals/2``) agrees on K within ``mesh_rtol``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable
from functools import lru_cache
from typing import Any

import casadi as ca
import numpy as np

from ..numerics.collocation import piecewise_interpolant, points_on_mesh
from ..numerics.ipopt import ipopt_options, solve_checked, warm_start_options
from ..result import Result, SolverError
from ..scene import Scene
from .problem import Problem, guess_path
from .results import (
    COMPLEMENTARITY_TOL,
    SATURATION_TOL,
    contact_points,
    contact_set,
    max_tension_result,
)
from .transcription import Transcription

__all__ = ["solve", "solve_problem", "sweep", "built", "COMPLEMENTARITY_TOL"]

_RAISES = 3

class _Built:
    """A transcription with its cold and warm IPOPT solvers (each built on first use)."""

    def __init__(self, n: int, d: int, extensible: bool, finite: bool, tol: float,
                 max_iter: int) -> None:
        self.tr = Transcription(n, d, extensible, finite)
        self.tol, self.max_iter = tol, max_iter
        self._solvers: dict[bool, ca.Function] = {}

    def solver(self, warm: bool) -> ca.Function:
        """The IPOPT ``nlpsol`` with cold or warm-start options."""
        if warm not in self._solvers:
            extra = warm_start_options(1e-8) if warm else {"mu_strategy": "adaptive"}
            opts = ipopt_options(tol=self.tol, max_iter=self.max_iter, **extra)
            self._solvers[warm] = ca.nlpsol("elastic_capstan", "ipopt", self.tr.nlp, opts)
        return self._solvers[warm]


@lru_cache(maxsize=8)
def built(n: int, d: int, extensible: bool, finite: bool, tol: float, max_iter: int) -> _Built:
    """A cached built problem (build once, solve many)."""
    return _Built(n, d, extensible, finite, tol, max_iter)

def _params(prob: Problem, rho: float, window: float, tangency: np.ndarray) -> list[float]:
    return [prob.t0, prob.wrap, prob.mu, prob.bending, prob.radius, rho, window,
            prob.t1 or 0.0, prob.length or 0.0, *tangency]


def point_nodes(tr: Transcription, sol: dict[str, Any], t0: float, gap_tol: float
                ) -> np.ndarray:
    """Weights 1 at the node nearest to each contact when the contact set has no arc (one or
    more isolated points, whose free-boundary condition is tangency), all 0 otherwise."""
    pts = contact_points(tr, sol)
    kind, clusters = contact_set(pts["s"], pts["force"], pts["gap"], t0, gap_tol,
                                 sol["S"] / tr.n_intervals)
    out = np.zeros(tr.n_intervals - 1)
    if kind in ("point", "two_points", "several_points"):
        nodes = tr.points(sol["S"], sol["sigma"])[0][1:-1]
        for c in clusters:
            centre = np.average(pts["s"][c], weights=pts["force"][c])
            out[int(np.argmin(np.abs(nodes - centre)))] = 1.0
    return out


def _pressure_to_nodes(tr: Transcription, sol: dict[str, Any], x: np.ndarray,
                       nodes: np.ndarray) -> np.ndarray:
    """``x`` with the line pressure (and its friction) lumped onto the nearest of the
    weighted ``nodes`` and then set to zero (the start of a point-contact re-solve)."""
    N = tr.n_intervals
    sm, sc = tr.points(sol["S"], sol["sigma"])
    length = sol["S"] * np.tile(tr.table.B, N) / N
    idx = np.nonzero(nodes > 0)[0]
    near = idx[np.argmin(np.abs(sc[:, None] - sm[1:-1][idx][None, :]), axis=1)]
    w, v = sol["w"].copy(), sol["v"].copy()
    np.add.at(w, near, sol["p"] * length)
    np.add.at(v, near, sol["f"] * length)
    zero = np.zeros_like(sol["p"])
    return tr.pack(sol["Xm"], sol["Xc"], {"w": w, "v": v, "p": zero, "f": zero}, sol["S"],
                   sol["T1"], sol["sigma"])


def initial_guess(tr: Transcription, prob: Problem, window: float) -> np.ndarray:
    """The flexible-string capstan sampled on the window (finite rod: centred on the arc)."""
    R, W = prob.radius, prob.wrap
    if prob.length is None:
        s_a, S = -R * math.tan(window), R * W + 2 * R * math.tan(window)
    else:
        s_a, S = R * W / 2 - prob.length / 2, prob.length
    sm, sc = tr.points(S)
    gm, gc = guess_path(prob, s_a + sm), guess_path(prob, s_a + sc)
    keys = ("x", "y", "theta", "m", "nx", "ny")
    Xm = np.array([gm[k] for k in keys])
    Xc = np.array([gc[k] for k in keys])
    p = np.where(gc["on"], gc["tension"] / R, 0.0)
    w = np.zeros(tr.n_intervals - 1)
    forces = {"w": w, "v": w, "p": p, "f": -prob.mu * p}
    t1 = prob.t1 if prob.t1 is not None else prob.t0 * math.exp(prob.mu * W)
    return tr.pack(Xm, Xc, forces, S, t1)

def refined_guess(fine: Transcription, coarse: Transcription, csol: dict[str, Any]
                  ) -> tuple[np.ndarray, np.ndarray]:
    """A first iterate on ``fine`` (twice the intervals of ``coarse``) from a coarse solution:
    its collocation polynomials at the fine points and its nodal forces spread over the fine
    nodes; and the coarse tangency weights carried over."""
    X = piecewise_interpolant(coarse.mesh, coarse.table.tau, csol["Xm"], csol["Xc"])
    tc = points_on_mesh(fine.mesh, fine.table.tau)
    point = csol["tangency"] > 0
    forces = {"p": np.zeros(tc.size), "f": np.zeros(tc.size)}
    for key in ("w", "v"):
        # a coarse node's force: half on the fine node there and a quarter on each fine
        # neighbour (a pressure stays a pressure: all on the node would leave every other
        # fine node empty, a local optimum that kept K at its coarse value); a point
        # contact's force stays on its node
        c = csol[key]
        spread = np.where(point, 0.0, c / 4)
        f = np.zeros(fine.n_intervals - 1)
        f[1::2] = np.where(point, c, c / 2)
        f[0::2] += np.r_[0.0, spread] + np.r_[spread, 0.0]
        forces[key] = f
    tangency = np.zeros(fine.n_intervals - 1)
    tangency[1::2] = csol["tangency"]
    x0 = fine.pack(X(fine.mesh), X(tc), forces, csol["S"], csol["T1"], csol["sigma"])
    return x0, tangency


def _point_mode_ok(tr: Transcription, prob: Problem, out: dict[str, Any]) -> bool:
    """Whether a point-contact solve is one: complementarity holds, friction is saturated at
    maximal tension, and the rod's curvature at the contact nodes is at most 1/R (a short
    arc taken for a point near the switch fails here)."""
    on = out["tangency"] > 0
    kappa = out["Xm"][3, 1:-1][on] / prob.bending
    w, v = out["w"], out["v"]
    sat = np.max(np.abs(v + prob.mu * w), initial=0.0) / max(np.max(w), 1e-300)
    return bool(out["complementarity"] <= COMPLEMENTARITY_TOL
                and (prob.t1 is not None or sat <= SATURATION_TOL)
                and np.all(kappa <= (1 + 1e-6) / prob.radius))


def _penalty_loop(b: _Built, prob: Problem, opts: dict[str, Any], args: dict[str, Any],
                  warm: bool, tangency: np.ndarray, points_allowed: bool
                  ) -> tuple[dict[str, Any], dict[str, Any]]:
    tr, window = b.tr, math.radians(opts["window_deg"])
    rho, iters, t_solve = float(opts["penalty"]), 0, 0.0
    pressure = tr.pressure_slice()
    for attempt in range(_RAISES + 2):
        if np.any(tangency > 0):  # point contacts: point forces at nodes, no line pressure
            args["lbx"][pressure] = args["ubx"][pressure] = 0.0
        args["p"] = _params(prob, rho, window, rho * tangency)
        sol, st = solve_checked(b.solver(warm), args,
                                f"elastic_capstan/max_tension at t0 = {prob.t0:g}")
        iters, t_solve = iters + st["iterations"], t_solve + st["solve_time_s"]
        gap, gap_c, resid = tr.gaps(sol["x"], args["p"])
        out = tr.unpack(sol["x"])
        out.update(gap=gap, gap_c=gap_c)
        points = point_nodes(tr, out, prob.t0, opts["gap_tol"]) if points_allowed else 0.0
        if np.any(points > tangency):  # a point contact appeared: impose its tangency
            tangency = np.maximum(tangency, points)
            # its pressure goes onto the node, and the active set changed: a cold re-solve
            args["x0"], warm = _pressure_to_nodes(tr, out, sol["x"], tangency), False
            continue
        if resid <= COMPLEMENTARITY_TOL or attempt >= _RAISES:
            break
        rho *= 10.0
        args.update(x0=sol["x"], lam_x0=sol["lam_x"], lam_g0=sol["lam_g"])
        warm = True
    out.update(x=sol["x"], lam_x=sol["lam_x"], lam_g=sol["lam_g"], tangency=tangency,
               complementarity=resid, rho=rho)
    stats = {"iterations": iters, "solve_time_s": t_solve, "return_status": st["return_status"],
             "penalty_final": rho, "tangency_nodes": int(np.sum(tangency > 0))}
    return out, stats


def solve_problem(b: _Built, prob: Problem, opts: dict[str, Any],
                  start: dict[str, Any] | None = None,
                  guess: tuple[np.ndarray, np.ndarray] | None = None
                  ) -> tuple[dict[str, Any], dict[str, Any]]:
    """Solve one problem (cold from the string guess or from ``guess`` = (x0, tangency
    weights), or warm from the primal-dual solution ``start``), imposing tangency at point
    contacts and raising the penalty while complementarity is violated. A point-contact
    solve that is not one (:func:`_point_mode_ok`) is redone from the string guess with the
    contact left to the line pressure. Returns the unpacked solution and stats."""
    tr, window = b.tr, math.radians(opts["window_deg"])

    def fresh() -> dict[str, Any]:
        lbx, ubx, lbg, ubg = tr.bounds(prob.length, prob.t1, opts["line_pressure"],
                                       prob.mu == 0.0)
        return {"lbx": lbx, "ubx": ubx, "lbg": lbg, "ubg": ubg}

    args, tangency, warm = fresh(), np.zeros(tr.n_intervals - 1), False
    if start is not None:
        args.update(x0=start["x"], lam_x0=start["lam_x"], lam_g0=start["lam_g"])
        warm, tangency = True, start["tangency"]
    elif guess is not None:
        args["x0"], tangency = guess
    else:
        args["x0"] = initial_guess(tr, prob, window)
    out, stats = _penalty_loop(b, prob, opts, args, warm, tangency, True)
    if np.any(out["tangency"] > 0) and not _point_mode_ok(tr, prob, out):
        args = fresh()
        args["x0"] = initial_guess(tr, prob, window)
        out, st2 = _penalty_loop(b, prob, opts, args, False, np.zeros_like(tangency), False)
        st2["iterations"] += stats["iterations"]
        stats = {**st2, "point_mode_rejected": True}
    return out, stats


def _mesh_pair(scene: Scene, prob: Problem, opts: dict[str, Any]
               ) -> tuple[dict, dict, tuple | None, float]:
    n, d = opts["n_intervals"], opts["degree"]
    t0 = time.perf_counter()
    fine = built(n, d, prob.extensible, prob.length is not None, opts["tol"], opts["max_iter"])
    t_build = time.perf_counter() - t0
    if not opts["mesh_check"]:
        sol, st = solve_problem(fine, prob, opts)
        return sol, st, None, t_build
    # coarse to fine: the half mesh first, its solution interpolated as the fine first iterate
    cb = built(n // 2, d, prob.extensible, prob.length is not None, opts["tol"],
               opts["max_iter"])
    csol, cst = solve_problem(cb, prob, opts)
    sol, st = solve_problem(fine, prob, opts, guess=refined_guess(fine.tr, cb.tr, csol))
    st["iterations_coarse"] = cst["iterations"]
    return sol, st, (cb.tr, csol), t_build

def solve(scene: Scene) -> Result:
    """Solve an ``elastic_capstan`` scene by maximal tension (or, for a finite rod with
    prescribed ``t1``, by the equilibrium with friction in the cone)."""
    t0 = time.perf_counter()
    opts = scene.method_options("max_tension")
    prob = Problem.from_params(scene.params, scene.effects)
    try:
        sol, st, coarse, t_build = _mesh_pair(scene, prob, opts)
    except SolverError as exc:
        raise SolverError(f"{exc}; the rod's equilibrium was not found from the string "
                          "guess", exc.status, exc.result) from exc
    b = built(opts["n_intervals"], opts["degree"], prob.extensible, prob.length is not None,
              opts["tol"], opts["max_iter"])
    res = max_tension_result(scene, prob, b.tr, sol, coarse, opts)
    res.stats.update(st)
    res.stats.update({"build_time_s": t_build, "n_variables": b.tr.n_x,
                      "n_constraints": b.tr.n_g, "wall_time_s": time.perf_counter() - t0})
    return res

def sweep(prob: Problem, t0s: Iterable[float], opts: dict[str, Any]
          ) -> list[tuple[dict[str, Any], dict[str, Any]]]:
    """Solve ``prob`` at each ``t0`` in turn, warm-started from the previous solution (a cold
    start again if a warm solve fails). Raises :class:`SolverError` if a cold start fails."""
    b = built(opts["n_intervals"], opts["degree"], prob.extensible, prob.length is not None,
              opts["tol"], opts["max_iter"])
    out: list[tuple[dict[str, Any], dict[str, Any]]] = []
    start = None
    for t in t0s:
        p = Problem(**{**prob.__dict__, "t0": float(t)})
        try:
            sol, st = solve_problem(b, p, opts, start)
        except SolverError:
            sol, st = solve_problem(b, p, opts, None)
        out.append((sol, st))
        start = sol
    return out

