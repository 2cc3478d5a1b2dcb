r"""Capstan as a maximal-tension optimal control problem (SI Sec. 4.E), by direct collocation.

The OCP is *not told* that friction saturates, that P(0+) = 0 or where Dirac deltas go:

* states T (and S with ``finite_radius``), controls P >= 0 (``finite_radius``), shear S
  (algebraic without ``finite_radius``, where P = kappa T) and slip rate 0 <= sigma <= 1 at the
  collocation points; the equations of :mod:`claspopt.capstan.terms` in the parameter tau of
  :mod:`claspopt.capstan.geometry` (mesh nodes at the apex and at the quarter points);
* friction cone -mu P <= S <= mu P [eq:friction_inequality]; friction law as the
  complementarity sigma >= 0 _|_ mu P - S >= 0 (tube sliding towards lift-off; with
  ``reverse`` towards s = 0: sigma _|_ mu P + S);
* impulses: a Dirac weight w_k >= 0 at *every* mesh node k = 0..N, touch-down and lift-off
  included, with alpha D S(s_k+) = alpha D S(s_k-) - w_k, S(0-) = 0 and S(L+) = 0. Hence
  S(L-) is free and the lift-off weight is w_N = alpha D S(L-);
* objective: max T(L) with T(0) = T0 (``reverse``: max T(0) with T(L) = T0).

MPCC strategy. Every solve starts from the fully relaxed problem (eps = infinity, no penalty),
a linear program in (T, S, P, w, sigma). Then, warm-started (primal and dual):

* ``mpcc = "penalty"`` (default): the exact l1 penalty rho * int sigma (mu P - S) dtau;
* ``mpcc = "scholtes"``: the relaxation sigma (mu P - S) <= eps with eps driven from
  ``mpcc_eps0`` by factors ``mpcc_factor`` down to ``mpcc_eps_min``.

The final complementarity residual max sigma (mu P - S) is reported. At the maximal-tension
optimum the friction reserve mu P - S vanishes, so sigma is not determined by T(L) (the
degenerate branch of the complementarity); a vanishing slip reward delta * int (1 - sigma) dtau
(``slip_reward``) selects sigma = 1 (sliding) there and keeps the iterates bounded. It cannot
create friction: a stuck zone (sigma = 0) would cost only delta per unit tau. Starting the
penalty from the cold point instead of the LP could cycle (seen at mu = 0.1, alpha = 1/2).

(mu, alpha, D, T0, eps, delta, rho) are CasADi parameters: a built problem is cached and
re-solved warm-started from its previous solution for new values (build once, solve many). IPOPT via
:func:`claspopt.numerics.ipopt.solve_checked` with ``bound_relax_factor = 0``.
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from ..numerics.ipopt import ipopt_options, solve_checked, warm_start_options
from ..result import Result
from ..scene import Scene
from .closed_forms import closed_forms
from .geometry import CapstanGeometry, capstan_geometry
from .terms import CapstanTerms, build_terms

__all__ = ["CapstanOCP", "build", "solve", "mesh", "mpcc_steps"]

_PARAMS = ("mu", "alpha", "D", "T0", "eps", "delta", "rho")
RELAXED = 1e20  # the value of eps that switches the Scholtes constraint off


def mesh(intervals: int, grading: float = 1.0, apex_grading: float = 1.0) -> np.ndarray:
    """Mesh nodes in tau in [0, 4], mirror-symmetric about the apex tau = 2.

    Parameters
    ----------
    intervals:
        Total number of intervals (a multiple of 4): ``intervals / 4`` per segment, so that
        the apex (tau = 2) and the quarter points are nodes.
    grading:
        Power-law clustering ``xi**grading`` at touch-down and lift-off (the layer of width
        ~mu alpha D of eq:normal_force_balance at touch-down).
    apex_grading:
        Clustering ``1 - (1 - xi)**apex_grading`` at the apex (sharp kappa peak, small theta_B).

    Returns
    -------
    numpy.ndarray
        ``intervals + 1`` increasing nodes.
    """
    m = intervals // 4
    x = np.linspace(0.0, 1.0, m + 1)
    seg0 = x**grading
    seg1 = 1.0 + (1.0 - (1.0 - x) ** apex_grading)
    half = np.concatenate([seg0, seg1[1:]])
    return np.concatenate([half, 4.0 - half[::-1][1:]])


@dataclass
class CapstanOCP:
    """A built capstan OCP (one geometry, effect set, mesh and direction)."""

    geom: CapstanGeometry
    model: CapstanTerms
    nodes: np.ndarray
    degree: int = 3
    scheme: str = "legendre"
    direction: int = 1
    tol: float = 1e-10
    warm_mu_init: float = 1e-9
    last: dict[str, np.ndarray] | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        t_build = time.perf_counter()
        self._transcribe()
        self.build_time_s = time.perf_counter() - t_build

    # ------------------------------------------------------------------ transcription
    def _transcribe(self) -> None:
        m, d = self.model, self.degree
        theta = np.array(ca.collocation_points(d, self.scheme))
        C, Dend, Bq = (np.asarray(a) for a in ca.collocation_coeff(list(theta)))
        Bq = Bq.ravel()
        slip_reg: Any = 0.0
        comp_pen: Any = 0.0
        Dend = Dend.ravel()
        N = len(self.nodes) - 1
        prm_sym = ca.SX.sym("p", len(_PARAMS))
        prm = dict(zip(_PARAMS, ca.vertsplit(prm_sym), strict=True))
        kinds = m.variables
        fr = m.has("finite_radius")

        w, lbw, ubw, w0, names = [], [], [], [], []
        groups: dict[str, list[list[int]]] = {k: [] for k in kinds}

        def var(name: str, n: int, lb: float, ub: float, guess: np.ndarray | float):
            sym = ca.SX.sym(name, n)
            start = sum(int(v.numel()) for v in w)
            w.append(sym)
            lbw.append(np.full(n, lb))
            ubw.append(np.full(n, ub))
            w0.append(np.broadcast_to(np.asarray(guess, dtype=float), (n,)).copy())
            names.append(name)
            groups[name].append(list(range(start, start + n)))
            return ca.vertsplit(sym)

        g, lbg, ubg, gname = [], [], [], []

        def con(name: str, expr: Any, lb: float, ub: Any) -> None:
            if isinstance(ub, ca.SX):  # a parametric upper bound: expr - ub <= 0
                expr, ub = expr - ub, 0.0
            g.append(expr)
            lbg.append(lb)
            ubg.append(float(ub))
            gname.append(name)

        k_seg = np.clip(np.floor(0.5 * (self.nodes[:-1] + self.nodes[1:])).astype(int), 0, 3)
        pts_tau, pts_coef = [], []
        impulses = var("w", N + 1, 0.0, np.inf, 0.0) if "w" in kinds else None
        prev_T = prev_S = None
        T_first = None
        obj_end = None
        for i in range(N):
            a, b = self.nodes[i], self.nodes[i + 1]
            h = b - a
            k = int(k_seg[i])
            c = self.geom.at_segment(k, a + h * theta - k)
            c = {key: np.asarray(val) for key, val in c.items()}
            pts_tau.append(a + h * theta)
            pts_coef.append(c)
            T = var("T", d + 1, -np.inf, np.inf, 1.0)
            S = P = sig = None
            if "S" in kinds:
                n_s = d + 1 if kinds["S"] == "state" else d
                S = var("S", n_s, -np.inf, np.inf, 0.0)
                sig = var("sigma", d, 0.0, 1.0, 0.5)
                # slip-rate selection: delta * int (1 - sigma) dtau (see module docstring)
                slip_reg = slip_reg + prm["delta"] * h * sum(
                    float(Bq[j]) * (1.0 - sig[j]) for j in range(d))
            if fr:
                P = var("P", d, 0.0, np.inf, c["kappa"])
            # continuity / boundary conditions at the left node
            if i == 0:
                T_first = T[0]
            else:
                con("continuity_T", T[0] - prev_T, 0.0, 0.0)
            if fr:
                aD = prm["alpha"] * prm["D"]
                left = 0.0 if i == 0 else prev_S
                con("jump_S", aD * (S[0] - left) + impulses[i], 0.0, 0.0)
            for j in range(d):
                cj = {key: float(val[j]) for key, val in c.items()}
                cjD = {**cj, "s_tau": cj["s_tau"] * prm["D"]}
                v = {"T": T[j + 1]}
                if S is not None:
                    v["S"] = S[j + 1] if kinds["S"] == "state" else S[j]
                    v["sigma"] = sig[j]
                if P is not None:
                    v["P"] = P[j]
                dT = sum(C[r, j] * T[r] for r in range(d + 1))
                con("collocation_T", dT - h * m.tension_rate(cjD, v, prm), 0.0, 0.0)
                if fr:
                    dS = sum(C[r, j] * S[r] for r in range(d + 1))
                    ch = {**cjD, "s_tau": cjD["s_tau"] * h, "psi_tau": cj["psi_tau"] * h}
                    con("collocation_S", m.get("finite_radius").shear_residual(ch, v, dS, prm),
                        0.0, 0.0)
                for name, expr, kind in m.path(cjD, v, prm, self.direction):
                    if kind == "ge0":
                        con(name, expr, 0.0, np.inf)
                    else:
                        con(name, expr, -np.inf, prm["eps"])
                        comp_pen = comp_pen + prm["rho"] * h * float(Bq[j]) * expr
            prev_T = sum(Dend[r] * T[r] for r in range(d + 1))
            if fr:
                prev_S = sum(Dend[r] * S[r] for r in range(d + 1))
        T_last = prev_T
        if fr:
            con("jump_S", prm["alpha"] * prm["D"] * (0.0 - prev_S) + impulses[N], 0.0, 0.0)
        if self.direction > 0:
            con("touchdown_T", T_first - prm["T0"], 0.0, 0.0)
            obj_end = T_last
        else:
            con("touchdown_T", T_last - prm["T0"], 0.0, 0.0)
            obj_end = T_first
        x = ca.vertcat(*w)
        self._lbg, self._ubg = np.array(lbg, dtype=float), np.array(ubg, dtype=float)
        gvec = ca.vertcat(*g)
        self._lbx, self._ubx = np.concatenate(lbw), np.concatenate(ubw)
        self._x0 = np.concatenate(w0)
        self._groups = {k: np.array(sum(v, []), dtype=int) for k, v in groups.items()}
        self.n_variables = int(x.numel())
        self.n_constraints = int(gvec.numel())
        self.variable_counts = {k: len(v) for k, v in self._groups.items()}
        self.constraint_counts = {n: gname.count(n) for n in dict.fromkeys(gname)}
        self._pts_tau = np.concatenate(pts_tau)
        self._pts = {key: np.concatenate([c[key] for c in pts_coef]) for key in pts_coef[0]}
        nlp = {"x": x, "p": prm_sym, "f": -obj_end / prm["T0"] + slip_reg + comp_pen, "g": gvec}
        self._nlp = nlp
        self._solver_cold = ca.nlpsol("capstan_ocp", "ipopt", nlp,
                                      ipopt_options(tol=self.tol))
        self._solver_warm = ca.nlpsol("capstan_ocp_warm", "ipopt", nlp,
                                      {**ipopt_options(tol=self.tol),
                                       **warm_start_options(self.warm_mu_init)})
        self._theta = theta

    # ------------------------------------------------------------------ solving
    def solve(self, mu: float, alpha: float, D: float = 1.0, T0: float = 1.0,
              steps: tuple[tuple[float, float], ...] = ((RELAXED, 0.0), (RELAXED, 1.0)),
              slip_reward: float = 1e-6, warm: bool = True,
              throw: bool = True) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Solve for parameters (mu, alpha, D, T0) along the MPCC ``steps`` ``(eps, rho)``.

        ``eps`` bounds the Scholtes relaxation sigma (mu P - S) <= eps, ``rho`` weighs the
        penalty rho * int sigma (mu P - S) dtau. With ``warm`` and a previous solution of this
        problem, every solve is warm-started (primal and dual); otherwise the first one starts
        from T = T0, S = 0, P = kappa T0, sigma = 1/2, w = 0 (nothing from the shooting).
        """
        stats: dict[str, Any] = {"iterations": 0, "solve_time_s": 0.0, "solves": 0}
        x0 = self._x0.copy()
        if "T" in self._groups:
            x0[self._groups["T"]] = T0
        if "P" in self._groups:
            x0[self._groups["P"]] *= T0 / D
        lam_x = lam_g = None
        if warm and self.last is not None:
            x0, lam_x, lam_g = self.last["x"], self.last["lam_x"], self.last["lam_g"]
        sol: dict[str, np.ndarray] = {}
        for eps, rho in steps:
            args: dict[str, Any] = {"x0": x0, "p": [mu, alpha, D, T0, eps, slip_reward, rho],
                                    "lbx": self._lbx, "ubx": self._ubx, "lbg": self._lbg,
                                    "ubg": self._ubg}
            solver = self._solver_cold
            if lam_x is not None:
                args.update(lam_x0=lam_x, lam_g0=lam_g)
                solver = self._solver_warm
            sol, st = solve_checked(solver, args, f"capstan/ocp (eps={eps:g}, rho={rho:g})",
                                    throw=throw)
            stats["iterations"] += st["iterations"]
            stats["solve_time_s"] += st["solve_time_s"]
            stats["solves"] += 1
            stats["return_status"] = st["return_status"]
            stats["status"] = st["status"]
            stats["success"] = st["success"]
            x0, lam_x, lam_g = sol["x"], sol["lam_x"], sol["lam_g"]
            if not st["success"]:
                break
        if stats["success"]:
            self.last = {"x": sol["x"], "lam_x": sol["lam_x"], "lam_g": sol["lam_g"]}
        return sol, stats

    # ------------------------------------------------------------------ outputs
    def unpack(self, sol: dict[str, np.ndarray], mu: float, alpha: float, D: float,
               T0: float) -> tuple[dict[str, float], dict[str, np.ndarray]]:
        """Values and arrays (see :func:`solve`) from an NLP solution."""
        x = sol["x"]
        d, N = self.degree, len(self.nodes) - 1
        m = self.model
        fr, fric = m.has("finite_radius"), m.has("friction")
        T = x[self._groups["T"]].reshape(N, d + 1)
        kap = self._pts["kappa"] / D
        Tc = T[:, 1:].ravel()
        if fric:
            Sv = x[self._groups["S"]].reshape(N, -1)
            Sc = (Sv[:, 1:] if fr else Sv).ravel()
            sig = x[self._groups["sigma"]]
        else:
            Sc, sig = np.zeros_like(Tc), np.zeros_like(Tc)
        Pc = x[self._groups["P"]] if fr else kap * Tc
        s_pts = self._pts["s"] * D
        dirn = self.direction
        reserve = mu * Pc - dirn * Sc
        Dend = np.asarray(ca.collocation_coeff(list(self._theta))[1]).ravel()
        T_end = float(T[-1] @ Dend)
        T_lo, T_td = (T_end, T[0, 0]) if dirn > 0 else (T[0, 0], T_end)
        wts = x[self._groups["w"]] if fr else np.zeros(N + 1)
        if fr:
            S_end = float(Sv[-1] @ Dend)
            shear_lo = S_end if dirn > 0 else -float(Sv[0, 0])
        else:
            shear_lo = 0.0
        # P at the contact side of each end, extrapolated (degree d-1) from the collocation
        # points of the end interval, leaving out a point at theta = 1 (Radau) at s = L, whose
        # P the optimum does not determine (NUMERICS.md)
        Pm = Pc.reshape(N, d)
        P0, PL = _extrapolate(Pm[0], self._theta, 0.0), _extrapolate(Pm[-1], self._theta, 1.0)
        p_td, p_lo = (P0, PL) if dirn > 0 else (PL, P0)
        td_w, lo_w = (wts[0], wts[N]) if dirn > 0 else (wts[N], wts[0])
        pscale = max(float(np.max(np.abs(mu * Pc))), 1e-300)
        # the optimum does not determine P at a collocation point exactly at lift-off
        # (NUMERICS.md): leave it out of the saturation and complementarity measures
        det = np.ones(reserve.shape, dtype=bool)
        if dirn > 0 and self._theta[-1] > 1.0 - 1e-12:
            det[-1] = False
        values = {
            "tension_liftoff": float(T_lo / T_td),
            "shear_liftoff": shear_lo,
            "liftoff_delta_weight": float(lo_w),
            "pressure_touchdown": p_td,
            "pressure_liftoff": p_lo,
            "touchdown_delta_weight": float(td_w),
            "max_interior_impulse": float(np.max(wts[1:N])) if N > 1 else 0.0,
            "contact_length": self.geom.contact_length * D,
            **closed_forms(self.geom, mu),
            "complementarity_residual": float(np.max((sig * reserve)[det])) if fric else 0.0,
            "max_friction_reserve": float(np.max(reserve[det]) / pscale) if fric else 0.0,
        }
        arrays = {
            "tau": self._pts_tau, "s": s_pts, "tension": Tc, "shear": Sc, "pressure": Pc,
            "slip_rate": sig,
            "curvature": kap,
            "beta": self._pts["beta"] if m.has("groove") else np.zeros_like(kap),
            "s_nodes": self.geom.at(self.nodes)["s"] * D,
            "impulse": wts,
        }
        return values, arrays


