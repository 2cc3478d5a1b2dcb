"""An independent capstan oracle for the tests: the EQT curves and the saturated capstan IVP in
arc length, from the paper's equations only (NumPy and SciPy, no claspopt code).

Geometry (SI Sec. 4.D): the corners (x_A, y) and (x_B, z) of the EQT obey eq:curve_A /
eq:curve_B with D = 1, T_A = 1, T_B = cos(theta_A/2) / cos(theta_B/2), from eq:initial_conditions
to y = 0 (eq:stopping_criteria); Gamma follows from differentiating
eq:force_balance_clasp_integral (affine in Gamma, solved pointwise). Along A:
sin psi_A = y / sqrt(d^2 + y^2) with d = x_A - x_B, kappa = -dpsi_A/ds, and the chords to
(x_B, 0, +-z) give cos(beta/2) = sqrt(d^2 + y^2). The capstan (SI Sec. 4.F):
eq:tangential_force_balance_sat and eq:normal_force_balance_sat with T(0) = 1, S(0) = 0, over
[0, L_A] and then over the mirrored half [L_A, 2 L_A] (kappa(L_A + r) = kappa(L_A - r)).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

RTOL, ATOL = 1e-13, 1e-14


def _geometry(y4: np.ndarray, tb: float) -> tuple[np.ndarray, float, float]:
    """d/ds (x_A, y, x_B, z), kappa_A and cos(beta_A / 2) at one point."""
    xa, y, xb, z = y4
    d = xa - xb
    ra, rb = np.hypot(d, y), np.hypot(d, z)
    dxa, dy = y / ra, -d / ra

    def rate(gamma: float) -> float:  # d/ds (sin psi_A + T_B sin psi_B) for this Gamma
        dxb, dz = gamma * z / rb, gamma * d / rb
        dd = dxa - dxb
        return (dy * d * d - y * d * dd) / ra**3 + tb * (dz * d * d - z * d * dd) / rb**3

    r0 = rate(0.0)
    gamma = -r0 / (rate(1.0) - r0)
    dxb, dz = gamma * z / rb, gamma * d / rb
    kappa = -(dy * d - y * (dxa - dxb)) / ra**2
    return np.array([dxa, dy, dxb, dz]), float(kappa), float(ra)


def capstan_oracle(theta_A_deg: float, theta_B_deg: float, mu: float, alpha: float,
                   s_eval: np.ndarray | None = None) -> dict[str, float | np.ndarray]:
    """T(L), S(L-), L and the lift-off weight alpha S(L-) (D = 1, T0 = 1) by DOP853; with
    ``s_eval`` also ``tension``, ``shear`` and ``curvature`` there (dense output)."""
    ta, tb_ang = np.radians(theta_A_deg), np.radians(theta_B_deg)
    tb = np.cos(ta / 2) / np.cos(tb_ang / 2)

    def first_half(s: float, u: np.ndarray) -> np.ndarray:
        dg, kap, cb = _geometry(u[:4], tb)
        T, S = u[4], u[5]
        return np.concatenate([dg, [(1 / cb - alpha * kap) * S, (kap * T - S / mu) / alpha]])

    def apex(s: float, u: np.ndarray) -> float:
        return u[1]

    apex.terminal, apex.direction = True, -1
    u0 = [np.sin(ta / 2), np.cos(ta / 2), 0.0, 0.0, 1.0, 0.0]
    one = solve_ivp(first_half, (0.0, 10.0), u0, method="DOP853", rtol=RTOL, atol=ATOL,
                    events=apex, dense_output=True)
    LA = float(one.t_events[0][0])
    T1, S1 = one.y_events[0][0][4:]

    def second_half(s: float, u: np.ndarray) -> np.ndarray:
        _, kap, cb = _geometry(one.sol(2 * LA - s)[:4], tb)  # the mirror image of the first
        T, S = u
        return np.array([(1 / cb - alpha * kap) * S, (kap * T - S / mu) / alpha])

    two = solve_ivp(second_half, (LA, 2 * LA), [T1, S1], method="DOP853", rtol=RTOL,
                    atol=ATOL, dense_output=True)
    T, S = two.y[:, -1]
    out: dict[str, float | np.ndarray] = {
        "tension_liftoff": float(T), "shear_liftoff": float(S), "contact_length": 2 * LA,
        "liftoff_delta_weight": float(alpha * S)}
    if s_eval is not None:
        s_eval = np.clip(np.asarray(s_eval, dtype=float), 0.0, 2 * LA)
        first = s_eval <= LA
        TS = np.where(first, one.sol(np.minimum(s_eval, LA))[4:],
                      two.sol(np.maximum(s_eval, LA)))
        mirror = np.where(first, s_eval, 2 * LA - s_eval)
        out.update(tension=TS[0], shear=TS[1], curvature=np.array(
            [_geometry(one.sol(m)[:4], tb)[1] for m in mirror]))
    return out
