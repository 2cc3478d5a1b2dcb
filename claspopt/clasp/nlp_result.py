"""Scaling of the contact-NLP outputs to the scene's units, and the Result arrays."""

from __future__ import annotations

import numpy as np

from . import nlp_post as post
from .nlp_model import Loads
from .nlp_solver import Level

__all__ = ["scaled_values", "arrays_of"]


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
        h = np.linalg.norm(r[1] - r[0])
        ext = np.outer(np.linspace(h, strand, 8), d)
        full = np.vstack([(r[0] + ext * m)[::-1], r, r[-1] + ext])
        arc = np.concatenate([-(n * h + np.linspace(h, strand, 8))[::-1],
                              h * (np.arange(len(r)) - n), n * h + np.linspace(h, strand, 8)])
        a[f"centreline_{t}"], a[f"arc_{t}"] = full * D, arc * D
    return a
