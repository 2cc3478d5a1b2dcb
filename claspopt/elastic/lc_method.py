"""Method ``bvp`` for ``thinning`` scenes: the line-contact BVP (:mod:`claspopt.elastic.lc_model`).

Thinned rods touch along a line, not at a diamond's corners (the thinning releases the
contact locally, so a distributed pressure can hold the gap at zero; a point force would
pinch a thinned rod: :mod:`claspopt.elastic.lc_law`). The strong form with the contact curve
and its pressure as unknowns is collocated (Gauss-Legendre, degree 4, CasADi + IPOPT on the
square system) -- no discretisation shared with method ``nlp``, whose nodes, segments and
contact rows it never sees.

Steps: (1) the first iterate is method ``bvp``'s own point-contact solution of the same scene
without ``thinning`` (its continuation and checks; a diamond at configuration 3), passed in
by :mod:`claspopt.elastic.bvp` as ``point_solver``; (2) the line problem on
:data:`K_COARSE` contact elements from it; (3) again on ``2 K`` from (2), doubling up to
:data:`K_MAX` until theta(eps) and h change by less than :data:`THETA_TOL_DEG` and
:data:`H_TOL`: the outputs are the last grid's, ``theta_mesh_error_deg`` /
``h_mesh_error`` the last changes (above the tolerances at ``K_MAX``:
``mesh_not_converged``). Checks
(:func:`claspopt.elastic.lc_solve.checks`): IPOPT's convergence, ``rho >= 0``, a monotone
curve, no overlap of the thinned tubes beyond ``GAP_TOL`` on the dense samples.

With ``h`` prescribed, (2) runs at the point solution's ``f_z`` and then at the given ``h``
from there (configuration 3, h = 12.387672: f_z = 0.05000002, the f_z = 0.05 solution's h
being 12.3876717). Scope: ``bending + extensible + thinning``, with or without
``neo_hookean`` (the axial law of :mod:`claspopt.elastic.lc_law`; the first iterate is then
bvp's neo-Hookean point contact); ``shearable`` and ``compliant_contact`` together with
``thinning`` are refused (SceneError naming method ``nlp``).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace

import numpy as np
from scipy.integrate import simpson

from ..result import Result, Status
from ..scene import Scene, load_scene
from ..spec import SceneError
from . import lc_law as law
from .lc_solve import LineSolution, checks, line_problem, read_out, solve_line

__all__ = ["solve", "K_COARSE", "K_MAX", "THETA_TOL_DEG", "H_TOL", "GAP_TOL", "LINE_EFFECTS"]

#: contact elements of the first line solve (the check solve has twice as many)
K_COARSE = 16
#: the finest grid of the refinement (contact elements)
K_MAX = 64
#: largest change of theta(eps) (0.01, 0.02, 0.05 D) and of h between K and 2K elements
THETA_TOL_DEG = 0.01
H_TOL = 1e-5
#: largest overlap of the thinned tubes on the dense samples (D)
GAP_TOL = 1e-5
#: the effect set this method solves
LINE_EFFECTS = ("bending", "extensible", "neo_hookean", "thinning")


def _refuse(scene: Scene) -> None:
    extra = [e for e in scene.effects if e not in LINE_EFFECTS]
    if extra:
        raise SceneError(f"effects: {extra!r} together with 'thinning' are not supported by "
                         f"method 'bvp' (its line contact solves {list(LINE_EFFECTS)}); use "
                         "method 'nlp', which supports every effect of elastic_clasp")


def _without_thinning(scene: Scene) -> Scene:
    data = scene.to_dict(defaults=False)
    data["effects"] = [e for e in scene.effects if e != "thinning"]
    return load_scene(data)


def _energy(ls: LineSolution) -> float:
    """Elastic energy of the whole clasp (four half-rods' worth: twice each half)."""
    out = 0.0
    for rod, EA, EI in ((ls.rod_A, ls.prob.EA_A, ls.prob.EI_A),
                        (ls.rod_B, ls.prob.EA_B, ls.prob.EI_B)):
        kappa = law.curvature(rod["m"], rod["lam"], EI)
        psi = law.energy_density(rod["lam"], kappa, EA, EI, ls.prob.neo_hookean)
        out += 2.0 * simpson(psi, x=rod["s"])
    return float(out)


def _mechanics(ls: LineSolution, values: dict) -> None:
    values["energy"] = _energy(ls)
    values["max_shear"] = 0.0
    values["contact_force_apex_A"] = values["contact_force_apex_B"] = 0.0
    for name, rod, EI in (("A", ls.rod_A, ls.prob.EI_A), ("B", ls.rod_B, ls.prob.EI_B)):
        kappa = law.curvature(rod["m"], rod["lam"], EI)
        values[f"max_curvature_{name}"] = float(np.max(np.abs(kappa) / rod["lam"]))


def _failed(scene: Scene, ls: LineSolution) -> Result:
    """A typed failure of an IPOPT solve of the line problem."""
    st = (Status.INFEASIBLE if "Infeasible" in ls.status else Status.MAX_ITERATIONS
          if "Maximum_Iterations" in ls.status else Status.FAILED)
    return Result.failure(scene.model, scene.method, scene.effects, scene.params, st,
                          f"elastic_clasp/bvp (line contact): IPOPT returned {ls.status} on "
                          f"{ls.K} contact elements (the contact may not be a single line "
                          "from apex to apex at this load)")


def _refine(prob, coarse: LineSolution) -> tuple:
    """Double the contact elements (each solve from the last) until theta(eps) and h
    change by less than the tolerances, or :data:`K_MAX` is reached: ``(solution, values,
    arrays, theta change, h change, IPOPT iterations)`` of the last solve."""
    cv, ca_ = read_out(coarse)
    iters = coarse.iterations
    while True:
        fine = solve_line(prob, ca_, coarse.a, coarse.b, coarse.h, 2 * coarse.K,
                          f_z=coarse.f_z, start=coarse)
        iters += fine.iterations
        if fine.status != "Solve_Succeeded":
            return fine, {}, {}, np.inf, np.inf, iters
        values, arrays = read_out(fine)
        dth, dh = _mesh_change(cv, values)
        if (dth <= THETA_TOL_DEG and dh <= H_TOL) or fine.K >= K_MAX:
            return fine, values, arrays, dth, dh, iters
        coarse, cv, ca_ = fine, values, arrays


def _mesh_change(coarse: dict, fine: dict) -> tuple[float, float]:
    keys = [k for k in fine if k.startswith("theta_") and "_eps" in k]
    dth = max(abs(fine[k] - coarse[k]) for k in keys)
    return float(dth), float(abs(fine["h"] - coarse["h"]))


def solve(scene: Scene, point_solver: Callable[[Scene], Result]) -> Result:
    """Solve a ``thinning`` scene of ``elastic_clasp`` (module docstring)."""
    _refuse(scene)
    t0, c0 = time.perf_counter(), time.process_time()
    base = point_solver(_without_thinning(scene))
    if not base.success:
        return Result.failure(scene.model, scene.method, scene.effects, scene.params,
                              Status.NO_INITIAL_ITERATE,
                              f"elastic_clasp/bvp (line contact): the point-contact solve "
                              f"without thinning, the first iterate, failed: {base.message}")
    bv = base.values
    prob = line_problem(scene)
    first = replace(prob, f_z=bv["f_z"], h=None)  # at the point solution's load
    coarse = solve_line(first, base.arrays, bv["contact_halflength_A"],
                        bv["contact_halflength_B"], bv["h"], K_COARSE)
    if prob.h is not None and coarse.status == "Solve_Succeeded":  # then at the given h
        coarse = solve_line(prob, base.arrays, coarse.a, coarse.b, coarse.h, K_COARSE,
                            f_z=coarse.f_z, start=coarse)
    if coarse.status != "Solve_Succeeded":
        return _failed(scene, coarse)
    fine, values, arrays, dth, dh, iters = _refine(prob, coarse)
    if fine.status != "Solve_Succeeded":
        return _failed(scene, fine)
    bad = checks(fine, values, arrays, GAP_TOL)
    _mechanics(fine, values)
    values["theta_mesh_error_deg"], values["h_mesh_error"] = dth, dh
    values["contact_elements"] = fine.K
    status = Status.SUCCESS
    if bad:
        status = (Status.COMPLEMENTARITY_VIOLATED if any("IPOPT" not in m for m in bad)
                  else Status.NOT_CONVERGED)
    elif dth > THETA_TOL_DEG or dh > H_TOL:
        status = Status.MESH_NOT_CONVERGED
        bad.append(f"theta(eps) changes by {dth:.3g} deg, h by {dh:.3g} between "
                   f"{fine.K // 2} and {fine.K} contact elements")
    message = "; ".join(bad) if bad else (
        f"converged; line contact from (0, {fine.b:.4f}) to ({fine.a:.4f}, 0); checks passed "
        f"(min surface gap {values['min_gap']:.2g}, rho >= 0, grid change {dth:.2g} deg)")
    stats = {"wall_time_s": time.perf_counter() - t0, "cpu_time_s": time.process_time() - c0,
             "iterations": iters, "point_start": bv["contact_type"]}
    return Result(model=scene.model, method=scene.method, effects=scene.effects,
                  params=dict(scene.params), success=status == Status.SUCCESS, status=status,
                  message=message, values=values, arrays=arrays, stats=stats)
