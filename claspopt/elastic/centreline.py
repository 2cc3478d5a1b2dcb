"""Cubic-spline centrelines of the elastic clasp's half-rods (used by
:mod:`claspopt.elastic.geometry`): each half-rod mirrored through its apex into one C2 curve,
its tangent turning, curvature and vectorised closest points.

Accuracy: O(h^4) in position, O(h^3) in the tangent, O(h^2) in the curvature for a smooth
curve sampled at spacing h. Next to a jump of the curvature (a string's touch-down; not an
elastic rod, whose curvature is continuous at frictionless contacts, SI Sec. 4.C) the
tangent error is ``h dkappa / (4 sqrt 3)`` (the spline of ``max(s, 0)^2 / 2``).
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.spatial import cKDTree

__all__ = ["GeometryError", "Curve", "as_samples"]

#: Newton steps of the closest-point refinement on a cubic piece (quadratic convergence from
#: the best of the piece's grid points, within 1/16 of the piece: four reach rounding)
_NEWTON = 4
#: grid intervals per cubic piece of the closest-point search
_GRID = 16
#: Newton steps after the golden-section search of :meth:`Curve.closest_golden`
_NEWTON_GOLDEN = 3
#: golden-section steps on the two segments around the nearest sample (0.618^24 ~ 1e-5 of
#: the bracket) before the Newton polish (:meth:`Curve.closest_golden`)
_GOLDEN = 24


class GeometryError(ValueError):
    """The sampled centrelines do not define the asked quantity (no contact, no gap edge,
    malformed samples); the message names the rod and the reason."""


def as_samples(name: str, s, u, z) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    s, u, z = (np.asarray(a, dtype=float).ravel() for a in (s, u, z))
    if not (s.size == u.size == z.size):
        raise GeometryError(f"half-rod {name}: s, lateral and z samples differ in length "
                            f"({s.size}, {u.size}, {z.size})")
    if s.size < 4:
        raise GeometryError(f"half-rod {name}: {s.size} samples; expected at least 4")
    if not (np.all(np.isfinite(s)) and np.all(np.isfinite(u)) and np.all(np.isfinite(z))):
        raise GeometryError(f"half-rod {name}: non-finite samples")
    if abs(s[0]) > 1e-12 or np.any(np.diff(s) <= 0.0):
        raise GeometryError(f"half-rod {name}: s must start at the apex (s = 0, got "
                            f"{s[0]!r}) and increase strictly")
    scale = max(1.0, float(np.max(np.abs(u))))
    if abs(u[0]) > 1e-9 * scale:
        raise GeometryError(f"half-rod {name}: the apex must lie on the other rod's plane "
                            f"(lateral coordinate 0 at s = 0, got {u[0]!r})")
    u = u.copy()
    u[0] = 0.0
    return s, u, z


class Curve:
    """C2 cubic spline of a half-rod mirrored through its apex, embedded in 3D.

    ``lateral`` is the axis index of the in-plane lateral coordinate (0: x for rod A, 1: y for
    rod B); the mirror image (lateral -> -lateral) makes the spline symmetric about s = 0.
    """

    def __init__(self, s: np.ndarray, u: np.ndarray, z: np.ndarray, lateral: int):
        self.s, self.lateral = s, lateral
        S = np.concatenate([-s[:0:-1], s])
        U = np.concatenate([-u[:0:-1], u])
        Z = np.concatenate([z[:0:-1], z])
        P = np.zeros((S.size, 3))
        P[:, lateral], P[:, 2] = U, Z
        self.points = P[s.size - 1:]  # the half's own samples in 3D
        self.tree = cKDTree(self.points)
        self.spline = CubicSpline(S, P, axis=0)
        self.d1 = self.spline.derivative(1)
        self.d2 = self.spline.derivative(2)

    def turning(self, at: np.ndarray) -> np.ndarray:
        """Signed turning of the tangent from the apex (radians), in the rod's plane."""
        t = self.d1(np.asarray(at, dtype=float))
        t0 = self.d1(0.0)
        lat = self.lateral
        cross = t0[lat] * t[..., 2] - t0[2] * t[..., lat]
        dot = t0[lat] * t[..., lat] + t0[2] * t[..., 2]
        return np.arctan2(cross, dot)

    def curvature(self, at: np.ndarray) -> np.ndarray:
        d1, d2 = self.d1(at), self.d2(at)
        lat = self.lateral
        num = np.abs(d1[..., lat] * d2[..., 2] - d1[..., 2] * d2[..., lat])
        return num / np.maximum(np.hypot(d1[..., lat], d1[..., 2]), 1e-300) ** 3

    def closest(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Arc length and distance of the closest point of the half-curve (0 <= s <= s_max)
        to each query point ``Q`` (m, 3), vectorised over the query points (NumPy only).

        The nearest sample (k-d tree), then on each of the spline's two cubic pieces beside
        it (their polynomial coefficients): the squared distance on ``_GRID + 1`` equally
        spaced points, and Newton steps on it from the piece's best point, kept inside the
        piece and accepted only where they decrease the distance; the better piece wins.
        The grid finds the basin where the squared distance is not convex (at the diamond's
        corners, where two closest points coalesce, the apex of the other rod is a local
        maximum of the distance and Newton alone does not move). s = 0 is a true minimum by
        the mirror symmetry, so clamping there is exact. Agrees with :meth:`closest_golden`
        (the former search) to rounding (unit test)."""
        Q = np.asarray(Q, dtype=float).reshape(-1, 3)
        n, m = self.s.size, len(Q)
        _, i = self.tree.query(Q)
        k = np.concatenate([np.maximum(i - 1, 0), np.minimum(i, n - 2)])
        t, d = self._on_piece(np.concatenate([Q, Q]), k)
        s_k = self.s[k] + t
        second = d[m:] < d[:m]
        return np.where(second, s_k[m:], s_k[:m]), np.where(second, d[m:], d[:m])

    def _on_piece(self, Q: np.ndarray, k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Local parameter in ``[0, s[k+1] - s[k]]`` and distance of the closest point of the
        half-curve's cubic piece ``k`` to each ``Q`` (grid, then Newton; :meth:`closest`)."""
        c = self.spline.c[:, self.s.size - 1 + k, :]  # (4, m, 3): t^3, t^2, t, 1
        length = self.s[k + 1] - self.s[k]
        c0, c1, c2, c3 = c[0], c[1], c[2], c[3] - Q
        rows = np.arange(len(k))
        grid = length[None, :] * np.linspace(0.0, 1.0, _GRID + 1)[:, None]  # (G+1, m)
        tg = grid[..., None]
        r = ((c0 * tg + c1) * tg + c2) * tg + c3
        d2 = np.einsum("gmj,gmj->gm", r, r)
        j = np.argmin(d2, axis=0)
        t, best = grid[j, rows], d2[j, rows]
        for _ in range(_NEWTON):
            tt = t[:, None]
            r = ((c0 * tt + c1) * tt + c2) * tt + c3
            d1 = (3.0 * c0 * tt + 2.0 * c1) * tt + c2
            H = np.einsum("ij,ij->i", d1, d1) + np.einsum("ij,ij->i", r, 6.0 * c0 * tt
                                                           + 2.0 * c1)
            g = np.einsum("ij,ij->i", r, d1)
            trial = np.clip(t - g / np.where(H > 0.0, H, np.inf), 0.0, length)
            tt = trial[:, None]
            r = ((c0 * tt + c1) * tt + c2) * tt + c3
            d = np.einsum("ij,ij->i", r, r)
            better = d < best
            t, best = np.where(better, trial, t), np.where(better, d, best)
        return t, np.sqrt(best)

    def closest_golden(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The former :meth:`closest` (golden-section search on the two segments around the
        nearest sample through SciPy's spline, then ``_NEWTON_GOLDEN`` Newton steps): 5x
        slower, kept as the unit tests' independent reference."""
        s, V = self.s, self.points
        _, i = self.tree.query(Q)
        lo_i, hi_i = np.maximum(i - 1, 0), np.minimum(i + 1, s.size - 1)
        best_s, best_d = s[i].copy(), np.linalg.norm(Q - V[i], axis=1)
        for a, b in ((lo_i, i), (i, hi_i)):
            seg = V[b] - V[a]
            L2 = np.maximum(np.einsum("ij,ij->i", seg, seg), 1e-300)
            t = np.clip(np.einsum("ij,ij->i", Q - V[a], seg) / L2, 0.0, 1.0)
            d = np.linalg.norm(V[a] + t[:, None] * seg - Q, axis=1)
            better = d < best_d
            best_s = np.where(better, s[a] + t * (s[b] - s[a]), best_s)
            best_d = np.where(better, d, best_d)
        lo, hi = s[lo_i], s[hi_i]
        best_s, best_d = self._golden(Q, lo, hi, best_s)
        for _ in range(_NEWTON_GOLDEN):
            r = self.spline(best_s) - Q
            d1, d2 = self.d1(best_s), self.d2(best_s)
            g = np.einsum("ij,ij->i", r, d1)
            H = np.einsum("ij,ij->i", d1, d1) + np.einsum("ij,ij->i", r, d2)
            step = np.where(H > 0.0, -g / np.where(H > 0.0, H, 1.0), 0.0)
            trial = np.clip(best_s + step, lo, hi)
            d = np.linalg.norm(self.spline(trial) - Q, axis=1)
            better = d < best_d
            best_s = np.where(better, trial, best_s)
            best_d = np.where(better, d, best_d)
        return best_s, best_d

    def _golden(self, Q: np.ndarray, lo: np.ndarray, hi: np.ndarray, s0: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
        """Golden-section search of the spline distance on [lo, hi], vectorised; the start
        ``s0`` is kept where it is better. Needed where the squared distance is not convex
        (H <= 0): at the diamond's corners, where two closest points coalesce, the apex of
        the other rod is a local maximum of the distance and Newton does not move."""
        dist = lambda x: np.linalg.norm(self.spline(x) - Q, axis=1)  # noqa: E731
        r = 0.5 * (np.sqrt(5.0) - 1.0)
        a, b = lo.copy(), hi.copy()
        c, d = b - r * (b - a), a + r * (b - a)
        fc, fd = dist(c), dist(d)
        for _ in range(_GOLDEN):
            left = fc < fd
            b = np.where(left, d, b)
            a = np.where(left, a, c)
            c_new, d_new = b - r * (b - a), a + r * (b - a)
            fc_new = dist(np.where(left, c_new, d))
            c, d = np.where(left, c_new, d), np.where(left, c, d_new)
            fc, fd = np.where(left, fc_new, fd), np.where(left, fc, dist(d_new))
        s = np.where(fc < fd, c, d)
        f = np.minimum(fc, fd)
        f0 = dist(s0)
        return np.where(f0 <= f, s0, s), np.minimum(f0, f)
