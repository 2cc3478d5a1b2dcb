r"""The paper's EQT ODE system in arc length s (SI Sec. 4.D), with Gamma eliminated.

States ``(x_A, y, x_B, z, s_B)`` over the arc length s of segment A from its touch-down
(s = 0) to its apex (s = L_A). With ``d = x_A - x_B``, ``rho_A = sqrt(d^2 + y^2)``,
``rho_B = sqrt(d^2 + z^2)`` the system [eq:curve_A]-[eq:curve_B] reads

    x_A' = y/rho_A,  y' = -d/rho_A,  x_B' = Gamma z/rho_B,  z' = Gamma d/rho_B,  s_B' = Gamma,

and differentiating the conserved x-force [eq:force_balance_clasp_integral]
``T_A y/rho_A + T_B z/rho_B`` and substituting gives (derived in the README)

    Gamma = (rho_A/rho_B) (T_A rho_B^3 + T_B y z rho_A) / (T_B rho_A^3 + T_A y z rho_B).

Initial conditions [eq:initial_conditions] and the stopping event y = 0
[eq:stopping_criteria]. This plain NumPy/SciPy implementation is both the ``arclength``
parametrisation of the shooting method and the baseline of ``claspopt bench``.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

__all__ = ["rhs", "solve_arclength"]


def rhs(s: float, v: np.ndarray, TA: float, TB: float) -> list[float]:
    """Right-hand side of the EQT ODE (D = 1)."""
    xa, y, xb, z, _ = v
    d = xa - xb
    ra = np.hypot(d, y)
    rb = np.hypot(d, z)
    gam = (ra / rb) * (TA * rb**3 + TB * y * z * ra) / (TB * ra**3 + TA * y * z * rb)
    return [y / ra, -d / ra, gam * z / rb, gam * d / rb, gam]


def _apex(s: float, v: np.ndarray, TA: float, TB: float) -> float:
    return v[1]


_apex.terminal = True  # type: ignore[attr-defined]
_apex.direction = -1  # type: ignore[attr-defined]


def solve_arclength(theta_A: float, theta_B: float, rtol: float = 1e-12,
                    dense: bool = True):
    """Integrate the EQT ODE with DOP853 until the apex event (D = 1, T_A = 1).

    Returns the SciPy ``OdeResult``; ``t_events[0][0]`` is L_A.
    """
    TA = 1.0
    TB = np.cos(theta_A / 2) / np.cos(theta_B / 2)
    v0 = [np.sin(theta_A / 2), np.cos(theta_A / 2), 0.0, 0.0, 0.0]
    # an upper bound on L_A: the arc length of A is below pi/2 times its chord extent + 2
    s_max = 10.0 + 10.0 / max(np.sin(theta_A / 2) * np.sin(theta_B / 2), 1e-6)
    return solve_ivp(rhs, (0.0, s_max), v0, method="DOP853", rtol=rtol,
                     atol=rtol * 1e-2, events=_apex, dense_output=dense, args=(TA, TB))
