r"""Method ``saturated`` of the ``sliding_clasp``: steady sliding with the friction saturated
opposite to A's slip, solved as a square nonlinear system for a given contact set (issue 14,
section 2, the second method).

Formulation (the discretisation of :mod:`claspopt.sliding_clasp.discrete`, shared with
``max_tension``; none of ``max_tension``'s NLP is used). A slides through the guides from
the dead load ``t0`` towards ``T1 = K t0``: towards increasing node index (the high guide at
``x_A + w_A/2``), or, with ``reverse``, towards decreasing index. On every active row the
friction on A is saturated and opposes the slip, ``f_i = -s mu p_i`` along A's tangent
(``s = +1`` forward, ``-1`` reversed: a sign fixed by the physics, not read from
``max_tension``; the rows where ``max_tension``'s friction has the other sign are counted in
``friction_sign_mismatch``). Unknowns: the interior node positions of A and B, A's material
length ``L`` (A's reference lengths are ``L f_k``, substituted), ``K``, the active rows'
normal forces ``p_i`` and the guides' forces ``R`` (3 per end). Equations: the equilibrium
of every node of A and every interior node of B over ``t0`` (the gradient of the stored
energy minus the rows' forces minus ``R`` at A's ends, CasADi's own derivatives), the axial
force at the guides (``R . e = 1`` at the dead-load end, ``K`` at the other, ``e`` the
outward guide direction) and ``gap_i = 0`` on the active rows: as many equations as
unknowns. No inequality is imposed. Effects ``neo_hookean`` and ``thinning`` enter through
the shared energy, gaps and row forces (``thinning``: the contact distance of the local
stretches and its ``-p grad dc``, :mod:`claspopt.sliding_clasp.thinning`).

Contact set: the rows of a ``max_tension`` solve of the same scene on the same mesh (run
inside this method through :func:`claspopt.api.solve`, with the scene's ``max_tension``
options and no mesh check; its arrays ``rows`` and ``row_force``) whose normal force exceeds
``active`` times the largest. Its status is reported (``max_tension_status``); this method's
success rests on its own checks. Start: *not* ``max_tension``'s solution but the
frictionless equilibrium of :func:`claspopt.sliding_clasp.start.frictionless` (``K = 1``,
the start's contact forces on the rows both sets share, zero on the others). Solver (option
``solver``): ``ipopt`` (default), IPOPT on ``min 0 subject to F(z) = 0`` (``nlpsol`` with a
zero objective: on a square system its steps are Newton's, globalised by the filter line
search and the restoration phase), in one solve at the scene's ``mu``; or
``newton_homotopy``, the Newton homotopy ``F(z; t0, lam mu) = (1 - lam) F(z_start; t0, 0)`` in
``steps`` equal steps of ``lam`` from 0 to 1, each a ``casadi.rootfinder`` ``newton`` solve.

Why IPOPT: the system has more than one root and plain Newton needs a path into the right
basin. Configuration 1, mesh 0.2, contact sets of max_tension: at t0 = 0.05 Newton
continued in ``mu`` alone (the set's gaps closed already at ``mu = 0``) reaches K = 2.03291
with two normal forces negative (-0.61 and -0.63 t0), an adhesive root the ``p >= 0`` check
rejects; the homotopy, closing the start's gaps (up to 0.023 D) as it raises ``mu``, reaches
K = 2.07177471 with every ``p > 0``; at t0 = 0.01 (a point contact, 3 rows) the homotopy's
Newton steps fail near ``mu = 0.03`` with 4 to 64 steps, and IPOPT through the homotopy's 4
steps ends on K = -0.27 with negative forces. IPOPT in one solve from the start reaches
K = 1.8743200 (t0 = 0.01, 52 iterations) and 2.0717747 (t0 = 0.05, 7 iterations), every
``p > 0``. Which root a solver finds is not guaranteed: the checks below decide.

A-posteriori checks (each failure: ``success=False`` with its status): the full residual
(equilibrium, axial, gaps) ``<= EQUILIBRIUM_TOL``; the checks of
:func:`claspopt.sliding_clasp.outputs.checks` (``p_i >= 0`` on the active rows, nodal
equilibrium, the dense overlap test); the gaps of every other candidate row (``max_tension``'s
rows and the rows the solution itself selects) ``>= -gap_tol``, else
``inadmissible_contact``. ``tension_ratio_max_tension`` and ``max_tension_rdiff`` report
the first method's K and the relative difference.
"""

from __future__ import annotations

import time
from typing import Any

import casadi as ca
import numpy as np

