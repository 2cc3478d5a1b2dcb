"""Method ``collocation``: the paper's free-boundary arc BVP (SI Sec. 4.C) by direct
collocation, solved by IPOPT.

The free part ``0 < s < s1`` is mapped to ``tau in [0, 1]`` (``s = s1 tau``, the touch-down
arc length ``s1`` is an unknown) on a Chebyshev-graded mesh (boundary layers at both ends,
SI Sec. 4.B) and transcribed with CasADi's ``collocation_points`` / ``collocation_coeff``.
Gauss-Legendre collocation of degree d is superconvergent at the mesh points: the states at
``tau = 1`` and hence the parameters ``s1``, ``n_y``, ``c_z`` and the opening angle converge
like ``h^(2d)`` (Radau: ``h^(2d-1)``).

Build once, solve many: rod length, width, clamp angle and the load are NLP parameters
``p = (L, w, theta_c, load, mode)`` where ``mode = 0`` prescribes ``f_z = load`` and
``mode = 1`` prescribes ``c_z = load``; a built problem is cached and reused, and
continuation warm-starts it (:func:`claspopt.numerics.ipopt.warm_start_options`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import casadi as ca
import numpy as np
from scipy.interpolate import BarycentricInterpolator

from ..numerics.ipopt import ipopt_options, solve_checked, warm_start_options
from ..result import Result, SolverError, Status
from ..scene import Scene
from .model import Geometry, Terms, arc_bc, free_rhs, string_guess
from .results import ArcSolution, arc_result

__all__ = ["ArcCollocation", "solve", "graded_mesh"]

NX = 4  # theta, kappa, y, z


def graded_mesh(n: int) -> np.ndarray:
    """Chebyshev-graded mesh on [0, 1], refined at both ends where the layers are."""
    return 0.5 * (1 - np.cos(np.pi * np.arange(n + 1) / n))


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
    tau_c: np.ndarray = field(init=False)
    nlp: dict = field(init=False)
    last: dict | None = field(default=None, init=False)

    def __post_init__(self) -> None:
        self.mesh = graded_mesh(self.n_intervals)
        d = self.degree
        self.tau_c = np.array(ca.collocation_points(d, self.scheme))
        C, D, B = ca.collocation_coeff(self.tau_c.tolist())
        self._quad = np.array(B).ravel()
        s1, n_y, f_z, c_z = (ca.SX.sym(k) for k in ("s1", "n_y", "f_z", "c_z"))
        P = ca.SX.sym("p", 5)  # L, w, theta_c, load, mode
        L, w, thc, load, mode = (P[i] for i in range(5))
        N = self.n_intervals
        Xm = ca.SX.sym("Xm", NX, N + 1)  # mesh points
        Xc = ca.SX.sym("Xc", NX, N * d)  # collocation points
        g = []
        for k in range(N):
            h = float(self.mesh[k + 1] - self.mesh[k])
            Z = ca.horzcat(Xm[:, k], Xc[:, k * d:(k + 1) * d])
            dZ = Z @ C
            for j in range(d):
                f = ca.vertcat(*free_rhs(Xc[:, k * d + j], s1, n_y, f_z, self.terms, ca))
                g.append(dZ[:, j] - h * f)
            g.append(Z @ D - Xm[:, k + 1])  # continuity
        x0 = Xm[:, 0]
        g.append(ca.vertcat(x0[0] - thc, x0[2] + w / 2, x0[3]))  # SI eq:BC_*_free, left
        g.append(ca.vertcat(*arc_bc(Xm[:, N], s1, n_y, f_z, c_z, L, self.terms, ca)))
        g.append((1 - mode) * (f_z - load) + mode * (c_z - load))
        x = ca.vertcat(ca.vec(Xm), ca.vec(Xc), s1, n_y, f_z, c_z)
        self.nlp = {"x": x, "p": P, "f": 0, "g": ca.vertcat(*g)}
        self.n_x, self.n_g = x.numel(), self.nlp["g"].numel()
        self._solvers: dict[Any, ca.Function] = {}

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
        """Mesh and collocation points in increasing order (the order of :meth:`states`)."""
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
        tc = (self.mesh[:-1, None] + np.diff(self.mesh)[:, None] * self.tau_c[None, :]).ravel()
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
        lbx = np.full(self.n_x, -np.inf)
        ubx = np.full(self.n_x, np.inf)
        lbx[-4] = 1e-6  # s1 > 0
        ubx[-4] = geom.length  # alpha may become negative: reported as inadmissible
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
                           nodes_tau=self.tau_all(), quad=self._free_quadrature(sol))

    def _interpolant(self, sol: dict[str, Any]):
        N, d = self.n_intervals, self.degree
        mesh, Xm, Xc = self.mesh, sol["Xm"], sol["Xc"]
        pieces = []
        for k in range(N):
            h = mesh[k + 1] - mesh[k]
            t = np.concatenate([[0.0], self.tau_c])
            Z = np.concatenate([Xm[:, k:k + 1], Xc[:, k * d:(k + 1) * d]], axis=1)
            pieces.append(BarycentricInterpolator(mesh[k] + h * t, Z.T))

        def free(tau: np.ndarray) -> np.ndarray:
            tau = np.atleast_1d(np.asarray(tau, dtype=float))
            k = np.clip(np.searchsorted(mesh, tau, side="right") - 1, 0, N - 1)
            out = np.empty((NX, tau.size))
            for i in np.unique(k):
                m = k == i
                out[:, m] = pieces[i](tau[m]).T
            out[:, tau >= 1.0] = Xm[:, -1:]
            return out

        return free

    def _free_quadrature(self, sol: dict[str, Any]):
        """``integrand -> integral over the free part in s`` with the collocation weights."""
        N, d = self.n_intervals, self.degree
        h = np.diff(self.mesh)
        Xc, s1 = sol["Xc"], sol["s1"]

        def integrate(fun) -> float:
            vals = fun(Xc).reshape(N, d)
            return float(s1 * np.sum(h[:, None] * self._quad[None, :] * vals))

        return integrate


@lru_cache(maxsize=32)
def built(n_intervals: int, degree: int, scheme: str, extensible: bool, tol: float,
          max_iter: int) -> ArcCollocation:
    """A cached :class:`ArcCollocation` (build once, solve many)."""
    return ArcCollocation(n_intervals, degree, scheme, Terms(extensible), tol, max_iter)


def load_path(target: float, start: float, steps: int) -> np.ndarray:
    """Geometric load steps from ``start`` to ``target`` (both included)."""
    if steps <= 0 or math.isclose(target, start):
        return np.array([target])
    return np.geomspace(start, target, steps + 1)


def secant_ratio(loads: np.ndarray, k: int) -> float:
    """Step ratio of the secant predictor in log-load between steps k-1 -> k -> k+1."""
    a, b, c = (math.log(abs(float(loads[i]))) for i in (k - 1, k, k + 1))
    return (c - b) / (b - a) if b != a else 0.0


def continue_to(col: ArcCollocation, geom: Geometry, loads: np.ndarray, mode: str = "f_z",
                state: dict | None = None) -> tuple[list[dict], list[dict]]:
    """Solve along ``loads`` warm-starting each solve from the previous one; the primal
    starting point is the secant predictor through the two previous solutions (linear in
    log-load), the duals are the previous ones."""
    loads = np.asarray(loads, dtype=float)
    sols: list[dict] = []
    stats: list[dict] = []
    for k, q in enumerate(loads):
        kw = {}
        if state is not None:
            x0 = state["x"]
            if len(sols) >= 2:
                x0 = x0 + secant_ratio(loads, k - 1) * (x0 - sols[-2]["x"])
            kw = {"x0": x0, "lam_x0": state["lam_x"], "lam_g0": state["lam_g"]}
        state, st = col.solve(geom, float(q), mode, **kw)
        sols.append(state)
        stats.append(st)
    return sols, stats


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
    logq = np.log(loads)
    solver = col.block_solver(block)
    lbx, ubx = np.full(col.n_x, -np.inf), np.full(col.n_x, np.inf)
    lbx[-4], ubx[-4] = 1e-6, geom.length
    while len(sols) < m:
        idx = np.arange(len(sols), len(sols) + block)
        idx = idx if idx[-1] < m else np.arange(m - block, m)
        a, b = sols[-2]["x"], sols[-1]["x"]
        la, lb = logq[len(sols) - 2], logq[len(sols) - 1]
        x0 = np.concatenate([b + (logq[j] - lb) / (lb - la) * (b - a) for j in idx])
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


def solve_scene_state(scene: Scene, col: ArcCollocation, opts: dict) -> tuple[dict, dict]:
    """Reach the scene's load from the string guess at ``start_f_z`` by continuation."""
    p, geom = scene.params, Geometry.from_params(scene.params)
    start, steps = opts["start_f_z"], opts["continuation_steps"]
    iters = 0
    if p["f_z"] is not None:
        sols, st = continue_to(col, geom, load_path(p["f_z"], max(start, p["f_z"]) if steps
                                                    else p["f_z"], steps))
        iters = sum(s["iterations"] for s in st)
        return sols[-1], {"iterations": iters, "solves": len(st),
                          "return_status": st[-1]["return_status"]}
    # c_z prescribed: follow f_z down (or up) until c_z is bracketed, then switch the mode
    target = p["c_z"]
    state, st = col.solve(geom, start, "f_z")
    n_solves, iters = 1, st["iterations"]
    q = start
    going_down = state["c_z"] > target
    for _ in range(200):
        if (state["c_z"] > target) != going_down:
            break
        q = q / 1.5 if going_down else q * 1.5
        if q < 1e-7 or q > 1e4:
            raise SolverError(f"c_z = {target:g} is not reached by the arc branch for "
                              f"f_z in [1e-7, 1e4]", Status.LOAD_OUT_OF_RANGE)
        state, st = col.solve(geom, q, "f_z", state["x"], state["lam_x"], state["lam_g"])
        n_solves, iters = n_solves + 1, iters + st["iterations"]
    state, st = col.solve(geom, target, "c_z", state["x"], state["lam_x"], state["lam_g"])
    return state, {"iterations": iters + st["iterations"], "solves": n_solves + 1,
                   "return_status": st["return_status"]}