def _extrapolate(values: np.ndarray, theta: np.ndarray, where: float) -> float:
    """Lagrange extrapolation of collocation values to ``where`` in {0, 1} of the interval."""
    keep = np.abs(theta - where) > 1e-12 if len(theta) > 1 else np.ones(theta.shape, bool)
    th, v = theta[keep], values[keep]
    lag = [np.prod([(where - th[q]) / (th[p] - th[q]) for q in range(len(th)) if q != p])
           for p in range(len(th))]
    return float(np.dot(lag, v))


@functools.lru_cache(maxsize=16)
def _build(theta_A: float, theta_B: float, effects: tuple[str, ...], intervals: int,
           degree: int, scheme: str, grading: float, apex_grading: float, direction: int,
           tol: float, warm_mu_init: float = 1e-9) -> CapstanOCP:
    return CapstanOCP(capstan_geometry(theta_A, theta_B), build_terms(effects),
                      mesh(intervals, grading, apex_grading), degree, scheme, direction, tol,
                      warm_mu_init)


def build(scene: Scene) -> CapstanOCP:
    """The (cached) built OCP of a scene; (mu, alpha, D, T0) stay symbolic.

    Returns
    -------
    CapstanOCP
        Shared by every scene with the same geometry, effects and ``[options.ocp]`` mesh and
        solver settings; its :meth:`CapstanOCP.solve` warm-starts from its last solution.
    """
    prm, o = scene.params, scene.method_options("ocp")
    return _build(float(np.radians(prm["theta_A_deg"])), float(np.radians(prm["theta_B_deg"])),
                  tuple(sorted(scene.effects)), o["intervals"], o["degree"], o["scheme"],
                  o["grading"], o["apex_grading"], -1 if o["reverse"] else 1, o["tol"],
                  o["warm_mu_init"])


