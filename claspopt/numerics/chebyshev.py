r"""Chebyshev interpolation, differentiation and quadrature: the one kit every model uses.

Model-free NumPy. Two point families, each with what its users need:

first kind, ``x_j = cos((2j + 1) pi / (2n + 2))`` (``numpy.polynomial.chebyshev.chebpts1``)
    interior points, so an integrand singular at an end of the interval is never sampled
    there. :func:`first_kind_operators` gives the matrix mapping values to the Chebyshev
    coefficients of the interpolant (as ``chebinterpolate``) and the weights integrating the
    interpolant exactly over [-1, 1] (Fejer's first rule, a Clenshaw-Curtis-type rule);
    :func:`uniform_vandermonde` evaluates a series on a fine uniform grid (for locating
    maxima). Used by the ideal clasp's EQT quadrature (:mod:`claspopt.clasp.kinematics`).
second kind (Chebyshev-Lobatto), ``x_j = cos(pi j / n)``
    includes both ends, so a boundary condition is imposed on a node: the spectral
    differentiation matrix and the values -> coefficients map (a discrete cosine transform),
    :func:`lobatto_operators` on [-1, 1] and :func:`lobatto_unit_interval` on [0, 1]. Used by
    the capstan's spectral collocation of its linear IVP (:mod:`claspopt.capstan.shooting`).

A series is converged (chebfun's rule of thumb) when its trailing coefficients are negligible
against its largest one: :func:`tail_and_scale`.

Every operator is cached per degree and returned as a shared array: do not modify it.
"""

from __future__ import annotations

import functools

import numpy as np
from numpy.polynomial import chebyshev as C

__all__ = ["first_kind_points", "first_kind_operators", "uniform_vandermonde",
           "cumulative_matrix", "lobatto_operators", "lobatto_unit_interval", "tail_and_scale"]


def first_kind_points(n: int) -> np.ndarray:
    """The n+1 Chebyshev points of the first kind in (-1, 1), ascending."""
    return C.chebpts1(n + 1)


@functools.cache
def first_kind_operators(n: int) -> tuple[np.ndarray, np.ndarray]:
    r"""Interpolation and quadrature at the n+1 points of :func:`first_kind_points`.

    Returns
    -------
    M : numpy.ndarray, shape (n+1, n+1)
        ``M @ f(x)`` are the coefficients ``c_k`` of the interpolant
        :math:`\sum_k c_k T_k(x)` (the discrete orthogonality of T_k at these points, as
        ``numpy.polynomial.chebyshev.chebinterpolate``).
    w : numpy.ndarray, shape (n+1,)
        ``w @ f(x)`` is the integral of the interpolant over [-1, 1]:
        :math:`\int_{-1}^1 T_k\,dx = 2/(1 - k^2)` for even k, 0 for odd k (Fejer's first rule).
    """
    x = first_kind_points(n)
    M = C.chebvander(x, n).T.copy()
    M[0] /= n + 1
    M[1:] /= 0.5 * (n + 1)
    k = np.arange(n + 1)
    # (k % 2) keeps the denominator away from zero at k = 1, where the moment is 0 anyway
    moments = np.where(k % 2 == 0, 2.0 / (1.0 - k**2 + (k % 2)), 0.0)
    return M, moments @ M


@functools.cache
def uniform_vandermonde(n: int, refine: int = 8) -> np.ndarray:
    """Chebyshev-Vandermonde matrix of degree n on ``refine * (n + 1) + 1`` uniform points of
    [-1, 1] (ends included): ``V @ c`` samples a series ``refine`` times finer than its degree,
    fine enough to bracket every local extremum of a resolved series."""
    return C.chebvander(np.linspace(-1.0, 1.0, refine * (n + 1) + 1), n)


@functools.lru_cache(maxsize=64)
def cumulative_matrix(n: int, m: int) -> np.ndarray:
    """Matrix K, shape (m, n+1): ``K @ c`` are the integrals from -1 of the series ``c`` of
    degree n at the m uniform points ``linspace(-1, 1, m)`` (``chebval(x, chebint(c,
    lbnd=-1))`` as one product; ``K[0] = 0`` exactly)."""
    anti = C.chebint(np.eye(n + 1), lbnd=-1)  # (n+2, n+1): coefficients -> antiderivative
    K = C.chebvander(np.linspace(-1.0, 1.0, m), n + 1) @ anti
    K[0] = 0.0
    return K


@functools.lru_cache(maxsize=32)
def lobatto_operators(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Spectral collocation at the n+1 Chebyshev-Lobatto points of [-1, 1].

    Returns
    -------
    x : numpy.ndarray, shape (n+1,)
        ``cos(pi j / n)``, j = 0..n (descending from 1 to -1).
    Dx : numpy.ndarray, shape (n+1, n+1)
        Differentiation matrix: ``Dx @ f(x)`` = p'(x) for the interpolant p (exact for
        polynomials of degree <= n). Diagonal by the negative row sums, which makes
        ``Dx @ 1 = 0`` exact and is more accurate than the closed-form diagonal (Trefethen,
        Spectral Methods in MATLAB, ``cheb``).
    V : numpy.ndarray, shape (n+1, n+1)
        ``V @ f(x)`` are the coefficients of the interpolant in T_k(x): the discrete cosine
        transform of the values (halved weights at both ends and for k = 0, n).
    """
    j = np.arange(n + 1)
    x = np.cos(np.pi * j / n)
    c = np.ones(n + 1)
    c[0] = c[-1] = 2.0
    c *= (-1.0) ** j
    X = np.tile(x, (n + 1, 1)).T
    dX = X - X.T
    Dx = np.outer(c, 1.0 / c) / (dX + np.eye(n + 1))
    Dx -= np.diag(Dx.sum(axis=1))
    w = np.ones(n + 1)
    w[0] = w[-1] = 0.5
    V = np.cos(np.pi * np.outer(j, j) / n) * w[None, :] * (2.0 / n)
    V[0] *= 0.5
    V[-1] *= 0.5
    return x, Dx, V


@functools.lru_cache(maxsize=32)
def lobatto_unit_interval(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`lobatto_operators` mapped to [0, 1] by ``xi = (1 - x) / 2``.

    Returns
    -------
    xi : numpy.ndarray
        The n+1 Lobatto points in [0, 1], ascending (``xi_0 = 0``, ``xi_n = 1``).
    D : numpy.ndarray
        d/dxi at those points (``-2 Dx``).
    V : numpy.ndarray
        Values -> coefficients in T_k(x) with ``x = 1 - 2 xi`` (evaluate a series at xi with
        ``chebval(1 - 2 xi, c)``).
    """
    x, Dx, V = lobatto_operators(n)
    return (1.0 - x) / 2.0, -2.0 * Dx, V


def tail_and_scale(coef: np.ndarray, axis: int = -1, count: int = 3
                   ) -> tuple[np.ndarray, np.ndarray]:
    """The largest magnitude of the last ``count`` Chebyshev coefficients along ``axis`` and
    the largest magnitude of all of them: a series is resolved to relative accuracy ``rtol``
    when ``tail <= rtol * scale`` (the neglected and aliased coefficients are of the size of
    the last ones)."""
    a = np.abs(coef)
    last = [slice(None)] * a.ndim
    last[axis] = slice(a.shape[axis] - count, None)  # a view: no copy (np.take makes one)
    return a[tuple(last)].max(axis=axis), a.max(axis=axis)
