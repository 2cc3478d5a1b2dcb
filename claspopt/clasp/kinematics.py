"""EQT kinematics of the ideal clasp by quadrature (SI Sec. 4.D): arc lengths and x-coordinates.

Physics shared by the ideal clasp's shooting and the capstan (:mod:`claspopt.capstan.geometry`,
whose flexible tube is tube A of the clasp). The chord is closed-form in the monotone
parameter u (:mod:`claspopt.clasp.geometry`); the arc lengths ``s_A``, ``s_B`` and the
x-coordinates ``x_A``, ``x_B`` are quadratures of analytic integrands. Each quadrature is a
Chebyshev interpolant of its integrand on one of the two halves of the u-interval (first-kind
points, :func:`claspopt.numerics.chebyshev.first_kind_operators`), with the degree doubled until
the trailing coefficients fall below ``rtol``; its integral is exact for the interpolant
(spectral accuracy).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from numpy.polynomial import chebyshev as C

from ..numerics.chebyshev import (
    cumulative_matrix,
    first_kind_operators,
    tail_and_scale,
    uniform_vandermonde,
)
from ..result import SolverError, Status
from . import geometry as G

__all__ = ["ClaspHalves", "quadrature", "quadrature_batch", "profile_maxima", "profile_maxima_one",
           "INTEGRANDS", "PROFILE_ROWS"]

#: the four integrands of the quadrature, in the column order of the series
INTEGRANDS = ("dsA_dt", "dsB_dt", "dxA_dt", "dxB_dt")
_MAX_DEGREE = 2048
#: the profiles of the ``profile_coef`` columns and of the ``ends`` rows
PROFILE_ROWS = ("lam_A", "lam_B", "kappa_A", "kappa_B")


@dataclass
class _HalfSeries:
    half: str
    t0: float  # t at the end of the half with smaller u
    t1: float
    coef: np.ndarray  # Chebyshev coefficients of the 4 integrands (times dt/dx), (n+1, 4)
    degree: int
    profile_coef: np.ndarray  # Chebyshev coefficients of Lambda_A, Lambda_B (per unit
    # tension), kappa_A, kappa_B; shape (n+1, 4)
    totals: np.ndarray  # the 4 integrals over the half (Fejer / Clenshaw-Curtis weights)
    ends: np.ndarray  # profiles (Lambda_A, Lambda_B, kappa_A, kappa_B) at (t0, t1), exact

    def x_of_t(self, t: np.ndarray) -> np.ndarray:
        return 2 * (np.asarray(t) - self.t0) / (self.t1 - self.t0) - 1

    @functools.cached_property
    def _antiderivative(self) -> np.ndarray:
        return C.chebint(self.coef, lbnd=-1)

    def cumulative(self, t: np.ndarray) -> np.ndarray:
        """Integrals from the small-u end to t, shape (4, len(t))."""
        return C.chebval(self.x_of_t(t), self._antiderivative)

    def cumulative_uniform(self, m: int) -> np.ndarray:
        """:meth:`cumulative` at the m uniform points ``linspace(t0, t1, m)``, shape (4, m):
        one product with a cached matrix (chebint + chebval cost 20 times more)."""
        return (cumulative_matrix(self.degree, m) @ self.coef).T

    def total(self) -> np.ndarray:
        return self.totals


def _series_pair(thA: float, thB: float, eA: float, eB: float, rtol: float
                 ) -> tuple[_HalfSeries, _HalfSeries]:
    """Chebyshev series of both halves from one call of :func:`geometry.sample_function`
    (of the supplements ``eA = pi - thA``, ``eB = pi - thB``),
    the degree doubled until the estimated relative error of every integral is below ``rtol``.

    The error estimate of an integral is the largest of the last three Chebyshev coefficients
    of its integrand relative to the largest one, times the weight 2/(n^2 - 1) with which a
    coefficient of degree n enters an integral (the neglected and aliased coefficients are of
    the size of the last ones). The profile series (pressures, curvatures) share the degree but
    are not part of the criterion: for small opening angles the other tube's apex curvature is
    a near-singular peak at the end of a half, which the quadrature does not need to resolve.
    They are used only to locate interior maxima; values at the ends are evaluated directly.
    """
    n = 16
    while True:
        v = G.samples(n, eA, eB)
        if not np.all(np.isfinite(v)):
            raise SolverError(
                f"EQT integrand is not finite (theta_A={np.degrees(thA)} deg, "
                f"theta_B={np.degrees(thB)} deg): too close to a degenerate limit",
                Status.NON_FINITE_INTEGRAND)
        m = 8 * (n + 1)
        f = v[:2 * m].reshape(2, n + 1, 8)  # half A, half B
        M, weights = first_kind_operators(n)
        coefs = M @ f
        tail, scale = tail_and_scale(coefs[:, :, :4], axis=1)
        if (tail / scale * (2 / (n**2 - 1)) <= rtol).all():
            break
        if n >= _MAX_DEGREE:
            raise SolverError(f"EQT quadrature did not reach rtol={rtol:g} at degree {n}",
                              Status.QUADRATURE_NOT_CONVERGED)
        n *= 2
    ends = v[2 * m:2 * m + 16].reshape(2, 2, 4).transpose(0, 2, 1)  # (half, row, end)
    totals = (f[:, :, :4].transpose(0, 2, 1) @ weights) * v[-2:, None]
    p, q = np.sin(eA / 2), np.sin(eB / 2)
    # the ends as in geometry.sample_function: the touch-down ends e/2 exactly
    intervals = ((float(np.arcsin(p / 2)), eA / 2), (eB / 2, float(np.arcsin(q / 2))))
    out = []
    for i, h in enumerate("AB"):
        t0, t1 = intervals[i]
        out.append(_HalfSeries(h, t0, t1, coefs[i, :, :4] * v[-2 + i], n, coefs[i, :, 4:],
                               totals[i], ends[i]))
    return out[0], out[1]


@dataclass
class ClaspHalves:
    """The quadratures of one (theta_A, theta_B) pair (D = 1), reusable for any output grid.

    ``A`` covers u in [1/2, 1] (t = psi_A), ``B`` covers u in [0, 1/2] (t = psi_B); each holds
    the Chebyshev series of the four :data:`INTEGRANDS` and of the profiles.
    """

    p: float
    q: float
    A: _HalfSeries
    B: _HalfSeries

    @property
    def totals(self) -> np.ndarray:
        """(L_A, L_B, X_A, X_B): the half-lengths and x-extents of both contacts (D = 1)."""
        return self.A.total() + self.B.total()

    @property
    def degree(self) -> int:
        return max(self.A.degree, self.B.degree)


def quadrature(theta_A: float, theta_B: float, rtol: float = 1e-13,
               supplements: tuple[float, float] | None = None) -> ClaspHalves:
    """Chebyshev quadratures of the EQT arc lengths and x-coordinates (SI Sec. 4.D).

    Parameters
    ----------
    theta_A, theta_B:
        Opening angles, radians.
    rtol:
        Relative accuracy of the four integrals.
    supplements:
        ``(pi - theta_A, pi - theta_B)`` to full relative accuracy
        (:func:`claspopt.clasp.geometry.supplement` of the angles in degrees); default
        computed from the radians, which loses the digits of an angle close to 180 deg.

    Raises
    ------
    SolverError
        ``non_finite_integrand`` near a degenerate limit, ``quadrature_not_converged`` if
        degree 2048 does not reach ``rtol``.
    """
    eA, eB = supplements if supplements is not None else (np.pi - theta_A, np.pi - theta_B)
    p, q = float(np.sin(eA / 2)), float(np.sin(eB / 2))
    return ClaspHalves(p, q, *_series_pair(theta_A, theta_B, float(eA), float(eB), rtol))


#: points per CasADi call of the batch (a fixed size: one mapped function per degree)
BATCH_BLOCK = 256


def _samples_block(n: int, eA: np.ndarray, eB: np.ndarray) -> np.ndarray:
    """:func:`geometry.samples` at many points, (k, len) : one mapped CasADi evaluation per
    block of :data:`BATCH_BLOCK` points, on two threads (the last block padded)."""
    k = eA.size
    out = np.empty((k, G.sample_function(n).nnz_out(0)))
    for i in range(0, k, BATCH_BLOCK):
        a, b = eA[i:i + BATCH_BLOCK], eB[i:i + BATCH_BLOCK]
        ev, args, res = G._buffer(("batch", n), lambda: G.sample_function(n).map(
            BATCH_BLOCK, "thread", 2))
        args[0][:] = a[-1]
        args[1][:] = b[-1]
        args[0][:a.size], args[1][:b.size] = a, b
        ev()
        out[i:i + a.size] = res.reshape(BATCH_BLOCK, -1)[:a.size]
    return out


def profile_maxima(coef: np.ndarray, ends: np.ndarray, n: int, p: np.ndarray, q: np.ndarray,
           intervals: np.ndarray) -> np.ndarray:
    """Maxima of the profiles (:data:`PROFILE_ROWS`) of many points: ``coef`` (k, 2, n+1, 4)
    profile series, ``ends`` (k, 2, 4, 2), ``intervals`` (k, 2, 2) the t-ends of the halves.
    The sampled maxima are vectorised; the few interior maxima above the end values are
    refined point by point (at the real roots of the derivative of the series)."""
    best = ends.max(axis=(1, 3))  # (k, 4)
    U = uniform_vandermonde(n)
    for half in (0, 1):  # the single solve visits A, then B
        # one GEMM for all points and rows (a stack of small products is 5x slower)
        c = coef[:, half].transpose(0, 2, 1).reshape(-1, n + 1)  # (k*4, n+1)
        v = c @ U.T  # (k*4, m): each series sampled along a contiguous row
        i = np.argmax(v, axis=1)
        vmax = v[np.arange(v.shape[0]), i].reshape(-1, 4)
        i = i.reshape(-1, 4)
        cand = (i > 0) & (i < v.shape[1] - 1) & (vmax > best)
        for j, row in zip(*np.nonzero(cand), strict=True):
            best[j, row] = _refine(coef[j, half, :, row], best[j, row], half, row,
                                   intervals[j, half], p[j], q[j])
    return best


def _refine(c: np.ndarray, best: float, half: int, row: int, interval, p: float,
            q: float) -> float:
    """The larger of ``best`` and the profile ``row`` of ``half`` at the interior real
    roots of the derivative of its series ``c`` (evaluated directly)."""
    roots = C.chebroots(C.chebder(c))
    roots = roots.real[(np.abs(roots.imag) < 1e-12) & (np.abs(roots.real) < 1)]
    if roots.size:
        t0, t1 = interval
        vals = G.evaluate("AB"[half], t0 + (t1 - t0) * (roots + 1) / 2, p, q)
        best = max(best, float(np.max(vals[PROFILE_ROWS[row]])))
    return best


def profile_maxima_one(h: ClaspHalves) -> np.ndarray:
    """:func:`profile_maxima` of one point, (4,), with the same operations on the same
    shapes (the sampled series of a half as one (4, n+1) @ (n+1, m) product, the candidates
    refined in the same order), without the batch's stacking and indexing."""
    U = uniform_vandermonde(h.degree)
    best = np.maximum(h.A.ends.max(axis=1), h.B.ends.max(axis=1))
    last = U.shape[0] - 1
    for half, s in enumerate((h.A, h.B)):  # A, then B, as the batch
        v = np.ascontiguousarray(s.profile_coef.T) @ U.T  # (4, m)
        i = v.argmax(axis=1)
        cand = (i > 0) & (i < last) & (v.max(axis=1) > best)
        for row in np.flatnonzero(cand):
            best[row] = _refine(s.profile_coef[:, row], best[row], half, row, (s.t0, s.t1),
                                h.p, h.q)
    return best