from ..api import solve as api_solve
from ..elastic.nlp3d_model import Pairs3D
from ..elastic.nlp3d_solver import select_pairs_3d
from ..numerics.ipopt import ipopt_options, solve_checked
from ..result import Result, SolverError, Status
from ..scene import Scene
from .discrete import Geometry, Symbols, contact_gaps, energy, gather, row_forces
from .outputs import EQUILIBRIUM_TOL, checked_result, checks, outputs
from .spec import clamp_angle_B
from .start import NEED, frictionless, interior_pairs, planar_start, resample
from .thinning import segment_diameters

__all__ = ["solve", "SquareSystem", "active_rows"]


def active_rows(pairs: Pairs3D, p: np.ndarray, threshold: float) -> tuple[Pairs3D, np.ndarray]:
    """The rows of ``pairs`` whose force ``p`` exceeds ``threshold`` times the largest, and
    their indices in ``pairs``."""
    keep = np.nonzero(p > threshold * max(float(np.max(p, initial=0.0)), 1e-300))[0]
    na = len(pairs.a_nodes)
    rows = pairs.a_nodes + pairs.b_nodes
    return (Pairs3D(tuple(rows[i] for i in keep if i < na),
                    tuple(rows[i] for i in keep if i >= na)), keep)


class SquareSystem:
    """The square system of one contact set (module docstring) as CasADi functions of the
    unknowns ``z = (A interior, B interior, L, K, p, R)`` and the parameters ``(t0, mu)``."""

    def __init__(self, geo: Geometry, pairs: Pairs3D, reverse: bool) -> None:
        self.geo, self.pairs, self.reverse = geo, pairs, reverse
        nA, nB = geo.n
        self.m = m = len(pairs.a_nodes) + len(pairs.b_nodes)
        Ai, Bi = ca.SX.sym("A", 3, nA - 1), ca.SX.sym("B", 3, nB - 1)
        L, K, p, R = ca.SX.sym("L"), ca.SX.sym("K"), ca.SX.sym("p", m), ca.SX.sym("R", 6)
        t0, mu = ca.SX.sym("t0"), ca.SX.sym("mu")
        col = [ca.DM(np.asarray(e, dtype=float).reshape(3, 1)) for e in geo.ends_A + geo.ends_B]
        A, B = ca.horzcat(col[0], Ai, col[1]), ca.horzcat(col[2], Bi, col[3])
        sym = Symbols(A, B, L, L * ca.DM(geo.frac_A))
        x = sym.x
        # the gradient with respect to all positions, the held ends included (their rows
        # carry the guides' forces): the energy of free symbols X, then X -> x
        X = ca.SX.sym("X", x.numel())
        XA = ca.reshape(X[:3 * (nA + 1)], 3, nA + 1)
        XB = ca.reshape(X[3 * (nA + 1):], 3, nB + 1)
        full = Symbols(XA, XB, L, L * ca.DM(geo.frac_A))
        g_all = ca.substitute(ca.gradient(energy(geo, full), X), X, x)
        slip = -1.0 if reverse else 1.0
        f = -slip * mu * p
        forces = (row_forces(geo, sym, gather(A, B, pairs), pairs, p, f) if m
                  else ca.SX.zeros(x.numel()))
        ends = ca.SX.zeros(x.numel())
        ends[0:3] = R[0:3]
        ends[3 * nA:3 * nA + 3] = R[3:6]
        nodal = g_all / t0 - forces - ends
        keep = np.r_[0:3 * (nA + 1), 3 * (nA + 2):3 * (nA + nB + 1)].tolist()
        up0 = -np.asarray(geo.tangents_A[0], dtype=float)
        up1 = np.asarray(geo.tangents_A[1], dtype=float)
        loads = (K, 1.0) if reverse else (1.0, K)
        axial = ca.vertcat(ca.dot(R[0:3], ca.DM(up0)) - loads[0],
                           ca.dot(R[3:6], ca.DM(up1)) - loads[1])
        gap, tpar = contact_gaps(geo, sym, pairs) if m else (ca.SX(0, 1), ca.SX(0, 1))
        z = ca.vertcat(ca.vec(Ai), ca.vec(Bi), L, K, p, R)
        par = ca.vertcat(t0, mu)
        self.n_z = int(z.numel())
        resid = ca.vertcat(nodal[keep], axial, gap)
        if int(resid.numel()) != self.n_z:
            raise ValueError(f"the system is not square: {resid.numel()} equations, "
                             f"{self.n_z} unknowns")
        self.residual = ca.Function("saturated_residual", [z, par], [resid])
        interior = np.r_[3:3 * nA, 3 * (nA + 1):3 * (nA + nB)].tolist()
        self.parts = ca.Function("saturated_parts", [z, par],
                                 [gap, tpar, nodal[keep][interior], energy(geo, sym),
                                  ca.vec(A), ca.vec(B)])
        self.thinning = geo.thinning
        self._z, self._par, self._resid = z, par, resid
        self._solvers: dict[tuple, Any] = {}

    def rootfinder(self, tol: float, max_iter: int) -> Any:
        """The ``newton`` rootfinder (module docstring), built on first use."""
        key = (tol, max_iter)
        if key not in self._solvers:
            offset = ca.SX.sym("offset", self.n_z)
            G = ca.Function("G", [self._z, self._par, offset], [self._resid - offset])
            self._solvers[key] = ca.rootfinder("saturated", "newton", G,
                                               {"abstol": tol, "abstolStep": 1e-14,
                                                "max_iter": max_iter, "error_on_fail": False})
        return self._solvers[key]

    def nlpsol(self, tol: float, max_iter: int) -> Any:
        """IPOPT on ``min 0 subject to F(z) = 0`` (module docstring), built on first use."""
        key = ("ipopt", tol, max_iter)
        if key not in self._solvers:
            nlp = {"x": self._z, "p": self._par, "f": 0, "g": self._resid}
            self._solvers[key] = ca.nlpsol("saturated", "ipopt", nlp,
                                           ipopt_options(tol=tol, max_iter=max_iter))
        return self._solvers[key]

    def pack(self, state: dict[str, Any], K: float, p: np.ndarray) -> np.ndarray:
        """``z`` of a state (``A``, ``B``: nodes x 3, ``L``), ``K`` and the rows' forces."""
        up0 = -np.asarray(self.geo.tangents_A[0], dtype=float)
        up1 = np.asarray(self.geo.tangents_A[1], dtype=float)
        l0, l1 = (K, 1.0) if self.reverse else (1.0, K)
        A, B = np.asarray(state["A"]), np.asarray(state["B"])
        return np.concatenate([A[1:-1].ravel(), B[1:-1].ravel(), [state["L"], K], p,
                               l0 * up0, l1 * up1])

    def unpack(self, z: np.ndarray, par: list[float]) -> tuple[dict[str, Any], dict]:
        """The solution (``A``, ``B``, ``L``, ``K``, ``p``, ``f``) and its rows (``gap``,
        ``t``, ``resid``: the interior nodes' force residual, ``energy``, ``residual``: the
        whole system's)."""
        nA, nB = self.geo.n
        gap, tpar, resid, stored, A, B = (np.asarray(v, dtype=float).ravel()
                                          for v in self.parts(z, par))
        k = 3 * (nA + nB - 2)
        p = np.asarray(z[k + 2:k + 2 + self.m], dtype=float)
        slip = -1.0 if self.reverse else 1.0
        sol = {"A": A.reshape(nA + 1, 3), "B": B.reshape(nB + 1, 3), "L": float(z[k]),
               "K": float(z[k + 1]), "p": p, "f": -slip * par[1] * p}
        rows = {"gap": gap, "t": tpar, "resid": resid, "energy": float(stored[0]),
                "residual": np.asarray(self.residual(z, par), dtype=float).ravel()}
        if self.thinning:  # the local diameters of the dense overlap check
            rows["diameter_A"] = segment_diameters(sol["A"], sol["L"] * self.geo.frac_A)
            rows["diameter_B"] = segment_diameters(sol["B"], self.geo.h_B)
        return sol, rows