def solve(scene: Scene) -> Result:
    """Solve a ``rod_on_cylinder`` scene by collocation of the arc BVP (SI Sec. 4.C).

    The result is checked for admissibility (SI Sec. 4.C assumes one contact arc); an
    inadmissible arc solution has ``success=False`` and a message naming the failed condition.
    """
    opts = scene.method_options("collocation")
    t0 = time.perf_counter()
    terms = Terms.from_effects(scene.effects)
    col = built(opts["n_intervals"], opts["degree"], opts["scheme"], terms.extensible,
                opts["tol"], opts["max_iter"])
    t_build = time.perf_counter() - t0
    try:
        state, st = solve_scene_state(scene, col, opts)
    except SolverError as exc:
        raise SolverError(
            f"{exc} -- the arc branch of SI Sec. 4.C was lost on the way to the scene's load, "
            "which happens where the contact is not one arc (point or two-point contact): "
            'use method = "complementarity"', exc.status) from exc
    arc = col.arc_solution(Geometry.from_params(scene.params), state)
    res = arc_result(scene, arc, scene.params["n_points"])
    res.stats.update(st)
    res.stats.update({"build_time_s": t_build, "n_variables": col.n_x,
                      "n_constraints": col.n_g, "wall_time_s": time.perf_counter() - t0})
    return res
