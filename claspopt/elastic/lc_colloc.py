"""Gauss-Legendre collocation of a semi-explicit DAE on ``t in [0, 1]`` (line-contact method).

``y' = f(t, y, z)``, ``0 = g(t, y, z, z_t)`` on ``K`` elements with ``d`` Legendre points each:
the state is a continuous piecewise polynomial of degree ``d`` (values at the element start
and the ``d`` collocation points), the algebraic variables live at the collocation points
only; ``z_t`` (for the algebraic equations that need a derivative of an algebraic variable)
is the derivative of the degree ``d - 1`` interpolant of ``z`` on the element's collocation
points. For ODEs the scheme has order ``2d`` at the element ends; with algebraic variables of
index 1, order ``d`` in ``z`` (stage order). CasADi's ``collocation_points`` gives the points;
the Lagrange coefficients are those of CasADi's direct collocation example.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

__all__ = ["Grid", "Part", "dense", "dense_z"]


def _lagrange(tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``C[r, j] = L_r'(tau_j)`` (derivative of basis ``r`` at point ``j``) and
    ``D[r] = L_r(1)`` for the basis on ``tau`` (``tau[0] = 0``)."""
    n = tau.size
    C, D = np.zeros((n, n)), np.zeros(n)
    for r in range(n):
        coeff = np.array([1.0])
        for k in range(n):
            if k != r:
                coeff = np.convolve(coeff, [1.0, -tau[k]]) / (tau[r] - tau[k])
        poly = np.poly1d(coeff)
        D[r] = poly(1.0)
        dp = np.polyder(poly)
        C[r] = [dp(t) for t in tau]
    return C, D


@dataclass(frozen=True)
class Grid:
    """Element boundaries ``edges`` (increasing, 0 .. 1) and the degree ``d``."""

    edges: np.ndarray
    d: int = 4

    @property
    def tau(self) -> np.ndarray:
        return np.append(0.0, ca.collocation_points(self.d, "legendre"))

    def points(self) -> np.ndarray:
        """All collocation points (``K * d``), in order."""
        e = self.edges
        return (e[:-1, None] + np.diff(e)[:, None] * self.tau[None, 1:]).ravel()