def mpcc_steps(opts: dict[str, Any]) -> tuple[tuple[float, float], ...]:
    """The (eps, rho) sequence of the scene's MPCC strategy.

    Both start from the fully relaxed problem (eps = infinity, rho = 0), which is a linear
    program; then ``penalty``: one warm-started solve with the exact l1 penalty rho;
    ``scholtes``: eps0, eps0*factor, ... down to eps_min, no penalty.
    """
    relaxed = (RELAXED, 0.0)  # eps = infinity, no penalty: an LP in (T, S, P, w, sigma)
    if opts["mpcc"] == "penalty":
        return (relaxed, (RELAXED, opts["mpcc_rho"]))
    out = [relaxed]
    eps = opts["mpcc_eps0"]
    while eps > opts["mpcc_eps_min"] * (1 + 1e-12):
        out.append((eps, 0.0))
        eps *= opts["mpcc_factor"]
    out.append((opts["mpcc_eps_min"], 0.0))
    return tuple(out)


def solve(scene: Scene) -> Result:
    """Solve a ``capstan`` scene by the maximal-tension OCP (see the module docstring).

    Returns
    -------
    Result
        values as :func:`claspopt.capstan.shooting.solve` (``max_interior_impulse`` and
        ``touchdown_delta_weight`` now computed, not imposed) plus
        ``complementarity_residual`` max sigma (mu P - S) and ``max_friction_reserve``
        max (mu P - S) / max(mu P); arrays at the collocation points (``s``, ``tension``,
        ``shear``, ``pressure``, ``slip_rate``, ``curvature``, ``beta``) and at the mesh
        nodes (``s_nodes``, ``impulse``: the Dirac weights).
    """
    prm, o = scene.params, scene.method_options("ocp")
    t0 = time.perf_counter()
    ocp = build(scene)
    t_build = time.perf_counter() - t0
    mu, alpha, D, T0 = prm["mu"], prm["alpha"], prm["diameter"], prm["tension_touchdown"]
    sched = mpcc_steps(o)
    sol, st = ocp.solve(mu, alpha, D, T0, sched, o["slip_reward"], warm=True, throw=False)
    values, arrays = ocp.unpack(sol, mu, alpha, D, T0)
    st.update({"build_time_s": t_build, "n_variables": ocp.n_variables,
               "n_constraints": ocp.n_constraints, "intervals": len(ocp.nodes) - 1,
               "degree": ocp.degree, "mpcc": o["mpcc"],
               "mpcc_steps": [list(x) for x in sched]})
    ok = bool(st["success"])
    return Result(model=scene.model, method=scene.method, effects=scene.effects,
                  params=dict(prm), success=ok,
                  status=st["status"],
                  message=f"maximal-tension OCP, {len(ocp.nodes) - 1} intervals, "
                          f"{ocp.scheme} degree {ocp.degree}, MPCC {o['mpcc']}",
                  values=values, arrays=arrays, stats=st)
