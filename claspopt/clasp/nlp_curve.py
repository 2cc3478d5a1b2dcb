r"""Smooth contact model of the planar contact NLP (``distance = "node_curve"``): each node of
one half tube against the other tube's C^1 curve (D = 1, T_A = 1).

Why (issue 10, item 1)
    With ``node_node`` rows a node of A is held at D from the *nodes* of B: between B's nodes
    A may come closer by up to the sagitta h²κ/8, and which node pairs bind changes
    irregularly as h is halved (a lattice ripple). A's apex sits at the focal point of B's
    touch-down arc (radius ≈ D), where many pairs are active at once and A's apex geometry is
    the small residual ``1 − κ_B D`` of B's shape, so the ripple is amplified about
    ``T_A/(T_B sin²(θ_B/2))`` times in A's apex values. Against a smooth curve the distance
    varies smoothly as a node slides along it: no lattice phase.

Curve
    The cubic Hermite interpolant of the other tube's nodes, segment by segment,

    .. math:: C_j(t) = h_{00}(t)\,r_j + h_{01}(t)\,r_{j+1} + L_j\,[h_{10}(t)\,m_j +
              h_{11}(t)\,m_{j+1}],

    with the nodal tangents ``m_k = (e_{k−1} + e_k)/2``, the mean of the adjacent unit chords
    ``e_k = (r_{k+1} − r_k)/L_k`` (``L_k`` the fixed segment lengths): along the bisector, of
    length ``cos(α_k/2) = 1 − O(h²κ²)``, and *linear* in the node coordinates, so every row is
    a polynomial. At the apex the mirror chord makes ``m_0`` normal to the symmetry axis (the
    mirror half continues the curve C^1); at the last node ``m_n = e_{n−1}``. The curve passes
    through the nodes, C^1.

Rows (node i of tube P against segment j of tube Q; the tubes lie in orthogonal planes
through the x axis)
    ``d² = p⊥² + |C_j(k/S) − (x_i, 0)|²`` in Q's plane for the :data:`SAMPLES` = S fixed
    sample points ``k = 0 … S−1`` of each candidate segment, ``p⊥`` the node's out-of-plane
    coordinate: quadratic in the variables. One row stands for the four mirror copies of the
    pair, as in ``node_node``. Between samples the node may come closer than D by the
    sagitta of the sample spacing, ``(h/S)²κ/8``: S² times less than node–node.

Which side carries the rows (:func:`~claspopt.clasp.nlp_solver.conditioned_side`)
    A node at the centre of curvature of the partner's curve (focal ratio ``q = κ_Q d_in`` =
    1, ``d_in`` the in-plane distance) sees a flat distance along the curve: A's apex against
    B's touch-down arc, B's apex against A's. Those rows are degenerate (their multipliers
    spread arbitrarily over the arc); the partner's nodes there project onto the apex
    (q → 0) and are well-conditioned. Each node keeps its rows if its q is below its nearest
    partner's, so the two families meet at the chord where the ratios agree.

Mesh (:func:`~claspopt.clasp.nlp_mesh.corner_ratios` with ``curve``)
    The partner's apex is then held by this tube's touch-down nodes, one of which maps onto
    f of the partner's arc; the touch-down gets the spacing that puts two of them on every
    partner apex segment (ρ_td = ρ_partner apex / (2 f_partner), ≤ 1). Without it, a finer
    apex (``grading_width = 1.5``) left B's apex nodes between A's contact points free:
    B's apex values 60–68 % off at (46.5°, 27°), h = 0.0125; with it 3.9 % (h = 0.0125) and
    3.1 % (h = 0.00625), against node_node's 9.9 % and 3.9 % (default grading).

Measured (worst of the 8 corner values against the closed forms, graded mesh, default
grading, loaded machine): (46.5°, 27°) 9.3 % / 5.1 % at h = 0.0125 / 0.00625 (node_node
9.9 % / 3.9 %); (100°, 15°) 22.4 % / 20.2 % (node_node 19.4 % / 10.7 %); (10°, 90°) 32 % at
h = 0.0125 (27 %); (20°, 20°) 16.6 % at h = 0.0125 (12.6 %). No better at the apices, the
apex values low in both models (the lattice is not the main error), and the CasADi build of
the ~8× more rows makes a solve 4–60× slower (wall, machine load 6–9): an option for
study, not the default.

Tried and discarded (measured at (46.5°, 27°))
    * both families everywhere: κ_A(apex) −0.35 % at h = 0.00625, but the touch-down
      pressures −4.7 % and −1.1 % (the degenerate rows put force anywhere on the arc);
    * the exact closest point inside the row (Newton steps in the expression): ~5,000
      instructions per row with its Hessian, 30 s to build 400 rows;
    * the closest point as an NLP parameter, re-solved to a fixed point: does not converge
      (the focal rows' closest points drift by 0.1–0.4 of a segment per solve).
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["SAMPLES", "tangents", "segment_point", "curve_rows", "curve_feet"]

#: sample points per segment of the other tube's curve (t = k/SAMPLES, k = 0 … SAMPLES − 1)
SAMPLES = 4


def _hermite(t: Any) -> tuple:
    t2, t3 = t * t, t * t * t
    return 2 * t3 - 3 * t2 + 1, -2 * t3 + 3 * t2, t3 - 2 * t2 + t, t3 - t2


def tangents(x: Any, w: Any, seg: np.ndarray, lib: Any = np) -> tuple[Any, Any]:
    """Nodal tangents ``m_k = (e_{k−1} + e_k)/2`` of a half tube (x, w) from its apex (w_0 = 0;
    the mirror chord before the apex, the last chord after the end)."""
    if lib is np:
        ex, ew = np.diff(x) / seg, np.diff(w) / seg
        mx = np.concatenate([[0.0], (ex[:-1] + ex[1:]) / 2, ex[-1:]])
        mw = np.concatenate([[ew[0]], (ew[:-1] + ew[1:]) / 2, ew[-1:]])
        return mx, mw
    import casadi as ca

    L = ca.DM(seg)
    ex, ew = (x[1:] - x[:-1]) / L, (w[1:] - w[:-1]) / L
    n = seg.size
    mx = ca.vertcat(0.0, (ex[:n - 1] + ex[1:]) / 2, ex[n - 1])
    mw = ca.vertcat(ew[0], (ew[:n - 1] + ew[1:]) / 2, ew[n - 1])
    return mx, mw


def segment_point(t: Any, x: Any, w: Any, m: tuple, seg: np.ndarray, j: np.ndarray
                  ) -> tuple[Any, Any]:
    """``C_j(t)`` of the segments ``j`` (NumPy arrays, or CasADi with ``t`` a column of the
    same length as ``j``)."""
    b00, b01, b10, b11 = _hermite(t)
    jl, jn = j, j + 1
    if not isinstance(x, np.ndarray):
        import casadi as ca

        jl, jn = j.tolist(), (j + 1).tolist()
        L = ca.DM(seg[j])
    else:
        L = seg[j]
    mx, mw = m
    cx = b00 * x[jl] + b01 * x[jn] + L * (b10 * mx[jl] + b11 * mx[jn])
    cw = b00 * w[jl] + b01 * w[jn] + L * (b10 * mw[jl] + b11 * mw[jn])
    return cx, cw


def _tubes_np(layout: Any, x: np.ndarray) -> tuple[tuple, tuple]:
    s = layout.sl
    return (x[s["xA"]], x[s["yA"]]), (x[s["xB"]], x[s["zB"]])


def curve_rows(tubes: Any, pairs: Any) -> Any:
    """Squared distances (CasADi) of the pairs ``a_on_b`` (A node, B segment, sample) and
    ``b_on_a`` (B node, A segment, sample) of a
    :class:`~claspopt.clasp.nlp_layout.PlanarTubes`: node to the sample point
    ``C_j(k/SAMPLES)`` of the other tube's curve."""
    import casadi as ca

    lay = tubes.layout
    rows = []
    for arr, (px, pw), (qx, qw), seg in (
            (pairs.a_on_b, (tubes.xA, tubes.yA), (tubes.xB, tubes.zB), lay.segB),
            (pairs.b_on_a, (tubes.xB, tubes.zB), (tubes.xA, tubes.yA), lay.segA)):
        if not len(arr):
            continue
        i = arr[:, 0].tolist()
        t = ca.DM(arr[:, 2] / SAMPLES)
        cx, cw = segment_point(t, qx, qw, tangents(qx, qw, seg, ca), seg, arr[:, 1])
        rows.append(pw[i] ** 2 + (cx - px[i]) ** 2 + cw ** 2)
    return ca.vertcat(*rows) if rows else ca.SX(0, 1)


def curve_feet(layout: Any, x: np.ndarray, arr: np.ndarray, a_on_b: bool
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """NumPy: squared distance, parameter t = k/SAMPLES and the point (3D) on the other
    tube's curve of the sample rows ``arr`` (``a_on_b``: A nodes on B's curve, else B's on
    A's)."""
    A, B = _tubes_np(layout, x)
    (px, pw), (qx, qw), seg = (A, B, layout.segB) if a_on_b else (B, A, layout.segA)
    i, j, t = arr[:, 0], arr[:, 1], arr[:, 2] / SAMPLES
    cx, cw = segment_point(t, qx, qw, tangents(qx, qw, seg), seg, j)
    foot = np.zeros((len(arr), 3))
    foot[:, 0] = cx
    foot[:, 2 if a_on_b else 1] = cw
    return pw[i] ** 2 + (cx - px[i]) ** 2 + cw ** 2, t, foot
