r"""Twist of rod B and the surface moment of friction (effect ``surface_moment``, issue 14 s. 2).

Formulation (discrete elastic rods, Bergou et al. 2008/2010, isotropic section):

* **Reference frame.** Edge ``k`` of rod B (tangent ``t_k``) carries the reference director
  ``a_k = unit(e_x - (e_x . t_k) t_k)``: the normal ``e_x`` of B's clamp plane (B's clamps and
  its start lie in ``x = 0``) projected on the edge's normal plane. It is local (a function of
  the edge alone) and smooth while ``|t_k . e_x| < 1``; outputs report
  ``frame_tilt_B = max |t_k . e_x|`` and the checks fail past :data:`MAX_FRAME_TILT`.
  On the planar start it coincides with the parallel-transported frame (``e_x`` is
  parallel-transported along a curve in ``x = 0``), so the start's reference twist is 0.
* **Material frame.** ``d1 = cos(theta_k) a_k + sin(theta_k) b_k``, ``b_k = t_k x a_k``:
  one material angle per edge.
* **Twist strain** at vertex ``i`` between edges ``i-1`` and ``i``:
  ``tau_i = theta_i - theta_{i-1} + m_i``, the reference twist ``m_i`` the signed angle about
  ``t_i`` from ``P(a_{i-1})`` to ``a_i`` (``P`` the parallel transport from ``t_{i-1}`` to
  ``t_i``, the rotation about ``t_{i-1} x t_i``). The clamps are ghost edges of zero length
  with the clamp tangent, the director ``e_x`` and ``theta = 0``: the clamps fix the material
  frame. Twist energy ``GJ sum_i tau_i^2 / (l_{i-1} + l_i)`` (``GJ/2 tau^2 / l_bar`` with the
  Voronoi length ``l_bar``; at a clamp vertex ``l_bar = l/2``), ``GJ = EI / (1 + nu)`` with
  ``nu = 1/2`` (solid circular section: ``J = 2 I``, ``G = E/3``); in units of EA D^2:
  ``GJ = stiffness_ratio_B * bending_ratio / (1 + nu)``.
* **Surface moment.** Friction ``t0 f tau`` acts on A's surface at ``(D/2) n`` from A's
  centreline (``n`` the unit normal from A to B) and its reaction ``-t0 f tau`` on B's surface
  at ``-(D/2) n`` from B's: the same moment ``M = (D/2) t0 f n x tau`` about either
  centreline (the pair's total moment is zero when the gap is 0). On a segment ``e`` the
  bending part is the force couple ``+-(M x e)/|e|^2`` on its nodes (the work of ``M`` on the
  segment's rotation ``e x de / |e|^2``); on B the twisting part ``M . t`` is the generalised
  force on ``theta_k``, and, because the reference director turns about ``t`` when the edge
  turns, ``(M . t) (da/de)^T b`` on the edge's nodes: the virtual work of ``M`` on the
  material frame's rotation, exactly. A moment at a node is split equally on the node's two
  segments. On A only the couple is applied, A has no twist variable: its ends pass
  frictionless pulleys that supply no axial torque, and friction along ``tau`` at
  ``(D/2) n`` with ``n`` normal to A's tangent has no axial moment on A. So A's twisting
  moment is 0 all along (in the continuum). The discrete ``M . t_A``, an O(h) artefact where
  ``n`` and the chord tangent are not quite orthogonal, is dropped.

The frictionless start ignores twist, which is exact there: B stays in its plane and the
twist is 0.

Measured (configuration 1, t0 = 0.05, mu = 0.32): K = 1.4334 with the surface moment against
2.0718 without on mesh 0.2 (1.4728 / 2.0988 on mesh 0.4; 1.43316 with it on mesh 0.1), B
twisted by up to 0.957 rad (54.8 deg; 0.990 rad on mesh 0.4, 0.970 on mesh 0.1). The drop
is the moment on A: with A's couples alone K = 1.4726, with B's moment alone 2.0990 (mesh
0.4). Its sign is the tubular capstan's
finite-radius effect (``capstan`` at this clasp's opening angles: K = 1.208 at alpha = 0.5
against 1.546 at alpha -> 0): the friction's moment on A is carried by a shear force and
``T' = f (1 - kappa alpha D)``; here the total friction is 2.0 (T1 - T0) against 1.03
without the moment.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from ..elastic.nlp3d_model import point_segment_3d

__all__ = ["POISSON", "MAX_FRAME_TILT", "torsional_stiffness", "reference_director",
           "parallel_transport", "reference_twist", "twist_strains", "twist_energy",
           "edge_moment_forces", "segment_couple", "twist_term_function",
           "moment_term_function"]

POISSON = 0.5
MAX_FRAME_TILT = 0.9
_EX = ca.DM([1.0, 0.0, 0.0])
_CACHE: dict[tuple, ca.Function] = {}


def torsional_stiffness(bending: float, ratio_B: float = 1.0) -> float:
    """``GJ / (EA_A D^2) = ratio_B * bending / (1 + nu)`` (module docstring)."""
    return ratio_B * bending / (1.0 + POISSON)


def _cross(u: Any, v: Any) -> Any:
    return ca.vertcat(u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                      u[0] * v[1] - u[1] * v[0])


def _unit(v: Any) -> Any:
    return v / ca.norm_2(v)


def reference_director(t: Any) -> Any:
    """``a = unit(e_x - (e_x . t) t)`` of a unit tangent ``t`` (3 x 1)."""
    return _unit(_EX - t[0] * t)


def parallel_transport(t1: Any, t2: Any, v: Any) -> Any:
    """``v`` rotated about ``t1 x t2`` by the angle that takes the unit ``t1`` to ``t2``:
    ``v + w x v + w x (w x v) / (1 + t1 . t2)``, ``w = t1 x t2`` (smooth unless
    ``t2 = -t1``)."""
    w = _cross(t1, t2)
    wv = _cross(w, v)
    return v + wv + _cross(w, wv) / (1.0 + ca.dot(t1, t2))


def reference_twist(t1: Any, a1: Any, t2: Any, a2: Any) -> Any:
    """Signed angle about ``t2`` from ``P(a1)`` to ``a2`` (module docstring)."""
    pa = parallel_transport(t1, t2, a1)
    return ca.atan2(ca.dot(_cross(pa, a2), t2), ca.dot(pa, a2))


def _frames(P: Any, tangents: tuple[np.ndarray, np.ndarray]) -> tuple[list, list]:
    """Unit tangents and reference directors of the ghost clamp edges and the edges."""
    ts = [ca.DM(np.asarray(tangents[0], dtype=float).reshape(3, 1))]
    ts += [_unit(P[:, k + 1] - P[:, k]) for k in range(P.shape[1] - 1)]
    ts.append(ca.DM(np.asarray(tangents[1], dtype=float).reshape(3, 1)))
    return ts, [reference_director(t) for t in ts]


def twist_strains(P: Any, theta: Any, tangents: tuple[np.ndarray, np.ndarray]) -> Any:
    """``tau_i``, ``i = 0 .. n`` (clamp vertices included) of the nodes ``P`` (3 x n+1,
    SX/MX/DM) with the material angles ``theta`` (n): the whole-rod expression, written
    without the term functions (their cross-check)."""
    ts, As = _frames(P, tangents)
    th = ca.vertcat(0.0, theta, 0.0)
    return ca.vertcat(*[th[i + 1] - th[i] + reference_twist(ts[i], As[i], ts[i + 1], As[i + 1])
                        for i in range(len(ts) - 1)])


def twist_energy(P: Any, theta: Any, h: np.ndarray, tangents: tuple[np.ndarray, np.ndarray],
                 gj: float) -> Any:
    """``GJ sum tau_i^2 / (l_{i-1} + l_i)`` with ghost clamp edges of length 0 (module
    docstring); ``h`` the reference segment lengths."""
    tau = twist_strains(P, theta, tangents)
    lbar = np.r_[h[0], h[:-1] + h[1:], h[-1]]
    return gj * ca.sum1(tau ** 2 / ca.DM(lbar))


def segment_couple(P0: Any, P1: Any, M: Any) -> Any:
    """Force on ``P1`` of the couple that applies the moment ``M`` to the segment (``-`` it
    on ``P0``): ``(M x e) / |e|^2`` (its moment ``e x F`` is M's part normal to ``e``)."""
    e = P1 - P0
    return _cross(M, e) / ca.dot(e, e)


def edge_moment_forces(P0: Any, P1: Any, M: Any) -> tuple[Any, Any]:
    """Generalised forces of a moment ``M`` on an edge of B with a material angle: the force
    on ``P1`` (``-`` it on ``P0``) and the one on ``theta`` (module docstring)."""
    e = P1 - P0
    t = _unit(e)
    u = _EX - t[0] * t
    b = _cross(t, u / ca.norm_2(u))
    mt = ca.dot(M, t)
    # the frame's turn about t per de, (da/de)^T b: da . b = du . b / |u| = -t_x dt . b / |u|
    # and dt . b = b . de / |e| (b normal to t)
    spin = -t[0] * b / (ca.norm_2(u) * ca.norm_2(e))
    return segment_couple(P0, P1, M) + mt * spin, mt


def _twist_term(kind: str, a: Any, tangents: tuple[np.ndarray, np.ndarray]) -> Any:
    """One vertex's ``tau^2 / (l0 + l1)`` (inner) or ``tau^2 / l`` at a clamp."""
    t_start, t_end = (ca.DM(np.asarray(t, dtype=float).reshape(3, 1)) for t in tangents)
    if kind == "twist_inner":  # a = (P0, P1, P2, theta0, theta1, l0, l1)
        t0, t1 = _unit(a[3:6] - a[0:3]), _unit(a[6:9] - a[3:6])
        tau = a[10] - a[9] + reference_twist(t0, reference_director(t0), t1,
                                             reference_director(t1))
        return tau ** 2 / (a[11] + a[12])
    t = _unit(a[3:6] - a[0:3])  # a = (P0, P1, theta, l)
    if kind == "twist_first":
        tau = a[6] + reference_twist(t_start, reference_director(t_start), t,
                                     reference_director(t))
    else:
        tau = -a[6] + reference_twist(t, reference_director(t), t_end,
                                      reference_director(t_end))
    return tau ** 2 / a[7]


def twist_term_function(kind: str, gj: float, tangents: tuple[np.ndarray, np.ndarray],
                        n_par: int) -> ca.Function:
    """``(a, par) -> GJ d(term)/d(positions, angles) / t0`` of a vertex kind
    (``twist_inner``: 11 outputs; ``twist_first``/``twist_last``: 7)."""
    key = (kind, float(gj), tuple(np.ravel(tangents).tolist()), n_par)
    if key not in _CACHE:
        size = 13 if kind == "twist_inner" else 8
        a, par = ca.SX.sym("a", size), ca.SX.sym("par", n_par)
        grad = ca.gradient(gj * _twist_term(kind, a, tangents), a)
        _CACHE[key] = ca.Function(kind, [a, par], [grad[:size - (2 if size == 13 else 1)]
                                                   / par[0]])
    return _CACHE[key]


def _row_moment(a: Any, sign: float) -> Any:
    """``M / t0 = (1/2) f n_AB x tau`` of a row with the contact arguments ``a`` of
    :mod:`claspopt.sliding_clasp.families` (``n`` from the segment to the node, so
    ``n_AB = -sign n``)."""
    P, Q0, Q1 = a[0:3], a[3:6], a[6:9]
    _, t = point_segment_3d(P, Q0, Q1)
    n = _unit(P - Q0 - t * (Q1 - Q0))
    tau = _unit(a[14:17] - a[11:14])
    return -0.5 * sign * a[10] * _cross(n, tau)


def moment_term_function(sign: float, n_par: int) -> ca.Function:
    """Minus the generalised forces of a row's surface moment (the rows are residuals).

    ``sign = +1`` (A's node ``i`` on B's segment ``j``): ``a`` = the contact arguments (17:
    ``A_i, B_j, B_j+1, p, f, A_i-1, A_i+1``); outputs on ``A_i-1, A_i, A_i+1, B_j, B_j+1``
    (15) and ``theta_j`` (1). ``sign = -1`` (B's node ``b`` on A's segment ``j``): ``a`` = the
    contact arguments (``B_b, A_j, A_j+1, p, f, A_j, A_j+1``) then ``B_b-1, B_b+1`` (23);
    outputs on ``B_b-1, B_b, B_b+1, A_j, A_j+1`` (15), ``theta_b-1``, ``theta_b`` (2)."""
    key = ("moment", float(sign), n_par)
    if key in _CACHE:
        return _CACHE[key]
    a, par = ca.SX.sym("a", 17 if sign > 0 else 23), ca.SX.sym("par", n_par)
    M = _row_moment(a, sign)
    if sign > 0:
        A0, A1, A2, B0, B1 = a[11:14], a[0:3], a[14:17], a[3:6], a[6:9]
        c0, c1 = segment_couple(A0, A1, M / 2), segment_couple(A1, A2, M / 2)
        fb, mt = edge_moment_forces(B0, B1, M)
        out = [-c0, c0 - c1, c1, -fb, fb, mt]
    else:
        B0, B1, B2, A0, A1 = a[17:20], a[0:3], a[20:23], a[3:6], a[6:9]
        f0, m0 = edge_moment_forces(B0, B1, M / 2)
        f1, m1 = edge_moment_forces(B1, B2, M / 2)
        ca_ = segment_couple(A0, A1, M)
        out = [-f0, f0 - f1, f1, -ca_, ca_, m0, m1]
    _CACHE[key] = ca.Function("moment", [a, par], [-ca.vertcat(*out)])
    return _CACHE[key]
