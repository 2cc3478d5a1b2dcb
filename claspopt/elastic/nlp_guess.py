"""First iterate of method ``nlp``: each half-rod a circular arc from its apex turning to the
clamp angle, then straight to the clamp, and rod A lowered until every centreline distance
of the window is at least ``1 + margin`` (a feasible, contact-free start)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.optimize import brentq

from .nlp_mesh import Mesh
from .terms import point_segment

__all__ = ["rod_shape", "min_distance", "initial_state"]


def rod_shape(mesh: Mesh, half_width: float, clamp_deg: float) -> dict[str, np.ndarray]:
    """Segment angles and node coordinates (``u`` from the apex, ``z`` rising from it) of the
    arc-then-straight guess that ends at ``u = half_width`` with the clamp angle."""
    half = float(sum(mesh.h))
    pc = math.radians(clamp_deg)
    s_mid = mesh.nodes[:-1] + np.asarray(mesh.h) / 2
    if pc < 1e-9 or half <= half_width * (1 + 1e-12):
        phi = np.full(mesh.n, pc)
    else:
        def reach(r: float) -> float:
            return r * math.sin(pc) + (half - r * pc) * math.cos(pc) - half_width

        r_max = half / pc
        r = brentq(reach, 1e-9, r_max) if reach(1e-9) * reach(r_max) < 0 else half_width
        phi = np.minimum(s_mid / r, pc)
    du, dz = np.asarray(mesh.h) * np.cos(phi), np.asarray(mesh.h) * np.sin(phi)
    u = np.concatenate([[0.0], np.cumsum(du)])
    u *= half_width / u[-1] if u[-1] > 0 else 1.0
    return {"phi": phi, "u": u, "z": np.concatenate([[0.0], np.cumsum(dz)])}


def min_distance(a: dict[str, np.ndarray], b: dict[str, np.ndarray],
                 n_a: int | None = None, n_b: int | None = None) -> tuple[float, float]:
    """Smallest centreline distance of A's nodes to B's polyline, and of B's nodes to A's
    (``a``, ``b``: ``u``, ``z`` arrays of the half-rods in their planes, positioned)."""
    out = []
    for p, q, n_p, n_q in ((a, b, n_a, n_b), (b, a, n_b, n_a)):
        pu, pz = p["u"][:None if n_p is None else n_p + 1], p["z"][:None if n_p is None
                                                                      else n_p + 1]
        qu, qz = q["u"][:None if n_q is None else n_q + 1], q["z"][:None if n_q is None
                                                                      else n_q + 1]
        d2, _ = point_segment(0.0, pz[:, None], qu[None, :-1], qz[None, :-1], qu[None, 1:],
                              qz[None, 1:])
        out.append(float(np.sqrt(np.min(pu[:, None] ** 2 + d2))))
    return out[0], out[1]


def initial_state(mesh_A: Mesh, mesh_B: Mesh, params: dict[str, Any],
                  clamps: tuple[float, float], margin: float = 0.05) -> dict[str, Any]:
    """The positioned guess as a state of :meth:`ElasticNLP.pack`."""
    a = rod_shape(mesh_A, params["w_A"] / 2, clamps[0])
    b = rod_shape(mesh_B, params["w_B"] / 2, clamps[1])
    b_pos = {"u": b["u"], "z": b["z"][-1] - b["z"], "phi": b["phi"]}
    top = float(b_pos["z"][0])

    def clearance(shift: float) -> float:
        a_pos = {"u": a["u"], "z": a["z"] + top - shift}
        return min(min_distance(a_pos, b_pos)) - 1.0

    # the smallest apex distance (in steps of margin) at which nothing penetrates: with
    # w = 2 the guess's legs are exactly one diameter from the other apex, so no margin
    # can be asked of every pair
    shift = 1.0 + margin
    while clearance(shift) < -1e-9 and shift < 1e3:
        shift += margin
    z_a = a["z"] + top - shift
    return {"h": float(z_a[-1]),
            "A": {"u": a["u"], "z": z_a, "phi": a["phi"]},
            "B": b_pos}
