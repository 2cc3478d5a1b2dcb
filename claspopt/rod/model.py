"""Equations of the rod on a cylinder, shared by every method (SI Sec. 4.A and 4.C).

Free part ``0 < s < s1`` (no external load): by SI eq:force_balance_int the internal force
``n = (n_y, n_z)`` is constant there, with ``n_z = f_z`` (the vertical clamp force), so the
paper's eq:n1 and eq:n3 are solved in closed form by ``n1 = n . d1`` and ``n3 = n . d3`` and
the remaining equations are eq:theta, eq:Y, eq:Z and eq:u2 with ``l2 = 0``::

    theta' = -kappa,  y' = e cos(theta),  z' = e sin(theta),  Bbar kappa' = e n1,

with the stretch ``e = 1`` (inextensible) or ``e = 1 + n3`` (effect ``extensible``, axial
strain n3/EA). Contact arc ``s1 < s < L/2`` on the circle of radius 1 about ``(0, c_z)``
(frictionless, SI Sec. 4.C): ``n1 = 0``, ``n3 = T`` constant, curvature ``e`` per reference
length, pressure ``p1 = T e`` and a point force ``P = n1(s1-)`` at touch-down.

The effects are term objects (:mod:`claspopt.rod.terms`, re-exported here as :class:`Terms`):
``bending`` gives eq:u2 and the bending energy, ``extensible`` the stretch factor and, in the
complementarity method, the strain variables and the strain energy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.integrate import cumulative_trapezoid
from scipy.optimize import brentq

from .terms import Terms

__all__ = ["Terms", "Geometry", "string_guess", "free_rhs", "arc_bc", "n1_n3"]


@dataclass(frozen=True)
class Geometry:
    """Rod length ``L``, clamp distance ``w`` and clamp tangent angle ``theta_c`` (radians)."""

    length: float
    width: float
    clamp_angle: float

    @classmethod
    def from_params(cls, p: dict) -> Geometry:
        """Geometry from a scene's ``params``."""
        return cls(float(p["length"]), float(p["width"]), math.radians(p["clamp_angle_deg"]))


def n1_n3(theta: Any, n_y: Any, f_z: Any, lib: Any = np) -> tuple[Any, Any]:
    """Director components of the constant free-part force ``n = (n_y, f_z)`` (SI Sec. 4.A:
    ``d3 = (cos theta, sin theta)``, ``d1 = (-sin theta, cos theta)``)."""
    s, c = lib.sin(theta), lib.cos(theta)
    return -n_y * s + f_z * c, n_y * c + f_z * s


def free_rhs(x: Any, s1: Any, n_y: Any, f_z: Any, terms: Terms, lib: Any = np) -> list:
    """Right-hand side in ``tau = s/s1`` of the free-part state ``(theta, kappa, y, z)``:
    SI eq:theta, eq:u2 (with eq:n1/eq:n3 integrated), eq:Y and eq:Z."""
    theta, kappa = x[0], x[1]
    n1, n3 = n1_n3(theta, n_y, f_z, lib)
    e = terms.stretch(n3)
    return [-s1 * kappa, terms.bending.curvature_rate(s1, e, n1), s1 * e * lib.cos(theta),
            s1 * e * lib.sin(theta)]


def arc_bc(x1: Any, s1: Any, n_y: Any, f_z: Any, c_z: Any, geom_L: Any, terms: Terms,
           lib: Any = np) -> list:
    """Touch-down conditions SI eq:BC_Y_free, eq:BC_Z_free, eq:BC_theta_free (right) and
    eq:BC_u2_free, with ``alpha = e (L/2 - s1)`` (``e = 1`` inextensible)."""
    theta, kappa, y, z = x1[0], x1[1], x1[2], x1[3]
    _, n3 = n1_n3(theta, n_y, f_z, lib)
    e = terms.stretch(n3)
    alpha = e * (geom_L / 2 - s1)
    return [theta - alpha, y + lib.sin(alpha), z - c_z - lib.cos(alpha), kappa - e]


def _string_alpha(g: Geometry, f_z: float, extensible: bool) -> float:
    """Wrap angle of the perfectly flexible string with the same clamps (the high-load limit)."""
    w2 = g.width / 2

    def reach(a: float) -> float:
        T = f_z / math.sin(a) if extensible else 0.0
        return (w2 - math.sin(a)) / math.cos(a) + a - g.length * (1 + T) / 2

    if abs(w2 - 1.0) < 1e-9 and not extensible:
        return math.pi / 2
    if w2 > 1.0 or extensible:
        lo, hi = 1e-6, math.pi / 2 - 1e-9
    else:
        lo, hi = math.pi / 2 + 1e-9, math.pi - math.asin(w2) - 1e-9
    try:
        return brentq(reach, lo, hi, xtol=1e-12)
    except ValueError:
        return 0.5 * (lo + hi)


def string_guess(g: Geometry, f_z: float, terms: Terms, tau: np.ndarray) -> dict[str, Any]:
    """A rough first iterate for the arc BVP at load ``f_z``: the string solution (straight
    strand tangent to the circle) with exponential boundary layers of width
    ``lambda = sqrt(Bbar/|n|)`` (SI eq:boundary_layer_thickness) at the clamp and touch-down."""
    a = _string_alpha(g, f_z, terms.extensible)
    T = f_z / max(math.sin(a), 1e-3)
    e = terms.stretch(T)
    s1 = max(g.length / 2 - a / e, 0.1 * g.length / 2)
    lam = math.sqrt(terms.bending.modulus / max(T, 1e-6))
    s = s1 * tau
    # clamp layer to the strand direction; touch-down layer to curvature 1
    theta = a + (g.clamp_angle - a) * np.exp(-s / lam)
    kappa = (g.clamp_angle - a) / lam * np.exp(-s / lam) + e * np.exp(-(s1 - s) / lam)
    theta = theta - e * lam * (np.exp(-(s1 - s) / lam) - np.exp(-s1 / lam))
    y = -g.width / 2 + e * cumulative_trapezoid(np.cos(theta), s, initial=0.0)
    z = e * cumulative_trapezoid(np.sin(theta), s, initial=0.0)
    alpha = float(theta[-1])
    c_z = float(z[-1] - math.cos(alpha))
    return {"theta": theta, "kappa": kappa, "y": y, "z": z, "s1": s1,
            "n_y": T * math.cos(a), "f_z": f_z, "c_z": c_z}
