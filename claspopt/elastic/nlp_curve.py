"""The smooth (C^1) centreline of a half-rod of method ``nlp``, against which the contact rows
are written, and its NumPy read-outs (contact location, tangent, dense gap).

Why a smooth curve (issue 13): a polyline touching a smooth tube, or the other rod's apex (a
point), touches in the segment whose normal points at the other centreline. The segment
normals turn in steps of ``kappa h`` (2.9 deg at h = 0.05 D, kappa ~ 1/D), so the contact
location sticks to a vertex while the true contact moves by up to half a segment: the
tangent there, and theta = 180 - 2 phi, carry an O(kappa h) error of a few degrees with no
convergence order (measured: theta_A 108.95/106.69/107.31 at meshes 0.1/0.05/0.025, bvp
107.18). On a C^1 curve the normal turns continuously, so the contact point moves
continuously along the other rod and its error is the curve's tangent error, O(h^2).

Curve (choice and why): the cubic Hermite interpolant of the nodes, segment by segment, with
unit nodal tangents along the bisector of the two adjacent chords (at the apex the mirror
chord makes it horizontal, exactly the symmetry tangent; at the last node of a rod the last
chord). It passes through the nodes, so a node that is feasible against the other rod's
curve is a point of its own rod's curve; its tangent is that of the discrete rod to O(h^2)
(the bisector of chords of a smooth curve); and it is an explicit function of the node
coordinates already in the NLP (no extra variables, no selection of the segment by an
integer). A closest-point parameter as a decision variable with its stationarity condition
was rejected: every apex is also a stationary point of the distance (a local maximum when the
rods touch off the apex), so the optimiser could sit on it and switch the row off.

Which rows use it (:func:`apex_and_safeguard_rows`): in this clasp every contact involves an
apex (each rod's apex against the other rod; apex on apex at small load), so the rows of the
two apex nodes are written against the other rod's curve, and the other nodes keep the
polyline rows (clamped projection, cheap) as a safeguard against penetration elsewhere,
relaxed by the segment's sagitta: every node lies inside the other rod's U, where a chord is
nearer than the curve, so unrelaxed they would bind next to a contact before the curve row
and pin it to a vertex again. Writing every row against the curve gave the same angles
(1e-4 deg at mesh 0.1) but made building the IPOPT problem 5-7 times slower (its Hessian).

Row of a pair (apex node ``i = 0`` of rod P, segment ``j`` of rod Q), rods in orthogonal
planes: ``d^2 = u_P^2 + |C_j(t) - (0, z_P)|^2`` with ``C_j`` the Hermite segment in Q's plane
and ``t`` its closest-point parameter on [0, 1], found by the clamped chord projection and
``NEWTON`` Newton steps on ``|C_j(t) - X|^2`` (curvature term floored at ``FLOOR |C'|^2`` so
that a step always descends). The contact of configuration 3 is nearly conformal
(``1 - kappa d = 0.06`` at A's apex against B): there a floor of 0.1 with two steps left the
parameter 0.07 segment off, the force acting off the closest point (theta_B 0.9 deg off at
mesh 0.05). The distance of a converged ``t`` has the envelope gradient (the force acts at
``C_j(t)``); at an end of the segment it is the node distance, which the neighbour segment's
row continues.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .terms import point_segment

__all__ = ["apex_and_safeguard_rows", "sagitta", "node_tangents", "segment_points",
           "closest_on_segments", "curve_tangent_angle", "closest_on_curve", "sample_curve",
           "NEWTON", "FLOOR"]

#: Newton steps of the closest-point parameter on a Hermite segment (from the chord
#: projection; three reach 1e-12 of the parameter at the nearly conformal contacts of
#: configuration 3, where 1 - kappa d = 0.06)
NEWTON = 3
#: floor of the Newton curvature term, times |C'|^2
FLOOR = 0.01
#: smoothing of the sagitta's norm at a straight segment
_SMOOTH = 1e-6


def _unit(du: Any, dz: Any, lib: Any) -> tuple[Any, Any]:
    n = lib.sqrt(du ** 2 + dz ** 2)
    return du / n, dz / n


def node_tangents(u: Any, z: Any, lib: Any = np) -> tuple[Any, Any]:
    """Unit tangents ``(tu, tz)`` at the nodes of a half-rod (``u[0] = 0`` its apex): the
    bisector of the adjacent chords, the mirror chord ``(u_1, z_0 - z_1)`` at the apex, the
    last chord at the last node."""
    n = u.shape[0] - 1
    cu, cz = _unit(u[1:] - u[:n], z[1:] - z[:n], lib)
    if lib is np:
        mu = np.concatenate([[cu[0]], cu[:-1] + cu[1:], [cu[-1]]])
        mz = np.concatenate([[-cz[0]], cz[:-1] + cz[1:], [cz[-1]]])
        mu[0] += cu[0]
        mz[0] += cz[0]
        return _unit(mu, mz, np)
    import casadi as ca

    mu = ca.vertcat(2 * cu[0], cu[:n - 1] + cu[1:], cu[n - 1])
    mz = ca.vertcat(0.0 * cz[0], cz[:n - 1] + cz[1:], cz[n - 1])
    return _unit(mu, mz, ca)


def _hermite(t: Any, p0: tuple, p1: tuple, m0: tuple, m1: tuple, L: Any
             ) -> tuple[tuple, tuple, tuple]:
    """Point, first and second derivative (in t) of the Hermite segment, per coordinate."""
    t2, t3 = t * t, t * t * t
    h00, h10, h01, h11 = 2 * t3 - 3 * t2 + 1, t3 - 2 * t2 + t, -2 * t3 + 3 * t2, t3 - t2
    d00, d10, d01, d11 = 6 * t2 - 6 * t, 3 * t2 - 4 * t + 1, -6 * t2 + 6 * t, 3 * t2 - 2 * t
    e00, e10, e01, e11 = 12 * t - 6, 6 * t - 4, -12 * t + 6, 6 * t - 2
    out = []
    for a, b, c, d in ((h00, h10, h01, h11), (d00, d10, d01, d11), (e00, e10, e01, e11)):
        out.append(tuple(a * p0[k] + b * L * m0[k] + c * p1[k] + d * L * m1[k]
                         for k in range(2)))
    return out[0], out[1], out[2]


def segment_points(t: Any, u: Any, z: Any, tang: tuple, j: Any) -> tuple:
    """Point, first and second ``t``-derivatives of the Hermite segments ``j`` at ``t``
    (vectorised over ``j``; ``tang`` from :func:`node_tangents`)."""
    tu, tz = tang
    p0, p1 = (u[j], z[j]), (u[j + 1], z[j + 1])
    m0, m1 = (tu[j], tz[j]), (tu[j + 1], tz[j + 1])
    L = ((u[j + 1] - u[j]) ** 2 + (z[j + 1] - z[j]) ** 2) ** 0.5
    return _hermite(t, p0, p1, m0, m1, L)


def _clamp(t: Any, lib: Any) -> Any:
    return np.clip(t, 0.0, 1.0) if lib is np else lib.fmin(lib.fmax(t, 0.0), 1.0)


def closest_on_segments(xu: Any, xz: Any, u: Any, z: Any, tang: tuple, j: Any,
                        lib: Any = np, newton: int | None = None) -> tuple[Any, Any]:
    """Squared distance of the points ``(xu, xz)`` to the Hermite segments ``j`` of the
    curve ``(u, z)`` and the closest-point parameters ``t`` in [0, 1] (module docstring)."""
    eu, ez = u[j + 1] - u[j], z[j + 1] - z[j]
    t = _clamp(((xu - u[j]) * eu + (xz - z[j]) * ez) / (eu ** 2 + ez ** 2), lib)
    fmax = np.maximum if lib is np else lib.fmax
    for _ in range(NEWTON if newton is None else newton):
        c, d1, d2 = segment_points(t, u, z, tang, j)
        ru, rz = c[0] - xu, c[1] - xz
        speed = d1[0] ** 2 + d1[1] ** 2
        g = ru * d1[0] + rz * d1[1]
        hess = fmax(speed + ru * d2[0] + rz * d2[1], FLOOR * speed)
        t = _clamp(t - g / hess, lib)
    c, _, _ = segment_points(t, u, z, tang, j)
    return (c[0] - xu) ** 2 + (c[1] - xz) ** 2, t


def curve_tangent_angle(u: np.ndarray, z: np.ndarray, j: np.ndarray, t: np.ndarray
                        ) -> np.ndarray:
    """Turning of the curve's tangent from the apex tangent (1, 0), radians (>= 0 as the rod
    turns away from the apex, either orientation of z)."""
    tang = node_tangents(u, z)
    _, d1, _ = segment_points(np.asarray(t, float), u, z, tang, np.asarray(j, int))
    return np.abs(np.arctan2(d1[1], d1[0]))


def closest_on_curve(xu: np.ndarray, xz: np.ndarray, u: np.ndarray, z: np.ndarray,
                     n_seg: int | None = None, newton: int = 8, tangents: tuple | None = None
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Closest points of the curve's first ``n_seg`` segments to the points ``(xu, xz)``:
    squared distance, segment and parameter (every segment tried, Newton-converged;
    ``tangents``: the nodal tangents, if ``u, z`` are a piece of a longer curve)."""
    m = (len(u) - 1) if n_seg is None else n_seg
    tang = node_tangents(u, z) if tangents is None else tangents
    j = np.arange(m)
    d2, t = closest_on_segments(np.asarray(xu, float)[:, None], np.asarray(xz, float)[:, None],
                                u, z, tang, j[None, :], newton=newton)
    k = np.argmin(d2, axis=1)
    rows = np.arange(d2.shape[0])
    return d2[rows, k], j[k], t[rows, k]


