r"""Corner values of the contact NLP from the nodes' own equilibrium data (D = 1, T_A = 1).

Why not the smoothed profiles
    The windowed fits of :mod:`claspopt.clasp.nlp_post` converge in the interior, but at the
    corners of the diamond (each tube's apex and touch-down) they extrapolate over a window of
    width ~h^{1/3} and overshoot the apex peak, e.g. +8 % on κ at (90°, 90°), h = 0.003125.

What is used instead
    Each node's contact force and turning angle are *cell averages*: a node's force divided by
    the length of its dual cell (half way to its neighbours; :func:`~claspopt.clasp.nlp_post.
    dual_cells`, uniform or graded meshes) is the mean of Λ over the cell (the apex node: over
    ``[0, h_0/2]`` by the mirror symmetry), its turning angle over the cell the mean of κ. The
    corner value is the least-squares fit of exact cell averages of a local basis to the first
    (or last) ``m`` cells:

    * apex: ``1, s, s²`` on the cells ``0 … m−1``. At large partner angles the profiles are
      smooth in s on the apex's side (κ_B at (60°, 120°) falls with a nearly constant slope
      over the first 0.016 D), with a derivative jump at the apex itself; a ``√s`` term (used
      before) only amplified the nodal noise (κ_B(apex) at (60°, 120°), graded, h = 0.003125:
      +1.6 % with it, +0.16 % without). At small partner angles they are not (last section);
    * touch-down: the line ``c0 + c1 (L − s)`` through the last 8 cells lying wholly inside the
      contact (the cell straddling the touch-down carries an arbitrary share and is left out),
      by the robust Theil–Sen estimator: single cells with a lattice outlier do not move it.

    The fit is local (its support is m cells → 0), so its error is the basis' truncation plus
    the nodal noise averaged over m cells. Where the apex layer is thin (the partner's angle
    small) it converges slowly: A's apex pairs with B's touch-down, where B is an arc of radius
    ≈ D around A's apex (a focal point), and A's apex layer is about ``T_B sin²(θ_B/2) / T_A``
    times thinner than B's touch-down stretch (0.011 at (100°, 15°)); the graded mesh
    (:mod:`claspopt.clasp.nlp_mesh`) refines it, and :mod:`claspopt.clasp.nlp` says
    ``mesh_not_converged`` where its two-mesh estimate exceeds the tolerance. A smooth contact
    model (``distance = "node_curve"``, :mod:`claspopt.clasp.nlp_curve`) was measured no
    better (with the barrier of tol = 1e-10, next section, which it shares).

The interior-point barrier at the apex (measured, graded, node–node)
    The apex values used to cross the closed form and diverge under refinement (Λ_A at
    (46.5°, 27°): −3.9, −1.5, +6.0 % at h = 0.00625, 0.003125, 0.0015625; κ_A at (100°, 15°):
    +1.0, +14.1, +28.7 %). Cause: IPOPT stops with its barrier parameter at about tol/10 and
    every pair within μ_b/μ of contact then carries a multiplier μ. At an apex (the focal point
    of the partner's touch-down arc) a dozen partner nodes lie within 1e-7 D of contact: with
    tol = 1e-10 A's apex node at (100°, 15°), h = 0.003125 shared its force among 10+ B nodes
    at μ ≈ 2e-4 each (slacks 4e-8 … 1.5e-7), a perturbation comparable to the apex cell's
    second difference κ h_0² ≈ 1e-7, growing like 1/h² relative to it. With the fine levels at
    tol = 1e-14 (:data:`claspopt.clasp.nlp.FINE_TOL`, barrier ≈ 1e-15) two or three pairs carry
    it (slacks ≤ 1e-11) and the apex values rise monotonically to the closed form: Λ_A at
    (100°, 15°) −20.0, −7.0, −2.1, −0.67 % at h = 0.0125 … 0.0015625 (orders 1.5, 1.8, 1.6), at
    (46.5°, 27°) −9.9, −3.25, −1.1, +0.08 %. The two-mesh check therefore credits the observed
    order of the last three levels (clipped to [MIN_ORDER, MAX_ORDER]). Aitken extrapolation is
    still not used: the orders drift from level to level (κ_A at (46.5°, 27°): 1.9 then 0.27 as
    it passes the closed form at +0.17 %), and extrapolating overshoots (+4.9 %).

Recovering the apex from the partner's side (measured, refused)
    The fan's force on A's apex equals the jump of B's tension vector over its touch-down arc
    (an integral the NLP resolves). Placing each B node's force at its multiplier-weighted
    landing point on A and fitting the cumulative force (and its component along the apex
    normal, T_A κ) with ``s, s^{3/2}, s²`` gave apex values 1–130 % off with no order at the
    four hard pairs (h = 0.0125 … 0.003125): where B's fan lands on A is as ill-conditioned as
    A's own nodes (at the corner both tubes' normal curvatures along the chord are 1/D).
"""

