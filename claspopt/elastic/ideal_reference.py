r"""The ideal clasp (SI Sec. 4.D) as a reference for the elastic clasp: its contact diamond in
the (s_A, s_B) plane, its centrelines in the elastic clasp's coordinates, and the distance of an
elastic contact set from the diamond (the paper's "skeleton" claim, measured).

Built from the ideal clasp's physics modules only (:mod:`claspopt.clasp.kinematics` for the
Chebyshev quadratures of the arc lengths and x-coordinates, :mod:`claspopt.clasp.geometry` for
the closed-form EQT chord), not from its method module (``claspopt.clasp.shooting``). Lengths
in the tube diameter D = 1.

Coordinates: the SI puts tube A in the x-y plane and B in the x-z plane with the shared axis x;
the elastic clasp shares the vertical axis z. The map is
``x_A(elastic) = y(SI)``, ``z_A = -x_A(SI)``, ``y_B(elastic) = z(SI)``, ``z_B = -x_B(SI)``, so that
B's apex is at the origin and A's apex lies below it.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq
from scipy.spatial import cKDTree

from ..clasp import geometry as IG
from ..clasp.kinematics import quadrature
from .centreline import GeometryError

__all__ = ["diamond", "ideal_halves", "diamond_distances", "diamond_coverage",
           "string_limit_angle"]

#: the ideal clasp is defined for 0 < theta < 180 deg; an elastic angle outside this range by
#: at most this much (degrees) is clipped to it
_CLIP = 1e-6


def _pairs(contact_s_A, contact_s_B) -> tuple[np.ndarray, np.ndarray]:
    """|s_A|, |s_B| of the contact pairs, checked (equal, non-empty, finite)."""
    cA = np.abs(np.asarray(contact_s_A, dtype=float).ravel())
    cB = np.abs(np.asarray(contact_s_B, dtype=float).ravel())
    if cA.size == 0 or cA.shape != cB.shape or not (np.all(np.isfinite(cA))
                                                    and np.all(np.isfinite(cB))):
        raise GeometryError(f"contact pairs: expected equal, non-empty, finite arrays "
                            f"(got {cA.size} and {cB.size} values)")
    return cA, cB


def _grid(theta_A_deg: float, theta_B_deg: float, n: int) -> dict[str, np.ndarray]:
    """The EQT on n points ordered by increasing u (u = 0: A's apex, u = 1: B's apex)."""
    if not (-_CLIP <= theta_A_deg <= 180.0 + _CLIP and -_CLIP <= theta_B_deg <= 180 + _CLIP):
        raise GeometryError(f"opening angles ({theta_A_deg!r}, {theta_B_deg!r}) deg: the "
                            "ideal clasp needs 0 <= theta <= 180 deg (a tangent turned by "
                            "more than 90 deg before the contact end has no ideal diamond)")
    thA = float(np.clip(theta_A_deg, 1e-4, 180.0 - 1e-7))
    thB = float(np.clip(theta_B_deg, 1e-4, 180.0 - 1e-7))
    h = quadrature(np.radians(thA), np.radians(thB),
                   supplements=(IG.supplement(thA), IG.supplement(thB)))
    nb = n // 2 + 1
    parts = []
    for series, m, base in ((h.B, nb, np.zeros(4)), (h.A, n - nb + 1, h.B.total())):
        t = np.linspace(series.t0, series.t1, m)
        cum = series.cumulative(t) + base[:, None]
        rows = IG.evaluate(series.half, t, h.p, h.q)
        parts.append({"y": rows["y"], "z": rows["z"], "cum": cum})
    y = np.concatenate([parts[0]["y"], parts[1]["y"][1:]])
    z = np.concatenate([parts[0]["z"], parts[1]["z"][1:]])
    cum = np.hstack([parts[0]["cum"], parts[1]["cum"][:, 1:]])
    L_A, L_B, X_A, X_B = h.totals
    return {"s_A": cum[0], "s_B": L_B - cum[1], "x_A": np.sin(np.radians(thA) / 2) + X_A
            - cum[2], "x_B": X_B - cum[3], "y": y, "z": z, "L_A": L_A, "L_B": L_B,
            "theta_A": np.radians(thA), "theta_B": np.radians(thB)}


def diamond(theta_A_deg: float, theta_B_deg: float, n: int = 801
            ) -> tuple[np.ndarray, np.ndarray]:
    """The ideal clasp's contact curve in the first quadrant of the (s_A, s_B) plane, from
    A's apex ``(0, L_B)`` to A's touch-down ``(L_A, 0)`` (n points); mirrored to the four
    quadrants it is the closed diamond of main text Fig. 3 (the contact set of shooting)."""
    g = _grid(theta_A_deg, theta_B_deg, n)
    sA, sB = g["s_A"].copy(), g["s_B"].copy()
    sA[0], sB[-1] = 0.0, 0.0
    return sA, sB


def ideal_halves(theta_A_deg: float, theta_B_deg: float, n: int = 401, strand: float = 3.0
                 ) -> dict[str, np.ndarray]:
    """The ideal clasp's half-rods in the elastic clasp's coordinates (the keyword arguments
    of :class:`claspopt.elastic.geometry.Halves`): the EQT curves from the apices to the
    touch-downs (n points of the EQT in all), continued by straight strands of length
    ``strand`` along the touch-down tangents, sampled as finely as the contact's last
    interval (the string's curvature jumps from 1/D to 0 there, and a spline's tangent error
    next to a curvature jump is O(h dkappa)), plus ``L_A``, ``L_B`` (the half-lengths)."""
    g = _grid(theta_A_deg, theta_B_deg, n)
    thA, thB = g["theta_A"], g["theta_B"]
    # A: samples by increasing u = increasing s_A; B: by decreasing u = increasing s_B
    sA, xA, zA = g["s_A"], g["y"], -g["x_A"]
    sB, yB, zB = g["s_B"][::-1], g["z"][::-1], -g["x_B"][::-1]
    xA = np.where(np.arange(xA.size) == 0, 0.0, xA)
    yB = np.where(np.arange(yB.size) == 0, 0.0, yB)
    out = {}
    for rod, s, lat, z, th, sign in (("A", sA, xA, zA, thA, 1.0), ("B", sB, yB, zB, thB, -1.0)):
        keep = np.concatenate([[True], np.diff(s) > 1e-12])  # drop repeated end points
        s, lat, z = s[keep], lat[keep], z[keep]
        t = np.linspace(0.0, strand, int(np.ceil(strand / (s[-1] - s[-2]))) + 1)[1:]
        d_lat, d_z = np.sin(th / 2), sign * np.cos(th / 2)
        lname = "x_A" if rod == "A" else "y_B"
        out[f"s_{rod}"] = np.concatenate([s - s[0], s[-1] - s[0] + t])
        out[lname] = np.concatenate([lat, lat[-1] + d_lat * t])
        out[f"z_{rod}"] = np.concatenate([z, z[-1] + d_z * t])
    out["L_A"], out["L_B"] = float(g["L_A"]), float(g["L_B"])
    return out


def _point_polyline_distance(P: np.ndarray, V: np.ndarray) -> np.ndarray:
    """Distance of each point P (k, 2) to the closed polyline through V (m, 2): the nearest
    vertex (k-d tree) and its two segments (exact for a polyline whose segments are short
    compared with the distances and radii of curvature that matter, as the diamond's are)."""
    m = V.shape[0]
    _, i = cKDTree(V).query(P)
    best = np.linalg.norm(P - V[i], axis=1)
    for a, b in (((i - 1) % m, i), (i, (i + 1) % m)):
        seg = V[b] - V[a]
        L2 = np.maximum(np.einsum("ij,ij->i", seg, seg), 1e-300)
        t = np.clip(np.einsum("ij,ij->i", P - V[a], seg) / L2, 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(V[a] + t[:, None] * seg - P, axis=1))
    return best


def _closed_diamond(sA: np.ndarray, sB: np.ndarray) -> np.ndarray:
    q1 = np.stack([sA, sB], 1)  # (0, L_B) -> (L_A, 0)
    q4 = q1[::-1][1:] * [1, -1]  # (L_A, 0) -> (0, -L_B)
    q3 = q1[1:] * [-1, -1]  # (0, -L_B) -> (-L_A, 0)
    q2 = q1[::-1][1:-1] * [-1, 1]  # (-L_A, 0) -> (0, L_B), open end
    return np.vstack([q1, q4, q3, q2])


def diamond_distances(theta_A_deg: float, theta_B_deg: float, contact_s_A, contact_s_B,
                      n: int = 801) -> dict[str, float]:
    r"""How far an elastic contact set is from the ideal clasp's diamond (units D).

    The elastic contact pairs ``(contact_s_A[i], contact_s_B[i])`` are mirrored to the four
    quadrants (the clasp's two mirror symmetries); the diamond is the ideal clasp's closed
    contact curve at the same opening angles, ``n`` points per quadrant (:func:`diamond`).

    * ``pair``: the largest distance of an elastic pair from the diamond *curve* (0 if every
      elastic contact lies on the ideal contact line; large if the elastic rods touch where
      the ideal tubes do not, e.g. at the apices inside the diamond's tip gap);
    * ``corner_A``, ``corner_B``: the distances of the diamond's corners ``(+-L_A, 0)``
      (A's touch-down, B's apex) and ``(0, +-L_B)`` (B's touch-down, A's apex) from the nearest
      elastic pair (0 if the elastic contact reaches the ideal corners, where the paper's FEM
      pressure peaks sit);
    * ``distance``: the largest of the three, a one-sided Hausdorff-type measure that is 0
      exactly when every elastic pair is on the diamond and every corner is an elastic pair;
    * ``L_A``, ``L_B``: the diamond's half-lengths.

    For exact pairs on the curve the result is the polyline error of the diamond, O(n^-2)
    (sagitta ``kappa h^2 / 8`` of the chord of the contact curve between two samples).
    """
    cA, cB = _pairs(contact_s_A, contact_s_B)
    sA, sB = diamond(theta_A_deg, theta_B_deg, n)
    L_A, L_B = float(sA[-1]), float(sB[0])
    P = np.stack([cA, cB], 1)
    pair = float(np.max(_point_polyline_distance(P, _closed_diamond(sA, sB))))
    # nearest mirrored pair of a corner (L_A, 0): the pair's own quadrant is the nearest
    corner_A = float(np.min(np.hypot(cA - L_A, cB)))
    corner_B = float(np.min(np.hypot(cA, cB - L_B)))
    return {"distance": max(pair, corner_A, corner_B), "pair": pair, "corner_A": corner_A,
            "corner_B": corner_B, "L_A": L_A, "L_B": L_B}


def _mirrored(cA: np.ndarray, cB: np.ndarray) -> np.ndarray:
    """The elastic pairs (|s_A|, |s_B|) mirrored to the four quadrants, (4k, 2)."""
    return np.vstack([np.stack([sa * cA, sb * cB], 1) for sa in (1, -1) for sb in (1, -1)])


def diamond_coverage(theta_A_deg: float, theta_B_deg: float, contact_s_A, contact_s_B,
                     eps: float = 0.05, n: int = 801) -> dict[str, float]:
    r"""The two-sided (Hausdorff) distance of an elastic contact set from the ideal diamond,
    and how much of the diamond it covers (units D).

    :func:`diamond_distances` is one-sided: it asks every elastic pair to lie on the diamond
    and both corners to be elastic pairs, so a contact at the apices and at two corner points
    (the point contact of a stiff clasp) can score nearly 0 although it touches nowhere
    along the diamond's sides. Here the diamond is also asked to lie on the contact set:

    * ``pair``: the largest distance of an elastic pair from the diamond curve (as in
      :func:`diamond_distances`);
    * ``cover``: the largest distance of a point of the diamond (its n-point polyline per
      quadrant, vertices and segment midpoints) from the nearest elastic pair (mirrored to
      the four quadrants); a few contact points leave ``cover`` of the order of the
      diamond's side length, a contact line along the diamond sampled every h leaves h/2;
    * ``hausdorff``: ``max(pair, cover)``, 0 exactly when the two sets coincide;
    * ``covered_fraction``: the fraction of the diamond's arc length within ``eps`` of an
      elastic pair (segment midpoints, weighted by segment length);
    * ``L_A``, ``L_B``: the diamond's half-lengths.

    A discrete contact set of pairs spaced h along the diamond has ``cover`` >= h/2, so a
    measured ``cover`` is meaningful only down to about the mesh of the method that made it.
    """
    cA, cB = _pairs(contact_s_A, contact_s_B)
    if not eps > 0.0:
        raise GeometryError(f"eps = {eps!r}: expected a distance > 0")
    sA, sB = diamond(theta_A_deg, theta_B_deg, n)
    V = _closed_diamond(sA, sB)
    pair = float(np.max(_point_polyline_distance(np.stack([cA, cB], 1), V)))
    seg = np.roll(V, -1, axis=0) - V
    mid = V + 0.5 * seg
    tree = cKDTree(_mirrored(cA, cB))
    d_vert, _ = tree.query(V)
    d_mid, _ = tree.query(mid)
    w = np.linalg.norm(seg, axis=1)
    cover = float(max(np.max(d_vert), np.max(d_mid)))
    return {"hausdorff": max(pair, cover), "pair": pair, "cover": cover,
            "covered_fraction": float(np.sum(w[d_mid <= eps]) / np.sum(w)),
            "L_A": float(sA[-1]), "L_B": float(sB[0])}


def _strand_miss(theta_deg: float, half: float, half_width: float) -> float:
    """Lateral miss of the clamp by the ideal clasp's strand (symmetric clasp, angle theta):
    the touch-down's lateral coordinate plus the strand of length ``half - L`` along the
    touch-down tangent, minus the clamp's ``half_width``."""
    g = _grid(theta_deg, theta_deg, 401)
    x_td = float(g["y"][-1])  # A's touch-down (u = 1 end of the EQT), lateral coordinate
    return x_td + np.sin(np.radians(theta_deg) / 2) * (half - float(g["L_A"])) - half_width


def string_limit_angle(length: float, width: float) -> float:
    r"""The opening angle (degrees) of a symmetric clasp of two inextensible *strings* (the
    ideal clasp, no bending) of length ``length`` between clamps ``width`` apart (units D):
    the angle at which the ideal clasp's straight strand, from its touch-down along the
    touch-down tangent, reaches the clamp after the rest of the half-length,
    ``x_td(theta) + sin(theta/2) (length/2 - L(theta)) = width/2``.

    This is the limit of the elastic clasp's opening angles as the bending ratio vanishes at
    fixed clamp forces with inextensible rods (Kirchhoff: only EI/F_z enters, and the strand
    straightens), for the symmetric scene ``l_A = l_B``, ``w_A = w_B`` (theta_A = theta_B by
    the A/B symmetry). Raises :class:`GeometryError` if no angle in (0.5, 179.5) deg closes
    (e.g. ``width <= 2``: the strand reaches the clamp only as theta -> 0, the strands
    vertical).
    """
    half, hw = 0.5 * float(length), 0.5 * float(width)
    lo, hi = 0.5, 179.5
    m_lo, m_hi = _strand_miss(lo, half, hw), _strand_miss(hi, half, hw)
    if not (m_lo < 0.0 < m_hi):
        raise GeometryError(f"length {length!r}, width {width!r}: no string clasp between "
                            f"{lo} and {hi} deg (strand misses the clamp by {m_lo:.3g} and "
                            f"{m_hi:.3g} D)")
    return float(brentq(_strand_miss, lo, hi, args=(half, hw), xtol=1e-10))
