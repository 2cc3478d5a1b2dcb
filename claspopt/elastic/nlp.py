"""Method ``nlp`` of the ``elastic_clasp``: energy minimisation of two planar symmetric
half-rods with non-penetration (CasADi + IPOPT), load continuation and self-checks.

Formulation (:mod:`claspopt.elastic.nlp_model`): the half of the clasp's potential,
``U_A + U_B (+ 2 C_quarter) - f_z h``, over lifted node positions and per-segment section
angles (and the stretches and shear strains of the effects, :mod:`claspopt.elastic.terms`),
with node-to-segment non-penetration in both directions (:mod:`claspopt.elastic.nlp_pairs`).
Assumption (stated, as for the frictionless ideal clasp): each rod stays in its plane and is
symmetric about the other rod's plane.

A scene's load is reached by warm-started continuation from ``start_f_z`` up
(:func:`claspopt.numerics.continuation.follow`); a prescribed ``h`` by bracketing the load.
Every result is re-solved on the halved mesh (``theta_mesh_error_deg``; above
``theta_tol_deg`` the status is ``mesh_not_converged``) and checked
(:func:`claspopt.elastic.nlp_post.checks`). :func:`curve` follows a list of loads, checks
that the opening angles fall monotonically along it, and returns one result per load; from
its second load on, each load is first corrected by Newton's method on the KKT system of the
current active set (:mod:`claspopt.elastic.nlp_newton`, from the secant predictor), accepted
only when its own checks and :func:`assess`'s pass, else solved by IPOPT as before.

Which opening angle to trust. The rows of the apex nodes act on the other rod's C^1 curve
(:mod:`claspopt.elastic.nlp_curve`) and theta at the extreme contact point is read from its
tangent: on the polyline the corner contacts stuck to vertices and theta moved by a few
degrees between meshes with no order (configuration 3, extensible, f_z = 0.05, meshes
0.1/0.05/0.025: theta_A 108.95/106.69/107.31; bvp 107.18). Now (meshes 0.1/0.05/0.025)
theta_A is 107.057/107.109/107.177 and theta_B 81.307/81.587/81.511 against bvp's 107.181
and 81.485 (errors -0.124/-0.072/-0.005 and -0.178/+0.102/+0.026 deg: B's fall by 3.9 from
0.05 to 0.025, O(h^2); A's successive changes 0.052/0.067 show no clean order yet), and the
halved-mesh change at mesh 0.05 (0.067, 0.075 deg) is within ``theta_tol_deg``; ``h``
12.11852/12.11770/12.11745 against 12.11737 (measured before the clamp windows below). Where
a rod leaves the other with a continuous curvature (the end of a wrapped arc: rod A on a
rigid B, configuration 4's Kirchhoff rods, configuration 1) the gap grows like the cube of
the distance from the lift-off point and the extreme contact row does not converge (rod A on
a rigid B, f_z = 0.05, meshes 0.1/0.05/0.025: 126.11/125.19/124.72 deg against 125.719); there
theta is read from the rod's first integral and curvature continuity at the arc's end
(:mod:`claspopt.elastic.nlp_arc`: 125.813/125.744/125.727, errors 0.094/0.025/0.0076 deg,
order 1.9 then 1.7), the extreme row kept as ``theta_*_extreme_row_deg``. The half-rods'
meshes are fine over ``WINDOW`` from the apex and ``CLAMP_WINDOW`` at the clamp (the clamp's
bending layer on coarse segments carried most of the wall distance's error: configuration 4,
f_z = 0.1, mesh 0.05: h 4.5e-3 off rod_on_cylinder's c_z, 3.8e-4 with the clamp window; at
mesh 0.025 it stays at 4.0e-4, where a uniform mesh gives 1.4e-4: the coarse middle segments
then limit h, not the clamp).
The theta(eps) angles (where the surface gap first
exceeds eps) are what an image of the rods shows as touching and are the better-conditioned
comparison with the paper's measured angles.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..numerics.continuation import bracket, follow, load_path, log_secant_ratio
from ..result import Result, SolverError, Status
from ..scene import Scene, load_scene
from .nlp_post import checks, outputs
from .nlp_solver import Session
from .nlp_start import (
    BRANCH_F_Z,
    BRANCH_STEPS,
    branch_check,
    deferred_check,
    deferred_index,
    hard_twin,
    refined_start,
)
from .spec import clamp_angles

# the names of the functions moved to nlp_start (kept for the tests and callers)
_branch_check, _hard = branch_check, hard_twin

__all__ = ["solve", "curve", "session_of", "refined_start", "BRANCH_F_Z", "BRANCH_STEPS"]

#: load from which the continuation starts (cold, from the guess)
START_F_Z = 0.002
_MONOTONE_TOL_DEG = 1e-6


def session_of(scene: Scene, mesh: float | None = None, rowwise: bool = True) -> Session:
    """The :class:`Session` of a scene (``mesh``: override the option; ``rowwise``: the
    contact rows' derivatives assembled row by row, ``False``: CasADi's own of the same NLP,
    the baseline of :mod:`claspopt.elastic.bench`)."""
    o = scene.method_options("nlp")
    return Session(dict(scene.params), tuple(scene.effects), clamp_angles(scene.params),
                   o["mesh"] if mesh is None else mesh, o["tol"], o["max_iter"],
                   rowwise=rowwise)


def _reach(session: Session, scene: Scene, start: Any = None, check: bool = True) -> Any:
    """The continuation trace to the scene's load (``f_z`` or ``h``). With
    ``compliant_contact`` the hard-contact problem is followed first and its minimum starts
    the compliant solve (a cold compliant start met no contact and did not converge).
    ``check``: the branch check (:func:`~claspopt.elastic.nlp_start.branch_check`) where the
    scene asks for it (``False``: a curve's deferred check makes it later)."""
    if session.compliant:
        hard = _hard(session)
        trace = _reach(hard, scene, start, check)
        p = scene.params
        state, st = session.solve_at(p["f_z"], refined_start(hard, trace.state, session),
                                     h=None if p["f_z"] is not None else p["h"])
        trace.append(trace.loads[-1], state, st)
        return trace
    o = scene.method_options("nlp")
    p, steps = scene.params, o["continuation_steps"]
    if p["f_z"] is not None:
        first = min(START_F_Z, p["f_z"]) if steps else p["f_z"]
        trace = follow(session.solve_at, load_path(p["f_z"], first, steps), state=start)
        if o["branch_check"] and start is None and check:
            _branch_check(session, p["f_z"], steps, trace)
        return trace
    try:
        return bracket(session.solve_at, lambda st: st["sol"]["h"], p["h"], START_F_Z,
                       hand_over=lambda h, st: session.solve_at(None, st, h=h),
                       load_range=(1e-5, 50.0), names=("f_z", "h"))
    except SolverError as exc:
        if "extensible" in scene.effects:
            raise
        raise SolverError(f"h = {p['h']:g} is not reached by the inextensible rods "
                          f"({exc}); add the effect 'extensible'", exc.status) from exc


def _reaction(session: Session, state: dict[str, Any], f_z: float | None) -> float:
    """The load: given, or the clamp force at a prescribed ``h`` (minus its multiplier)."""
    if f_z is not None:
        return float(f_z)
    return float(-state["lam_x"][session.problem(state["pairs"]).i_h])


def _result(scene: Scene, values: dict, arrays: dict, bad: list, stats: dict) -> Result:
    status, msg = (Status.SUCCESS, "energy minimum with non-penetration: "
                   f"{values.get('contact_type')} contact") if not bad else bad[0]
    if bad:
        msg = "; ".join(m for _, m in bad)
    res = Result(model=scene.model, method="nlp", effects=tuple(scene.effects),
                 params=dict(scene.params), success=not bad, status=status, message=msg,
                 values=values, arrays=arrays)
    res.stats.update(stats)
    return res


def assess(scene: Scene, coarse: Session, state: dict, fine: Session | None,
           fine_state: dict | None, f_z: float | None, stats: dict) -> Result:
    """The checked result of a solution and its halved-mesh partner."""
    load = _reaction(coarse, state, f_z)
    values, arrays = outputs(coarse, state, load)
    for key in ("branch_potential_gap", "branch_switched"):
        if key in state:
            values[key] = state[key]
    bad = checks(coarse, state, values)
    tol = scene.method_options("nlp")["theta_tol_deg"]
    if fine_state is not None and fine is not None:
        fv, _ = outputs(fine, fine_state, _reaction(fine, fine_state, f_z))
        err = max(abs(fv["theta_A_deg"] - values["theta_A_deg"]),
                  abs(fv["theta_B_deg"] - values["theta_B_deg"]))
        values["theta_mesh_error_deg"] = float(err)
        values["theta_A_fine_deg"], values["theta_B_fine_deg"] = (fv["theta_A_deg"],
                                                                  fv["theta_B_deg"])
        if err > tol:
            bad.append((Status.MESH_NOT_CONVERGED,
                        f"theta changes by {err:.3g} deg on the halved mesh (mesh = "
                        f"{fine.mesh:g}), more than theta_tol_deg = {tol:g}; refine 'mesh'"))
    return _result(scene, values, arrays, bad, stats)


def solve(scene: Scene) -> Result:
    """Solve an ``elastic_clasp`` scene (module docstring); a failed solve raises
    :class:`SolverError` with the status, a failed check gives ``success=False``."""
    t0 = time.perf_counter()
    o = scene.method_options("nlp")
    coarse = session_of(scene)
    trace = _reach(coarse, scene)
    state, st = trace.state, trace.stats[-1]
    fine = fine_state = None
    if o["check_mesh"]:
        fine = session_of(scene, coarse.mesh / 2)
        f_z = scene.params["f_z"]
        fine_state, _ = fine.solve_at(f_z, refined_start(coarse, state, fine),
                                      h=None if f_z is not None else scene.params["h"])
    stats = {"iterations": trace.sum("iterations"), "solves": trace.n_solves,
             "return_status": st["return_status"], "wall_time_s": time.perf_counter() - t0,
             "n_variables": coarse.problem(state["pairs"]).n_x,
             "n_constraints": coarse.problem(state["pairs"]).n_g,
             **_cost(coarse, fine)}
    return assess(scene, coarse, state, fine, fine_state, scene.params["f_z"], stats)


def curve(scene: Scene, f_z_values: Sequence[float], check_mesh: bool | None = None,
          rowwise: bool = True, newton: bool = True, defer_branch: bool = True
          ) -> list[Result]:
    """One result per load of ``f_z_values``, by continuation along the list (from
    ``START_F_Z`` up to its first load). A failed step is a result with ``success=False``
    and its status (the curve goes on from the last good state); opening angles that rise
    with the load mark the result as ``invariant_violated`` (a branch jump). ``rowwise``:
    see :func:`session_of`. ``newton``: each later load is first corrected by the
    active-set Newton step of :mod:`claspopt.elastic.nlp_newton` from the secant predictor
    (IPOPT's warm-started solve where it refuses, and where its result fails a check of
    :func:`assess`; ``False``: IPOPT at every load, the baseline). Every result's stats
    carry the cost of its point (``cost_*``: IPOPT solves, iterations and seconds, problems
    and solvers built and their seconds, Newton tries, accepted points, steps and
    seconds) and ``newton`` (whether the coarse point is Newton's).

    The scene's branch check runs at the curve's first load ``>= BRANCH_F_Z`` when the
    first load lies below it (``defer_branch``; :mod:`claspopt.elastic.nlp_start`): one cold
    start there against the curve's state, its record (``branch_switched``,
    ``branch_potential_gap``, ``branch_check_load``) in that load's values. Where the cold
    start's potential is lower, the curve is computed again with the check at its first
    point (``defer_branch=False``: that check, as :func:`solve` makes it)."""
    o = scene.method_options("nlp")
    check = o["check_mesh"] if check_mesh is None else check_mesh
    later = deferred_index(f_z_values, o["branch_check"] and defer_branch)
    first = _at_load(scene, f_z_values[0])
    coarse = session_of(first, rowwise=rowwise)
    fine = session_of(first, coarse.mesh / 2, rowwise) if check else None
    hist: dict[str, list] = {"coarse": [], "fine": []}
    out = []
    for k, q in enumerate(f_z_values):
        t0, before = time.perf_counter(), _cost(coarse, fine)
        sc = _at_load(scene, q)
        try:
            res = _point(sc, (coarse, fine), float(q), hist, newton, later is None)
        except SolverError as exc:
            out.append(Result.failure(sc.model, "nlp", sc.effects, sc.params, exc.status,
                                      str(exc)))
            continue
        if later is not None and k >= later:  # the first solved load from there on
            later = None
            record = deferred_check(coarse, float(q), hist["coarse"][-1][1])
            if record.get("branch_switched"):
                return curve(scene, f_z_values, check_mesh, rowwise, newton, False)
            res.values.update({key: v for key, v in record.items()
                               if key != "branch_check_failed"})
            res.stats.update(record)
        res.stats.update({"wall_time_s": time.perf_counter() - t0,
                          **_cost(coarse, fine, before)})
        out.append(res)
    _monotone(out, f_z_values)
    return out


def _point(sc: Scene, sessions: tuple[Session, Session | None], q: float,
           hist: dict[str, list], newton: bool, check: bool = True) -> Result:
    """The checked result at the load ``q`` of :func:`curve` (``hist``: the latest
    ``(load, state)`` of each session, updated; ``check``: the branch check at a first
    point, :func:`_reach`)."""
    coarse, fine = sessions
    took = {"coarse": False, "fine": False}
    states: dict[str, Any] = {}
    why = ""
    for key, session in (("coarse", coarse), ("fine", fine)):
        if session is None:
            states[key] = None
            continue
        h = hist[key]
        if not h:
            start = (_reach(session, sc, check=check).state if key == "coarse"
                     else refined_start(coarse, states["coarse"], session))
            states[key], _ = (start, None) if key == "coarse" else session.solve_at(q, start)
        else:
            states[key], took[key], note = _advance(session, q, h, newton)
            why = why or note
    res = assess(sc, coarse, states["coarse"], fine, states["fine"], q, {})
    if not res.success and (took["coarse"] or took["fine"]):
        # a check failed on a corrected point: IPOPT's step from the same states decides
        why = f"a check failed on Newton's point: {res.message}"
        for key, session in (("coarse", coarse), ("fine", fine)):
            if took[key]:
                states[key], _ = session.solve_at(q, hist[key][-1][1])
        took = dict.fromkeys(took, False)
        res = assess(sc, coarse, states["coarse"], fine, states["fine"], q, {})
    for key in hist:
        if states[key] is not None:
            hist[key][:] = (hist[key] + [(q, states[key])])[-2:]
    res.stats["newton"] = took["coarse"]
    if why:
        res.stats["newton_refused"] = why
    return res


def _advance(session: Session, q: float, hist: list, newton: bool
             ) -> tuple[dict[str, Any], bool, str]:
    """The state at ``q`` from the latest states ``hist`` of a session: Newton's corrector
    if it accepts, else IPOPT's warm-started solve; whether Newton's was taken, and why
    not."""
    (q_old, older), (q_new, state) = ([(None, None)] + hist)[-2:]
    why = ""
    if newton:
        ratio = log_secant_ratio(q_old, q_new, q) if older is not None else 0.0
        new, st = session.correct_at(q, state, older, ratio)
        if new is not None:
            return new, True, ""
        why = st["newton_why"]
    return session.solve_at(q, state)[0], False, why


def _cost(coarse: Session, fine: Session | None, since: dict | None = None
          ) -> dict[str, float]:
    """The sessions' running totals (:attr:`Session.counters`) as ``cost_*`` stats, minus
    ``since`` (the totals at an earlier point)."""
    out = {f"cost_{k}": v + (fine.counters[k] if fine is not None else 0)
           for k, v in coarse.counters.items()}
    if since is not None:
        out = {k: v - since[k] for k, v in out.items()}
    return out


def _at_load(scene: Scene, f_z: float) -> Scene:
    """The scene under load control at ``f_z`` (a given ``h`` is dropped)."""
    d = scene.to_dict(defaults=False)
    d["params"] = {k: v for k, v in d["params"].items() if k != "h"}
    d["params"]["f_z"] = float(f_z)
    return load_scene(d)


def _monotone(results: list[Result], loads: Sequence[float]) -> None:
    """Mark results whose opening angles rise with the load along the curve."""
    last = None
    for k, r in enumerate(results):
        if not r.values:
            continue
        if last is not None:
            dq = np.sign(loads[k] - loads[last])
            for rod in ("A", "B"):
                d = r.values[f"theta_{rod}_deg"] - results[last].values[f"theta_{rod}_deg"]
                if dq * d > _MONOTONE_TOL_DEG + r.values.get("theta_mesh_error_deg", 0.0):
                    r.success, r.status = False, Status.INVARIANT_VIOLATED
                    r.message = (f"theta_{rod} rises by {d:.3g} deg from f_z = "
                                 f"{loads[last]:g} to {loads[k]:g}: a branch jump")
        last = k