def quadrature_batch(eA: np.ndarray, eB: np.ndarray, rtol: float) -> dict[str, np.ndarray]:
    """:func:`quadrature` (and the profile maxima) at many points, vectorised over the points.

    ``eA``, ``eB``: supplements ``pi - theta`` (radians, 1-D). Returns ``degree`` (k,),
    ``totals`` (k, 4) as :attr:`ClaspHalves.totals`, ``ends`` (k, 2, 4, 2) as the halves'
    ``ends``, ``peaks`` (k, 4) and ``status`` (k,) of :class:`Status` values; the rows of a
    failed point are NaN. Each point runs the degree doubling of :func:`quadrature` on its
    own, so it gets the same degree and the same numbers as a single solve.
    """
    k = eA.size
    out = {"degree": np.zeros(k, int), "totals": np.full((k, 4), np.nan),
           "ends": np.full((k, 2, 4, 2), np.nan), "peaks": np.full((k, 4), np.nan),
           "status": np.full(k, Status.SUCCESS.value, dtype=object)}
    todo, n = np.arange(k), 16
    while todo.size:
        v = _samples_block(n, eA[todo], eB[todo])
        finite = np.isfinite(v).all(axis=1)
        out["status"][todo[~finite]] = Status.NON_FINITE_INTEGRAND.value
        m = 8 * (n + 1)
        f = v[:, :2 * m].reshape(-1, 2, n + 1, 8)
        M, weights = first_kind_operators(n)
        # one GEMM: (n+1, n+1) @ (n+1, k*2*8)
        coefs = (M @ f.transpose(2, 0, 1, 3).reshape(n + 1, -1)).reshape(
            n + 1, -1, 2, 8).transpose(1, 2, 0, 3)
        tail, scale = tail_and_scale(coefs[..., :4], axis=2)
        with np.errstate(invalid="ignore", divide="ignore"):
            conv = finite & (tail / scale * (2 / (n**2 - 1)) <= rtol).all(axis=(1, 2))
        done, vd = todo[conv], v[conv]
        ends = vd[:, 2 * m:2 * m + 16].reshape(-1, 2, 2, 4).transpose(0, 1, 3, 2)
        totals = (f[conv][..., :4].transpose(0, 1, 3, 2) @ weights) * vd[:, -2:, None]
        p, q = np.sin(eA[done] / 2), np.sin(eB[done] / 2)
        intervals = np.stack([np.stack([np.arcsin(p / 2), eA[done] / 2], 1),
                              np.stack([eB[done] / 2, np.arcsin(q / 2)], 1)], 1)
        out["degree"][done] = n
        out["totals"][done] = totals[:, 0] + totals[:, 1]
        out["ends"][done] = ends
        out["peaks"][done] = profile_maxima(coefs[conv][..., 4:], ends, n, p, q, intervals)
        todo = todo[finite & ~conv]
        if n >= _MAX_DEGREE:
            out["status"][todo] = Status.QUADRATURE_NOT_CONVERGED.value
            break
        n *= 2
    return out
