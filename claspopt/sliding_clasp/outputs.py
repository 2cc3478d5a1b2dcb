"""Outputs and a-posteriori checks of a ``max_tension`` solution.

Rows *in contact*: force above ``ACTIVE`` times the largest. A row's contact on the node's
rod is the node, on the other rod the clamped projection on the segment. Opening angles: 180
deg minus the angle between the tangents (cubic spline of the nodes in reference arc length)
at the extreme contact points of each rod. Line pressure along A: the rows' normal forces
binned on A's segments, per reference length (EA/D); the touch-down is A's first contact
(low-tension side, s < 0), the lift-off its last.

Checks (each failed one makes ``success=False`` with its status): the complementarity
residual ``max p_i gap_i / t0 <= COMPLEMENTARITY_TOL``; no negative contact force; friction
saturated at maximal tension (``| |f_i| - mu p_i | <= SATURATION_TOL max p`` on every row);
the equilibrium residual (nodal force over t0) ``<= EQUILIBRIUM_TOL``; the polylines,
resampled 8 times per segment, overlap by at most ``GAP_TOL_FACTOR mesh^2 kappa_max`` (the
sagitta of the polygon is ``h^2 kappa / 8``; with ``thinning`` against the mean of the two
segments' local diameters ``rows["diameter_A/B"]``); with ``surface_moment``, B's reference frame
away from its singularity (``frame_tilt_B <= MAX_FRAME_TILT``, :mod:`.twist`).

With ``surface_moment``: ``twist_B_max`` (rad; ``_deg``) the largest material angle of B's
edges from the reference director, ``total_twist_B`` the sum of the twist strains (rad),
``twist_rate_B_max`` (rad/D: the twisting moment over GJ), ``frame_tilt_B``; arrays
``s_theta_B``, ``theta_B`` (edges), ``twist_rate_B`` (vertices, clamps included).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.interpolate import CubicSpline

from ..elastic.nlp3d_solver import distance_table_3d
from ..result import Result, Status
from .discrete import angle_between
from .twist import MAX_FRAME_TILT

__all__ = ["outputs", "checks", "checked_result", "ACTIVE", "COMPLEMENTARITY_TOL", "SATURATION_TOL",
           "EQUILIBRIUM_TOL", "GAP_TOL_FACTOR"]

ACTIVE = 1e-3
COMPLEMENTARITY_TOL = 1e-8
SATURATION_TOL = 1e-5
EQUILIBRIUM_TOL = 1e-6
GAP_TOL_FACTOR = 0.25


def _locations(sol: dict[str, Any], pairs: Any, t: np.ndarray, s: dict[str, np.ndarray]
               ) -> dict[str, np.ndarray]:
    na = len(pairs.a_nodes)
    a = np.asarray(pairs.a_nodes, dtype=int).reshape(-1, 2)
    b = np.asarray(pairs.b_nodes, dtype=int).reshape(-1, 2)
    ta, tb = t[:na], t[na:]
    sA, sB = s["A"], s["B"]
    on_A = np.concatenate([sA[a[:, 0]], sA[b[:, 1]] + tb * (sA[b[:, 1] + 1] - sA[b[:, 1]])])
    on_B = np.concatenate([sB[a[:, 1]] + ta * (sB[a[:, 1] + 1] - sB[a[:, 1]]), sB[b[:, 0]]])
    return {"A": on_A, "B": on_B}


def _curvature(spl: CubicSpline, s: np.ndarray) -> float:
    d1, d2 = spl.derivative(1)(s), spl.derivative(2)(s)
    return float(np.max(np.linalg.norm(np.cross(d1, d2), axis=1)
                        / np.linalg.norm(d1, axis=1) ** 3))


def _pressure(sA: np.ndarray, where: np.ndarray, force: np.ndarray) -> tuple[np.ndarray, ...]:
    binned = np.histogram(where, bins=sA, weights=force)[0]
    return 0.5 * (sA[1:] + sA[:-1]), binned / np.diff(sA)


def outputs(sol: dict[str, Any], rows: dict[str, np.ndarray], pairs: Any, s: dict[str, Any],
            t0: float, mu: float, energy: float) -> tuple[dict[str, Any], dict[str, Any]]:
    """``(values, arrays)`` of a solution (``sol`` unpacked, ``rows`` with ``gap``, ``t``)."""
    force, fric = t0 * sol["p"], t0 * sol["f"]
    on = force > ACTIVE * max(float(np.max(force, initial=0.0)), 1e-300)
    loc = _locations(sol, pairs, rows["t"], s)
    values: dict[str, Any] = {"tension_ratio": sol["K"], "t0": t0, "t1": sol["K"] * t0,
                              "mu": mu, "length_A": sol["L"], "energy": energy,
                              "n_contacts": int(np.sum(on))}
    for rod in ("A", "B"):
        spl = CubicSpline(s[rod], sol[rod], axis=0)
        c = loc[rod][on]
        # the extreme contacts themselves (friction slides the contact off s = 0, so no
        # clamping to 0; no contact: both 0)
        lo, hi = (float(np.min(c)), float(np.max(c))) if c.size else (0.0, 0.0)
        values[f"theta_{rod}_deg"] = 180.0 - angle_between(spl(lo, 1), spl(hi, 1))
        values[f"contact_halflength_{rod}"] = 0.5 * (hi - lo)
        values[f"contact_start_{rod}"], values[f"contact_end_{rod}"] = lo, hi
        values[f"max_curvature_{rod}"] = _curvature(spl, s[rod])
    values["out_of_plane_A"] = float(np.max(np.abs(sol["A"][:, 1])))
    values["out_of_plane_B"] = float(np.max(np.abs(sol["B"][:, 0])))
    mid, line = _pressure(s["A"], loc["A"][on], force[on])
    touched = np.nonzero(line > 0)[0]
    values["pressure_touchdown"] = float(line[touched[0]]) if touched.size else 0.0
    values["pressure_liftoff"] = float(line[touched[-1]]) if touched.size else 0.0
    k = int(np.argmax(line))
    values["pressure_peak"], values["s_pressure_peak"] = float(line[k]), float(mid[k])
    values["total_normal_force"] = float(np.sum(force))
    values["total_friction"] = float(np.sum(fric))
    arrays = {"s_A": s["A"], "r_A": sol["A"], "s_B": s["B"], "r_B": sol["B"],
              "contact_s_A": loc["A"][on], "contact_s_B": loc["B"][on],
              "contact_force": force[on], "contact_friction": fric[on],
              "line_pressure_s": mid, "line_pressure_A": line}
    if "theta_B" in sol:
        _twist(sol, rows["twist_strain"], s["B"], values, arrays)
    return values, arrays


def _twist(sol: dict[str, Any], strain: np.ndarray, sB: np.ndarray, values: dict[str, Any],
           arrays: dict[str, Any]) -> None:
    """B's twist outputs (effect ``surface_moment``, :mod:`claspopt.sliding_clasp.twist`)."""
    h = np.diff(sB)
    lbar = np.r_[h[0] / 2, (h[:-1] + h[1:]) / 2, h[-1] / 2]
    e = np.diff(sol["B"], axis=0)
    theta = sol["theta_B"]
    values["twist_B_max"] = float(np.max(np.abs(theta)))
    values["twist_B_max_deg"] = float(np.degrees(values["twist_B_max"]))
    values["total_twist_B"] = float(np.sum(strain))
    values["twist_rate_B_max"] = float(np.max(np.abs(strain / lbar)))
    values["frame_tilt_B"] = float(np.max(np.abs(e[:, 0]) / np.linalg.norm(e, axis=1)))
    arrays["s_theta_B"] = 0.5 * (sB[1:] + sB[:-1])
    arrays["theta_B"] = theta
    arrays["twist_rate_B"] = strain / lbar


