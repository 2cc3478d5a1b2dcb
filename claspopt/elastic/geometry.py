r"""Post-processing of the elastic clasp shared by its methods: surface gaps, opening angles,
the tip gap, the distance to the ideal clasp's diamond, and the geometric outputs of the
output contract (:mod:`claspopt.elastic.spec`).

Geometry (:mod:`claspopt.elastic`), lengths in D: half-rod A lies in the plane ``y = 0`` from
its apex (``s_A = 0``, ``x_A = 0``) to its clamp, half-rod B in the plane ``x = 0`` from its apex
(``y_B = 0``) to its clamp; A's apex lies below B's. A point of A and a point of B are
``sqrt(x_A^2 + y_B^2 + (z_A - z_B)^2)`` apart; the mirror halves (``x -> -x``, ``y -> -y``) are
at the same distances, so one half of each rod carries all the information.

Each half-rod is interpolated by a cubic spline of its samples *mirrored through the apex*
(the lateral coordinate odd, ``z`` even in s), so that the apex is an interior point of a
C2 curve (:mod:`claspopt.elastic.centreline`): tangents, curvatures and closest points are
read from that spline, continuously in the arc length, not from the samples. The spline's
error is O(h^4) in position, O(h^3) in the tangent and O(h^2) in the curvature for a sample
spacing h of a smooth curve. A method whose non-penetration acts on the polyline of its nodes
sees its contacts at gap 0 where the spline of the same nodes is up to ``kappa h^2 / 8`` away
(3e-4 D at h = 0.05 D, kappa = 1/D; seen on an nlp solution of configuration 3): thresholds
``eps`` must be well above that, as 0.01 D is.

theta(eps) jumps where eps crosses the largest gap *inside* the contact (the dip between an
apex contact and an off-apex contact of a nearly conformal solution): below it the edge is
inside the dip, above it beyond the off-apex point. The contract's eps = 0.01, 0.02, 0.05 D
lie above the dip met so far (0.0047 D for configuration 3 at f_z = 0.05, extensible
Kirchhoff rods, nlp at mesh 0.05), but only by a factor 2: :func:`assemble` reports the dip
as ``inner_gap_max_A/B`` so that a curve theta(eps)(f_z) can be checked for such a jump.

Opening angle (main text, "Opening angles of the elastic clasp"; Fig. 1b): the angle described
by the tangents to the centreline at touch-down and lift-off. By the mirror symmetry the two
tangents are the reflections of each other, so ``theta(s_c) = 180 deg - 2 phi(s_c)`` with
``phi(s_c)`` the turning of the tangent from the apex to the contact end ``s_c``
(``theta -> 180`` straight rod, ``theta -> 0`` hairpin).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .centreline import Curve, GeometryError, as_samples
from .ideal_reference import diamond_distances

__all__ = ["Halves", "GeometryError", "surface_gap", "tangent_turning", "opening_angle",
           "opening_angles", "overlap_angles", "tip_gap", "ideal_clasp_distance",
           "gap_at", "gap_edge", "current_arclength", "inner_gap_max", "max_curvature",
           "contact_pairs",
           "assemble", "DEFAULT_EPS"]

#: the surface-gap thresholds (units D) of the theta(eps) outputs
DEFAULT_EPS = (0.01, 0.02, 0.05)
#: points of the fine grid on which a gap edge is located inside its bracketing interval
_SUB = 33


@dataclass
class Halves:
    """Sampled half-rod centrelines from the apex (lengths in D).

    ``s_A``, ``x_A``, ``z_A``: rod A (plane y = 0), ``s_A[0] = 0`` at the apex, ``x_A[0] = 0``,
    s strictly increasing; ``s_B``, ``y_B``, ``z_B``: rod B (plane x = 0). ``diam_A``,
    ``diam_B``: local diameters (default 1; with ``thinning`` D/sqrt(lambda)). s is the
    parameter the method samples along (its arc length, reference or current): tangents and
    distances do not depend on it, contact half-lengths are read in it.
    """

    s_A: np.ndarray
    x_A: np.ndarray
    z_A: np.ndarray
    s_B: np.ndarray
    y_B: np.ndarray
    z_B: np.ndarray
    diam_A: np.ndarray | None = None
    diam_B: np.ndarray | None = None

    def __post_init__(self) -> None:
        self.s_A, self.x_A, self.z_A = as_samples("A", self.s_A, self.x_A, self.z_A)
        self.s_B, self.y_B, self.z_B = as_samples("B", self.s_B, self.y_B, self.z_B)
        for rod, s in (("A", self.s_A), ("B", self.s_B)):
            name = f"diam_{rod}"
            v = getattr(self, name)
            v = np.ones_like(s) if v is None else np.asarray(v, dtype=float).ravel()
            if v.shape != s.shape or not np.all(np.isfinite(v)) or np.any(v <= 0.0):
                raise GeometryError(f"{name}: expected {s.size} finite positive diameters")
            setattr(self, name, v)
        self._curves: dict[str, Curve] = {}

    def curve(self, rod: str) -> Curve:
        if rod not in self._curves:
            self._curves[rod] = (Curve(self.s_A, self.x_A, self.z_A, 0) if rod == "A"
                                 else Curve(self.s_B, self.y_B, self.z_B, 1))
        return self._curves[rod]

    def swapped(self) -> Halves:
        """The same clasp with the names A and B exchanged (z -> -z keeps A's apex below)."""
        return Halves(self.s_B, self.y_B, -self.z_B, self.s_A, self.x_A, -self.z_A,
                      self.diam_B, self.diam_A)


def current_arclength(halves: Halves) -> tuple[Halves, Callable, Callable]:
    """The same centrelines parametrised by their current (deformed) arc length from the
    apex, for extensible rods sampled in the reference arc length: ``(halves', map_A,
    map_B)`` with ``map_X(s_ref) -> s_current`` (the length of the spline, 3-point Gauss per
    interval: O(h^4)) to carry contact points over. The ideal clasp's diamond is drawn in
    the current arc lengths of inextensible tubes, so compare in these."""
    x, w = np.polynomial.legendre.leggauss(3)
    maps = []
    for rod in ("A", "B"):
        s = halves.s_A if rod == "A" else halves.s_B
        c = halves.curve(rod)
        mid, half = 0.5 * (s[1:] + s[:-1]), 0.5 * np.diff(s)
        at = mid[:, None] + half[:, None] * x[None, :]
        speed = np.linalg.norm(c.d1(at.ravel()), axis=1).reshape(at.shape)
        cum = np.concatenate([[0.0], np.cumsum(half * (speed @ w))])
        maps.append((s, cum))
    (sA, cA), (sB, cB) = maps
    new = Halves(cA, halves.x_A, halves.z_A, cB, halves.y_B, halves.z_B, halves.diam_A,
                 halves.diam_B)
    return new, (lambda v: np.interp(v, sA, cA)), (lambda v: np.interp(v, sB, cB))


def _other(rod: str) -> str:
    return "B" if rod == "A" else "A"


def _diam(halves: Halves, rod: str, s: np.ndarray) -> np.ndarray:
    own_s = halves.s_A if rod == "A" else halves.s_B
    return np.interp(s, own_s, halves.diam_A if rod == "A" else halves.diam_B)


def gap_at(halves: Halves, rod: str, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Surface gap of rod ``rod`` at its arc lengths ``s`` against the other rod, and the
    partner arc length: ``min_s' |r(s) - r'(s')| - (D(s) + D'(s'))/2`` (the minimum is over
    the centreline distance; the contact distance is the mean of the two local diameters at
    the closest pair, exact for uniform diameters)."""
    s = np.atleast_1d(np.asarray(s, dtype=float))
    Q = halves.curve(rod).spline(s)
    partner, dist = halves.curve(_other(rod)).closest(Q)
    contact = 0.5 * (_diam(halves, rod, s) + _diam(halves, _other(rod), partner))
    return dist - contact, partner


def surface_gap(halves: Halves) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(gap_A, gap_B, partner_s_B, partner_s_A)`` at the samples of each rod (units D).

    ``gap_A[i]``: surface gap of A's sample i to the continuous rod B (both halves, by the
    mirror symmetry), the minimum of the centreline distance minus the contact distance;
    ``partner_s_B[i]``: the arc length of the closest point of B. Negative: overlap.
    """
    gap_A, partner_B = gap_at(halves, "A", halves.s_A)
    gap_B, partner_A = gap_at(halves, "B", halves.s_B)
    return gap_A, gap_B, partner_B, partner_A


def tangent_turning(s, x, z, at=None) -> np.ndarray:
    """Signed turning (radians) of the tangent of a half-rod (plane coordinates ``x``
    lateral, ``z`` vertical, from the apex s = 0) from its apex tangent, at ``at`` (default:
    the samples), read from the mirrored cubic spline: continuous in ``at``."""
    s, x, z = as_samples("curve", s, x, z)
    return Curve(s, x, z, 0).turning(s if at is None else at)


def opening_angle(s, x, z, s_c) -> np.ndarray | float:
    """``180 - 2 |phi(s_c)|`` degrees, phi the tangent turning from the apex to ``s_c``
    (main text: the angle between the tangents at touch-down and lift-off)."""
    out = 180.0 - 2.0 * np.degrees(np.abs(tangent_turning(s, x, z, at=s_c)))
    return float(out) if np.ndim(out) == 0 else out


def _angle(halves: Halves, rod: str, s_c: float) -> float:
    return float(180.0 - 2.0 * np.degrees(abs(float(halves.curve(rod).turning(s_c)))))


def gap_edge(halves: Halves, rod: str, level: float, gap: np.ndarray | None = None,
             strict: bool = False) -> float:
    """Arc length where the surface gap of ``rod`` first rises above ``level`` going out from
    the apex, after it has been at or below it (``strict``: below it, for the overlap edge
    ``level = 0``); located between the bracketing samples on the gap of the spline curve
    (continuous in the data). Raises :class:`GeometryError` if the gap never
    comes down to ``level`` or never rises above it again."""
    return gap_edges(halves, rod, (level,), gap, strict)[0]


def gap_edges(halves: Halves, rod: str, levels: Sequence[float],
              gap: np.ndarray | None = None, strict: bool = False) -> list[float]:
    """:func:`gap_edge` at several ``levels`` with one evaluation of the spline gap on all
    their bracketing intervals (the per-point closest-point search is the same, so are the
    edges: one call of :func:`gap_at` instead of one per level)."""
    s = halves.s_A if rod == "A" else halves.s_B
    g = gap_at(halves, rod, s)[0] if gap is None else gap
    ks = [_edge_bracket(rod, g, level, strict) for level in levels]
    if not ks:
        return []
    # the gap of the spline curve on a fine grid of each bracketing interval (one vectorised
    # call), then the crossing of the cubic through the four grid points about the sign
    # change: O((h/32)^4), continuous in the data (the former not-a-knot spline through all
    # 33 points gave the same crossing to ~1e-12 at 20 times the cost)
    subs = [np.linspace(s[k - 1], s[k], _SUB) for k in ks]
    gs_all = gap_at(halves, rod, np.concatenate(subs))[0]
    return [_edge_crossing(sub, gs_all[m * _SUB:(m + 1) * _SUB] - level, strict, float(s[k - 1]))
            for m, (sub, k, level) in enumerate(zip(subs, ks, levels, strict=True))]


def _edge_bracket(rod: str, g: np.ndarray, level: float, strict: bool) -> int:
    """The first sample beyond the apex region where the gap ``g`` is within ``level``."""
    inside = g < level if strict else g <= level
    if not inside.any():
        raise GeometryError(f"rod {rod}: the surface gap never falls to {level:g} D (minimum "
                            f"{g.min():.3g} D): the rods do not touch at this level")
    first = int(np.argmax(inside))
    out = np.nonzero(~inside[first:])[0]
    if out.size == 0:
        raise GeometryError(f"rod {rod}: the surface gap stays within {level:g} D up to the "
                            "end of the samples; sample a longer half-rod")
    return first + int(out[0])


def _edge_crossing(sub: np.ndarray, gs: np.ndarray, strict: bool, start: float) -> float:
    """The crossing of the gap ``gs - level`` on the grid ``sub`` (``start``: the bracket's
    first sample, where the spline's gap disagrees with the samples' at the bracket end)."""
    j = int(np.argmax(gs >= 0.0 if strict else gs > 0.0))
    if j == 0:
        return start
    root = _cubic_crossing(sub, gs, j)
    if root is not None:
        return root
    return float(sub[j - 1] - gs[j - 1] * (sub[j] - sub[j - 1]) / (gs[j] - gs[j - 1]))


def _cubic_crossing(x: np.ndarray, y: np.ndarray, j: int) -> float | None:
    """The zero in ``[x[j-1], x[j]]`` of the cubic through the four points of ``(x, y)``
    about it (``None`` if it has none there)."""
    lo = min(max(j - 2, 0), x.size - 4)
    x0, dx = x[j - 1], x[j] - x[j - 1]
    # the interpolating cubic (4 points: the Vandermonde system, exact; np.polyfit's
    # least squares gave the same to rounding at 3x the cost)
    roots = np.roots(np.linalg.solve(np.vander((x[lo:lo + 4] - x0) / dx, 4), y[lo:lo + 4]))
    t = np.sort(roots[np.abs(roots.imag) <= 1e-9].real)
    t = t[(t >= 0.0) & (t <= 1.0)]
    return float(x0 + t[0] * dx) if t.size else None


def _eps_key(e: float) -> str:
    c = e * 100.0
    return f"eps{round(c):02d}" if abs(c - round(c)) < 1e-9 else f"eps{e:g}".replace(".", "p")


def opening_angles(halves: Halves, contact_s_A, contact_s_B, eps=DEFAULT_EPS,
                   gaps: tuple[np.ndarray, np.ndarray] | None = None) -> dict:
    """Opening angles (degrees) by the definitions of the output contract.

    ``theta_A_deg``, ``theta_B_deg``: at the extreme contact points ``max(contact_s_A)``,
    ``max(contact_s_B)``; ``theta_A_eps01_deg`` etc. (one per ``eps``, and for B): at the
    :func:`gap_edge` of level eps; ``contact_halflength_A/B``: the extreme contact points.
    """
    out = {}
    g = gaps if gaps is not None else surface_gap(halves)[:2]
    for rod, cs, gap in (("A", contact_s_A, g[0]), ("B", contact_s_B, g[1])):
        cs = np.asarray(cs, dtype=float).ravel()
        if cs.size == 0 or not np.all(np.isfinite(cs)):
            raise GeometryError(f"contact_s_{rod}: expected at least one finite contact point")
        s_c = float(np.max(np.abs(cs)))
        out[f"theta_{rod}_deg"] = _angle(halves, rod, s_c)
        out[f"contact_halflength_{rod}"] = s_c
        for e, edge in zip(eps, gap_edges(halves, rod, tuple(eps), gap), strict=True):
            out[f"theta_{rod}_{_eps_key(e)}_deg"] = _angle(halves, rod, edge)
    return out


def overlap_angles(halves: Halves, gaps: tuple[np.ndarray, np.ndarray] | None = None) -> dict:
    """``theta_A_overlap_deg``, ``theta_B_overlap_deg``: the opening angles at the edge of the
    region where the surface gap is negative (compliant contact: the flattened patch)."""
    g = gaps if gaps is not None else surface_gap(halves)[:2]
    return {f"theta_{rod}_overlap_deg": _angle(halves, rod, gap_edge(halves, rod, 0.0, gp,
                                                                     strict=True))
            for rod, gp in (("A", g[0]), ("B", g[1]))}


def tip_gap(halves: Halves) -> float:
    """Surface gap between the two apices: ``z_B(0) - z_A(0) - (D_A(0) + D_B(0))/2`` (signed;
    A's apex lies below B's in an interlocked clasp, negative: overlap)."""
    return float(halves.z_B[0] - halves.z_A[0] - 0.5 * (halves.diam_A[0] + halves.diam_B[0]))


def max_curvature(halves: Halves, rod: str) -> float:
    """Largest curvature (kappa D) of the spline of ``rod``, at its samples and midpoints."""
    s = halves.s_A if rod == "A" else halves.s_B
    at = np.concatenate([s, 0.5 * (s[1:] + s[:-1])])
    return float(np.max(halves.curve(rod).curvature(at)))


def inner_gap_max(halves: Halves, rod: str, s_c: float, n: int = 257) -> float:
    """Largest surface gap of ``rod`` between its apex and its extreme contact point ``s_c``
    (on ``n`` points of the spline curve): the depth of the dip of a nearly conformal
    contact, 0 for a contact at the apex only."""
    if s_c <= 0.0:
        return 0.0
    return float(max(np.max(gap_at(halves, rod, np.linspace(0.0, s_c, n))[0]), 0.0))


def contact_pairs(halves: Halves, tol: float = 1e-6, gaps=None) -> tuple[np.ndarray, np.ndarray]:
    """Pairs ``(s_A, s_B)`` whose surface gap is at most ``tol``: A's samples with their
    closest points on B and B's samples with theirs (for the diamond comparison)."""
    gA, gB, pB, pA = gaps if gaps is not None else surface_gap(halves)
    a, b = gA <= tol, gB <= tol
    return (np.concatenate([halves.s_A[a], pA[b]]), np.concatenate([pB[a], halves.s_B[b]]))


def ideal_clasp_distance(theta_A_deg: float, theta_B_deg: float, contact_s_A, contact_s_B,
                         details: bool = False) -> float | dict:
    """Distance (units D) in the (s_A, s_B) plane between the elastic contact set and the
    ideal clasp's diamond at the same opening angles (the paper's "skeleton" claim, measured).

    The elastic pairs ``(contact_s_A[i], contact_s_B[i])`` are mirrored to the four quadrants;
    the diamond is the ideal clasp's closed contact curve for ``(theta_A_deg, theta_B_deg)``
    (SI Sec. 4.D, from :mod:`claspopt.clasp.kinematics`), corners ``(+-L_A, 0)`` and
    ``(0, +-L_B)``. The result is ``max(P, C_A, C_B)`` with

    * ``P``: the largest distance of an elastic pair from the diamond curve (the elastic rods
      touch where the ideal tubes do not, e.g. apex to apex inside the ideal tip gap);
    * ``C_A``, ``C_B``: the distances of the corners ``(L_A, 0)`` (A's touch-down at B's apex)
      and ``(0, L_B)`` (B's touch-down at A's apex) from the nearest elastic pair (the elastic
      contact does not reach where the ideal one ends, where the FEM pressure peaks sit).

    It is 0 exactly when every elastic pair lies on the diamond and both corners are elastic
    pairs; it does not ask the elastic set to cover the whole curve (a hard elastic contact
    touches at a few points). ``details=True`` returns ``P`` (``pair``), ``C_A``, ``C_B``,
    ``L_A``, ``L_B`` and the ``distance``. For exact pairs on the curve the value is the
    diamond polyline's error, O(n^-2): below 1e-6 D for the n = 801 points per quadrant.
    """
    d = diamond_distances(theta_A_deg, theta_B_deg, contact_s_A, contact_s_B)
    return d if details else d["distance"]


def assemble(halves: Halves, contact_s_A, contact_s_B, contact_force, *, compliant=False,
             curvature_A=None, curvature_B=None, eps=DEFAULT_EPS,
             min_force: float | None = None) -> tuple[dict, dict]:
    """The geometric outputs of the output contract: ``(values, arrays)``.

    values: the opening angles (extreme contact, theta(eps), and with ``compliant`` the
    overlap edge), ``contact_halflength_A/B``, ``tip_gap``, ``inner_gap_max_A/B``
    (:func:`inner_gap_max`; theta(eps) jumps where eps crosses it), ``max_curvature_A/B`` (from the
    ``curvature_*`` arrays if given, else from the spline), ``ideal_clasp_distance`` with its
    two parts ``ideal_clasp_pair_distance`` and ``ideal_clasp_corner_distance``. arrays: the
    centrelines, ``gap_A``, ``gap_B``, ``partner_s_B``, ``partner_s_A`` and the contact pairs.
    The methods add energy, forces, strains.

    ``contact_s_A[i]``, ``contact_s_B[i]`` is one contact pair with the force
    ``contact_force[i]``; with ``min_force`` only the pairs of a larger force count for the
    extreme contact points and the diamond distance (a method's windowed candidate pairs with
    zero multipliers are not contacts); the arrays keep all pairs.
    """
    cA, cB, cF = (np.asarray(a, dtype=float).ravel() for a in (contact_s_A, contact_s_B,
                                                                contact_force))
    if not (cA.size == cB.size == cF.size):
        raise GeometryError(f"contact pairs: contact_s_A, contact_s_B, contact_force differ "
                            f"in length ({cA.size}, {cB.size}, {cF.size})")
    active = np.ones(cA.size, bool) if min_force is None else cF > min_force
    gA, gB, pB, pA = surface_gap(halves)
    values = opening_angles(halves, cA[active], cB[active], eps, gaps=(gA, gB))
    if compliant:
        values.update(overlap_angles(halves, gaps=(gA, gB)))
    values["tip_gap"] = tip_gap(halves)
    for rod in ("A", "B"):
        values[f"inner_gap_max_{rod}"] = inner_gap_max(halves, rod,
                                                       values[f"contact_halflength_{rod}"])
    for rod, given in (("A", curvature_A), ("B", curvature_B)):
        values[f"max_curvature_{rod}"] = (float(np.max(np.abs(given))) if given is not None
                                          else max_curvature(halves, rod))
    d = diamond_distances(values["theta_A_deg"], values["theta_B_deg"], cA[active],
                          cB[active])
    values["ideal_clasp_distance"] = d["distance"]
    values["ideal_clasp_pair_distance"] = d["pair"]
    values["ideal_clasp_corner_distance"] = max(d["corner_A"], d["corner_B"])
    arrays = {"s_A": halves.s_A, "x_A": halves.x_A, "z_A": halves.z_A,
              "s_B": halves.s_B, "y_B": halves.y_B, "z_B": halves.z_B,
              "gap_A": gA, "gap_B": gB, "partner_s_B": pB, "partner_s_A": pA,
              "contact_s_A": cA, "contact_s_B": cB, "contact_force": cF}
    bad = [k for k, v in values.items() if not np.isfinite(v)]
    if bad:
        raise GeometryError(f"non-finite geometric outputs {bad}")
    return values, arrays
