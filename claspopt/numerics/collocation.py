"""Direct collocation shared by every IPOPT transcription (capstan ``ocp``, rod ``collocation``
and ``complementarity``, and the elastic models that follow).

Everything here is model-free: the Lagrange tables come from CasADi's own
``collocation_points`` / ``collocation_coeff``, meshes are plain NumPy arrays, and the residual
helpers work on CasADi expressions and NumPy arrays alike.

On one interval ``[t_k, t_k + h]`` with states ``Z = [x_k, x_1, ..., x_d]`` (the mesh value
followed by the values at the ``d`` collocation points ``t_k + h tau_j``), CasADi's tables give

* ``Z @ C[:, j]`` = h x'(t_k + h tau_j) (the derivative of the interpolating polynomial),
* ``Z @ D`` = x(t_k + h) (its value at the end of the interval, the continuity condition),
* ``h * B @ f(x_j)`` = the integral of f over the interval (the collocation quadrature).

Gauss-Legendre points give order 2d at the mesh points, right Radau points 2d - 1.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
from scipy.interpolate import BarycentricInterpolator

__all__ = ["Table", "table", "chebyshev_graded_mesh", "points_on_mesh", "collocation_residuals",
           "end_value", "interval_quadrature", "lagrange_extrapolate", "piecewise_interpolant",
           "richardson"]


@dataclass(frozen=True)
class Table:
    """Collocation points ``tau`` (d,) in (0, 1], derivative matrix ``C`` (d+1, d),
    continuity weights ``D`` (d+1,) and quadrature weights ``B`` (d,) of one scheme."""

    degree: int
    scheme: str
    tau: np.ndarray
    C: np.ndarray
    D: np.ndarray
    B: np.ndarray

    @property
    def order(self) -> int:
        """Order of the states at the mesh points: 2d (Legendre) or 2d - 1 (Radau)."""
        return 2 * self.degree if self.scheme == "legendre" else 2 * self.degree - 1


@functools.lru_cache(maxsize=32)
def table(degree: int, scheme: str = "legendre") -> Table:
    """The collocation table of ``degree`` points of ``scheme`` ('legendre' or 'radau')."""
    tau = np.array(ca.collocation_points(degree, scheme), dtype=float)
    C, D, B = (np.asarray(a, dtype=float) for a in ca.collocation_coeff(tau.tolist()))
    return Table(degree, scheme, tau, C, D.ravel(), B.ravel())


def chebyshev_graded_mesh(n: int) -> np.ndarray:
    """``n + 1`` nodes on [0, 1] clustered like Chebyshev-Lobatto points at both ends (where
    boundary layers sit)."""
    return 0.5 * (1 - np.cos(np.pi * np.arange(n + 1) / n))


def points_on_mesh(mesh: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """All collocation points of a mesh, interval by interval, shape ``(N * d,)``."""
    mesh = np.asarray(mesh, dtype=float)
    return (mesh[:-1, None] + np.diff(mesh)[:, None] * np.asarray(tau)[None, :]).ravel()


def collocation_residuals(Z: Any, h: Any, rates: Sequence[Any], tab: Table) -> list[Any]:
    """The collocation equations ``Z C[:, j] - h f_j`` of one interval (j = 1..d).

    ``Z`` is ``(n_states, d+1)`` (mesh value first), ``rates`` the d right-hand sides
    ``f(x_j)`` (each ``(n_states, 1)`` or scalar), ``h`` the interval length in the
    parameter of the ODE. Works on CasADi and NumPy values.
    """
    dZ = Z @ tab.C
    return [dZ[:, j] - h * rates[j] for j in range(tab.degree)]


def end_value(Z: Any, tab: Table) -> Any:
    """The interpolating polynomial at the end of the interval: ``Z @ D``."""
    return Z @ tab.D


def interval_quadrature(h: Any, values: Sequence[Any], tab: Table) -> Any:
    """``h * sum_j B_j values_j``: the integral over one interval of a function given at the
    collocation points."""
    total: Any = 0
    for j in range(tab.degree):
        total = total + float(tab.B[j]) * values[j]
    return h * total


def lagrange_extrapolate(values: np.ndarray, tau: np.ndarray, where: float) -> float:
    """Lagrange extrapolation of values at the collocation points ``tau`` of one interval to
    the local coordinate ``where`` (0 or 1), leaving out a point that sits exactly there
    (e.g. the right Radau point at 1, whose algebraic value an optimum may not determine)."""
    keep = np.abs(tau - where) > 1e-12 if len(tau) > 1 else np.ones(tau.shape, bool)
    th, v = tau[keep], values[keep]
    lag = [np.prod([(where - th[q]) / (th[p] - th[q]) for q in range(len(th)) if q != p])
           for p in range(len(th))]
    return float(np.dot(lag, v))


def piecewise_interpolant(mesh: np.ndarray, tau: np.ndarray, Xm: np.ndarray, Xc: np.ndarray
                          ) -> Callable[[np.ndarray], np.ndarray]:
    """The collocation polynomials of a solution as one callable ``t -> X(t)``.

    ``Xm`` are the states at the mesh nodes ``(n, N + 1)``, ``Xc`` at the collocation points
    ``(n, N d)``; each interval's polynomial interpolates its left mesh value and its d
    collocation values (barycentric form). Points beyond the last node take its value.
    """
    N, d = len(mesh) - 1, len(tau)
    t_loc = np.concatenate([[0.0], tau])
    pieces = []
    for k in range(N):
        h = mesh[k + 1] - mesh[k]
        Z = np.concatenate([Xm[:, k:k + 1], Xc[:, k * d:(k + 1) * d]], axis=1)
        pieces.append(BarycentricInterpolator(mesh[k] + h * t_loc, Z.T))

    def evaluate(t: np.ndarray) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t, dtype=float))
        k = np.clip(np.searchsorted(mesh, t, side="right") - 1, 0, N - 1)
        out = np.empty((Xm.shape[0], t.size))
        for i in np.unique(k):
            m = k == i
            out[:, m] = pieces[i](t[m]).T
        out[:, t >= mesh[-1]] = Xm[:, -1:]
        return out

    return evaluate


def richardson(coarse: Any, fine: Any, order: float, ratio: float = 2.0) -> Any:
    """Richardson extrapolation of a quantity of error ``O(h^order)`` from meshes ``h`` and
    ``h / ratio``: ``fine + (fine - coarse) / (ratio**order - 1)``."""
    return fine + (fine - coarse) / (ratio**order - 1.0)
