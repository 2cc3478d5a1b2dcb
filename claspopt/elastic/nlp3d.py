"""Method ``nlp_3d`` of the ``elastic_clasp``: the check of the planar symmetric assumption
of method ``nlp`` (issue 13) by both *whole* rods as 3D polylines (CasADi + IPOPT).

Formulation (:mod:`claspopt.elastic.nlp3d_model`): node positions of both rods clamp to
clamp, the turning-angle bending energy (``Bbar/2 psi^2`` per vertex length, second order:
the planar method's discrete bending written in positions),
stretching (effect ``extensible``, linear law) or segment-length constraints, the load work
``-2 f_z h`` (or ``h`` fixed), node-to-segment non-penetration in 3D in both directions
between windowed pairs (:mod:`claspopt.elastic.nlp3d_solver`). No twist (stated and
justified in the model's docstring: the check is of bending and stretching kinematics).
Effects: ``bending`` and ``extensible`` only.

Procedure: the planar symmetric solution of method ``nlp`` (same mesh, ``check_mesh`` off)
is mirrored to whole rods on the same nodes and perturbed asymmetrically and out of plane by
``perturbation`` D (:mod:`claspopt.elastic.nlp3d_start`); the 3D problem is solved from there
at the scene's load, inside a trust box of half-width ``0.5 + 2 perturbation`` D, capped so
that the rods cannot pass through each other within one solve (:func:`cold_trust`: the
start's overlap; :func:`claspopt.elastic.nlp3d_solver.window_trust`: the rows' windows,
0.2 D at mesh 0.05), re-centred while the solution presses on it (warm re-solves); if IPOPT
fails, again from the start with a 0.1 D box.
These solves use node-to-segment rows on the polylines; from their minimum the problem
is solved again (warm) with every row on the other rod's C^1 curve (the minimum reported: on the
polyline the contact can stick at a vertex, :mod:`claspopt.elastic.nlp3d_model`). The
reference (the unperturbed start) goes through the same two stages.

Check values: ``out_of_plane_A/B`` (max |y| of A, |x| of B), ``asymmetry_A/B`` (max distance
of a node from the mirror image of its partner on the other half), ``planar_distance`` (max
node distance to the planar solution on the same nodes), each also ``_start`` (at the
perturbed start), ``energy_difference`` (3D minus planar stored energy), ``planar_energy_3d``
(the 3D functional at the mirrored planar solution), and the differences of theta and h to
the planar method. Tolerances:

* ``out_of_plane``, ``asymmetry`` <= ``SYMMETRY_TOL`` = 1e-5 D: the discrete 3D problem is
  exactly mirror-symmetric (symmetric nodes, energy, clamps), so a symmetric minimum is
  symmetric to the solver's precision (measured ~1e-8 D at tol 1e-9); 1e-5 D is far below
  the perturbation and the mesh error and far above the solver noise.
* ``planar_distance`` <= ``PLANAR_TOL`` = 1e-4 D: the distance to this problem's own planar
  symmetric minimum, the 3D solve from the *unperturbed* mirrored planar solution (the
  reference). Since stop 10 the planar method's apex rows act on a C^1 curve while these 3D
  rows act on the polyline, so the planar method's solution is no longer a stationary point
  here; the reference removes that discretisation difference from the check, which is about
  the return from the perturbed start (measured 1e-7 D before the change, when the two
  problems coincided). The differences to the planar method (``*_difference``,
  ``energy_difference``, ``planar_method_distance``) are reported, not checked: they are the
  two discretisations' difference, O(h^2).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from ..api import solve as api_solve
from ..result import Result, SolverError, Status
from ..scene import Scene, load_scene
from ..spec import SceneError
from .nlp3d_model import Rods3D
from .nlp3d_post import checks, outputs
from .nlp3d_solver import solve_3d
from .nlp3d_start import (
    clamp_tangents,
    mirror_error,
    mirror_planar,
    node_distance,
    out_of_plane,
    perturb,
)
from .spec import clamp_angles

__all__ = ["solve", "SUPPORTED", "SYMMETRY_TOL", "PLANAR_TOL", "planar_solution", "cold_trust"]

SUPPORTED = ("bending", "extensible")
SYMMETRY_TOL = 1e-5
PLANAR_TOL = 1e-4
#: half-widths (D) of the trust box: the first try (plus twice the perturbation), the fallback
TRUST = (0.5, 0.1)
#: the share of the relative motion a pass-through needs that one solve's box may allow
PASS_SAFETY = 0.8


def cold_trust(perturbation: float, min_gap_start: float) -> float:
    """Half-width (D) of the first solve's box: ``TRUST[0] + 2 perturbation``, capped so that
    the relative motion of two rods' points (at most twice the half-width) stays below
    ``PASS_SAFETY`` times the ``2 + min_gap`` D a node needs to pass through the other tube
    from the start (the rows are unsigned distances and IPOPT's iterates may be infeasible:
    at mesh 0.05 the uncapped 0.9 D box let rod A pass through rod B from the start's
    0.2 D overlap, after which h rose by the box width every round). Later solves start
    feasible (a pass needs 2 D): the same cap holds for them."""
    return min(TRUST[0] + 2 * perturbation,
               PASS_SAFETY * (2.0 + min(float(min_gap_start), 0.0)) / 2.0)


def _check_effects(scene: Scene) -> None:
    bad = [e for e in scene.effects if e not in SUPPORTED]
    if bad:
        raise SceneError(f"effects: {bad[0]!r} is not supported by method 'nlp_3d'; it "
                         f"supports only {list(SUPPORTED)!r} (got {list(scene.effects)!r})")


def planar_solution(scene: Scene, mesh: float) -> Result:
    """Method ``nlp`` on the same scene at ``mesh`` (``check_mesh`` off)."""
    o = scene.method_options("nlp_3d")
    d = scene.to_dict(defaults=False)
    d["method"] = "nlp"
    d["options"] = {"nlp": {"mesh": mesh, "tol": o["tol"], "check_mesh": False}}
    return api_solve(load_scene(d))


def _rods(scene: Scene, start: dict[str, Any]) -> Rods3D:
    p = scene.params
    cA, cB = clamp_angles(p)
    return Rods3D(h_A=np.diff(start["s_A"]), h_B=np.diff(start["s_B"]),
                  ends_A=(np.array([-p["w_A"] / 2, 0.0, 0.0]),
                          np.array([p["w_A"] / 2, 0.0, 0.0])),
                  ends_B=(np.array([0.0, -p["w_B"] / 2, 0.0]),
                          np.array([0.0, p["w_B"] / 2, 0.0])),
                  tangents_A=clamp_tangents("A", cA), tangents_B=clamp_tangents("B", cB),
                  bending=float(p["bending_ratio"]), ratio_B=float(p["stiffness_ratio_B"]),
                  extensible="extensible" in scene.effects)


def _measures(state: dict[str, Any], planar: dict[str, Any], suffix: str) -> dict[str, float]:
    return {f"out_of_plane_A{suffix}": out_of_plane("A", state["A"]),
            f"out_of_plane_B{suffix}": out_of_plane("B", state["B"]),
            f"asymmetry_A{suffix}": mirror_error("A", state["A"]),
            f"asymmetry_B{suffix}": mirror_error("B", state["B"]),
            f"planar_distance{suffix}": max(node_distance(state["A"], planar["A"]),
                                            node_distance(state["B"], planar["B"]))}


def _solve_from(rods: Rods3D, start: dict, scene: Scene, o: dict) -> tuple[dict, dict]:
    """The 3D solve from the perturbed start; if IPOPT fails, again with a smaller trust box
    (``TRUST[1]``, re-centred on each solution: a continuation in the displacement)."""
    p = scene.params
    f_z = 0.0 if p["f_z"] is None else float(p["f_z"])
    cache: dict = {}
    try:
        state, stats = solve_3d(rods, start, f_z, p["h"],
                                cold_trust(o["perturbation"], start["min_gap"]), o["tol"],
                                o["max_iter"], cache)
        stats["fallback"] = False
    except SolverError:
        state, stats = solve_3d(rods, start, f_z, p["h"], TRUST[1], o["tol"], o["max_iter"],
                                cache)
        stats["fallback"] = True
    # the same minimum with the rows on the other rod's C^1 curve, from the polyline minimum
    # (the cold start stays on the polyline rows, as in the planar method)
    state, curve = solve_3d(rods, state["sol"], f_z, p["h"], TRUST[0], o["tol"],
                            o["max_iter"], cache, curve=True, warm=state)
    stats["polyline_iterations"] = stats["iterations"]
    stats["iterations"] += curve["iterations"]
    stats["rounds"] += curve["rounds"]
    stats["solve_time_s"] += curve["solve_time_s"]
    stats["warm_failed"] += curve["warm_failed"]
    stats.update({k: curve[k] for k in ("return_status", "n_variables", "n_constraints")})
    return state, stats


def _values(state: dict, planar_res: Result, planar: dict, start: dict, o: dict
            ) -> tuple[dict, dict, list]:
    pv = planar_res.values
    f_z = pv["f_z"] if planar_res.params["f_z"] is None else planar_res.params["f_z"]
    if planar_res.params["f_z"] is None:  # h prescribed: the load is the h multiplier
        f_z = float(-state["lam_x"][state["problem"].i_h] / 2.0)
    s = {"A": start["s_A"], "B": start["s_B"]}
    values, arrays = outputs(state, s, f_z)
    bad = checks(state, values, o["mesh"])
    values.update(_measures(state["sol"], planar, ""))
    values.update(_measures(start, planar, "_start"))
    values["perturbation"] = o["perturbation"]
    values["min_gap_start"] = start["min_gap"]
    values["planar_tolerance"] = PLANAR_TOL
    values["energy_planar"] = pv["energy"]
    values["energy_difference"] = values["energy"] - pv["energy"]
    values["planar_energy_3d"] = state["problem"].energy(state["problem"].pack(planar))
    for key in ("theta_A_deg", "theta_B_deg", "h", "contact_halflength_A",
                "contact_halflength_B"):
        values[f"{key}_planar"] = pv[key]
        values[f"{key}_difference"] = values[key] - pv[key]
    if values["tip_gap"] < -1.0:
        bad.append((Status.INVARIANT_VIOLATED,
                    f"rod A's apex is {-1.0 - values['tip_gap']:.3g} D above rod B's: the rods "
                    "passed through each other (the clasp is no longer interlocked)"))
    sym = max(values[f"{k}_{r}"] for k in ("out_of_plane", "asymmetry") for r in "AB")
    if sym > SYMMETRY_TOL:
        bad.append((Status.INVARIANT_VIOLATED,
                    f"the 3D solution is not planar symmetric: out_of_plane/asymmetry up to "
                    f"{sym:.3g} D > {SYMMETRY_TOL:g} D (from {values['planar_distance_start']:.3g}"
                    " D at the start)"))
    if sym <= SYMMETRY_TOL and values["planar_distance"] > PLANAR_TOL:
        bad.append((Status.DISAGREES_WITH_ORACLE,
                    f"the 3D solution is symmetric but {values['planar_distance']:.3g} D from "
                    f"this problem's own planar symmetric minimum (> {PLANAR_TOL:g} D): "
                    "another minimum"))
    return values, arrays, bad


def solve(scene: Scene) -> Result:
    """Solve an ``elastic_clasp`` scene in 3D from the perturbed planar solution (module
    docstring); a failed solve raises :class:`SolverError`, a failed check or a solution
    that does not return to the planar symmetric one gives ``success=False``."""
    t0 = time.perf_counter()
    _check_effects(scene)
    o = scene.method_options("nlp_3d")
    planar_res = planar_solution(scene, o["mesh"])
    planar = mirror_planar(planar_res.arrays, planar_res.values["h"])
    t_planar = time.perf_counter() - t0
    start = perturb(planar, o["perturbation"], o["seed"])
    rods = _rods(scene, planar)
    reference, _ = _solve_from(rods, perturb(planar, 0.0, o["seed"]), scene, o)
    state, stats = _solve_from(rods, start, scene, o)
    values, arrays, bad = _values(state, planar_res, {**planar, **{r: reference["sol"][r]
                                                                    for r in ("A", "B")}},
                                  start, o)
    # the 3D functional at the mirrored planar solution of method nlp (contact rows aside,
    # the two discretisations' energies are the same functional: an identity check)
    values["planar_energy_3d"] = state["problem"].energy(state["problem"].pack(planar))
    values["planar_method_distance"] = max(node_distance(state["sol"][r], planar[r])
                                           for r in ("A", "B"))
    status, msg = ((Status.SUCCESS, "returned to the planar symmetric solution: "
                    f"planar_distance {values['planar_distance']:.2e} D, asymmetry "
                    f"{max(values['asymmetry_A'], values['asymmetry_B']):.2e} D")
                   if not bad else (bad[0][0], "; ".join(m for _, m in bad)))
    res = Result(model=scene.model, method="nlp_3d", effects=tuple(scene.effects),
                 params=dict(scene.params), success=not bad, status=status, message=msg,
                 values=values, arrays=arrays)
    res.stats.update(stats)
    res.stats.update(wall_time_s=time.perf_counter() - t0, planar_time_s=t_planar,
                     planar_iterations=planar_res.stats.get("iterations"))
    return res