def _ipopt(system: SquareSystem, z0: np.ndarray, t0: float, mu: float, tol: float,
           max_iter: int) -> tuple[np.ndarray, int]:
    """One IPOPT solve of ``F(z; t0, mu) = 0`` from ``z0``: the root and the iterations.
    Raises :class:`SolverError` with IPOPT's status."""
    n = system.n_z
    sol, st = solve_checked(system.nlpsol(tol, max_iter),
                            {"x0": z0, "p": [t0, mu], "lbg": np.zeros(n), "ubg": np.zeros(n)},
                            f"sliding_clasp/saturated at t0 = {t0:g}, mu = {mu:g}")
    return sol["x"], int(st["iterations"])


def _continue(system: SquareSystem, z0: np.ndarray, t0: float, mu: float, steps: int,
              tol: float, max_iter: int) -> tuple[np.ndarray, int]:
    """The Newton homotopy ``F(z; t0, lam mu) = (1 - lam) F(z0; t0, 0)`` from the start
    ``z0`` (``lam = 0``: ``z0`` itself) to the system ``F = 0`` at ``lam = 1``, one Newton
    solve per ``lam = k / steps``. Returns the root and the total Newton iterations. Raises
    :class:`SolverError` (``newton_failed``) if a step does not converge."""
    rf, iters, z = system.rootfinder(tol, max_iter), 0, z0
    r0 = np.asarray(system.residual(z0, [t0, 0.0]), dtype=float).ravel()
    for k in range(1, steps + 1):
        lam = k / steps
        offset = (1.0 - lam) * r0
        z_new = np.asarray(rf(z, [t0, lam * mu], offset), dtype=float).ravel()
        st = rf.stats()
        iters += int(st.get("iter_count", 0))
        res = np.asarray(system.residual(z_new, [t0, lam * mu]), dtype=float).ravel() - offset
        worst = float(np.max(np.abs(res))) if np.all(np.isfinite(res)) else np.inf
        if not st.get("success", False) or not worst <= tol:
            raise SolverError(f"sliding_clasp/saturated at t0 = {t0:g}: Newton did not "
                              f"converge at homotopy step {k} of {steps} (mu = {lam * mu:g}; "
                              f"{st.get('return_status', '?')}, residual {worst:.2e} after "
                              f"{st.get('iter_count', '?')} iterations)", Status.NEWTON_FAILED)
        z = z_new
    return z, iters


