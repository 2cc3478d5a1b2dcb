"""Scaling of the contact-NLP outputs to the scene's units, and the Result arrays."""

from __future__ import annotations

import time

import numpy as np

from . import nlp_post as post
from .nlp_model import Loads
from .nlp_solver import Level

__all__ = ["scaled_values", "arrays_of", "kkt_values", "symmetry_values", "solve_stats"]


def scaled_values(v: dict, extrap: dict, loads: Loads, D: float, TA: float,
                   level: Level) -> dict:
    """Public values in the scene's units (lengths in D, forces in T_A) from the raw ones."""
    TB = TA * loads.tension_B
    val = {**v, **extrap}
    lay = level.layout
    pend = lay.positions(level.x)
    tA = pend[0][-1] - pend[0][-2]
    tB = pend[1][-1] - pend[1][-2]
    out = {
        "tension_A": float(TA), "tension_B": float(TB), "tension_ratio": float(TB / TA),
        "contact_halflength_A": val["contact_halflength_A"] * D,
        "contact_halflength_B": val["contact_halflength_B"] * D,
        "contact_length_A": 2 * val["contact_halflength_A"] * D,
        "contact_length_B": 2 * val["contact_halflength_B"] * D,
        "tip_gap": val["tip_gap"] * D,
    }
    for t in "AB":
        out[f"curvature_{t}_apex"] = v[f"curvature_{t}_apex"] / D
    for t in "AB":
        out[f"curvature_{t}_touchdown"] = v[f"curvature_{t}_touchdown"] / D
    for t in "AB":
        out[f"max_curvature_{t}"] = v[f"max_curvature_{t}"] / D
    for t in "AB":
        out[f"max_nodal_curvature_{t}"] = v[f"max_nodal_curvature_{t}"] / D
    for t in "AB":
        for where in ("apex", "touchdown"):
            out[f"line_pressure_{t}_{where}"] = TA * v[f"line_pressure_{t}_{where}"] / D
    out["max_line_pressure_A"] = TA * v["max_line_pressure_A"] / D
    out["max_line_pressure_B"] = TA * v["max_line_pressure_B"] / D
    out["theta_A_end_deg"] = float(np.degrees(2 * np.arctan2(abs(tA[1]), -tA[0])))
    out["theta_B_end_deg"] = float(np.degrees(2 * np.arctan2(abs(tB[2]), tB[0])))
    out["chord_length_error"] = v["chord_length_error"]
    out["x_force_error"] = v["x_force_error"]
    out.update({
        "kkt_residual": v["kkt_residual"], "complementarity_residual":
        v["complementarity_residual"], "pin_reaction": TA * v["pin_reaction"],
        "n_active_contacts": v["n_active_contacts"],
        "total_contact_force": TA * v["total_contact_force"],
        "contact_force_x": TA * v["contact_force_x"],
        "min_contact_multiplier": v["min_contact_multiplier"],
        "mesh_size": float(level.layout.hA) * D,
    })
    for k in ("max_thickness_multiplier", "n_active_thickness"):
        if k in v:
            out[k] = v[k]
    for k in ("gauge_reaction", "distance_from_planar", "distance_from_symmetric"):
        if k in v and (k != "gauge_reaction" or lay.variant == "3d"):
            out[k] = v[k] * (TA if k == "gauge_reaction" else D)
    return out