class Part:
    """One collocated segment: Opti variables, the equations, and accessors."""

    def __init__(self, opti: ca.Opti, grid: Grid, ns: int, nz: int):
        self.opti, self.grid, self.ns, self.nz = opti, grid, ns, nz
        K = grid.edges.size - 1
        self.X0 = [opti.variable(ns) for _ in range(K + 1)]
        self.Xc = [opti.variable(ns, grid.d) for _ in range(K)]
        self.Zc = [opti.variable(nz, grid.d) if nz else None for _ in range(K)]
        self.C, self.D = _lagrange(grid.tau)
        self.Cz = self._zderiv(grid.tau[1:])

    @staticmethod
    def _zderiv(taus: np.ndarray) -> np.ndarray:
        """``M[r, j] = l_r'(taus_j)`` for the basis on the collocation points only."""
        n = taus.size
        M = np.zeros((n, n))
        for r in range(n):
            coeff = np.array([1.0])
            for k in range(n):
                if k != r:
                    coeff = np.convolve(coeff, [1.0, -taus[k]]) / (taus[r] - taus[k])
            dp = np.polyder(np.poly1d(coeff))
            M[r] = [dp(t) for t in taus]
        return M

    @property
    def start(self) -> Any:
        return self.X0[0]

    @property
    def end(self) -> Any:
        return self.X0[-1]

    def impose(self, f, g=None) -> None:
        """Collocation equations of ``y' = f(y, z)`` and ``0 = g(y, z, z_t)``."""
        opti, d, e = self.opti, self.grid.d, self.grid.edges
        for k in range(e.size - 1):
            hk = float(e[k + 1] - e[k])
            cols = [self.X0[k]] + [self.Xc[k][:, j] for j in range(d)]
            Z = self.Zc[k]
            Zt = (Z @ self.Cz / hk) if Z is not None else None
            for j in range(1, d + 1):
                xp = sum(self.C[r, j] * cols[r] for r in range(d + 1))
                zj = Z[:, j - 1] if Z is not None else None
                opti.subject_to(xp == hk * f(cols[j], zj))
                if g is not None:
                    opti.subject_to(g(cols[j], zj, Zt[:, j - 1]) == 0)
            opti.subject_to(self.X0[k + 1] == sum(self.D[r] * cols[r] for r in range(d + 1)))

    def set_initial(self, y_of_t, z_of_t=None) -> None:
        """Initial values from callables ``t -> array (ns, len(t))``."""
        e, tau = self.grid.edges, self.grid.tau
        for k in range(e.size):
            self.opti.set_initial(self.X0[k], y_of_t(np.array([e[k]]))[:, 0])
        for k in range(e.size - 1):
            t = e[k] + (e[k + 1] - e[k]) * tau[1:]
            self.opti.set_initial(self.Xc[k], y_of_t(t))
            if self.nz and z_of_t is not None:
                self.opti.set_initial(self.Zc[k], z_of_t(t))

    def values(self, sol: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(t, y, z)`` at element starts + collocation points (sorted), ``z`` at the
        collocation points only (NaN at element starts)."""
        e, tau = self.grid.edges, self.grid.tau
        ts, ys, zs = [], [], []
        for k in range(e.size - 1):
            ts.append(e[k] + (e[k + 1] - e[k]) * tau)
            y = np.column_stack([np.atleast_1d(sol.value(self.X0[k])),
                                 np.atleast_2d(sol.value(self.Xc[k])).reshape(self.ns, -1)])
            ys.append(y)
            if self.nz:
                z = np.atleast_2d(sol.value(self.Zc[k])).reshape(self.nz, -1)
                zs.append(np.column_stack([np.full(self.nz, np.nan), z]))
        ts.append(np.array([e[-1]]))
        ys.append(np.atleast_1d(sol.value(self.X0[-1])).reshape(self.ns, 1))
        if self.nz:
            zs.append(np.full((self.nz, 1), np.nan))
        z = np.hstack(zs) if self.nz else np.zeros((0, sum(t.size for t in ts)))
        return np.concatenate(ts), np.hstack(ys), z


def dense(part: Part, sol: Any, n: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """The state polynomials of ``part`` at ``n`` uniform points per element (and t = 1)."""
    e, tau, d = part.grid.edges, part.grid.tau, part.grid.d
    loc = np.linspace(0.0, 1.0, n, endpoint=False)
    basis = np.ones((d + 1, n))
    for r in range(d + 1):
        for k in range(d + 1):
            if k != r:
                basis[r] *= (loc - tau[k]) / (tau[r] - tau[k])
    ts, ys = [], []
    for k in range(e.size - 1):
        cols = np.column_stack([np.atleast_1d(sol.value(part.X0[k])),
                                np.atleast_2d(sol.value(part.Xc[k])).reshape(part.ns, -1)])
        ts.append(e[k] + (e[k + 1] - e[k]) * loc)
        ys.append(cols @ basis)
    ts.append(np.array([e[-1]]))
    ys.append(np.atleast_1d(sol.value(part.X0[-1])).reshape(part.ns, 1))
    return np.concatenate(ts), np.hstack(ys)


def dense_z(part: Part, sol: Any, n: int = 8) -> np.ndarray:
    """The algebraic variables of ``part`` at the points of :func:`dense`: each element's
    degree ``d - 1`` interpolant of its collocation values (the last element's at t = 1)."""
    e, taus = part.grid.edges, part.grid.tau[1:]
    loc = np.linspace(0.0, 1.0, n, endpoint=False)
    out = []
    for k in range(e.size - 1):
        Z = np.atleast_2d(sol.value(part.Zc[k])).reshape(part.nz, -1)
        pts = loc if k < e.size - 2 else np.append(loc, 1.0)
        basis = np.ones((taus.size, pts.size))
        for r in range(taus.size):
            for q in range(taus.size):
                if q != r:
                    basis[r] *= (pts - taus[q]) / (taus[r] - taus[q])
        out.append(Z @ basis)
    return np.hstack(out)
