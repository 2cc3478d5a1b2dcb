r"""Corner values of the contact NLP from the nodes' own equilibrium data (D = 1, T_A = 1).

Why not the smoothed profiles
    The windowed fits of :mod:`claspopt.clasp.nlp_post` converge in the interior, but at the
    corners of the diamond (each tube's apex and touch-down) they extrapolate over a window of
    width ~h^{1/3}: at the apex Λ and κ behave like ``a + b√s`` (the focal degeneracy: the chord
    map s_B(s_A) has a square-root branch there) and the cusp basis overshoots, e.g. +8 % on κ
    at (90°, 90°), h = 0.003125.

What is used instead
    Each node's contact force and turning angle are *cell averages*: a node's force divided by
    its dual cell length h is the mean of Λ over ``[s_i − h/2, s_i + h/2]`` (the apex node: over
    ``[0, h/2]`` by the mirror symmetry), its turning angle over h the mean of κ, to O(h²). The
    measured lattice noise of these nodal means is ~1 % (not O(1)) away from the corners.
    The corner value is the least-squares fit of exact cell averages of a local basis to the
    first (or last) ``m`` cells:

    * apex: ``1, √s, s`` on the cells ``0 … m−1``;
    * touch-down: ``1, (L − s)`` on the last ``m`` cells lying wholly inside the contact (the cell
      straddling the touch-down carries an arbitrary share and is left out).

    The fit is local (its support is m h → 0), so its error is the basis' truncation
    O(h^{3/2}) plus the nodal noise averaged over m cells. Where the apex layer is thinner than a
    few cells (the other tube's opening angle small: the layer scales like sin²(θ/2) D) the
    basis does not describe the data and the value is wrong; :mod:`claspopt.clasp.nlp` detects
    that with its two-mesh check instead of reporting it as converged.
"""

from __future__ import annotations

import numpy as np

__all__ = ["cell_means", "apex_value", "touchdown_value", "corner_values"]

#: cells used by each corner fit
CELLS = 6


def cell_means(r_half: np.ndarray, h: float, force: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Nodal line pressure ``F_i/h`` and curvature ``α_i/h`` of a half tube from its apex.

    ``force[i]``: force per contact line on node i (node 0: the whole apex node, both mirror
    halves). ``α_i``: turning angle at node i (node 0: twice the angle between the first
    segment and the apex tangent).
    """
    t = np.diff(r_half, axis=0)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    turn = np.arccos(np.clip(np.sum(t[1:] * t[:-1], 1), -1, 1))
    psi0 = float(np.arcsin(np.clip(abs(t[0, 0]), 0.0, 1.0)))  # apex tangent is normal to x
    alpha = np.concatenate([[2 * psi0], turn, [0.0]])
    return force / h, alpha / h


def _sqrt_mean(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Mean of √s over [a, b] (0 ≤ a < b)."""
    return (2.0 / 3.0) * (b**1.5 - a**1.5) / (b - a)


def apex_value(means: np.ndarray, h: float, m: int = CELLS) -> float:
    """Value at s = 0 of the fit ``c0 + c1 √s + c2 s`` to the first m cell means."""
    a = np.maximum(h * (np.arange(m) - 0.5), 0.0)
    b = h * (np.arange(m) + 0.5)
    V = np.stack([np.ones(m), _sqrt_mean(a, b), (a + b) / 2], 1)
    return float(np.linalg.lstsq(V, means[:m], rcond=None)[0][0])


def touchdown_value(means: np.ndarray, h: float, L: float, m: int = CELLS) -> float:
    """Value at s = L⁻ of the line ``c0 + c1 (L − s)`` fitted to the last m full cells."""
    last = int(np.floor(L / h - 0.5 + 1e-9))  # the last node whose cell ends before L
    idx = np.arange(max(last - m + 1, 1), last + 1)
    V = np.stack([np.ones(len(idx)), L - h * idx], 1)
    return float(np.linalg.lstsq(V, means[idx], rcond=None)[0][0])


def corner_values(r_half: np.ndarray, h: float, force: np.ndarray, L: float) -> dict:
    """Apex and touch-down line pressure and curvature of one half tube (keys without tube)."""
    lam, kap = cell_means(r_half, h, force)
    return {"line_pressure_apex": apex_value(lam, h), "curvature_apex": apex_value(kap, h),
            "line_pressure_touchdown": touchdown_value(lam, h, L),
            "curvature_touchdown": touchdown_value(kap, h, L)}


#: the local outputs the two-mesh check compares (per tube)
CORNER_KEYS = ("curvature_{}_apex", "line_pressure_{}_apex", "curvature_{}_touchdown",
               "line_pressure_{}_touchdown")
#: largest |∇L| and largest wrong-signed contact multiplier (relative) accepted
KKT_TOL, SIGN_TOL = 1e-6, 1e-6


def mesh_indicator(fine: dict, coarse: dict | None) -> dict[str, float]:
    """Relative two-mesh differences ``|v_h − v_2h| / max(|v_h|, |v_2h|)`` of the corner values.

    With the observed order p ≥ 1 of the corner fits the error of the finer value is at most
    about the difference (``1/(2^p − 1)`` of it); ``coarse = None`` (one level) gives NaN.
    """
    out = {}
    for t in "AB":
        for key in CORNER_KEYS:
            k = key.format(t)
            scale = max(abs(fine[k]), abs(coarse[k]), 1e-300) if coarse is not None else 1.0
            out[k] = (float(abs(fine[k] - coarse[k]) / scale) if coarse is not None
                      else float("nan"))
    return out


def self_checks(v: dict, indicator: dict[str, float], tol: float,
                mesh_check: bool) -> tuple[str | None, str]:
    """The a-posteriori checks of one solve: (failed status name or None, message).

    KKT and complementarity residuals ≤ KKT_TOL, every contact multiplier of the right sign
    (pushing apart) within
    SIGN_TOL of the largest one, and, with ``mesh_check``, every two-mesh indicator ≤ ``tol``.
    """
    if v["kkt_residual"] > KKT_TOL:
        return "NOT_CONVERGED", (
            f"KKT residual {v['kkt_residual']:.2g} > {KKT_TOL:g}; lower tol")
    if v["complementarity_residual"] > KKT_TOL:
        return "COMPLEMENTARITY_VIOLATED", (
            f"complementarity residual {v['complementarity_residual']:.2g} > {KKT_TOL:g}; "
            "lower tol")
    biggest = max(v["total_contact_force"], 1e-300)
    if -v["min_contact_multiplier"] > SIGN_TOL * biggest:
        return "MULTIPLIER_SIGN", (
            f"a contact multiplier pulls the tubes together ({-v['min_contact_multiplier']:.2g})"
            "; lower tol or change distance")
    worst = max(indicator, key=lambda k: np.nan_to_num(indicator[k], nan=-1.0))
    if mesh_check and indicator[worst] > tol:
        return "MESH_NOT_CONVERGED", (
            f"{worst} changes by {indicator[worst]:.2%} between h and 2h (> corner_tolerance "
            f"{tol:.2%}); halve mesh_size (the apex layer scales like sin^2(theta/2) D of the "
            "other tube's angle)")
    return None, ""