def sample_curve(u: np.ndarray, z: np.ndarray, refine: int) -> tuple[np.ndarray, ...]:
    """The curve at ``refine`` points per segment (and the last node): ``u, z`` and the
    fractional node index of every sample."""
    n = len(u) - 1
    tang = node_tangents(u, z)
    t = np.arange(refine) / refine
    j = np.repeat(np.arange(n), refine)
    tt = np.tile(t, n)
    c, _, _ = segment_points(tt, u, z, tang, j)
    return (np.concatenate([c[0], u[-1:]]), np.concatenate([c[1], z[-1:]]),
            np.concatenate([j + tt, [n]]))


def sagitta(u: Any, z: Any, tang: tuple, j: Any, lib: Any = np) -> Any:
    """``|C_j(1/2) - (p_j + p_{j+1})/2| = L_j |m_j - m_{j+1}| / 8``: how far the curve's
    segment ``j`` bulges off its chord (smoothed at 0 so that it is differentiable)."""
    tu, tz = tang
    L = lib.sqrt((u[j + 1] - u[j]) ** 2 + (z[j + 1] - z[j]) ** 2)
    dm2 = (tu[j] - tu[j + 1]) ** 2 + (tz[j] - tz[j + 1]) ** 2
    return L * (lib.sqrt(dm2 + _SMOOTH ** 2) - _SMOOTH) / 8.0