def checks(sol: dict[str, Any], rows: dict[str, np.ndarray], values: dict[str, Any],
           mu: float, mesh: float) -> list[tuple[Status, str]]:
    """Failed checks as ``(status, message)`` pairs; adds the residuals to ``values``."""
    bad: list[tuple[Status, str]] = []
    p, f, gap = sol["p"], sol["f"], rows["gap"]
    scale = max(float(np.max(p, initial=0.0)), 1e-300)
    values["complementarity_residual"] = comp = float(np.max(np.abs(p * gap), initial=0.0))
    if comp > COMPLEMENTARITY_TOL:
        bad.append((Status.COMPLEMENTARITY_VIOLATED, f"complementarity residual max p gap / "
                    f"t0 = {comp:.2e} > {COMPLEMENTARITY_TOL:g}"))
    if float(np.min(p, initial=0.0)) < -1e-9 * scale:
        bad.append((Status.MULTIPLIER_SIGN, f"a contact force is negative ({np.min(p):.2e})"))
    values["saturation_residual"] = sat = float(
        np.max(np.abs(np.abs(f) - mu * p), initial=0.0)) / scale
    if mu > 0 and sat > SATURATION_TOL:
        bad.append((Status.FRICTION_RESERVE_VIOLATED, f"friction not saturated at maximal "
                    f"tension: max | |f| - mu p | = {sat:.2e} max p > {SATURATION_TOL:g}"))
    values["equilibrium_residual"] = eq = float(np.max(np.abs(rows["resid"]), initial=0.0))
    if eq > EQUILIBRIUM_TOL:
        bad.append((Status.INVARIANT_VIOLATED, f"nodal equilibrium residual {eq:.2e} t0 > "
                    f"{EQUILIBRIUM_TOL:g} t0"))
    if values.get("frame_tilt_B", 0.0) > MAX_FRAME_TILT:
        bad.append((Status.INVARIANT_VIOLATED, f"rod B's tangent leaves its clamp plane: max "
                    f"|t . e_x| = {values['frame_tilt_B']:.3f} > {MAX_FRAME_TILT:g}, where the "
                    "reference frame of the twist is near its singularity"))
    kappa = max(values["max_curvature_A"], values["max_curvature_B"], 1.0)
    tol = GAP_TOL_FACTOR * mesh ** 2 * kappa
    t = np.arange(8) / 8
    worst = np.inf
    diam = (rows.get("diameter_A"), rows.get("diameter_B"))
    for P, Q, dP, dQ in ((sol["A"], sol["B"], *diam), (sol["B"], sol["A"], *diam[::-1])):
        dense = np.concatenate([(P[:-1, None, :] * (1 - t)[None, :, None]
                                 + P[1:, None, :] * t[None, :, None]).reshape(-1, 3), P[-1:]])
        dc = 1.0
        if dP is not None:  # thinning: the mean of the two segments' local diameters
            dc = 0.5 * (np.r_[np.repeat(dP, 8), dP[-1:]][:, None] + dQ[None, :])
        worst = min(worst, float((distance_table_3d(dense, Q) - dc).min()))
    values["min_gap_dense"] = worst
    if worst < -tol:
        bad.append((Status.INADMISSIBLE_CONTACT, f"the tubes overlap by {-worst:.2e} D on the "
                    f"dense resampling, more than {tol:.2e} = {GAP_TOL_FACTOR} h^2 kappa_max"))
    return bad


def checked_result(scene: Any, method: str, values: dict[str, Any], arrays: dict[str, Any],
                   bad: list[tuple[Status, str]], success_message: str = "") -> Result:
    """The :class:`Result` of a solution: ``success`` exactly when no check failed, the
    status of the first failed check and every failed check's message otherwise."""
    status, msg = ((Status.SUCCESS, success_message) if not bad
                   else (bad[0][0], "; ".join(m for _, m in bad)))
    return Result(model=scene.model, method=method, effects=tuple(scene.effects),
                  params=dict(scene.params), success=not bad, status=status, message=msg,
                  values=values, arrays=arrays)
