"""Outputs and a-posteriori checks of a ``max_tension`` solution.

Contact set (:func:`contact_set`): the interior nodes (point forces ``w_k``) and the
collocation points (line pressure ``p``) in order of arc length; a point touches if its gap
is below ``gap_tol`` and its force is positive; clusters of touching points give the type
(``point``, ``two_points``, ``arc``). The touch-down and lift-off are the first and last
touching point (polar angles); the wrap angle of the contact ``phi`` is the tangent's turning
between them. The point force at an end of an arc is the shear of the free strand there,
``T |sin(theta - theta_load)|`` (its internal force is its dead load, and the shear vanishes on
the arc), accurate like the end's position; the sum of the nodal forces within one interval
of the end (``*_node_force``) scatters by tens of per cent between meshes.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..result import Result, Status
from ..scene import Scene
from .problem import Problem
from .transcription import Transcription

__all__ = ["max_tension_result", "contact_set", "contact_points", "COMPLEMENTARITY_TOL",
           "FORCE_TOL", "SATURATION_TOL"]

#: tolerance of max_k w_k gap_k / T0 (a force T0 h acting 1e-9 D away from the surface)
COMPLEMENTARITY_TOL = 1e-9
#: a nodal force below FORCE_TOL * T0 counts as zero
FORCE_TOL = 1e-9
#: |v_k + mu w_k| <= SATURATION_TOL * max w on the contact nodes at maximal tension (IPOPT
#: at tol 1e-10 leaves up to ~3e-6 on the weakest contact forces)
SATURATION_TOL = 1e-5


def contact_set(s: np.ndarray, force: np.ndarray, gap: np.ndarray, t0: float, gap_tol: float,
                h: float) -> tuple[str, list[np.ndarray]]:
    """Contact type and clusters of touching points (indices into ``s``, the arc lengths of
    the interior nodes and collocation points in order; ``force`` a nodal force or a line
    pressure times its length; ``h`` the mean interval).

    A point touches if its gap is below ``gap_tol`` and its force above ``FORCE_TOL T0``;
    consecutive touching points form clusters, and two clusters are merged when every point
    between them is within ``h^3`` of the surface (the lift-off by ~1e-6 D right behind a
    concentrated end force, against gaps of order D between the two points of a two-point
    contact). A cluster longer than ``1.5 h`` is an arc.
    """
    on = (gap <= gap_tol) & (force > FORCE_TOL * t0)
    idx = np.nonzero(on)[0]
    if idx.size == 0:
        return "none", []
    clusters = np.split(idx, np.nonzero(np.diff(idx) > 1)[0] + 1)
    merged = [clusters[0]]
    for c in clusters[1:]:
        if np.all(gap[merged[-1][-1] + 1:c[0]] <= h**3):
            merged[-1] = np.arange(merged[-1][0], c[-1] + 1)
        else:
            merged.append(c)
    arcs = sum(s[c[-1]] - s[c[0]] > 1.5 * h for c in merged)
    if arcs:
        return ("arc" if len(merged) == 1 else "arc_and_points"), merged
    return ("point" if len(merged) == 1 else
            "two_points" if len(merged) == 2 else "several_points"), merged


def _polar_deg(x: float, y: float) -> float:
    """Polar angle in degrees, in (-270, 90] so that the wrap reads continuously."""
    a = math.degrees(math.atan2(y, x))
    return a - 360.0 if a > 90.0 else a


def contact_points(tr: Transcription, sol: dict[str, Any]) -> dict[str, np.ndarray]:
    """Interior nodes and collocation points merged in order of arc length."""
    N = tr.n_intervals
    sm, sc = tr.points(sol["S"], sol["sigma"])
    length = sol["S"] * np.tile(tr.table.B, N) / N
    is_node = np.r_[np.ones(N - 1, bool), np.zeros(sc.size, bool)]
    s = np.r_[sm[1:-1], sc]
    order = np.argsort(s, kind="stable")
    X = np.c_[sol["Xm"][:, 1:-1], sol["Xc"]]
    cols = {"s": s, "node": is_node, "force": np.r_[sol["w"], sol["p"] * length],
            "normal": np.r_[sol["w"], sol["p"]], "tangential": np.r_[sol["v"], sol["f"]],
            "gap": np.r_[sol["gap"], sol["gap_c"]]}
    out = {k: v[order] for k, v in cols.items()}
    out.update({k: X[i, order] for i, k in enumerate(("x", "y", "theta"))})
    return out


def _contact_values(prob: Problem, pts: dict[str, np.ndarray], kind: str,
                    clusters: list[np.ndarray], h: float, t1: float) -> dict[str, Any]:
    i, j = int(clusters[0][0]), int(clusters[-1][-1])
    phi = float(pts["theta"][j] - pts["theta"][i])
    on = np.concatenate(clusters)
    sat = np.abs(pts["tangential"][on] + prob.mu * pts["normal"][on])
    node = pts["node"][on]
    scale = [max(np.max(pts["normal"][on][m], initial=0.0), 1e-300) for m in (node, ~node)]
    vals = {"touchdown_deg": _polar_deg(pts["x"][i], pts["y"][i]),
            "liftoff_deg": _polar_deg(pts["x"][j], pts["y"][j]),
            "touchdown_s": float(pts["s"][i]), "liftoff_s": float(pts["s"][j]),
            "wrap_contact_deg": math.degrees(phi),
            "capstan_ratio_contact": math.exp(prob.mu * phi),
            "contact_force_total": float(np.sum(pts["force"][on])),
            "saturation_residual": float(max(np.max(sat[node], initial=0.0) / scale[0],
                                             np.max(sat[~node], initial=0.0) / scale[1]))}
    if kind == "arc":
        # the shear of the free strand at the contact end (its n is the dead load there, the
        # shear on the arc vanishes): the point force the end transmits
        th_a, th_b = float(pts["theta"][i]), float(pts["theta"][j])
        vals["touchdown_force"] = prob.t0 * abs(math.sin(th_a))
        vals["liftoff_force"] = t1 * abs(math.sin(th_b - prob.wrap))
        c = clusters[0]
        ends = [c[(pts["s"][c] - pts["s"][i] <= 1.01 * h) & pts["node"][c]],
                c[(pts["s"][j] - pts["s"][c] <= 1.01 * h) & pts["node"][c]]]
        vals["touchdown_node_force"] = float(np.sum(pts["force"][ends[0]]))
        vals["liftoff_node_force"] = float(np.sum(pts["force"][ends[1]]))
    return vals


def _analyse(prob: Problem, tr: Transcription, sol: dict[str, Any], gap_tol: float
             ) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    Xm, S = sol["Xm"], sol["S"]
    h = S / tr.n_intervals
    pts = contact_points(tr, sol)
    kind, clusters = contact_set(pts["s"], pts["force"], pts["gap"], prob.t0, gap_tol, h)
    th = Xm[2]
    vals: dict[str, Any] = {"t0": prob.t0, "t1": sol["T1"], "tension_ratio": sol["T1"] / prob.t0,
                            "capstan_ratio": prob.capstan_ratio, "contact_type": kind,
                            "window_length": S, "mesh_shift": sol["sigma"],
                            "complementarity": sol["complementarity"]}
    if clusters:
        vals.update(_contact_values(prob, pts, kind, clusters, h, sol["T1"]))
    vals["min_gap"] = float(np.min(pts["gap"]))
    sm, sc = tr.points(S, sol["sigma"])
    arrays = {"s": sm, "x": Xm[0], "y": Xm[1], "theta": th, "moment": Xm[3],
              "tension": Xm[4] * np.cos(th) + Xm[5] * np.sin(th),
              "s_pressure": sc, "pressure": sol["p"], "friction": sol["f"],
              "s_nodes": sm[1:-1], "point_force": sol["w"], "point_friction": sol["v"]}
    return vals, arrays


def _verdict(prob: Problem, vals: dict[str, Any], sol: dict[str, Any],
             coarse: dict[str, Any] | None, opts: dict[str, Any]) -> tuple[Status, str]:
    """The status of a solution: its checks in order (``coarse``: the half mesh's values)."""
    if vals["contact_type"] == "none":
        return Status.NO_CONTACT, "no node touches the cylinder"
    low = min(np.min(sol["w"], initial=0.0), np.min(sol["p"], initial=0.0))
    if low < 0.0:
        return Status.MULTIPLIER_SIGN, f"a contact force or pressure is negative ({low:.3g})"
    if vals["complementarity"] > COMPLEMENTARITY_TOL:
        return (Status.COMPLEMENTARITY_VIOLATED,
                f"max w_k gap_k / T0 = {vals['complementarity']:.3g} > {COMPLEMENTARITY_TOL:g}"
                f" at penalty {sol['rho']:g}")
    if prob.t1 is None and vals["saturation_residual"] > SATURATION_TOL:
        return (Status.FRICTION_RESERVE_VIOLATED,
                f"friction not saturated at maximal tension: max |v + mu w| / max w = "
                f"{vals['saturation_residual']:.3g}")
    if coarse is not None and prob.t1 is None:
        k_c = coarse["tension_ratio"]
        err = abs(vals["tension_ratio"] - k_c)
        vals["tension_ratio_coarse"], vals["mesh_error"] = k_c, err
        if err > opts["mesh_rtol"] * vals["tension_ratio"]:
            return (Status.MESH_NOT_CONVERGED,
                    f"K = {vals['tension_ratio']:.8g} on {opts['n_intervals']} intervals, "
                    f"{k_c:.8g} on half as many")
    elif coarse is not None:  # prescribed loads: the contact's position is the output
        a, b = vals.get("touchdown_deg", math.nan), coarse.get("touchdown_deg", math.nan)
        vals["touchdown_deg_coarse"], vals["mesh_error"] = b, abs(a - b)
        if not abs(a - b) <= opts["mesh_rtol"] * 90.0:
            return (Status.MESH_NOT_CONVERGED,
                    f"touch-down at {a:.6g} deg on {opts['n_intervals']} intervals, {b:.6g} "
                    f"deg on half as many (tolerance mesh_rtol x 90 deg)")
    return Status.SUCCESS, ""


def max_tension_result(scene: Scene, prob: Problem, tr: Transcription, sol: dict[str, Any],
                       coarse: tuple[Transcription, dict[str, Any]] | None,
                       opts: dict[str, Any]) -> Result:
    """The :class:`~claspopt.result.Result` of a solution, its checks deciding success."""
    vals, arrays = _analyse(prob, tr, sol, opts["gap_tol"])
    coarse_vals = None if coarse is None else _analyse(prob, coarse[0], coarse[1],
                                                       opts["gap_tol"])[0]
    status, msg = _verdict(prob, vals, sol, coarse_vals, opts)
    res = Result(model=scene.model, method="max_tension", effects=scene.effects,
                 params=dict(scene.params), success=status.converged, status=status,
                 message=msg, values=vals, arrays=arrays)
    res.check_finite(throw=False)
    return res
