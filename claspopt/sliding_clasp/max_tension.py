"""Method ``max_tension`` of the ``sliding_clasp``: maximise T1 over the static equilibria of
both rods in 3D with Coulomb friction in the cone (CasADi + IPOPT; the NLP in
:mod:`claspopt.sliding_clasp.equilibrium`, the discretisation in
:mod:`claspopt.sliding_clasp.discrete`).

Procedure: the frictionless start (:mod:`claspopt.sliding_clasp.start`); then the NLP at
``mu_k = mu k / mu_steps`` (k = 0..mu_steps, warm-started; with ``mu = 0`` or without effect
``friction`` only k = 0), each solve followed by the row and trust-box loop (rows the solution
needs but the NLP lacks, or a node on the box: rebuild with the union and re-solve, warm,
from the solution carried to the new rows) and the penalty loop (weight x10, at most 3 times,
while complementarity is violated). :func:`curve` continues in ``t0``: each load is a cold
solve from the previous load's state (a primal-dual warm start across loads was measured
worse). The NLP of one row set is built once (its derivatives term by term,
:mod:`claspopt.sliding_clasp.families`) and cached for the whole run.

With ``rigid_B = "ideal_clasp"`` (:mod:`claspopt.sliding_clasp.rigid_b`) rod B is fixed on
the ideal clasp's shape, A starts from its ideal shape (no potential start: the first NLP is
the mu = 0 one) and the NLP is :class:`~claspopt.sliding_clasp.rigid_b.RigidMaxTension`.

Success requires the checks of :mod:`claspopt.sliding_clasp.outputs` and, with
``mesh_check``, K on the mesh twice as coarse within ``mesh_rtol``. Without effect
``surface_moment`` friction acts on the centrelines and twist is not modelled; with it rod B
twists under the friction's moment about the centrelines (:mod:`claspopt.sliding_clasp.twist`).
Param ``reverse`` puts the dead load ``t0`` at the high guide (A's last node) and ``K t0`` at
the low one: the same NLP with the two axial rows swapped (node numbering, rows and start
unchanged), so the mirror image of the forward solution is an answer, not an input.

K(t0) is not monotonic at low loads, and that is the model's physics (task slidet0;
configuration 1, mu = 0.32, mesh 0.2): K = 1.8743, 1.8500, 1.9121, 1.9971, 2.0718 at
t0 = 0.01 ... 0.05, a minimum where A's contact switches from a point (rows within
0.1-0.2 D of A at 0.01, 0.02) to an arc (0.8 D at 0.03, theta_A = 133 deg). It is not the
mesh (1.8901 / 1.8605 at t0 = 0.01 / 0.02 on mesh 0.1, 1.9265 / 1.8572 on 0.4) nor another
maximum (cold and continued starts, 0.01 -> 0.02 and back, agree to 1e-8). The ``elastic_capstan``
with ``extensible`` has the same minimum (point branch 1.8607, 1.8530, 1.8454 at 0.01, 0.015,
0.02, falling about 0.85 t0 relatively through the stretch; arc 1.8668, 1.9430, 2.0142 at
0.03, 0.04, 0.05); here, in addition, the fixed pulleys tilt the strands inwards (11.5 + 7.6
deg at mid-height at 0.01, 7.6 + 4.9 at 0.02, mesh 0.1), a wrap that shrinks as the load
narrows the strands' elastica tails.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable
from typing import Any

import numpy as np

from ..elastic.nlp3d_solver import select_pairs_3d
from ..numerics.ipopt import solve_checked
from ..result import Result, SolverError, Status
from ..scene import Scene
from .discrete import Geometry
from .equilibrium import MaxTension
from .outputs import COMPLEMENTARITY_TOL, checked_result, checks, outputs
from .rigid_b import RigidGeometry, nlp_class, rigid_setup
from .spec import clamp_angle_B
from .start import BUILD, NEED, TRUST, frictionless, interior_pairs, planar_start, resample

__all__ = ["solve", "curve", "run"]

_ROUNDS = 6
_RAISES = 3


def geometry(scene: Scene, mesh: float, L: float) -> Geometry:
    """Uniform meshes of segment length ~``mesh`` for A of length ``L`` and for B."""
    p = scene.params
    return Geometry.build(p["w_A"], p["h"], p["guide_angle_A_deg"], p["l_B"], p["w_B"],
                          clamp_angle_B(p), p["bending_ratio"], max(int(round(L / mesh)), 8),
                          max(int(round(p["l_B"] / mesh)), 8), p["stiffness_ratio_B"],
                          p["x_A"], surface_moment="surface_moment" in scene.effects,
                          neo_hookean="neo_hookean" in scene.effects,
                          thinning="thinning" in scene.effects)


def _on_box(x: np.ndarray, lbx: np.ndarray, ubx: np.ndarray, k: int) -> bool:
    free = (ubx > lbx)[:k]
    return bool(np.any(free & ((x[:k] - lbx[:k] < 1e-6 * TRUST)
                               | (ubx[:k] - x[:k] < 1e-6 * TRUST))))


def _solve_mu(geo: Geometry, start: dict[str, Any], o: dict[str, Any], t0: float,
              mu: float, cache: dict) -> dict[str, Any]:
    """One maximal-tension solve at ``mu`` from ``start`` (``state``, ``pairs``, ``K``,
    ``p``, ``f`` and, for a warm start, ``x``/``lam_x``/``lam_g`` of the same row set)."""
    pairs, rho, iters = start["pairs"], float(o["penalty"]), 0
    state, K, p, f = start["state"], start["K"], start["p"], start["f"]
    warm = start.get("x") is not None
    make = nlp_class(geo)
    for _ in range(_ROUNDS + _RAISES):
        if pairs not in cache:
            cache[pairs] = make(geo, pairs, o["tol"], o["max_iter"], o["rowwise"],
                                o["reverse"])
        nlp: MaxTension = cache[pairs]
        x0 = start["x"] if warm else nlp.pack(state, K, p, f)
        lbx, ubx, lbg, ubg = nlp.bounds(x0, TRUST, mu == 0.0)
        args = {"x0": np.clip(x0, lbx, ubx), "p": [t0, mu, rho], "lbx": lbx, "ubx": ubx,
                "lbg": lbg, "ubg": ubg}
        if warm:
            args.update(lam_x0=start["lam_x"], lam_g0=start["lam_g"])
        sol, st = solve_checked(nlp.solver(warm), args,
                                f"sliding_clasp/max_tension at t0 = {t0:g}, mu = {mu:g}")
        iters += st["iterations"]
        u = nlp.unpack(sol["x"])
        rows = nlp.parts(sol["x"], args["p"])
        need = interior_pairs(select_pairs_3d(u, **NEED), geo)
        boxed = _on_box(sol["x"], lbx, ubx, nlp.n_pos)
        comp = float(np.max(np.abs(u["p"] * rows["gap"]), initial=0.0))
        out = {"state": u, "pairs": pairs, "K": u["K"], "p": u["p"], "f": u["f"],
               "x": sol["x"], "lam_x": sol["lam_x"], "lam_g": sol["lam_g"], "rows": rows,
               "nlp": nlp, "iterations": iters, "rho": rho, "energy": float(rows["energy"][0])}
        if not pairs.covers(need) or boxed:
            pairs = pairs.union(interior_pairs(select_pairs_3d(u, **BUILD), geo))
            if pairs not in cache:
                cache[pairs] = make(geo, pairs, o["tol"], o["max_iter"], o["rowwise"],
                                    o["reverse"])
            x, lam_x, lam_g = cache[pairs].carry(nlp, sol["x"], sol["lam_x"], sol["lam_g"])
            start, warm = {"x": x, "lam_x": lam_x, "lam_g": lam_g}, True
            continue
        if comp <= COMPLEMENTARITY_TOL or rho >= o["penalty"] * 10 ** _RAISES:
            return out
        rho *= 10.0
        start, warm = out, True
    raise SolverError(f"sliding_clasp/max_tension at t0 = {t0:g}, mu = {mu:g}: the rows, the "
                      "trust box or the penalty did not settle", Status.ACTIVE_SET_NOT_CONVERGED)


def run(scene: Scene, mesh: float, t0s: Iterable[float] | None = None,
        keep_going: bool = False) -> list[tuple[Geometry, dict[str, Any]]]:
    """Solve the scene on ``mesh`` at each dead load of ``t0s`` (default: the scene's t0),
    continued in t0 from the first; returns ``(geometry, solution)`` per load. A failed load
    raises its :class:`SolverError`; with ``keep_going`` it is ``(geometry, error)`` instead
    and the continuation goes on from the last solved load."""
    p = scene.params
    o = {**scene.method_options("max_tension"), "reverse": bool(p["reverse"])}
    mu = float(p["mu"]) if "friction" in scene.effects else 0.0
    loads = [float(p["t0"])] if t0s is None else [float(t) for t in t0s]
    if p["rigid_B"] == "ideal_clasp":  # B fixed on the ideal clasp's shape, A's ideal start
        geo, state = rigid_setup(p, mesh)
    else:
        planar = planar_start(scene, mesh)
        geo = geometry(scene, mesh, planar["L"])
        state = resample(planar, geo, planar["L"])
    cache: dict = {}
    out: list[tuple[Geometry, dict[str, Any]]] = []
    prev: dict[str, Any] | None = None
    prev_t0 = loads[0]
    for t0 in loads:
        if prev is None and isinstance(geo, RigidGeometry):  # no potential start: mu = 0 NLP
            pairs = interior_pairs(select_pairs_3d(state, **BUILD), geo)
            lam = np.zeros(len(pairs.a_nodes) + len(pairs.b_nodes))
        elif prev is None:
            state, pairs, lam = frictionless(geo, state, t0, o["tol"], o["max_iter"], cache)
        if prev is None:
            cur: dict[str, Any] = {"state": state, "pairs": pairs, "K": 1.0, "p": lam / t0,
                                   "f": np.zeros_like(lam), "x": None}
            steps = [0.0] + ([mu * k / o["mu_steps"] for k in range(1, o["mu_steps"] + 1)]
                             if mu > 0 else [])
        else:
            # cold from the previous load's state (a primal-dual warm start across loads
            # measured worse: 60-200 iterations and at t0 = 0.06 a worse local maximum)
            cur, steps = {**prev, "x": None, "p": prev["p"] * prev_t0 / t0,
                          "f": prev["f"] * prev_t0 / t0}, [mu]
        try:
            for m in steps:
                cur = _solve_mu(geo, cur, o, t0, m, cache)
        except SolverError as exc:
            if not keep_going:
                raise
            out.append((geo, exc))
            continue
        out.append((geo, cur))
        prev, prev_t0 = cur, t0
    return out


def _result(scene: Scene, geo: Geometry, sol: dict[str, Any], mesh: float) -> tuple:
    p = scene.params
    mu = float(p["mu"]) if "friction" in scene.effects else 0.0
    u, rows = sol["state"], sol["rows"]
    s = {"A": geo.s_A(u["L"]), "B": geo.s_B()}
    values, arrays = outputs(u, rows, sol["pairs"], s, float(p["t0"]), mu, sol["energy"])
    if p["reverse"]:  # A's touch-down is at its high node index when it slides backwards
        values["pressure_touchdown"], values["pressure_liftoff"] = (
            values["pressure_liftoff"], values["pressure_touchdown"])
    bad = checks(u, rows, values, mu, mesh)
    # the whole row set (kind 0: A's node against B's segment, 1: B's node against A's
    # segment; node; segment) and every row's normal force over t0: method saturated's input
    pr = sol["pairs"]
    arrays["rows"] = np.array([(0, i, j) for i, j in pr.a_nodes]
                              + [(1, i, j) for i, j in pr.b_nodes], dtype=np.int64).reshape(-1, 3)
    arrays["row_force"] = np.asarray(u["p"], dtype=float)
    return values, arrays, bad


def solve(scene: Scene) -> Result:
    """Solve a ``sliding_clasp`` scene (module docstring); a failed solve raises
    :class:`SolverError`, a failed check gives ``success=False`` with its status."""
    t_start = time.perf_counter()
    o = scene.method_options("max_tension")
    geo, sol = run(scene, o["mesh"])[0]
    values, arrays, bad = _result(scene, geo, sol, o["mesh"])
    if o["mesh_check"]:
        _, coarse = run(scene, 2 * o["mesh"])[0]
        values["tension_ratio_coarse"] = k2 = coarse["K"]
        values["mesh_error"] = err = abs(values["tension_ratio"] - k2) / values["tension_ratio"]
        if err > o["mesh_rtol"]:
            bad.append((Status.MESH_NOT_CONVERGED, f"K = {values['tension_ratio']:.6g} on mesh "
                        f"{o['mesh']:g} and {k2:.6g} on {2 * o['mesh']:g}: relative difference "
                        f"{err:.2e} > mesh_rtol = {o['mesh_rtol']:g}"))
    res = checked_result(scene, "max_tension", values, arrays, bad,
                         f"K = {values['tension_ratio']:.6g} at t0 = {values['t0']:g}, "
                         f"mu = {values['mu']:g}")
    res.stats.update(iterations=sol["iterations"], penalty_final=sol["rho"],
                     n_variables=sol["nlp"].n_x, n_constraints=sol["nlp"].n_g,
                     wall_time_s=time.perf_counter() - t_start)
    return res


#: a cold solve beats the continued one when its K is larger by more than this (relative)
BRANCH_RTOL = 1e-6


def _better(cont: tuple, cold: tuple | None) -> tuple[tuple, dict[str, Any]]:
    """The larger of the continued and the cold maximum (a failed one loses) and the branch
    check's values."""
    (_, a), b = cont, (cold[1] if cold is not None else None)
    ka = None if isinstance(a, SolverError) else float(a["K"])
    kb = None if b is None or isinstance(b, SolverError) else float(b["K"])
    info: dict[str, Any] = {"tension_ratio_continued": ka if ka is not None else math.nan,
                            "tension_ratio_cold": kb if kb is not None else math.nan}
    use_cold = kb is not None and (ka is None or kb > ka * (1.0 + BRANCH_RTOL))
    info["branch_switched"] = bool(use_cold)
    return (cold if use_cold else cont), info


def curve(scene: Scene, t0s: Iterable[float], branch_check: bool = True) -> list[Result]:
    """K(t0) by continuation in t0 on the scene's mesh (no mesh check), one result per load
    (``success=False`` with the status of a failed check, or of a failed solve: the curve
    goes on from the last solved load).

    ``branch_check``: every load after the first is also solved cold (from the frictionless
    start at that load) and the larger maximum is kept, with ``tension_ratio_continued``,
    ``tension_ratio_cold`` and ``branch_switched`` in its values. The continuation can end on
    a lower local maximum that passes every check (configuration 4, mesh 0.2, continued from
    t0 = 0.02 to 0.05: K = 1.1523 with two contact rows, against 1.6433 cold): a maximum is
    only as good as the starts it was sought from. Costs one cold solve per load."""
    o = scene.method_options("max_tension")
    loads = [float(t) for t in t0s]
    out = []
    for k, (t0, cont) in enumerate(zip(loads, run(scene, o["mesh"], loads, True),
                                       strict=True)):
        sc = scene.with_params(t0=t0)
        cold = run(sc, o["mesh"], None, True)[0] if branch_check and k > 0 else None
        (geo, sol), info = _better(cont, cold)
        if isinstance(sol, SolverError):
            out.append(Result.failure(sc.model, "max_tension", tuple(sc.effects),
                                      dict(sc.params), sol.status, str(sol)))
            continue
        values, arrays, bad = _result(sc, geo, sol, o["mesh"])
        if cold is not None:
            values.update(info)
        out.append(checked_result(sc, "max_tension", values, arrays, bad))
    return out