def arrays_of(v: dict, D: float, TA: float, rho: float, strand: float, loads: Loads) -> dict:
    """Per-tube profiles (each on its own arc-length grid), geometry and contact set."""
    a: dict = {}
    for t in "AB":
        a[f"s_{t}"] = v[f"_s_{t}"] * D
        a[f"line_pressure_{t}"] = TA * v[f"_lp_{t}"] / D
        a[f"curvature_{t}"] = v[f"_kappa_{t}"] / D
        a[f"cumulative_s_{t}"] = v[f"_cum_s_{t}"] * D
        a[f"cumulative_force_{t}"] = TA * v[f"_cum_{t}"]
        a[f"nodal_force_{t}"] = TA * v[f"_nodal_{t}"]
        a[f"nodal_line_pressure_{t}"] = TA * v[f"_nodal_lp_{t}"] / D  # F_i / |dual cell|
    sA, sB, pA, pB = v["_map_sA"], v["_map_sB"], v["_map_pA"], v["_map_pB"]
    a["chord_map_s_A"], a["chord_map_s_B"] = sA * D, sB * D
    a["beta_A"] = 2 * np.arcsin(np.clip(pB[:, 2], 0, 1))
    a["beta_B"] = 2 * np.arcsin(np.clip(pA[:, 1], 0, 1))
    a["chord_A"], a["chord_B"] = pA * D, pB * D
    a["contact_set"], a["contact_line"] = (c * D for c in post.closed_contact(sA, sB, pA, pB,
                                                                               rho))
    for t, r, d in (("A", v["_rA"], loads.dir_A()), ("B", v["_rB"], loads.dir_B())):
        m = np.array([1, -1, 1]) if t == "A" else np.array([1, 1, -1])
        if len(r) == len(v[f"_half_{t}"]):  # planar half: mirror it
            r = np.vstack([(r * m)[::-1], r[1:]])
        n = len(r) // 2
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(r, axis=0), axis=1))])
        s -= s[n]  # arc length from the middle node (the apex of a planar half)
        h = s[-1] - s[-2]
        ext = np.outer(np.linspace(h, strand, 8), d)
        full = np.vstack([(r[0] + ext * m)[::-1], r, r[-1] + ext])
        arc = np.concatenate([(s[0] - np.linspace(h, strand, 8))[::-1], s,
                              s[-1] + np.linspace(h, strand, 8)])
        a[f"centreline_{t}"], a[f"arc_{t}"] = full * D, arc * D
    return a


def kkt_values(level: Level) -> dict:
    """KKT and complementarity residuals, pin (gauge) reactions, thickness multipliers."""
    b, x, lg = level.built, level.x, level.lam_g
    grad = np.asarray(b.grad_lag(x, lg)).ravel() + level.lam_x
    g = np.asarray(b.contact(x)).ravel()
    comp = float(np.max(np.abs(lg[b.rows["contact"]]) * (g - 1.0), initial=0.0))
    pin = lg[b.rows["pin"]]
    thick = {}
    if "thickness" in b.rows:
        lt, gt = lg[b.rows["thickness"]], np.asarray(b.thickness(x)).ravel()
        thick = {"max_thickness_multiplier": float(np.max(np.abs(lt), initial=0.0)),
                 "n_active_thickness": int(np.sum(np.abs(lt) > 1e-8))}
        comp = max(comp, float(np.max(np.abs(lt) * gt, initial=0.0)))
    return {"kkt_residual": float(np.max(np.abs(grad))), "complementarity_residual": comp,
            "pin_reaction": float(np.linalg.norm(pin[:3]) * (2 if pin.size == 1 else 1)),
            "gauge_reaction": float(np.linalg.norm(pin[3:])) if pin.size > 1 else 0.0, **thick}


def symmetry_values(level: Level) -> dict:
    """Distances of a 3D solution from planarity and two-fold mirror symmetry."""
    rA, rB = level.layout.positions(level.x)
    planar = max(np.max(np.abs(rA[:, 2])), np.max(np.abs(rB[:, 1])))
    sym = max(np.max(np.abs(rA - (rA * [1, -1, 1])[::-1])),
              np.max(np.abs(rB - (rB * [1, 1, -1])[::-1])))
    return {"distance_from_planar": float(planar), "distance_from_symmetric": float(sym)}


def solve_stats(levels: list[Level], t0: float) -> dict:
    """Per-level and total solver statistics of a solve started at ``t0`` (perf_counter)."""
    return {
        "levels": [{"mesh_size": lv.layout.hA, "nodes": int(lv.layout.nx), "rounds": lv.rounds,
                    "iterations": lv.iterations, "pairs": lv.pairs.count,
                    "build_time_s": lv.build_time_s, "solve_time_s": lv.solve_time_s}
                   for lv in levels],
        "iterations": sum(lv.iterations for lv in levels),
        "build_time_s": sum(lv.build_time_s for lv in levels),
        "solve_time_s": sum(lv.solve_time_s for lv in levels),
        "return_status": levels[-1].stats[-1]["return_status"],
        "wall_time_s": time.perf_counter() - t0,
    }
