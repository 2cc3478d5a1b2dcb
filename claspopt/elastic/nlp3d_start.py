"""The start of method ``nlp_3d``: the planar symmetric solution mirrored to whole rods, then
perturbed asymmetrically and out of plane; and the measures of symmetry and planarity.

Whole rods, clamp to clamp: rod A from ``(-w_A/2, 0, h)`` over its apex (the middle node) to
``(w_A/2, 0, h)``, rod B from ``(0, -w_B/2, 0)`` to ``(0, w_B/2, 0)``; the nodes are the planar
solution's half-rod nodes mirrored through the apex (the same mesh, so the planar distance
needs no interpolation when the planar arrays are its nodes; otherwise the planar curve is
interpolated linearly in s onto them).

Perturbation of size ``delta`` (D), every part times the envelope ``w = cos^2(pi s / L)``
(1 at the apex, 0 with zero slope at the clamps, so the clamps stay exact):

* rod A: a shift of ``delta`` in y and a rotation by ``25 delta`` degrees about the vertical
  axis through its apex (5 deg at delta = 0.2 D);
* rod B: a shift of ``-delta/2`` in x and a rotation by ``-12.5 delta`` degrees;
* both: a smooth random field, per coordinate ``sum_k a_k sin(k pi (s/L + 1/2))``, k = 1..4,
  ``a_k ~ N(0, (delta / (4 k))^2)`` (fixed ``seed``), even and odd in s (asymmetric).

If the perturbed rods overlap (node-to-segment distance below 1, or below the planar
solution's smallest distance: with w = 2 the legs touch the other rod's apex region at
distance 1), rod A's middle is lowered by the envelope times the smallest multiple of
0.01 D that removes the overlap (A hangs
below B's apex: lowering it opens the clasp), as the planar method's guess does.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .nlp3d_solver import distance_table_3d

__all__ = ["mirror_planar", "perturb", "mirror_error", "out_of_plane", "node_distance",
           "min_gap", "clamp_tangents", "MIRROR"]

#: the mirror of each rod through the other rod's plane
MIRROR = {"A": np.array([-1.0, 1.0, 1.0]), "B": np.array([1.0, -1.0, 1.0])}


def _whole(s: np.ndarray, lat: np.ndarray, z: np.ndarray, axis: int
           ) -> tuple[np.ndarray, np.ndarray]:
    S = np.concatenate([-s[:0:-1], s])
    P = np.zeros((S.size, 3))
    P[:, axis] = np.concatenate([-lat[:0:-1], lat])
    P[:, 2] = np.concatenate([z[:0:-1], z])
    return S, P


def mirror_planar(arrays: dict[str, np.ndarray], h: float) -> dict[str, Any]:
    """Whole rods (``A``, ``B``: nodes x 3, ``s_A``, ``s_B``: signed reference arc length
    from the apex) from a planar result's half-rod arrays, and ``h``."""
    sA, A = _whole(np.asarray(arrays["s_A"]), np.asarray(arrays["x_A"]),
                   np.asarray(arrays["z_A"]), 0)
    sB, B = _whole(np.asarray(arrays["s_B"]), np.asarray(arrays["y_B"]),
                   np.asarray(arrays["z_B"]), 1)
    return {"A": A, "B": B, "s_A": sA, "s_B": sB, "h": float(h)}


def clamp_tangents(rod: str, angle_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """Unit tangents at the first and the last node (direction of increasing s): rod A
    leaves its left clamp downward and reaches its right clamp upward; rod B the reverse."""
    c, s = math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))
    axis = 0 if rod == "A" else 1
    sign = 1.0 if rod == "A" else -1.0
    t0, t1 = np.zeros(3), np.zeros(3)
    t0[axis] = t1[axis] = c
    t0[2], t1[2] = -sign * s, sign * s
    return t0, t1


def _envelope(s: np.ndarray) -> np.ndarray:
    L = s[-1] - s[0]
    return np.cos(np.pi * s / L) ** 2


def _rotate_z(P: np.ndarray, apex: np.ndarray, deg: float) -> np.ndarray:
    a = math.radians(deg)
    R = np.array([[math.cos(a), -math.sin(a), 0.0], [math.sin(a), math.cos(a), 0.0],
                  [0.0, 0.0, 1.0]])
    return (P - apex) @ R.T + apex - P


def perturb(state: dict[str, Any], delta: float, seed: int) -> dict[str, Any]:
    """The perturbed start (module docstring), with its ``min_gap`` (D, negative: overlap)."""
    rng = np.random.default_rng(seed)
    out = dict(state)
    for rod, shift, deg in (("A", np.array([0.0, 1.0, 0.0]), 25.0),
                            ("B", np.array([-0.5, 0.0, 0.0]), -12.5)):
        P, s = np.asarray(state[rod]), np.asarray(state[f"s_{rod}"])
        w = _envelope(s)[:, None]
        apex = P[(len(P) - 1) // 2]
        L = s[-1] - s[0]
        field = np.zeros_like(P)
        for k in range(1, 5):
            field += np.outer(np.sin(k * np.pi * (s / L + 0.5)),
                              rng.normal(0.0, delta / (4 * k), 3))
        out[rod] = P + w * (delta * shift + _rotate_z(P, apex, deg * delta) + field)
    out["min_gap"] = min_gap(out["A"], out["B"])
    return out


def min_gap(A: np.ndarray, B: np.ndarray) -> float:
    """Smallest node-to-segment centreline distance minus 1, both directions."""
    return float(min(distance_table_3d(A, B).min(), distance_table_3d(B, A).min()) - 1.0)


def mirror_error(rod: str, P: np.ndarray) -> float:
    """Largest distance of a node from the mirror image (through the other rod's plane) of
    its partner node on the other half (the mesh is symmetric about the apex)."""
    P = np.asarray(P)
    return float(np.max(np.linalg.norm(P - (P * MIRROR[rod])[::-1], axis=1)))


def out_of_plane(rod: str, P: np.ndarray) -> float:
    """Largest distance from the rod's own plane (|y| of A, |x| of B)."""
    return float(np.max(np.abs(np.asarray(P)[:, 1 if rod == "A" else 0])))


def node_distance(P: np.ndarray, Q: np.ndarray) -> float:
    """Largest distance of corresponding nodes."""
    return float(np.max(np.linalg.norm(np.asarray(P) - np.asarray(Q), axis=1)))
