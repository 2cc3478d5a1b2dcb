"""Method ``collocation``: the paper's free-boundary arc BVP (SI Sec. 4.C) by direct
collocation, solved by IPOPT.

The free part ``0 < s < s1`` is mapped to ``tau in [0, 1]`` (``s = s1 tau``, the touch-down
arc length ``s1`` is an unknown) on a Chebyshev-graded mesh (boundary layers at both ends,
SI Sec. 4.B) and transcribed with the shared collocation kit (:mod:`claspopt.numerics.collocation`:
CasADi's ``collocation_points`` / ``collocation_coeff``).
Gauss-Legendre collocation of degree d is superconvergent at the mesh points: the states at
``tau = 1`` and hence the parameters ``s1``, ``n_y``, ``c_z`` and the opening angle converge
like ``h^(2d)`` (Radau: ``h^(2d-1)``).

Build once, solve many: rod length, width, clamp angle and the load are NLP parameters
``p = (L, w, theta_c, load, mode)`` where ``mode = 0`` prescribes ``f_z = load`` and
``mode = 1`` prescribes ``c_z = load``; a built problem is cached and reused, and
continuation (:mod:`claspopt.numerics.continuation`, secant predictor in log-load) warm-starts
it (:func:`claspopt.numerics.ipopt.warm_start_options`); from a predictor a Newton solve of the
square system (CasADi ``rootfinder``) usually replaces IPOPT.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import casadi as ca
import numpy as np

from ..numerics.collocation import (
    Table,
    chebyshev_graded_mesh,
    collocation_residuals,
    end_value,
    interval_quadrature,
    piecewise_interpolant,
    points_on_mesh,
    table,
)
from ..numerics.continuation import (
    SolveAt,
    follow,
    load_path,
    log_secant_ratio,
    secant_primal,
    secant_ratio,
    warm_start,
)
from ..numerics.ipopt import ipopt_options, solve_checked, warm_start_options
from ..result import Result, SolverError, Status
from ..scene import Scene
from .loading import reach_scene_load
from .model import Geometry, Terms, arc_bc, free_rhs, string_guess
from .results import ArcSolution, arc_result

__all__ = ["ArcCollocation", "solve", "graded_mesh", "built", "continue_to", "block_curve",
           "load_path", "secant_ratio"]

NX = 4  # theta, kappa, y, z

#: the Chebyshev-graded mesh on [0, 1] (refined at both ends, where the layers are); the
#: name is kept for compatibility
graded_mesh = chebyshev_graded_mesh


@dataclass
class ArcCollocation:
    """A built collocation NLP of the arc BVP, reusable for any rod and load."""

    n_intervals: int
    degree: int
    scheme: str
    terms: Terms
    tol: float = 1e-12
    max_iter: int = 500
    newton: bool = True
    mesh: np.ndarray = field(init=False)
    table: Table = field(init=False)
    tau_c: np.ndarray = field(init=False)
    nlp: dict = field(init=False)
    last: dict | None = field(default=None, init=False)

    def __post_init__(self) -> None:
        self.mesh = chebyshev_graded_mesh(self.n_intervals)
        self.table = table(self.degree, self.scheme)
        self.tau_c = self.table.tau
        s1, n_y, f_z, c_z = (ca.SX.sym(k) for k in ("s1", "n_y", "f_z", "c_z"))
        P = ca.SX.sym("p", 5)  # L, w, theta_c, load, mode
        L, w, thc, load, mode = (P[i] for i in range(5))
        N = self.n_intervals
        Xm = ca.SX.sym("Xm", NX, N + 1)  # mesh points
        Xc = ca.SX.sym("Xc", NX, N * self.degree)  # collocation points
        g = self._free_part(Xm, Xc, s1, n_y, f_z)
        x0 = Xm[:, 0]
        g.append(ca.vertcat(x0[0] - thc, x0[2] + w / 2, x0[3]))  # SI eq:BC_*_free, left
        g.append(ca.vertcat(*arc_bc(Xm[:, N], s1, n_y, f_z, c_z, L, self.terms, ca)))
        g.append((1 - mode) * (f_z - load) + mode * (c_z - load))
        x = ca.vertcat(ca.vec(Xm), ca.vec(Xc), s1, n_y, f_z, c_z)
        self.nlp = {"x": x, "p": P, "f": 0, "g": ca.vertcat(*g)}
        self.n_x, self.n_g = x.numel(), self.nlp["g"].numel()
        self._solvers: dict[Any, ca.Function] = {}

    def _free_part(self, Xm: ca.SX, Xc: ca.SX, s1: ca.SX, n_y: ca.SX, f_z: ca.SX) -> list:
        """Collocation equations and continuity of SI eq:theta..eq:u2 on every interval."""
        d, tab, g = self.degree, self.table, []
        for k in range(self.n_intervals):
            h = float(self.mesh[k + 1] - self.mesh[k])
            Z = ca.horzcat(Xm[:, k], Xc[:, k * d:(k + 1) * d])
            rates = [ca.vertcat(*free_rhs(Xc[:, k * d + j], s1, n_y, f_z, self.terms, ca))
                     for j in range(d)]
            g += collocation_residuals(Z, h, rates, tab)
            g.append(end_value(Z, tab) - Xm[:, k + 1])  # continuity
        return g

    def block_solver(self, k: int) -> ca.Function:
        """IPOPT ``nlpsol`` of ``k`` independent copies of the BVP with loads
        ``p = (L, w, theta_c, f_z1, ..., f_zk)`` (warm-start options), built on first use.
        One IPOPT call then advances the continuation by ``k`` loads, which amortises the
        per-iteration overhead of IPOPT on these small systems."""
        key = ("block", k)
        if key not in self._solvers:
            g1 = ca.Function("g1", [self.nlp["x"], self.nlp["p"]], [self.nlp["g"]])
            X = ca.SX.sym("X", self.n_x, k)
            P = ca.SX.sym("P", 3 + k)
            gs = [g1(X[:, i], ca.vertcat(P[0], P[1], P[2], P[3 + i], 0)) for i in range(k)]
            nlp = {"x": ca.vec(X), "p": P, "f": 0, "g": ca.vertcat(*gs)}
            opts = ipopt_options(tol=self.tol, max_iter=self.max_iter, **warm_start_options())
            self._solvers[key] = ca.nlpsol(f"rod_arc_colloc_x{k}", "ipopt", nlp, opts)
        return self._solvers[key]

    def rootfinder(self) -> ca.Function:
        """Newton's method (CasADi ``rootfinder``, sparse LU) on the square collocation system
        g(x; p) = 0, built on first use. The NLP has no objective and as many equations as
        unknowns, so from a good predictor a few Newton steps solve it, without IPOPT's
        per-iteration overhead; its multipliers vanish at the solution."""
        if "newton" not in self._solvers:
            x, P = self.nlp["x"], self.nlp["p"]
            g = ca.Function("g", [x, P], [self.nlp["g"]])
            self._solvers["newton"] = ca.rootfinder(
                "rod_arc_newton", "newton", g,
                {"abstol": 1e-12, "abstolStep": 1e-14, "max_iter": 20,
                 "error_on_fail": False, "linear_solver": "csparse"})
        return self._solvers["newton"]

    def solver(self, warm: bool) -> ca.Function:
        """The IPOPT ``nlpsol`` (cold or warm-start options), built on first use."""
        if warm not in self._solvers:
            extra = warm_start_options() if warm else {}
            opts = ipopt_options(tol=self.tol, max_iter=self.max_iter, **extra)
            self._solvers[warm] = ca.nlpsol("rod_arc_colloc", "ipopt", self.nlp, opts)
        return self._solvers[warm]

    # -- packing ---------------------------------------------------------------------------
    def tau_all(self) -> np.ndarray:
        """Mesh and collocation points in increasing order (the order of :meth:`states`);
        computed once per built problem."""
        if "tau_all" not in self._solvers:
            self._solvers["tau_all"] = self._tau_all()
        return self._solvers["tau_all"]

    def _tau_all(self) -> np.ndarray:
        h = np.diff(self.mesh)
        pts = [self.mesh[:1]]
        for k in range(self.n_intervals):
            inner = self.mesh[k] + h[k] * self.tau_c
            pts.append(inner[inner < self.mesh[k + 1] - 1e-15])
            pts.append(self.mesh[k + 1:k + 2])
        return np.concatenate(pts)

    def pack(self, tau: np.ndarray, X: np.ndarray, s1: float, n_y: float, f_z: float,
             c_z: float) -> np.ndarray:
        """Decision vector from states ``X`` (4 x len(tau)) given on any grid ``tau``."""
        N, d = self.n_intervals, self.degree
        Xm = np.array([np.interp(self.mesh, tau, X[i]) for i in range(NX)])
        tc = points_on_mesh(self.mesh, self.tau_c)
        Xc = np.array([np.interp(tc, tau, X[i]) for i in range(NX)])
        assert Xc.shape[1] == N * d
        return np.concatenate([Xm.ravel(order="F"), Xc.ravel(order="F"),
                               [s1, n_y, f_z, c_z]])

    def unpack(self, x: np.ndarray) -> dict[str, Any]:
        """Split a decision vector into mesh/collocation states and the scalar unknowns."""
        N, d = self.n_intervals, self.degree
        nm = NX * (N + 1)
        Xm = x[:nm].reshape((NX, N + 1), order="F")
        Xc = x[nm:nm + NX * N * d].reshape((NX, N * d), order="F")
        s1, n_y, f_z, c_z = x[-4:]
        return {"Xm": Xm, "Xc": Xc, "s1": float(s1), "n_y": float(n_y), "f_z": float(f_z),
                "c_z": float(c_z)}

    # -- solving ---------------------------------------------------------------------------
    def guess(self, geom: Geometry, f_z: float) -> np.ndarray:
        """First iterate at load ``f_z`` from :func:`string_guess`."""
        tau = np.linspace(0.0, 1.0, 801)
        gs = string_guess(geom, f_z, self.terms, tau)
        X = np.array([gs["theta"], gs["kappa"], gs["y"], gs["z"]])
        return self.pack(tau, X, gs["s1"], gs["n_y"], gs["f_z"], gs["c_z"])

    def bounds(self, geom: Geometry) -> tuple[np.ndarray, np.ndarray]:
        """Bounds of the decision vector: only ``0 < s1 <= L`` (a negative ``alpha`` is
        allowed, and reported as inadmissible)."""
        lbx, ubx = np.full(self.n_x, -np.inf), np.full(self.n_x, np.inf)
        lbx[-4], ubx[-4] = 1e-6, geom.length
        return lbx, ubx

    def solve(self, geom: Geometry, load: float, mode: str = "f_z",
              x0: np.ndarray | None = None, lam_x0: np.ndarray | None = None,
              lam_g0: np.ndarray | None = None) -> tuple[dict[str, Any], dict[str, Any]]:
        """Solve the arc BVP for one load; warm-start when ``x0`` is given.

        Returns the unpacked solution and IPOPT stats; raises :class:`SolverError` when
        IPOPT fails.
        """
        if x0 is None:
            if mode != "f_z":
                raise SolverError("a c_z-prescribed solve needs an initial iterate",
                                  Status.NO_INITIAL_ITERATE)
            x0 = self.guess(geom, load)
        p = [geom.length, geom.width, geom.clamp_angle, load, 1.0 if mode == "c_z" else 0.0]
        lbx, ubx = self.bounds(geom)
        args = {"x0": x0, "p": p, "lbg": 0.0, "ubg": 0.0, "lbx": lbx, "ubx": ubx}
        warm = lam_x0 is not None and lam_g0 is not None
        if warm and self.newton:
            out = self._newton(x0, p, geom)
            if out is not None:
                return out
        if warm:
            args.update(lam_x0=lam_x0, lam_g0=lam_g0)
        sol, stats = solve_checked(self.solver(warm), args,
                                   f"rod_on_cylinder/collocation at {mode} = {load:g}")
        self.last = sol
        out = self.unpack(sol["x"])
        out["x"], out["lam_x"], out["lam_g"] = sol["x"], sol["lam_x"], sol["lam_g"]
        return out, stats

    def _newton(self, x0: np.ndarray, p: list, geom: Geometry
                ) -> tuple[dict[str, Any], dict[str, Any]] | None:
        """A Newton solve from the predictor ``x0``; ``None`` (fall back to IPOPT) unless it
        converges to a finite point with 0 < s1 <= L and residual below the tolerance."""
        t0 = time.perf_counter()
        rf = self.rootfinder()
        x = np.asarray(rf(x0, p), dtype=float).ravel()
        st = rf.stats()
        ok = bool(st.get("success")) and np.all(np.isfinite(x)) and 0 < x[-4] <= geom.length
        if not ok:
            return None
        out = self.unpack(x)
        out["x"], out["lam_x"], out["lam_g"] = x, np.zeros(self.n_x), np.zeros(self.n_g)
        stats = {"return_status": "Newton converged", "iterations": int(st.get("iter_count", -1)),
                 "solve_time_s": time.perf_counter() - t0, "success": True}
        return out, stats

    def arc_solution(self, geom: Geometry, sol: dict[str, Any]) -> ArcSolution:
        """The solution as an :class:`ArcSolution` with a piecewise-polynomial interpolant."""
        return ArcSolution(geom=geom, terms=self.terms, s1=sol["s1"], n_y=sol["n_y"],
                           f_z=sol["f_z"], c_z=sol["c_z"], free=self._interpolant(sol),
                           nodes_tau=self.tau_all(), quad=self._free_quadrature(sol),
                           end=sol["Xm"][:, -1])

    def _interpolant(self, sol: dict[str, Any]) -> Callable[[np.ndarray], np.ndarray]:
        """The collocation polynomials as ``tau -> X``, built on first call: a curve that
        only reads ``phi`` (issue 12: two thirds of the curve's time) never builds them."""
        built: list = []

        def free(tau: np.ndarray) -> np.ndarray:
            if not built:
                built.append(piecewise_interpolant(self.mesh, self.tau_c, sol["Xm"], sol["Xc"]))
            return built[0](tau)

        return free

    def _free_quadrature(self, sol: dict[str, Any]):
        """``integrand -> integral over the free part in s`` with the collocation weights."""
        N, d = self.n_intervals, self.degree
        h = np.diff(self.mesh)
        Xc, s1 = sol["Xc"], sol["s1"]

        def integrate(fun) -> float:
            vals = fun(Xc).reshape(N, d)
            return float(s1 * sum(interval_quadrature(h[k], vals[k], self.table)
                                  for k in range(N)))

        return integrate

    def solve_at(self, geom: Geometry, mode: str = "f_z") -> SolveAt:
        """``(load, start) -> (solution, stats)`` for :mod:`claspopt.numerics.continuation`:
        :meth:`solve` warm-started from ``start`` (a solution, or a predicted one)."""
        return lambda load, start: self.solve(geom, load, mode, **warm_start(start))


@lru_cache(maxsize=32)
def built(n_intervals: int, degree: int, scheme: str, extensible: bool, tol: float,
          max_iter: int) -> ArcCollocation:
    """A cached :class:`ArcCollocation` (build once, solve many)."""
    return ArcCollocation(n_intervals, degree, scheme, Terms(extensible), tol, max_iter)


def continue_to(col: ArcCollocation, geom: Geometry, loads: np.ndarray, mode: str = "f_z",
                state: dict | None = None) -> tuple[list[dict], list[dict]]:
    """Solve along ``loads`` warm-starting each solve from the previous one; the primal
    starting point is the secant predictor through the two previous solutions (linear in
    log-load), the duals are the previous ones."""
    trace = follow(col.solve_at(geom, mode), loads, state, predict=secant_primal)
    return trace.states, trace.stats


def block_curve(col: ArcCollocation, geom: Geometry, loads: np.ndarray, block: int = 10,
                ) -> tuple[list[dict], list[dict]]:
    """Continuation in ``f_z`` along ``loads`` in blocks of ``block`` loads per IPOPT call.

    The first two loads are solved one by one (:func:`continue_to`); every block is then
    started from the secant predictor (linear in log-load) through the two latest solutions
    and the latest duals. If a block fails, the rest of the curve is done load by load.
    Returns per-load solutions (``x``, ``lam_g`` and the unpacked unknowns) and IPOPT stats.
    """
    loads = np.asarray(loads, dtype=float)
    m = loads.size
    if m <= 2 + block:
        return continue_to(col, geom, loads)
    sols, stats = continue_to(col, geom, loads[:2])
    solver = col.block_solver(block)
    lbx, ubx = col.bounds(geom)
    while len(sols) < m:
        idx = np.arange(len(sols), len(sols) + block)
        idx = idx if idx[-1] < m else np.arange(m - block, m)
        a, b = sols[-2]["x"], sols[-1]["x"]
        qa, qb = loads[len(sols) - 2], loads[len(sols) - 1]
        x0 = np.concatenate([b + log_secant_ratio(qa, qb, loads[j]) * (b - a) for j in idx])
        args = {"x0": x0, "lam_g0": np.tile(sols[-1]["lam_g"], block),
                "lam_x0": np.zeros_like(x0),
                "p": [geom.length, geom.width, geom.clamp_angle, *loads[idx]],
                "lbg": 0.0, "ubg": 0.0, "lbx": np.tile(lbx, block), "ubx": np.tile(ubx, block)}
        try:
            sol, st = solve_checked(solver, args, f"rod_on_cylinder/collocation block "
                                                  f"f_z = {loads[idx[0]]:g}..{loads[idx[-1]]:g}")
        except SolverError:
            rest, rst = continue_to(col, geom, loads[len(sols):], state=sols[-1])
            return sols + rest, stats + rst
        X = sol["x"].reshape((block, col.n_x))
        L = sol["lam_g"].reshape((block, col.n_g))
        for i, j in enumerate(idx):
            if j >= len(sols):
                out = col.unpack(X[i])
                out.update(x=X[i], lam_x=np.zeros(col.n_x), lam_g=L[i])
                sols.append(out)
                stats.append(st)
    return sols, stats


def solve(scene: Scene) -> Result:
    """Solve a ``rod_on_cylinder`` scene by collocation of the arc BVP (SI Sec. 4.C).

    The scene's load is reached by continuation (:func:`claspopt.rod.loading.reach_scene_load`,
    secant predictor along the load path). The result is checked for admissibility (SI Sec.
    4.C assumes one contact arc); an inadmissible arc solution has ``success=False`` and a
    message naming the failed condition.
    """
    opts = scene.method_options("collocation")
    t0 = time.perf_counter()
    terms = Terms.from_effects(scene.effects)
    col = built(opts["n_intervals"], opts["degree"], opts["scheme"], terms.extensible,
                opts["tol"], opts["max_iter"])
    t_build = time.perf_counter() - t0
    geom = Geometry.from_params(scene.params)
    try:
        trace = reach_scene_load(scene, opts, lambda mode: col.solve_at(geom, mode),
                                 lambda sol: sol["c_z"], predict=secant_primal)
    except SolverError as exc:
        raise SolverError(
            f"{exc} -- the arc branch of SI Sec. 4.C was lost on the way to the scene's load, "
            "which happens where the contact is not one arc (point or two-point contact): "
            'use method = "complementarity"', exc.status, exc.result) from exc
    res = arc_result(scene, col.arc_solution(geom, trace.state), scene.params["n_points"])
    res.stats.update({"iterations": trace.sum("iterations"), "solves": trace.n_solves,
                      "return_status": trace.stats[-1]["return_status"]})
    res.stats.update({"build_time_s": t_build, "n_variables": col.n_x,
                      "n_constraints": col.n_g, "wall_time_s": time.perf_counter() - t0})
    return res
