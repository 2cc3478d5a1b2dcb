"""An independent oracle of the rod-on-cylinder arc BVP (SI Sec. 4.A and 4.C), for the tests.

Written from the paper, sharing no code with ``claspopt.rod``: eq:theta, eq:Y, eq:Z and
eq:u2 with ``p1 = p3 = l2 = 0`` on the free part ``0 < s < s1``, where by
eq:force_balance_int the internal force ``n = (n_y, f_z)`` is constant, so eq:n1/eq:n3 give
``n1 = n . d1``, ``n3 = n . d3`` with ``d3 = (cos theta, sin theta)``, ``d1 = (-sin theta,
cos theta)``; mapped to ``t = s/s1 in [0, 1]``, with the boundary conditions eq:BC_Y_free,
eq:BC_Z_free, eq:BC_theta_free, eq:BC_u2_free (``alpha = L/2 - s1``). Unknown parameters
``s1``, ``n_y`` and ``c_z``. Solved by SciPy's ``solve_bvp`` by continuation
in ``f_z`` from 0.2 (string-with-layers first iterate), each step from the previous solution.
Inextensible rod only (the paper's model), bending modulus 1/16.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import cumulative_trapezoid, solve_bvp
from scipy.optimize import brentq

BBAR = 1.0 / 16.0


@dataclass
class OracleSolution:
    """The oracle's answer: opening angle (deg), touch-down arc length, cylinder height,
    clamp force components, and the free-part arrays."""

    phi_deg: float
    s1: float
    c_z: float
    n_y: float
    energy: float
    sol: object


def _rhs(f_z):
    def rhs(t, u, p):
        s1, n_y, _ = p
        th, ka = u[0], u[1]
        shear = f_z * np.cos(th) - n_y * np.sin(th)  # n . d1
        return s1 * np.array([-ka, shear / BBAR, np.cos(th), np.sin(th)])
    return rhs


def _bc(length, width, clamp):
    def bc(ua, ub, p):
        s1, _, c_z = p
        alpha = length / 2 - s1
        return np.array([ua[0] - clamp, ua[2] + width / 2, ua[3],
                         ub[0] - alpha, ub[2] + math.sin(alpha), ub[3] - c_z - math.cos(alpha),
                         ub[1] - 1.0])
    return bc


def _string_angle(length: float, width: float) -> float:
    """Touch-down angle of a string with the same clamps: a straight strand from the clamp,
    tangent to the circle, plus the wrapped arc, of total length L/2."""
    half_w = width / 2
    if abs(half_w - 1.0) < 1e-9:
        return math.pi / 2

    def excess(a: float) -> float:
        return a + (half_w - math.sin(a)) / math.cos(a) - length / 2

    if half_w > 1.0:
        return brentq(excess, 1e-9, math.pi / 2 - 1e-9)
    return brentq(excess, math.pi / 2 + 1e-9, math.pi - math.asin(half_w) - 1e-9)


def _first_iterate(length, width, clamp, f_z, t):
    a = _string_angle(length, width)
    s1 = max(length / 2 - a, 0.2 * length / 2)
    tension = f_z / max(math.sin(a), 1e-3)
    lam = math.sqrt(BBAR / tension)
    s = s1 * t
    e0, e1 = np.exp(-s / lam), np.exp(-(s1 - s) / lam)
    th = a + (clamp - a) * e0 - lam * (e1 - math.exp(-s1 / lam))
    ka = (clamp - a) / lam * e0 + e1
    y = -width / 2 + cumulative_trapezoid(np.cos(th), s, initial=0.0)
    z = cumulative_trapezoid(np.sin(th), s, initial=0.0)
    return np.array([th, ka, y, z]), [s1, tension * math.cos(a), z[-1] - math.cos(th[-1])]


def arc_oracle(length: float, width: float, f_z: float, clamp_angle_deg: float = 90.0,
               tol: float = 1e-10, steps: int = 12) -> OracleSolution:
    """The arc BVP at ``f_z`` by ``solve_bvp`` continuation from ``f_z = 0.2``."""
    clamp = math.radians(clamp_angle_deg)
    t = np.linspace(0.0, 1.0, 201)
    u, p = _first_iterate(length, width, clamp, 0.2, t)
    sol = None
    for q in np.geomspace(0.2, f_z, steps + 1) if f_z != 0.2 else [0.2]:
        sol = solve_bvp(_rhs(q), _bc(length, width, clamp), t, u, p=p, tol=tol,
                        bc_tol=tol, max_nodes=200000)
        if sol.status != 0:
            raise RuntimeError(f"oracle: solve_bvp failed at f_z = {q:g}: {sol.message}")
        t, u, p = sol.x, sol.y, sol.p
    s1, n_y, c_z = sol.p
    alpha = length / 2 - s1
    # bending energy of the whole rod: free parts (Gauss-Legendre on the solver's mesh, on the
    # cubic interpolant) plus the two half arcs of unit curvature
    g, wg = np.polynomial.legendre.leggauss(6)
    a, b = sol.x[:-1], sol.x[1:]
    tq = ((a + b)[:, None] + (b - a)[:, None] * g) / 2
    wq = (b - a)[:, None] / 2 * wg
    free = s1 * float(np.sum(wq * BBAR * sol.sol(tq.ravel())[1].reshape(tq.shape) ** 2 / 2))
    energy = 2 * (free + BBAR / 2 * alpha)
    return OracleSolution(math.degrees(math.pi - 2 * alpha), float(s1), float(c_z),
                          float(n_y), energy, sol)
