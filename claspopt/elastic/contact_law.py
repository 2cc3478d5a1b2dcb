"""The compliant contact law of effect ``compliant_contact`` (cross-section flattening).

Pair energy over the two centrelines (units D = 1, EA = 1 of rod A)::

    U = k * int int c^2 (1 - d/c)_+^(3/2) / d  ds_A ds_B,     d = |r_A(s_A) - r_B(s_B)|,

with ``c`` the undeformed contact distance (the mean diameter, 1 without ``thinning``) and
``k = HERTZ_K = 16 / (9 pi^2 sqrt(2))`` for two rods of the same material. For two straight
rods crossing at right angles at centreline distance ``d0`` the double integral over the whole
(s_A, s_B) plane is taken in polar coordinates about the crossing (``rho^2 = s_A^2 + s_B^2``,
``r^2 = rho^2 + d0^2``, ``rho drho = r dr``)::

    U(d0) = 2 pi k c^2 int_{d0}^{c} (1 - r/c)^(3/2) dr = (4 pi k c^3 / 5) (1 - d0/c)^(5/2),
    F = -dU/dd0 = 2 pi k c^2 (1 - d0/c)^(3/2) = 2 pi k sqrt(c) delta^(3/2),  delta = c - d0,

which is the Hertz force of two equal cylinders of diameter c crossed at right angles: their
relative curvatures are 2/c in two orthogonal directions, the equivalent radius
``R = sqrt(R_1 R_2) = c/2`` (a sphere of radius c/2 on a plane; Johnson, Contact Mechanics,
1985, Sec. 4.2), ``F = (4/3) E* sqrt(R) delta^(3/2)`` with ``1/E* = (1 - nu_1^2)/E_1 +
(1 - nu_2^2)/E_2``, i.e. ``E* = E / (2 (1 - nu^2))`` for identical bodies, ``nu = 1/2`` and
``E = EA / A = 4/pi``, so ``E* = 8 / (3 pi)`` and ``F = (32 / (9 pi)) sqrt(c/2) delta^(3/2)``;
equal to ``2 pi k sqrt(c) delta^(3/2)`` for ``k = 16 / (9 pi^2 sqrt 2) ~ 0.1274``. The law
is derived, not fitted: its exponent and prefactor are those of Hertz. (The factor c^2, i.e.
``c (1 - d/c)^(3/2) / (d/c)``, makes the force scale as sqrt(R) for thinned rods; a law in
``d/c`` alone would scale as 1/sqrt(c).)

A rod B of another stiffness (``stiffness_ratio_B`` = E_B/E_A at equal diameters) changes E*:
the prefactor is :func:`pair_prefactor` ``= HERTZ_K * 2 r / (1 + r)`` (twice HERTZ_K for a
rigid B). For two *parallel* rods the same law gives a line-contact force per length linear in
the overlap, ``p = (4 / (3 pi)) delta`` to first order, where Hertz's line contact is linear up to
a logarithm of the contact width: the law is exact for crossing rods and of the right order for
parallel ones. The energy is that of the whole rods: a solver on the half-rods integrates one
quadrant pair (A's half against B's half) and multiplies by 4, the two mirror symmetries.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["HERTZ_K", "POISSON", "pair_energy", "pair_prefactor", "hertz_force_crossed"]

#: Poisson ratio of the incompressible elastomer
POISSON = 0.5

#: prefactor of the pair energy in units D = 1, EA = 1 (two rods of the same material)
HERTZ_K = 16.0 / (9.0 * math.pi ** 2 * math.sqrt(2.0))


def pair_prefactor(stiffness_ratio_B: float = 1.0) -> float:
    """The prefactor k for E_B/E_A = ``stiffness_ratio_B``: ``HERTZ_K * 2 r / (1 + r)``
    (Hertz's E* of two bodies of the same Poisson ratio; r -> infinity: a rigid rod B)."""
    r = float(stiffness_ratio_B)
    return HERTZ_K * (2.0 if math.isinf(r) else 2.0 * r / (1.0 + r))


def pair_energy(d: Any, contact_distance: Any = 1.0, lib: Any = np, k: Any = HERTZ_K) -> Any:
    """Pair energy density ``k c (1 - d/c)_+^(3/2) / (d/c)`` (``c`` the undeformed contact
    distance, 1 for rods of diameter D; ``lib`` is ``numpy`` or ``casadi``)."""
    rel = d / contact_distance
    return k * contact_distance * lib.fmax(1.0 - rel, 0.0) ** 1.5 / rel


def hertz_force_crossed(delta: Any, contact_distance: Any = 1.0,
                        stiffness_ratio_B: float = 1.0) -> Any:
    """Hertz force of two straight rods of diameter ``contact_distance`` (E_A = 4/pi,
    E_B = ``stiffness_ratio_B`` E_A, nu = 1/2) crossed at right angles and pressed together by
    the overlap ``delta``: ``(4/3) E* sqrt(c/2) delta^(3/2)``."""
    e_a = 4.0 / math.pi
    r = float(stiffness_ratio_B)
    inv = (1.0 - POISSON ** 2) / e_a * (1.0 + (0.0 if math.isinf(r) else 1.0 / r))
    radius = 0.5 * np.asarray(contact_distance, dtype=float)
    return 4.0 / 3.0 / inv * np.sqrt(radius) * np.maximum(delta, 0.0) ** 1.5
