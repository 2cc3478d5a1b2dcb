"""Point and two-point contact as boundary value problems (oracles for ``complementarity``).

When the arc of SI Sec. 4.C is inadmissible the contact set is a point on the symmetry plane
or two symmetric points. Each case is again a BVP for the planar equations (SI
eq:theta..eq:u2, ``l2 = 0``) with piecewise-constant internal force, solved here by SciPy's
``solve_bvp`` on the half rod:

``point``
    free from the clamp to the symmetry plane: ``theta = 0``, ``y = 0``, ``z = c_z + 1`` at
    ``s = L/2``; the point force is ``2 f_z``. Admissible if ``kappa(L/2) <= 1`` (else the rod
    penetrates next to the apex) and the gap is nonnegative.
``two_points``
    free from the clamp to the contact ``s_c`` at angle ``beta`` (position on the circle,
    tangent ``theta = beta``, curvature continuous but free), a normal point force ``P``
    (``n`` jumps by ``-P d1``), free again to the symmetry plane where ``theta = y = 0`` and,
    by symmetry, ``n_z = 0``, i.e. ``f_z = P cos(beta)``. Admissible if ``P >= 0`` and the gap
    is nonnegative on both parts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_bvp

from ..result import SolverError, Status
from .model import Geometry, Terms, free_rhs

__all__ = ["ContactBVP", "point_contact", "two_point_contact"]


@dataclass
class ContactBVP:
    """Solution of a point / two-point contact BVP."""

    kind: str
    c_z: float
    n_y: float
    alpha: float  # angular position of the contact point(s)
    s_contact: float
    point_force: float
    min_gap: float
    kappa_contact: float

    @property
    def phi_deg(self) -> float:
        return math.degrees(math.pi - 2 * self.alpha)


def point_contact(geom: Geometry, f_z: float, s: np.ndarray, X: np.ndarray, c_z: float,
                  n_y: float, tol: float = 1e-10) -> ContactBVP:
    """Point contact on the symmetry plane; ``s, X (theta, kappa, y, z)`` is a first iterate."""
    terms, half = Terms(False), geom.length / 2

    def fun(t, x, p):
        return np.array(free_rhs(x, half, p[0], f_z, terms))

    def bc(a, b, p):
        return np.array([a[0] - geom.clamp_angle, a[2] + geom.width / 2, a[3],
                         b[0], b[2], b[3] - p[1] - 1])

    sol = solve_bvp(fun, bc, s / half, X, p=[n_y, c_z], tol=tol, max_nodes=200000)
    if sol.status != 0:
        raise SolverError(f"point-contact BVP: {sol.message}", Status.SOLVE_BVP_FAILED)
    tt = np.linspace(0, 1, 4001)
    Y = sol.sol(tt)
    gap = np.hypot(Y[2], Y[3] - sol.p[1]) - 1
    return ContactBVP("point", float(sol.p[1]), float(sol.p[0]), 0.0, half, 2 * f_z,
                      float(gap.min()), float(sol.y[1, -1]))


def two_point_contact(geom: Geometry, f_z: float, s: np.ndarray, X: np.ndarray, c_z: float,
                      n_y: float, s_c: float, beta: float, tol: float = 1e-10) -> ContactBVP:
    """Two symmetric point contacts; the first iterate is given on the whole half rod."""
    terms, half = Terms(False), geom.length / 2
    P0 = f_z / math.cos(beta)
    tau = np.linspace(0, 1, 401)

    def on(sq):
        return np.array([np.interp(sq, s, X[i]) for i in range(4)])

    Y0 = np.vstack([on(s_c * tau), on(s_c + (half - s_c) * tau)])

    def fun(t, x, p):
        sc, ny, P, cz, b = p
        ny2, fz2 = ny + P * math.sin(b), f_z - P * math.cos(b)
        r1 = free_rhs(x[:4], sc, ny, f_z, terms)
        r2 = free_rhs(x[4:], half - sc, ny2, fz2, terms)
        return np.vstack([np.array(r1), np.array(r2)])

    def bc(a, b_, p):
        sc, ny, P, cz, b = p
        return np.array([
            a[0] - geom.clamp_angle, a[2] + geom.width / 2, a[3],
            b_[0] - b, b_[2] + math.sin(b), b_[3] - cz - math.cos(b),
            a[4] - b_[0], a[5] - b_[1], a[6] - b_[2], a[7] - b_[3],
            b_[4], b_[6], f_z - P * math.cos(b)])

    sol = solve_bvp(fun, bc, tau, Y0, p=[s_c, n_y, P0, c_z, beta], tol=tol, max_nodes=200000)
    if sol.status != 0:
        raise SolverError(f"two-point-contact BVP: {sol.message}", Status.SOLVE_BVP_FAILED)
    sc, ny, P, cz, b = sol.p
    tt = np.linspace(0, 1, 4001)
    Y = sol.sol(tt)
    gap = np.minimum(np.hypot(Y[2], Y[3] - cz), np.hypot(Y[6], Y[7] - cz)) - 1
    return ContactBVP("two_points", float(cz), float(ny), float(b), float(sc), float(P),
                      float(gap.min()), float(sol.y[1, -1]))
