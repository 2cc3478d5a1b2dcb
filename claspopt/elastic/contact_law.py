"""The compliant contact law of effect ``compliant_contact`` (cross-section flattening).

Pair energy over the two centrelines (units D = 1, EA = 1)::

    U = k * int int (1 - d)_+^(3/2) / d  ds_A ds_B,     d = |r_A(s_A) - r_B(s_B)|,

with ``k = HERTZ_K = 16 / (9 pi^2 sqrt(2))``. For two straight rods crossing at right angles at
centreline distance ``d0`` the double integral is taken in polar coordinates about the
crossing (``rho^2 = s_A^2 + s_B^2``, ``r^2 = rho^2 + d0^2``, ``rho drho = r dr``)::

    U(d0) = 2 pi k int_{d0}^{1} (1 - r)^(3/2) dr = (4 pi k / 5) (1 - d0)^(5/2),
    F = -dU/dd0 = 2 pi k (1 - d0)^(3/2),

which is the Hertz force of a sphere of radius R = D/2 on a plane (two equal cylinders crossed
at right angles), ``F = (4/3) E* sqrt(R) delta^(3/2)`` with ``delta = 1 - d0``,
``E* = E / (2 (1 - nu^2))``, ``nu = 1/2`` and ``E = EA / A = 4/pi``:
``F = 32 / (9 pi sqrt 2) delta^(3/2)``, hence ``k = 16 / (9 pi^2 sqrt 2) ~ 0.1274``.
The law is derived, not fitted: its exponent and prefactor are those of Hertz.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["HERTZ_K", "POISSON", "pair_energy", "hertz_force_crossed"]

#: Poisson ratio of the incompressible elastomer
POISSON = 0.5

#: prefactor of the pair energy in units D = 1, EA = 1
HERTZ_K = 16.0 / (9.0 * math.pi ** 2 * math.sqrt(2.0))


def pair_energy(d: Any, contact_distance: Any = 1.0, lib: Any = np) -> Any:
    """Pair energy density ``k (1 - d/dc)_+^(3/2) / (d/dc)`` (``dc`` the undeformed contact
    distance, 1 for rods of diameter D; ``lib`` is ``numpy`` or ``casadi``)."""
    rel = d / contact_distance
    return HERTZ_K * lib.fmax(1.0 - rel, 0.0) ** 1.5 / rel


def hertz_force_crossed(delta: Any) -> Any:
    """Hertz force of two equal straight rods (diameter 1, E = 4/pi, nu = 1/2) crossed at
    right angles and pressed together by the overlap ``delta``."""
    e_star = (4.0 / math.pi) / (2.0 * (1.0 - POISSON ** 2))
    return 4.0 / 3.0 * e_star * math.sqrt(0.5) * np.maximum(delta, 0.0) ** 1.5
