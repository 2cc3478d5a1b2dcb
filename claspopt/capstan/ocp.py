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

Mesh (issue 10): the touch-down layer of width ~mu alpha D is resolved by geometric nodes
(ratio 2) from a first interval of ``layer`` x mu alpha D (at 40 intervals, ~1/intervals);
the lift-off end gets the same with a 4x larger first interval and is never power-graded, so
the delta stays on the end node. P(0+) -> 0 at the stage order ~3 for alpha in [1e-3, 0.9].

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
:func:`claspopt.numerics.ipopt.solve_checked` with ``bound_relax_factor = 0``. The
transcription (variable and constraint order) is in :mod:`claspopt.capstan.ocp_transcription`.
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from ..numerics.collocation import lagrange_extrapolate, table
from ..numerics.ipopt import ipopt_options, solve_checked, warm_start_options
from ..result import Result, Status
from ..scene import Scene
from .closed_forms import closed_forms
from .geometry import CapstanGeometry, capstan_geometry
from .ocp_transcription import PARAMS as _PARAMS
from .ocp_transcription import layer_first, mesh, transcribe, wrong_sign
from .terms import CapstanTerms, build_terms

__all__ = ["CapstanOCP", "build", "solve", "mesh", "layer_first", "mpcc_steps"]

RELAXED = 1e20  # the value of eps that switches the Scholtes constraint off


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
        self._tab = table(self.degree, self.scheme)
        tr = transcribe(self.geom, self.model, self.nodes, self._tab, self.direction)
        self._nlp = tr.nlp
        self._lbx, self._ubx, self._x0 = tr.lbx, tr.ubx, tr.x0
        self._lbg, self._ubg = tr.lbg, tr.ubg
        self._groups = tr.groups
        self._pts_tau, self._pts = tr.pts_tau, tr.pts
        self.n_variables = int(tr.nlp["x"].numel())
        self.n_constraints = int(tr.nlp["g"].numel())
        self.variable_counts = tr.variable_counts
        self.constraint_counts = tr.constraint_counts
        self._solver_cold = ca.nlpsol("capstan_ocp", "ipopt", tr.nlp,
                                      ipopt_options(tol=self.tol))
        self._solver_warm = ca.nlpsol("capstan_ocp_warm", "ipopt", tr.nlp,
                                      {**ipopt_options(tol=self.tol),
                                       **warm_start_options(self.warm_mu_init)})
        self.build_time_s = time.perf_counter() - t_build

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
        if warm and self.last is not None:
            # a converged point of this problem is as good a start as the relaxed LP: only
            # the last (eps, rho) step is solved; a failure falls back to the cold sequence
            start = (self.last["x"], self.last["lam_x"], self.last["lam_g"])
            sol, stats = self._steps(steps[-1:], start, mu, alpha, D, T0, slip_reward, False)
            if stats["success"]:
                return sol, stats
            self.last = None
        x0 = self._x0.copy()
        if "T" in self._groups:
            x0[self._groups["T"]] = T0
        if "P" in self._groups:
            x0[self._groups["P"]] *= T0 / D
        return self._steps(steps, (x0, None, None), mu, alpha, D, T0, slip_reward, throw)

    def _steps(self, steps: tuple[tuple[float, float], ...], start: tuple[Any, Any, Any],
               mu: float, alpha: float, D: float, T0: float, slip_reward: float,
               throw: bool) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """The MPCC steps from the primal-dual ``start`` (lam_x None: a cold start)."""
        stats: dict[str, Any] = {"iterations": 0, "solve_time_s": 0.0, "solves": 0}
        x0, lam_x, lam_g = start
        sol: dict[str, np.ndarray] = {}
        for eps, rho in steps:
            p = {"mu": mu, "alpha": alpha, "D": D, "T0": T0, "eps": eps, "delta": slip_reward,
                 "rho": rho}
            args: dict[str, Any] = {"x0": x0, "p": [p[k] for k in _PARAMS],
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
        tab = self._tab
        T_end = float(T[-1] @ tab.D)
        T_lo, T_td = (T_end, T[0, 0]) if dirn > 0 else (T[0, 0], T_end)
        wts = x[self._groups["w"]] if fr else np.zeros(N + 1)
        if fr:
            S_end = float(Sv[-1] @ tab.D)
            shear_lo = S_end if dirn > 0 else -float(Sv[0, 0])
        else:
            shear_lo = 0.0
        # P at the contact side of each end, extrapolated (degree d-1) from the collocation
        # points of the end interval, leaving out a point at theta = 1 (Radau) at s = L, whose
        # P the optimum does not determine (NUMERICS.md)
        Pm = Pc.reshape(N, d)
        P0 = lagrange_extrapolate(Pm[0], tab.tau, 0.0)
        PL = lagrange_extrapolate(Pm[-1], tab.tau, 1.0)
        p_td, p_lo = (P0, PL) if dirn > 0 else (PL, P0)
        td_w, lo_w = (wts[0], wts[N]) if dirn > 0 else (wts[N], wts[0])
        pscale = max(float(np.max(np.abs(mu * Pc))), 1e-300)
        # the optimum does not determine P at a collocation point exactly at lift-off
        # (NUMERICS.md): leave it out of the saturation and complementarity measures
        det = np.ones(reserve.shape, dtype=bool)
        if dirn > 0 and tab.tau[-1] > 1.0 - 1e-12:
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
        self._check_data = {"pscale": pscale, "sliding_reserve": float(np.max(
            reserve[det & (sig >= 0.5)], initial=0.0) / pscale) if fric else 0.0,
            "min_pressure": float(np.min(Pc)) / pscale, "min_impulse": float(np.min(wts))}
        arrays = {
            "tau": self._pts_tau, "s": s_pts, "tension": Tc, "shear": Sc, "pressure": Pc,
            "slip_rate": sig,
            "curvature": kap,
            "beta": self._pts["beta"] if m.has("groove") else np.zeros_like(kap),
            "s_nodes": self.geom.at(self.nodes)["s"] * D,
            "impulse": wts,
        }
        return values, arrays


    def multiplier_sign_error(self, sol: dict[str, np.ndarray]) -> float:
        """Largest wrong-signed multiplier over the largest one (:func:`wrong_sign`)."""
        return wrong_sign(sol, self._lbg, self._ubg, self._lbx, self._ubx)


@functools.lru_cache(maxsize=16)
def _build(theta_A: float, theta_B: float, effects: tuple[str, ...], intervals: int,
           degree: int, scheme: str, grading: float, apex_grading: float, direction: int,
           tol: float, warm_mu_init: float = 1e-9, layer: float = 0.0) -> CapstanOCP:
    return CapstanOCP(capstan_geometry(theta_A, theta_B), build_terms(effects),
                      mesh(intervals, grading, apex_grading, layer, direction), degree, scheme,
                      direction, tol, warm_mu_init)


def build(scene: Scene) -> CapstanOCP:
    """The (cached) built OCP of a scene; (mu, alpha, D, T0) stay symbolic.

    Returns
    -------
    CapstanOCP
        Shared by every scene with the same geometry, effects and ``[options.ocp]`` mesh and
        solver settings; its :meth:`CapstanOCP.solve` warm-starts from its last solution.
    """
    return build_mesh(scene, scene.method_options("ocp")["intervals"])


def build_mesh(scene: Scene, intervals: int) -> CapstanOCP:
    """:func:`build` with ``intervals`` base intervals (the two-mesh check's coarse mesh)."""
    prm, o = scene.params, scene.method_options("ocp")
    thA, thB = float(np.radians(prm["theta_A_deg"])), float(np.radians(prm["theta_B_deg"]))
    layer = 0.0
    if "finite_radius" in scene.effects:  # the layer exists only with a finite radius
        layer = layer_first(capstan_geometry(thA, thB), prm["mu"], prm["alpha"], intervals,
                            o["layer"])
    return _build(thA, thB, tuple(sorted(scene.effects)), intervals, o["degree"], o["scheme"],
                  o["grading"], o["apex_grading"], -1 if o["reverse"] else 1, o["tol"],
                  o["warm_mu_init"], layer)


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


#: tolerances of the a-posteriori checks (see :func:`solve`)
CHECK_TOL = {"complementarity": 1e-6, "friction_reserve": 1e-6, "multiplier_sign": 1e-6,
             "mesh_tension": 1e-5, "mesh_weight": 1e-3, "mesh_pressure": 1e-2}


def _solve_on(scene: Scene, ocp: CapstanOCP) -> tuple[dict, dict, dict[str, Any]]:
    prm, o = scene.params, scene.method_options("ocp")
    mu, alpha, D, T0 = prm["mu"], prm["alpha"], prm["diameter"], prm["tension_touchdown"]
    sol, st = ocp.solve(mu, alpha, D, T0, mpcc_steps(o), o["slip_reward"], warm=True,
                        throw=False)
    values, arrays = ocp.unpack(sol, mu, alpha, D, T0)
    st["multiplier_sign_error"] = ocp.multiplier_sign_error(sol)
    st.update(ocp._check_data)
    return values, arrays, st


def _mesh_check(scene: Scene, values: dict[str, float]) -> dict[str, float]:
    """Two-mesh differences of the reported outputs against half the base intervals."""
    o, prm = scene.method_options("ocp"), scene.params
    coarse = build_mesh(scene, max(4, 4 * round(o["intervals"] / 8)))
    vc, _, stc = _solve_on(scene, coarse)
    if not stc["success"]:
        return {"mesh_tension": np.inf, "mesh_weight": np.inf, "mesh_pressure": np.inf}
    w = max(abs(values["liftoff_delta_weight"]), 1e-300)
    return {"mesh_tension": abs(vc["tension_liftoff"] / values["tension_liftoff"] - 1),
            "mesh_weight": abs(vc["liftoff_delta_weight"] - values["liftoff_delta_weight"]) / w
            if "finite_radius" in scene.effects else 0.0,
            "mesh_pressure": abs(vc["pressure_touchdown"] - values["pressure_touchdown"])
            * prm["diameter"] / prm["tension_touchdown"]}


def _verdict(checks: dict[str, float]) -> tuple[Status, str]:
    """The first failed check (a Status and what to change) or SUCCESS."""
    t = CHECK_TOL
    rules = [
        ("complementarity", Status.COMPLEMENTARITY_VIOLATED,
         "max sigma (mu P - S) / max(mu P)", "refine the mesh or raise mpcc_rho"),
        ("friction_reserve", Status.FRICTION_RESERVE_VIOLATED,
         "max (mu P - S) / max(mu P) where sigma >= 1/2",
         "refine the mesh or lower grading (intervals far below the mean)"),
        ("multiplier_sign", Status.MULTIPLIER_SIGN,
         "largest wrong-signed multiplier / largest multiplier", "tighten tol"),
        ("mesh_tension", Status.MESH_NOT_CONVERGED,
         "|T(L) on intervals/2 - T(L)| / T(L)", "raise intervals"),
        ("mesh_weight", Status.MESH_NOT_CONVERGED,
         "relative two-mesh difference of the lift-off weight", "raise intervals or layer"),
        ("mesh_pressure", Status.MESH_NOT_CONVERGED,
         "two-mesh difference of P(0+) in units T0/D", "raise intervals or lower layer"),
    ]
    for key, status, what, change in rules:
        if not checks.get(key, 0.0) <= t[key]:
            return status, (f"check failed: {what} = {checks[key]:.1e} > {t[key]:g}; "
                            f"{change}")
    return Status.SUCCESS, "checks passed"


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

    Self-checks (``CHECK_TOL``; a failed one gives ``success = False``, its Status and a
    message naming the check and what to change; the measures are in ``stats["checks"]``):

    * ``COMPLEMENTARITY_VIOLATED``: max sigma (mu P - S) / max(mu P) <= 1e-6. At IPOPT tol
      1e-10 and rho = 1 the converged residual is 1e-10..1e-8; a smeared delta gave 8e-5.
    * ``FRICTION_RESERVE_VIOLATED``: max (mu P - S) / max(mu P) where sigma >= 1/2 (sliding:
      friction must be saturated) <= 1e-6, the same margin.
    * ``MULTIPLIER_SIGN``: wrong-signed multipliers of one-sided constraints, or P, w < 0,
      relative to the largest multiplier <= 1e-6 (converged: ~1e-16).
    * ``MESH_NOT_CONVERGED`` (``mesh_check``, on by default; one more warm solve on
      intervals/2, about half the cost): |Delta T(L)| / T(L) <= 1e-5 (order 2d = 6: the
      fine-mesh error is ~Delta/63 <= 2e-7, inside the 1e-6 target), relative Delta of the
      lift-off weight <= 1e-3 and Delta P(0+) <= 1e-2 T0/D (stage order 3: the fine-mesh error
      is ~Delta/7, small against P ~ kappa T0 ~ T0/D away from touch-down).
    """
    prm, o = scene.params, scene.method_options("ocp")
    t0 = time.perf_counter()
    ocp = build(scene)
    t_build = time.perf_counter() - t0
    values, arrays, st = _solve_on(scene, ocp)
    st.update({"build_time_s": t_build, "n_variables": ocp.n_variables,
               "n_constraints": ocp.n_constraints, "intervals": len(ocp.nodes) - 1,
               "degree": ocp.degree, "mpcc": o["mpcc"],
               "mpcc_steps": [list(x) for x in mpcc_steps(o)]})
    status, note = st["status"], "IPOPT failed"
    if st["success"]:
        checks = {"complementarity": values["complementarity_residual"] / st["pscale"],
                  "friction_reserve": st["sliding_reserve"],
                  "multiplier_sign": max(st["multiplier_sign_error"],
                                         -min(st["min_pressure"], st["min_impulse"], 0.0))}
        if o["mesh_check"]:
            checks.update(_mesh_check(scene, values))
        st["checks"] = checks
        status, note = _verdict(checks)
    return Result(model=scene.model, method=scene.method, effects=scene.effects,
                  params=dict(prm), success=status.converged, status=status,
                  message=f"maximal-tension OCP, {len(ocp.nodes) - 1} intervals, "
                          f"{ocp.scheme} degree {ocp.degree}, MPCC {o['mpcc']}: {note}",
                  values=values, arrays=arrays, stats=st)
