"""Method ``shooting``: the arc BVP of SI Sec. 4.C solved by SciPy's ``solve_bvp``.

An independent cross-check of :mod:`claspopt.rod.collocation` (and the baseline of the
bench): same equations (:mod:`claspopt.rod.model`), but SciPy's 4th-order Lobatto IIIA
collocation with residual control and mesh adaptation instead of a fixed CasADi
transcription and IPOPT. Unknown parameters are ``s1``, ``n_y`` and the free one of
``c_z`` / ``f_z``. As for collocation, the scene's load is reached by continuation from
``start_f_z`` (NUMERICS.md: from high load down), each step started from the previous
solution.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.integrate import solve_bvp

from ..numerics.continuation import SolveAt, follow
from ..result import Result, SolverError, Status
from ..scene import Scene
from .loading import reach_scene_load
from .model import Geometry, Terms, arc_bc, free_rhs, string_guess
from .results import ArcSolution, arc_result

__all__ = ["BVPState", "bvp_solve", "solve", "continuation", "arc_solution"]


@dataclass
class BVPState:
    """A ``solve_bvp`` solution: mesh, states, and the scalar unknowns."""

    x: np.ndarray
    y: np.ndarray
    s1: float
    n_y: float
    f_z: float
    c_z: float
    sol: object
    nfev: int = 0
    n_nodes: int = 0


def _guess(geom: Geometry, f_z: float, terms: Terms) -> BVPState:
    tau = np.linspace(0.0, 1.0, 201)
    g = string_guess(geom, f_z, terms, tau)
    y = np.array([g["theta"], g["kappa"], g["y"], g["z"]])
    return BVPState(tau, y, g["s1"], g["n_y"], f_z, g["c_z"], None)


def bvp_solve(geom: Geometry, terms: Terms, load: float, mode: str, start: BVPState,
              tol: float = 1e-10, max_nodes: int = 100000) -> BVPState:
    """One ``solve_bvp`` solve of the arc BVP at ``f_z = load`` or ``c_z = load``."""
    prescribed_f = mode == "f_z"

    def unpack(p):
        s1, n_y, q = p
        return (s1, n_y, load, q) if prescribed_f else (s1, n_y, q, load)

    def fun(x, y, p):
        s1, n_y, f_z, _ = unpack(p)
        return np.array(free_rhs(y, s1, n_y, f_z, terms))

    def bc(ya, yb, p):
        s1, n_y, f_z, c_z = unpack(p)
        left = [ya[0] - geom.clamp_angle, ya[2] + geom.width / 2, ya[3]]
        return np.array(left + arc_bc(yb, s1, n_y, f_z, c_z, geom.length, terms))

    p0 = [start.s1, start.n_y, start.c_z if prescribed_f else start.f_z]
    sol = solve_bvp(fun, bc, start.x, start.y, p=p0, tol=tol, max_nodes=max_nodes,
                    bc_tol=tol)
    if sol.status != 0:
        raise SolverError(f"rod_on_cylinder/shooting: solve_bvp failed at {mode} = {load:g}: "
                          f"{sol.message}", Status.SOLVE_BVP_FAILED)
    s1, n_y, f_z, c_z = unpack(sol.p)
    return BVPState(sol.x, sol.y, float(s1), float(n_y), float(f_z), float(c_z), sol,
                    int(sol.niter), int(sol.x.size))


def solve_at(geom: Geometry, terms: Terms, mode: str, tol: float = 1e-10,
             max_nodes: int = 100000) -> SolveAt:
    """``(load, start) -> (state, stats)`` for :mod:`claspopt.numerics.continuation`:
    :func:`bvp_solve` from ``start`` (``None``: the string guess at that load)."""

    def at(load: float, start: BVPState | None) -> tuple[BVPState, dict[str, Any]]:
        if start is None:
            start = _guess(geom, load, terms)
        st = bvp_solve(geom, terms, load, mode, start, tol, max_nodes)
        return st, {"iterations": st.nfev}

    return at


def secant_state(older: BVPState, newer: BVPState, ratio: float) -> BVPState:
    """The secant predictor of a ``solve_bvp`` solution: on the newer mesh, states and
    parameters moved along the last step (the older solution evaluated on the newer mesh)."""
    y_old = older.sol.sol(newer.x)
    return BVPState(newer.x, newer.y + ratio * (newer.y - y_old),
                    newer.s1 + ratio * (newer.s1 - older.s1),
                    newer.n_y + ratio * (newer.n_y - older.n_y), newer.f_z,
                    newer.c_z + ratio * (newer.c_z - older.c_z), None)


def continuation(geom: Geometry, terms: Terms, loads, tol: float = 1e-10,
                 max_nodes: int = 100000, state: BVPState | None = None,
                 predictor: bool = True) -> list[BVPState]:
    """``solve_bvp`` along decreasing ``f_z`` loads, each started from the previous solution
    (mesh, states, parameters) moved by the same secant predictor in log-load as the
    collocation continuation (:func:`secant_state`); ``predictor=False``: the previous
    solution as it is."""
    return follow(solve_at(geom, terms, "f_z", tol, max_nodes), loads, state,
                  predict=secant_state if predictor else None).states


def arc_solution(geom: Geometry, terms: Terms, st: BVPState) -> ArcSolution:
    """The solution as an :class:`ArcSolution` (``solve_bvp``'s C1 cubic interpolant)."""
    return ArcSolution(geom=geom, terms=terms, s1=st.s1, n_y=st.n_y, f_z=st.f_z, c_z=st.c_z,
                       free=lambda tau: st.sol.sol(np.clip(tau, 0.0, 1.0)), nodes_tau=st.x)


def solve(scene: Scene) -> Result:
    """Solve a ``rod_on_cylinder`` scene with ``solve_bvp`` (arc contact assumed, checked)."""
    opts = scene.method_options("shooting")
    t0 = time.perf_counter()
    geom, terms = Geometry.from_params(scene.params), Terms.from_effects(scene.effects)
    tol, max_nodes = opts["tol"], opts["max_nodes"]
    trace = reach_scene_load(scene, opts,
                             lambda mode: solve_at(geom, terms, mode, tol, max_nodes),
                             lambda st: st.c_z, predict=secant_state)
    st = trace.state
    res = arc_result(scene, arc_solution(geom, terms, st), scene.params["n_points"])
    res.stats.update({"solves": trace.n_solves, "n_nodes": st.n_nodes,
                      "wall_time_s": time.perf_counter() - t0})
    return res