def apex_and_safeguard_rows(pu: Any, pz: Any, qu: Any, qz: Any, i: np.ndarray, j: np.ndarray,
                            lib: Any = np) -> tuple[Any, Any]:
    """Centreline distances of the pairs (node ``i`` of rod p, segment ``j`` of rod q) and
    the relaxation added to their rows ``d - dc + relax >= 0``.

    Apex nodes (``i = 0``): the distance to q's C^1 curve, no relaxation: these are the rows
    that locate the contacts of the frictionless clasp (each rod's apex against the other
    rod, module docstring). Other nodes: the distance to q's polyline (the safeguard against
    penetration elsewhere, cheap), relaxed by the segment's :func:`sagitta`: every node of
    this clasp lies on the concave side of the other rod (inside its U), where the chord is
    nearer than the curve by up to the sagitta, so that the unrelaxed polyline rows of the
    nodes next to a contact would bind before the curve rows and pin the contact to a vertex
    again (the O(h) error this module removes).
    """
    tang = node_tangents(qu, qz, lib)
    apex = i == 0
    out_d, out_r = [], []
    for sel, curve in ((apex, True), (~apex, False)):
        if not np.any(sel):
            continue
        ii, jj = i[sel], j[sel]
        if curve:
            d2, _ = closest_on_segments(0.0, pz[ii], qu, qz, tang, jj, lib)
            relax = 0.0 * d2
        else:
            d2, _ = point_segment(0.0, pz[ii], qu[jj], qz[jj], qu[jj + 1], qz[jj + 1], lib)
            relax = sagitta(qu, qz, tang, jj, lib)
        out_d.append(lib.sqrt(pu[ii] ** 2 + d2))
        out_r.append(relax)
    order = np.concatenate([np.nonzero(apex)[0], np.nonzero(~apex)[0]])
    inv = np.argsort(order)
    if lib is np:
        return np.concatenate(out_d)[inv], np.concatenate(out_r)[inv]
    d, r = lib.vertcat(*out_d), lib.vertcat(*out_r)
    return d[inv.tolist()], r[inv.tolist()]
