r"""Outputs of the contact NLP: geometric contact extent, smoothed profiles, contact set.

Everything here works on *half tubes from the apex* (node 0 = apex, arc length s = k h) in units
D = 1, T_A = 1, and on a list of contact chords with their forces.

Contact extent
    At A's touch-down the contact chord ends at B's apex and is normal to A's straight strand
    (SI Sec. 4.D, u = 1). So the touch-down is the foot of the perpendicular from B's apex onto
    the discrete straight strand (which carries no contact force and is exactly straight), and
    its arc length is ``ℓ_A + (r_B,apex − r_A,end)·d_A``: no count of active nodes (error ~h).

Smoothed profiles (why they converge)
    Raw nodal forces F_i carry lattice noise of relative size O(1) that does not shrink with N,
    but their *cumulative* sum Φ(s) = Σ_{s_i ≤ s} F_i is within O(h) of ∫_0^s Λ ds uniformly.
    Λ(s) is taken as the derivative of a local weighted quadratic fit of Φ over a window of half
    width w (clipped to the contact [0, L], one-sided at the ends): the fit's bias is O(w²) for
    smooth Λ and the noise contributes O(h/w), so with w = c h^{1/3} the error is
    O(h^{2/3}) → 0. The curvature is the same derivative of the tangent angle ψ(s) (segment
    directions, relative to the apex tangent). At the touch-down Λ and κ jump to zero and at
    the apex their derivative jumps; clipping the window keeps both sides apart.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["Chords", "segments", "dual_cells", "touchdown_arclength", "local_slope",
           "half_profiles", "closed_contact", "nearest_on_polygon"]


@dataclass
class Chords:
    """Contact chords of a solution, mapped onto the + halves (y ≥ 0 on A, z ≥ 0 on B).

    ``s_A``, ``s_B``: arc lengths of the endpoints from the apices; ``force``: force per chord
    (one contact line); ``r_A``, ``r_B``: endpoints (k, 3).
    """

    s_A: np.ndarray
    s_B: np.ndarray
    force: np.ndarray
    r_A: np.ndarray
    r_B: np.ndarray


def segments(h, n: int) -> np.ndarray:
    """The n segment lengths of a half tube: ``h`` a scalar (uniform mesh) or the lengths."""
    return np.array(np.broadcast_to(np.asarray(h, float), (n,)))


def dual_cells(h, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Node arc lengths s (n+1) from the apex and each node's dual cell ``[lo, hi]``.

    A node's cell reaches half way to its neighbours; the apex node's cell is
    ``[−h_0/2, h_0/2]`` (its mirror half included), the last node's ends at the node.
    """
    seg = segments(h, n)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    mids = (s[1:] + s[:-1]) / 2
    return s, np.concatenate([[-seg[0] / 2], mids]), np.concatenate([mids, [s[-1]]])


def touchdown_arclength(r_half: np.ndarray, h, other_apex: np.ndarray) -> tuple[float, int]:
    """Arc length of the touch-down point and the number of straight segments beyond it.

    Parameters
    ----------
    r_half:
        Nodes of the half tube from its apex, shape (n+1, 3).
    h:
        Segment length (uniform) or the n segment lengths (graded).
    other_apex:
        The apex of the other tube (the far end of the touch-down chord).
    """
    n = len(r_half) - 1
    seg = segments(h, n)
    d = r_half[-1] - r_half[-2]
    d /= np.linalg.norm(d)
    t = float((other_apex - r_half[-1]) @ d)
    s_td = float(seg.sum()) + t
    beyond = np.cumsum(seg[::-1])  # arc length from the end back to each node
    return s_td, int(np.sum(beyond <= -t + 1e-9 * seg[-1]))


def local_slope(s_data: np.ndarray, f_data: np.ndarray, s_eval: np.ndarray, w: float,
                lo: float, hi: float, cusp_at_lo: bool = False,
                value: bool = False) -> np.ndarray:
    """Derivative (or, with ``value``, the value) at ``s_eval`` of a local weighted
    least-squares fit of (s_data, f_data).

    Epanechnikov weights over a window of width 2w; only data in ``[lo, hi]`` are used, so the
    window is one-sided near the ends. The fit is quadratic in ``s − s0``; with ``cusp_at_lo``
    a window that touches ``lo`` is fitted by ``1, x, x^{3/2}, x²`` with ``x = s − lo``, so that
    a derivative behaving like ``a + b √x`` there (the focal degeneracy at an apex, see the
    module docstring) is reproduced without bias.
    """
    keep = (s_data >= lo - 1e-12) & (s_data <= hi + 1e-12)
    s, f = s_data[keep], f_data[keep]
    out = np.empty(len(s_eval))
    for k, s0 in enumerate(s_eval):
        # a window of width 2w inside [lo, hi]: centred, or one-sided near the ends
        a, b = s0 - w, s0 + w
        if a < lo:
            a, b = lo, min(hi, lo + 2 * w)
        elif b > hi:
            a, b = max(lo, hi - 2 * w), hi
        m = (s >= a) & (s <= b)
        mid, half = (a + b) / 2, max((b - a) / 2, 1e-300)
        wt = np.sqrt(np.clip(1 - ((s[m] - mid) / half) ** 2, 1e-3, None))
        if cusp_at_lo and a <= lo:
            x = np.maximum(s[m] - lo, 0.0)
            V = np.stack([np.ones_like(x), x, x**1.5, x**2], 1)
            c = np.linalg.lstsq(V * wt[:, None], f[m] * wt, rcond=None)[0]
            x0 = max(s0 - lo, 0.0)
            out[k] = (c[0] + c[1] * x0 + c[2] * x0**1.5 + c[3] * x0**2 if value
                      else c[1] + 1.5 * c[2] * np.sqrt(x0) + 2 * c[3] * x0)
        else:
            x = s[m] - s0
            V = np.stack([np.ones_like(x), x, x**2], 1)
            out[k] = np.linalg.lstsq(V * wt[:, None], f[m] * wt, rcond=None)[0][0 if value else 1]
    return out


