"""Method ``max_tension`` of the ``sliding_clasp``: maximise T1 over the static equilibria of
both rods in 3D with Coulomb friction in the cone (CasADi + IPOPT; the NLP in
:mod:`claspopt.sliding_clasp.equilibrium`, the discretisation in
:mod:`claspopt.sliding_clasp.discrete`).

Procedure: the frictionless start (:mod:`claspopt.sliding_clasp.start`); then the NLP at
``mu_k = mu k / mu_steps`` (k = 0..mu_steps, warm-started; with ``mu = 0`` or without effect
``friction`` only k = 0), each solve followed by the row and trust-box loop (rows the solution
needs but the NLP lacks, or a node on the box: rebuild with the union and re-solve, warm,
from the solution carried to the new rows) and the penalty loop (weight x10, at most 3 times,
while complementarity is violated). :func:`run` continues in ``t0``: each load is a cold
solve from the previous load's state (a primal-dual warm start across loads was measured
worse). The NLP of one row set is built once (its derivatives term by term,
:mod:`claspopt.sliding_clasp.families`) and cached for the whole run. :func:`curve`
continues the same way and solves cold for its branch check only where K drops by more than
1 %, a load fails, the contact clusters change, and at the last load; with the opt-in
``corrector`` the loads after the first are first sought by the Newton corrector of
:mod:`claspopt.sliding_clasp.corrector` (accepted when this module's checks pass; its root
can be another saturated state than this method's maximum, see :func:`curve`).

With ``rigid_B = "ideal_clasp"`` (:mod:`claspopt.sliding_clasp.rigid_b`) rod B is fixed on
the ideal clasp's shape, A starts from its ideal shape (no potential start: the first NLP is
the mu = 0 one) and the NLP is :class:`~claspopt.sliding_clasp.rigid_b.RigidMaxTension`.

Polish (default on; ``polish=False`` in :func:`run`, :func:`solve`, :func:`curve`): each
answer is followed by the corrector's root from the previous path point and IPOPT at a small
barrier from it, kept only when K is larger and every check passes
(:mod:`claspopt.sliding_clasp.polish`; values ``polished``, ``polish_gain``).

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
from .corrector import Corrector
from .discrete import Geometry
from .equilibrium import MaxTension
from .outputs import ACTIVE, COMPLEMENTARITY_TOL, checked_result, checks, outputs
from .polish import kept as _polish
from .polish import options as _options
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


def _setup(scene: Scene, mesh: float, polish: bool | None = None
           ) -> tuple[Geometry, dict[str, Any], dict[str, Any], float]:
    """The geometry, the start state (planar start, or A's ideal shape with a rigid B), the
    method options (:func:`_options`) and ``mu``."""
    p = scene.params
    o = _options(scene, polish)
    mu = float(p["mu"]) if "friction" in scene.effects else 0.0
    if p["rigid_B"] == "ideal_clasp":  # B fixed on the ideal clasp's shape, A's ideal start
        geo, state = rigid_setup(p, mesh)
    else:
        planar = planar_start(scene, mesh)
        geo = geometry(scene, mesh, planar["L"])
        state = resample(planar, geo, planar["L"])
    return geo, state, o, mu


def _first_load(geo: Geometry, state: dict[str, Any], o: dict[str, Any], t0: float,
                mu: float, cache: dict) -> tuple[dict[str, Any], tuple | None]:
    """The first load: the frictionless start (or the mu = 0 NLP with a rigid B), then the
    NLP at ``mu k / mu_steps``, k = 0 .. mu_steps. (Measured and dropped: the corrector's
    Newton path in mu instead of the steps k >= 1, then one NLP solve at mu: 40 s CPU
    against 15 s, configuration 1, t0 = 0.05, mesh 0.2, on shared cores.)"""
    if isinstance(geo, RigidGeometry):  # no potential start: the mu = 0 NLP
        pairs = interior_pairs(select_pairs_3d(state, **BUILD), geo)
        lam = np.zeros(len(pairs.a_nodes) + len(pairs.b_nodes))
    else:
        state, pairs, lam = frictionless(geo, state, t0, o["tol"], o["max_iter"], cache)
    cur: dict[str, Any] = {"state": state, "pairs": pairs, "K": 1.0, "p": lam / t0,
                           "f": np.zeros_like(lam), "x": None}
    seed, m_prev = None, 0.0
    for m in [0.0] + ([mu * k / o["mu_steps"] for k in range(1, o["mu_steps"] + 1)]
                      if mu > 0 else []):
        seed = (m_prev, cur, "mu") if cur["x"] is not None else None
        cur, m_prev = _solve_mu(geo, cur, o, t0, m, cache), m
    return cur, seed


def _next_load(geo: Geometry, prev: dict[str, Any], prev_t0: float, o: dict[str, Any],
               t0: float, mu: float, cache: dict) -> dict[str, Any]:
    """A later load, cold from the previous load's state (a primal-dual warm start across
    loads measured worse: 60-200 iterations and at t0 = 0.06 a worse local maximum)."""
    cur = {**prev, "x": None, "p": prev["p"] * prev_t0 / t0, "f": prev["f"] * prev_t0 / t0}
    return _solve_mu(geo, cur, o, t0, mu, cache)


def run(scene: Scene, mesh: float, t0s: Iterable[float] | None = None,
        keep_going: bool = False, polish: bool | None = None
        ) -> list[tuple[Geometry, dict[str, Any]]]:
    """Solve the scene on ``mesh`` at each dead load of ``t0s`` (default: the scene's t0),
    continued in t0 from the first; returns ``(geometry, solution)`` per load. A failed load
    raises its :class:`SolverError`; with ``keep_going`` it is ``(geometry, error)`` instead
    and the continuation goes on from the last solved load. Each answer is polished
    (:mod:`claspopt.sliding_clasp.polish`: from the last ``mu`` step at the first load, from
    the previous load's kept answer after it) unless ``polish`` is false (default: the
    option ``polish``, else on)."""
    loads = [float(scene.params["t0"])] if t0s is None else [float(t) for t in t0s]
    geo, state, o, mu = _setup(scene, mesh, polish)
    cache: dict = {}
    out: list[tuple[Geometry, dict[str, Any]]] = []
    prev: dict[str, Any] | None = None
    prev_t0 = loads[0]
    for t0 in loads:
        try:
            if prev is None:
                cur, seed = _first_load(geo, state, o, t0, mu, cache)
            else:
                cur, seed = _next_load(geo, prev, prev_t0, o, t0, mu, cache), (prev_t0, prev,
                                                                                "t0")
            cur = _polish(geo, o, cache, cur, seed, t0, mu, mesh)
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
    values.update({k: v for k, v in sol.get("polish", {}).items()
                   if k in ("polished", "polish_gain", "tension_ratio_unpolished",
                            "polish_reason", "polish_cpu_s", "polish_corrector_K")})
    # the whole row set (kind 0: A's node against B's segment, 1: B's node against A's
    # segment; node; segment) and every row's normal force over t0: method saturated's input
    pr = sol["pairs"]
    arrays["rows"] = np.array([(0, i, j) for i, j in pr.a_nodes]
                              + [(1, i, j) for i, j in pr.b_nodes], dtype=np.int64).reshape(-1, 3)
    arrays["row_force"] = np.asarray(u["p"], dtype=float)
    return values, arrays, bad


def solve(scene: Scene, polish: bool | None = None) -> Result:
    """Solve a ``sliding_clasp`` scene (module docstring); a failed solve raises
    :class:`SolverError`, a failed check gives ``success=False`` with its status. ``polish``:
    see :func:`run` (both meshes of the mesh check are polished)."""
    t_start = time.perf_counter()
    o = scene.method_options("max_tension")
    geo, sol = run(scene, o["mesh"], polish=polish)[0]
    values, arrays, bad = _result(scene, geo, sol, o["mesh"])
    if o["mesh_check"]:
        _, coarse = run(scene, 2 * o["mesh"], polish=polish)[0]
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
                     wall_time_s=time.perf_counter() - t_start,
                     polished=bool(values.get("polished", False)))
    return res


#: a cold solve beats the continued one when its K is larger by more than this (relative)
BRANCH_RTOL = 1e-6
#: the branch check's trigger: K below the previous load's by more than this (relative)
BRANCH_DROP = 0.01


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


def contact_clusters(sol: dict[str, Any]) -> int:
    """The number of contact clusters along A: rows in contact (force above ``ACTIVE`` times
    the largest) placed at A's node (A's node rows) or segment (B's node rows), split where
    consecutive places are more than 2 segments apart."""
    p, pairs = np.asarray(sol["p"]), sol["pairs"]
    on = p > ACTIVE * max(float(np.max(p, initial=0.0)), 1e-300)
    where = np.array([i for i, _ in pairs.a_nodes] + [j + 0.5 for _, j in pairs.b_nodes])
    s = np.sort(where[on]) if on.size else np.zeros(0)
    return int(s.size > 0) + int(np.sum(np.diff(s) > 2.0))


def _trigger(prev: dict[str, Any] | None, cur: Any, last: bool) -> str:
    """Why a load needs the cold solve of the branch check ('' if it does not), the first
    that applies of: the continuation failed, K dropped by more than :data:`BRANCH_DROP`,
    the curve's last load, the contact clusters changed."""
    if isinstance(cur, SolverError) or prev is None:
        return "continuation failed"
    if cur["K"] < prev["K"] * (1.0 - BRANCH_DROP):
        return f"K dropped {prev['K']:.6g} -> {cur['K']:.6g}"
    if last:
        return "last load"
    if contact_clusters(cur) != contact_clusters(prev):
        return f"contact clusters {contact_clusters(prev)} -> {contact_clusters(cur)}"
    return ""


def _continue(geo: Geometry, cor: Corrector | None, prev: dict[str, Any] | None,
              prev_t0: float, t0: float, mu: float, o: dict[str, Any], state: dict,
              cache: dict) -> tuple[Any, dict[str, Any]]:
    """One load of :func:`curve`: the corrector, else max_tension (the first load: from the
    start) and its polish; the solution (or the :class:`SolverError`) and the corrector's
    diagnostics."""
    info: dict[str, Any] = {"corrected": False}
    try:
        if prev is None:
            sol, seed = _first_load(geo, state, o, t0, mu, cache)
            return _polish(geo, o, cache, sol, seed, t0, mu, o["mesh"]), info
        if cor is not None:
            sol, cinfo = cor.correct(t0, mu)
            info.update(corrector_newton_iterations=cinfo["newton_iterations"],
                        corrector_substeps=cinfo["substeps"])
            if sol is not None:
                info["corrected"] = True
                return sol, info
            info["corrector_rejected"] = cinfo["reason"]
        sol = _next_load(geo, prev, prev_t0, o, t0, mu, cache)
        return _polish(geo, o, cache, sol, (prev_t0, prev, "t0"), t0, mu, o["mesh"]), info
    except SolverError as exc:
        return exc, info


def curve(scene: Scene, t0s: Iterable[float], branch_check: bool | str = True,
          corrector: bool = False, polish: bool | None = None) -> list[Result]:
    """K(t0) by continuation in t0 on the scene's mesh (no mesh check), one result per load
    (``success=False`` with the status of a failed check, or of a failed solve: the curve
    goes on from the last solved load, from the kept maximum).

    ``branch_check``: a load is also solved cold (from the frictionless start at that load)
    and the larger maximum kept, with ``tension_ratio_continued``, ``tension_ratio_cold``,
    ``branch_switched`` and ``branch_trigger`` (why) in its values: with ``True`` where
    :func:`_trigger` asks (the contact clusters change, K drops by more than
    :data:`BRANCH_DROP`, the continuation failed, the last load), with ``"every"`` at every
    load after the first (the former default), with ``False`` never. The continuation can
    end on a lower local maximum that passes every check (configuration 4, mesh 0.2,
    continued from t0 = 0.02 to 0.05: K = 1.1523 with two contact rows, K dropping from
    1.6010: the trigger fires; cold 1.3885): a maximum is only as good as the starts it was
    sought from. Measured (mesh 0.2, 20 loads geomspace(0.01, 0.1), 2 shared cores): the
    trigger solved cold at 4 loads of configuration 1 (clusters 1 <-> 2 at the arc's end;
    the cold K never larger, 1.8985 against 2.1058 at 0.0546) and at 1 of configuration 4
    (the last): 265 s and 205 s CPU, against about 770 and 655 s with ``"every"``
    (continuation plus 19 cold solves of 25-34 s). A lower maximum reached with K falling by
    less than 1 % per load and the clusters unchanged is not caught.

    ``corrector`` (experimental, off by default; not with ``rigid_B``): after the first load
    each load is first sought by the Newton corrector (:mod:`claspopt.sliding_clasp.corrector`,
    warm from the previous load, accepted when max_tension's checks pass; values
    ``corrected``, ``corrector_newton_iterations``), else by max_tension (then polished).
    ``polish``: see :func:`run` (the cold solves of the branch check are polished too)."""
    o = scene.method_options("max_tension")
    loads = [float(t) for t in t0s]
    geo, state, oo, mu = _setup(scene, o["mesh"], polish)
    cache: dict = {}
    fast = corrector and not isinstance(geo, RigidGeometry)
    cor = Corrector(geo, o["mesh"], oo, cache) if fast else None
    out: list[Result] = []
    prev: dict[str, Any] | None = None
    prev_t0 = loads[0]
    for k, t0 in enumerate(loads):
        sc = scene.with_params(t0=t0)
        sol, cinfo = _continue(geo, cor, prev, prev_t0, t0, mu, oo, state, cache)
        why = ("" if not branch_check or k == 0 else "every load" if branch_check == "every"
               else _trigger(prev, sol, k == len(loads) - 1))
        cold = run(sc, o["mesh"], None, True, polish)[0] if why else None
        (geo_k, best), info = _better((geo, sol), cold)
        if isinstance(best, SolverError):
            out.append(Result.failure(sc.model, "max_tension", tuple(sc.effects),
                                      dict(sc.params), best.status, str(best)))
            continue
        values, arrays, bad = _result(sc, geo_k, best, o["mesh"])
        if cold is not None:
            values.update(info)
        if branch_check and k > 0:
            values["branch_trigger"] = why
        if fast:
            values.update(cinfo, corrected=bool(cinfo["corrected"]
                                                and not info["branch_switched"]))
        out.append(checked_result(sc, "max_tension", values, arrays, bad))
        prev, prev_t0 = best, t0  # the kept maximum, checked or not, as run() goes on
        if cor is not None and not values.get("corrected", False):
            cor.seed(t0, best)
    return out