from __future__ import annotations

import numpy as np
from scipy.stats import theilslopes

from .nlp_post import dual_cells

__all__ = ["cell_means", "apex_value", "touchdown_value", "corner_values", "mesh_indicator",
           "observed_orders", "error_estimates", "self_checks"]

#: cells used by the apex fit and by the touch-down fit
CELLS, TOUCHDOWN_CELLS = 6, 8


def cell_means(r_half: np.ndarray, h, force: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Nodal line pressure ``F_i/|c_i|`` and curvature ``α_i/|c_i|`` of a half tube from its
    apex, ``|c_i|`` the length of node i's dual cell (:func:`~claspopt.clasp.nlp_post.dual_cells`;
    ``h``: the segment length or lengths).

    ``force[i]``: force per contact line on node i (node 0: the whole apex node, both mirror
    halves). ``α_i``: turning angle at node i (node 0: twice the angle between the first
    segment and the apex tangent).
    """
    t = np.diff(r_half, axis=0)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    turn = np.arccos(np.clip(np.sum(t[1:] * t[:-1], 1), -1, 1))
    psi0 = float(np.arcsin(np.clip(abs(t[0, 0]), 0.0, 1.0)))  # apex tangent is normal to x
    alpha = np.concatenate([[2 * psi0], turn, [0.0]])
    _, lo, hi = dual_cells(h, len(r_half) - 1)
    return force / (hi - lo), alpha / (hi - lo)


def _power_mean(a: np.ndarray, b: np.ndarray, p: float) -> np.ndarray:
    """Mean of s**p over [a, b] (0 ≤ a < b)."""
    return (b ** (p + 1) - a ** (p + 1)) / ((p + 1) * (b - a))


#: powers of s in the apex fit: the profiles are smooth in s on the apex's side (measured on
#: the shooting profiles: no square-root branch), with a derivative jump at the apex itself
APEX_POWERS = (0.0, 1.0, 2.0)


def apex_value(means: np.ndarray, h, m: int = CELLS) -> float:
    """Value at s = 0 of the fit ``c0 + c1 s + c2 s²`` (:data:`APEX_POWERS`) to the first m
    cell means (``h``: the segment length or lengths; the apex cell is ``[0, h_0/2]`` by the
    mirror symmetry)."""
    _, lo, hi = dual_cells(h, len(means) - 1)
    a, b = np.maximum(lo[:m], 0.0), hi[:m]
    V = np.stack([_power_mean(a, b, p) for p in APEX_POWERS], 1)
    return float(np.linalg.lstsq(V, means[:m], rcond=None)[0][0])


def touchdown_value(means: np.ndarray, h, L: float, m: int = TOUCHDOWN_CELLS) -> float:
    """Value at s = L⁻ of the line ``c0 + c1 (L − s)`` through the last m cells that lie
    wholly inside the contact (the cell straddling L carries an arbitrary share), by the
    Theil–Sen estimator (median of the pairwise slopes): a single cell with a lattice outlier
    (measured −3.7 % next to +-0.05 % at B's touch-down of (46.5°, 27°), h = 0.003125) does
    not move it, where a least-squares line moved by −2.2 %."""
    _, lo, hi = dual_cells(h, len(means) - 1)
    full = np.flatnonzero(hi[1:] <= L + 1e-12) + 1
    if len(full) < 2:  # a contact of a few cells (angles near 180°): the apex cell too
        full = np.arange(0, len(full) + 1)
    idx = full[-m:]
    if len(idx) < 2:
        return float(means[0])
    x = L - (np.maximum(lo[idx], 0.0) + hi[idx]) / 2
    return float(theilslopes(means[idx], x)[1])


def corner_values(r_half: np.ndarray, h, force: np.ndarray, L: float) -> dict:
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
#: largest complementarity residual max μ·slack accepted (≈ IPOPT's final barrier parameter;
#: 9e-16 … 1.3e-15 measured with ``FINE_TOL`` = 1e-14). At 1e-11 (IPOPT tol 1e-10) the barrier
#: shared each apex's force among a dozen partner nodes within 1e-7 D of contact (the focal
#: fan, module docstring of :mod:`claspopt.clasp.nlp`) and the apex values were 14 % off
COMPL_TOL = 1e-13
#: smallest order the two-mesh check assumes: the error of the finer value is estimated as
#: indicator / (2^p − 1) = 2.41 x the indicator. The corner values' observed orders between
#: successive meshes scatter from about 0.5 to 2 where they converge (bench table); with
#: p = 1 (estimate = indicator) (90°, 90°) at h = 0.0125 passed with κ_A(touch-down) 1.35 %
#: off (indicator 0.84 %, observed order 0.7)
MIN_ORDER = 0.5
#: largest order the estimate credits from an observed three-level order: with p ≥ 1 observed
#: the estimate is the indicator itself. Measured (graded, tol 1e-14, 13 pairs × h = 0.0125 …
#: 0.003125 and 4 hard pairs at 0.0015625): crediting up to 1.5 made (10°, 90°) at h = 0.0015625
#: a wrong success (Λ_B(apex) −1.96 %, observed order 2.16, estimate 0.97 %: the order drifts
#: down level by level); with 1.0 none of the 42 solves is a wrong success (5 successes) — per
#: value the estimate is still below the error in 33 of 336 values (most at h = 0.0125): only
#: the worst of the eight is a safe check
MAX_ORDER = 1.0


def mesh_indicator(fine: dict, coarse: dict | None) -> dict[str, float]:
    """Relative two-mesh differences ``|v_h − v_2h| / max(|v_h|, |v_2h|)`` of the corner values.

    If the error decreases like h^p the error of the finer value is about ``1/(2^p − 1)`` of
    the difference (:data:`MIN_ORDER`); ``coarse = None`` (one level) gives NaN.
    """
    out = {}
    for t in "AB":
        for key in CORNER_KEYS:
            k = key.format(t)
            scale = max(abs(fine[k]), abs(coarse[k]), 1e-300) if coarse is not None else 1.0
            out[k] = (float(abs(fine[k] - coarse[k]) / scale) if coarse is not None
                      else float("nan"))
    return out


def observed_orders(fine: dict, coarse: dict | None, coarser: dict | None) -> dict[str, float]:
    """Observed order ``log2(|v_2h − v_4h| / |v_h − v_2h|)`` of each corner value over three
    levels, NaN where the differences change sign (no monotone convergence) or a level is
    missing."""
    out = {}
    for t in "AB":
        for key in CORNER_KEYS:
            k = key.format(t)
            if coarse is None or coarser is None:
                out[k] = float("nan")
                continue
            d2, d1 = fine[k] - coarse[k], coarse[k] - coarser[k]
            out[k] = (float(np.log2(abs(d1 / d2))) if d1 * d2 > 0 else float("nan"))
    return out


def error_estimates(indicator: dict[str, float], orders: dict[str, float]) -> dict[str, float]:
    """Error estimate of each corner value on the finest level: ``indicator / (2^p − 1)`` with
    p the observed order clipped to ``[MIN_ORDER, MAX_ORDER]``, ``MIN_ORDER`` where there is
    none (NaN order: differences of changing sign, or only two levels)."""
    out = {}
    for k, d in indicator.items():
        p = orders.get(k, float("nan"))
        p = MIN_ORDER if not np.isfinite(p) else float(np.clip(p, MIN_ORDER, MAX_ORDER))
        out[k] = float(d / (2**p - 1))
    return out


def self_checks(v: dict, indicator: dict[str, float], tol: float,
                mesh_check: bool, orders: dict[str, float] | None = None) -> tuple[str | None, str]:
    """The a-posteriori checks of one solve: (failed status name or None, message).

    KKT residual ≤ KKT_TOL, complementarity residual ≤ COMPL_TOL, every contact multiplier of
    the right sign (pushing apart) within SIGN_TOL of the largest one, and, with
    ``mesh_check``, every corner value's error estimate (:func:`error_estimates`, from the
    two-mesh indicator and the observed ``orders``) ≤ ``tol``.
    """
    if v["kkt_residual"] > KKT_TOL:
        return "NOT_CONVERGED", (
            f"KKT residual {v['kkt_residual']:.2g} > {KKT_TOL:g}; lower tol")
    if v["complementarity_residual"] > COMPL_TOL:
        return "COMPLEMENTARITY_VIOLATED", (
            f"complementarity residual {v['complementarity_residual']:.2g} > {COMPL_TOL:g} "
            "(the interior-point barrier shares the apex force among the partner's "
            "touch-down nodes); lower tol")
    biggest = max(v["total_contact_force"], 1e-300)
    if -v["min_contact_multiplier"] > SIGN_TOL * biggest:
        return "MULTIPLIER_SIGN", (
            f"a contact multiplier pulls the tubes together ({-v['min_contact_multiplier']:.2g})"
            "; lower tol or change distance")
    orders = orders or {}
    est = error_estimates(indicator, orders)
    worst = max(est, key=lambda k: np.nan_to_num(est[k], nan=-1.0))
    if mesh_check and est[worst] > tol:
        p = orders.get(worst, float("nan"))
        return "MESH_NOT_CONVERGED", (
            f"{worst} changes by {indicator[worst]:.2%} between h and 2h (observed order "
            f"{p:.2g}): estimated error {est[worst]:.2%} (order clipped to [{MIN_ORDER:g}, "
            f"{MAX_ORDER:g}]) > corner_tolerance {tol:.2%}; halve mesh_size (the apex values "
            "converge slowly where the other tube's angle is small: its touch-down arc "
            "focuses on this apex)")
    return None, ""