def half_profiles(r_half: np.ndarray, h, force: np.ndarray, L: float,
                  w: float, s_eval: np.ndarray) -> dict[str, np.ndarray]:
    """Smoothed line pressure and curvature of one half tube at ``s_eval`` (0 ≤ s ≤ L).

    ``h``: segment length or lengths (see :func:`dual_cells`); ``force[i]`` is the force per
    contact line on node i (node 0: the whole apex node). Also returns
    ``max_nodal_curvature``: the largest curvature of the circles through three consecutive
    nodes, ``2 sin(α)/|r_{i+1} − r_{i−1}|`` (what the ``thickness`` effect bounds by 2/D).
    """
    n = len(r_half) - 1
    s_nodes, _, hi = dual_cells(h, n)
    weights = np.ones(n + 1)
    weights[0] = 0.5  # the apex node is shared by the two halves
    cum = np.cumsum(force * weights)
    s_cum = np.concatenate([[0.0], hi])
    cum = np.concatenate([[0.0], cum])
    t = np.diff(r_half, axis=0)
    seg = np.linalg.norm(t, axis=1)
    t /= seg[:, None]
    turn = np.arccos(np.clip(np.sum(t[1:] * t[:-1], 1), -1, 1))
    # half of the apex turning: angle between the first segment and the apex tangent, which is
    # normal to the apex-to-mirror direction; for a symmetric half it is asin(|t0 . axis|)
    psi0 = _apex_half_turn(r_half, t[0])
    psi = np.concatenate([[0.0], psi0 + np.concatenate([[0.0], np.cumsum(turn)])])
    s_psi = np.concatenate([[0.0], hi[:-1]])
    span = np.concatenate([[2 * seg[0] * np.cos(psi0)],
                           np.linalg.norm(r_half[2:] - r_half[:-2], axis=1)])
    nodal = np.concatenate([[np.sin(2 * psi0)], np.sin(turn)]) * 2 / span
    return {
        "max_nodal_curvature": float(np.max(nodal)),
        "line_pressure": local_slope(s_cum, cum, s_eval, w, 0.0, L, cusp_at_lo=True),
        "curvature": local_slope(s_psi, psi, s_eval, w, 0.0, L, cusp_at_lo=True),
        "cumulative_s": s_cum,
        "cumulative_force": cum,
    }


def _apex_half_turn(r_half: np.ndarray, t0: np.ndarray) -> float:
    """Angle between the first segment and the apex tangent.

    The apex lies on the symmetry plane of its tube; the apex tangent is the in-plane unit vector
    normal to the tube's axis of symmetry (x). For A (in x-y) it is ±y, for B (x-z) ±z.
    """
    axis = np.array([1.0, 0.0, 0.0])
    return float(np.arcsin(np.clip(abs(t0 @ axis), 0.0, 1.0)))


def closed_contact(s_A: np.ndarray, s_B: np.ndarray, pA: np.ndarray, pB: np.ndarray,
                   rho: float) -> tuple[np.ndarray, np.ndarray]:
    """Contact set in the (s_A, s_B) plane and contact line, closed over the four quadrants.

    Inputs: the chord map on the + halves, ordered by increasing s_A, and its endpoints.
    """
    my, mz = np.array([1, -1, 1]), np.array([1, 1, -1])
    c = np.stack([s_A, s_B], 1)
    cs = np.vstack([c, (c * [-1, 1])[::-1], c * [-1, -1], (c * [1, -1])[::-1], c[:1]])
    pp = pA + rho * (pB - pA)
    mp = pA * my + rho * (pB - pA * my)
    mm = pA * my + rho * (pB * mz - pA * my)
    pm = pA + rho * (pB * mz - pA)
    line = np.vstack([pp, mp[::-1], mm, pm[::-1], pp[:1]])
    return cs, line


def nearest_on_polygon(p: np.ndarray, r: np.ndarray, S: np.ndarray) -> np.ndarray:
    """Arc length (node arc lengths S from r[0]) of the point of polygon r nearest to each p."""
    _, k = cKDTree(r).query(p)
    best = np.full(len(p), np.inf)
    s_out = np.zeros(len(p))
    for j in (k - 1, k):
        j = np.clip(j, 0, len(r) - 2)
        a, e = r[j], r[j + 1] - r[j]
        t = np.clip(np.sum((p - a) * e, 1) / np.sum(e * e, 1), 0, 1)
        d = np.linalg.norm(p - a - t[:, None] * e, axis=1)
        better = d < best
        best = np.where(better, d, best)
        s_out = np.where(better, S[j] + t * (S[j + 1] - S[j]), s_out)
    return s_out