def _candidate_gaps(geo: Geometry, sol: dict[str, Any], rows: Pairs3D) -> np.ndarray:
    """The surface gaps of ``rows`` at the solution's nodes."""
    if not rows.a_nodes and not rows.b_nodes:
        return np.zeros(0)
    sym = Symbols.make(geo)
    gaps = ca.Function("gaps", [sym.A, sym.B, sym.ell], [contact_gaps(geo, sym, rows)[0]])
    return np.asarray(gaps(sol["A"].T, sol["B"].T, sol["L"] * geo.frac_A),
                      dtype=float).ravel()


def _others(geo: Geometry, sol: dict[str, Any], mt_pairs: Pairs3D, active: Pairs3D
            ) -> Pairs3D:
    """Every candidate row but the active ones: ``max_tension``'s rows and the rows the
    saturated solution itself selects (:data:`claspopt.sliding_clasp.start.NEED`)."""
    mine = interior_pairs(select_pairs_3d(sol, **NEED), geo)
    both = mt_pairs.union(mine)
    on = set(active.a_nodes) | set(active.b_nodes)
    return Pairs3D(tuple(r for r in both.a_nodes if r not in on),
                   tuple(r for r in both.b_nodes if r not in on))


def _start_forces(active: Pairs3D, start_pairs: Pairs3D, lam: np.ndarray, t0: float
                  ) -> np.ndarray:
    """The frictionless start's contact forces (over t0) on the active rows it shares."""
    index = {r: i for i, r in enumerate(start_pairs.a_nodes + start_pairs.b_nodes)}
    return np.array([lam[index[r]] / t0 if r in index else 0.0
                     for r in active.a_nodes + active.b_nodes])


def _first_method(scene: Scene) -> tuple[Geometry, dict[str, Any], Result]:
    """``max_tension`` on the scene (through :func:`claspopt.api.solve`, without its mesh
    check): its geometry (rebuilt from its node counts), its row set with the rows' forces
    and friction signs, and its result."""
    p = scene.params
    d = scene.to_dict(defaults=False)
    d["method"] = "max_tension"
    d["options"] = {"max_tension": {**scene.options.get("max_tension", {}),
                                    "mesh_check": False}}
    res = api_solve(d, throw=False)
    if "rows" not in res.arrays:
        raise SolverError(f"sliding_clasp/saturated: the max_tension solve that gives the "
                          f"contact set failed: {res.message}", res.status)
    rows = np.asarray(res.arrays["rows"], dtype=np.int64).reshape(-1, 3)
    pairs = Pairs3D(tuple((int(i), int(j)) for k, i, j in rows if k == 0),
                    tuple((int(i), int(j)) for k, i, j in rows if k == 1))
    geo = Geometry.build(p["w_A"], p["h"], p["guide_angle_A_deg"], p["l_B"], p["w_B"],
                         clamp_angle_B(p), p["bending_ratio"], len(res.arrays["s_A"]) - 1,
                         len(res.arrays["s_B"]) - 1, p["stiffness_ratio_B"], p["x_A"],
                         neo_hookean="neo_hookean" in scene.effects,
                         thinning="thinning" in scene.effects)
    return geo, {"pairs": pairs, "p": np.asarray(res.arrays["row_force"], dtype=float),
                 "K": float(res.values["tension_ratio"])}, res


