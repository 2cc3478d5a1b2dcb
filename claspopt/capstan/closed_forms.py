r"""Closed forms of the reduced capstan models (SI Sec. 4.F), shared by every capstan method.

* alpha -> 0 with the groove [eq:max_tension_delta_zero]: the saturated friction law
  ``dT/ds = mu kappa sec(beta/2) T`` integrates to
  ``T(L)/T0 = exp(mu \int kappa sec(beta/2) ds)``;
* the classic capstan (no groove, alpha -> 0): ``T(L)/T0 = exp(mu phi)`` with the turning angle
  ``phi = \int kappa ds = pi - theta_A``.

Both integrals are properties of the contact geometry (:mod:`claspopt.capstan.geometry`).
"""

from __future__ import annotations

import numpy as np

from .geometry import CapstanGeometry

__all__ = ["closed_forms"]


def closed_forms(geom: CapstanGeometry, mu: float) -> dict[str, float]:
    """Reduced-model tension ratios (SI eq:max_tension_delta_zero and the classic capstan).

    Parameters
    ----------
    geom:
        The contact geometry (its ``grooved_turning`` and ``turning_angle``).
    mu:
        Friction coefficient.

    Returns
    -------
    dict
        ``tension_ratio_alpha0`` = exp(mu int kappa sec(beta/2) ds) and
        ``tension_ratio_classic`` = exp(mu (pi - theta_A)).
    """
    return {
        "tension_ratio_alpha0": float(np.exp(mu * geom.grooved_turning())),
        "tension_ratio_classic": float(np.exp(mu * geom.turning_angle())),
    }