def _solve_square(scene: Scene) -> dict[str, Any]:
    """The contact set from ``max_tension``, the frictionless start, the Newton homotopy
    and the candidate rows' gaps (module docstring)."""
    p, o = scene.params, scene.method_options("saturated")
    om = scene.method_options("max_tension")
    mesh, t0 = float(om["mesh"]), float(p["t0"])
    mu = float(p["mu"]) if "friction" in scene.effects else 0.0
    geo, msol, first = _first_method(scene)
    active, _ = active_rows(msol["pairs"], msol["p"], o["active"])
    planar = planar_start(scene, mesh)
    state = resample(planar, geo, planar["L"])
    state, start_pairs, lam = frictionless(geo, state, t0, om["tol"], om["max_iter"])
    system = SquareSystem(geo, active, bool(p["reverse"]))
    z0 = system.pack(state, 1.0, _start_forces(active, start_pairs, lam, t0))
    if o["solver"] == "ipopt":
        z, iters = _ipopt(system, z0, t0, mu, float(o["tol"]), int(o["max_iter"]))
    else:
        z, iters = _continue(system, z0, t0, mu, int(o["steps"]), float(o["tol"]),
                             int(o["max_iter"]))
    sol, rows = system.unpack(z, [t0, mu])
    others = _others(geo, sol, msol["pairs"], active)
    slip = -1.0 if p["reverse"] else 1.0
    fric = np.asarray(first.arrays["contact_friction"], dtype=float)
    return {"geo": geo, "sol": sol, "rows": rows, "active": active, "mesh": mesh, "mu": mu,
            "K_max_tension": msol["K"], "first": first, "iterations": iters,
            "n_z": system.n_z, "other_gaps": _candidate_gaps(geo, sol, others),
            "n_other": len(others.a_nodes) + len(others.b_nodes),
            "mismatch": int(np.sum(slip * fric > 0.0))}


def _verdict(r: dict[str, Any], values: dict[str, Any], gap_tol: float
             ) -> list[tuple[Status, str]]:
    """The checks of ``outputs`` plus the whole residual and the candidate rows' gaps."""
    bad = checks(r["sol"], r["rows"], values, r["mu"], r["mesh"])
    values["residual_norm"] = res = float(np.max(np.abs(r["rows"]["residual"])))
    if res > EQUILIBRIUM_TOL:
        bad.append((Status.INVARIANT_VIOLATED, f"the square system's residual {res:.2e} > "
                    f"{EQUILIBRIUM_TOL:g}"))
    g = r["other_gaps"]
    values["min_gap_other_rows"] = worst = float(np.min(g, initial=np.inf))
    if worst < -gap_tol:
        n = int(np.sum(g < -gap_tol))
        bad.append((Status.INADMISSIBLE_CONTACT, f"{n} candidate rows outside the contact set "
                    f"penetrate (min gap {worst:.2e} D < -gap_tol = {-gap_tol:g})"))
    return bad


def solve(scene: Scene) -> Result:
    """Solve a ``sliding_clasp`` scene by method ``saturated`` (module docstring): a failed
    Newton solve raises :class:`SolverError`, a failed check gives ``success=False``."""
    t_start = time.perf_counter()
    p, o = scene.params, scene.method_options("saturated")
    r = _solve_square(scene)
    geo, sol, rows = r["geo"], r["sol"], r["rows"]
    s = {"A": geo.s_A(sol["L"]), "B": geo.s_B()}
    values, arrays = outputs(sol, rows, r["active"], s, float(p["t0"]), r["mu"],
                             rows["energy"])
    if p["reverse"]:  # A's touch-down is at its high node index when it slides backwards
        values["pressure_touchdown"], values["pressure_liftoff"] = (
            values["pressure_liftoff"], values["pressure_touchdown"])
    bad = _verdict(r, values, float(o["gap_tol"]))
    k = values["tension_ratio"]
    values.update(tension_ratio_max_tension=r["K_max_tension"],
                  max_tension_rdiff=abs(k - r["K_max_tension"]) / r["K_max_tension"],
                  n_active_rows=len(sol["p"]),
                  n_other_rows=r["n_other"], friction_sign_mismatch=r["mismatch"],
                  max_tension_status=str(r["first"].status))
    res = checked_result(scene, "saturated", values, arrays, bad,
                         f"K = {k:.8g} at t0 = {values['t0']:g}, mu = {values['mu']:g} "
                         f"(max_tension: {r['K_max_tension']:.8g})")
    res.stats.update(iterations=r["iterations"], n_unknowns=r["n_z"],
                     max_tension_wall_time_s=r["first"].stats.get("wall_time_s"),
                     wall_time_s=time.perf_counter() - t_start)
    return res
