r"""Meshes of the planar contact NLP: uniform, or graded into the apices (``mesh``).

Why grade
    The corner values sit in thin layers. A's apex pairs with B's touch-down: a unit of B's
    arc length there carries the force of ``f_A = T_B sin²(θ_B/2) / T_A`` units of A's
    (``Λ_B(L_B) / Λ_A(0)``), so A's apex layer is about ``f_A`` times as thin as B's touch-down
    stretch (at (100°, 15°): Λ_A halves within 5e-4 D, f_A = 0.011). On a uniform mesh the apex
    fit sees a fraction of a cell of that layer.

The graded mesh (``mesh = "graded"``, the default of ``variant = "planar"``)
    Each half tube is meshed from its apex with the spacing field

    .. math:: h(s) = \min\bigl(h,\ \min_c\, [\,h\,\rho_c + g\,h\,|s - s_c|\,]\bigr),

    over its corners c: the apex s = 0 with ``ρ = clip(f/W, ρ_min, 1)`` (``W = grading_width``)
    and the touch-down s = L (estimated on the previous level) with ``ρ = 1``;
    ``g = grading_rate`` (segments grow by the factor ``1 + g h`` per node: smooth as h → 0).
    Every spacing is proportional to h, so halving h halves every segment and the observed
    order is an order in h. The nodes are marched from the apex with the midpoint spacing; the
    last node lies at or just beyond the requested length (the straight strand's end).

    The touch-downs are not refined, and the apices only moderately. Measured at (100°, 15°)
    with IPOPT tol 1e-10: finer touch-down nodes of B (ρ = 0.1–0.3) made B's touch-down values
    5–49 % wrong and finer apex nodes of A (ρ < 0.1) A's apex values 30–600 % wrong — with the
    barrier of that tolerance spreading the apex force over B's touch-down fan
    (:mod:`claspopt.clasp.nlp_recovery`). With the fine levels at tol 1e-14 finer apices help
    the raw values but make them converge irregularly (measured, graded, h = 0.003125, worst of
    the 8 corner values at (100°, 15°), (46.5°, 27°), (20°, 20°), (10°, 90°)): ``grading_width``
    W = 0.3 (default) 2.07, 1.12, 0.69, 3.71 %, monotone from below (orders 1.4–2.4);
    W = 1 0.44, 0.37, 0.52, 1.41 %, but not monotone over the levels (no observed order for
    the two-mesh check); W = 3 1.75 and 0.90 % at the first two, not monotone either.
"""

from __future__ import annotations

import numpy as np

__all__ = ["corner_ratios", "graded_segments", "RHO_MIN"]

#: smallest corner spacing relative to h (guards θ → 0, where the layer vanishes)
RHO_MIN = 1e-3


def corner_ratios(theta_A: float, theta_B: float, width: float,
                  curve: bool = False) -> dict[str, tuple[float, float]]:
    """Corner spacings relative to h, (apex, touch-down), of each half tube (angles in rad).

    A's apex and B's touch-down share their chords: there a unit of B's arc length carries
    the force of ``f_A = ds_A/ds_B = Λ_B(L)/Λ_A(0) = T_B sin²(θ_B/2)/T_A`` units of A's. The
    apex gets the spacing ``h·clip(f_A/W, ρ_min, 1)``; the touch-down keeps h (finer nodes on
    the arc of radius D around the other apex only multiply the degenerate node–node contacts:
    measured worse). A ↔ B.
    """
    wa, wb = np.sin(theta_A / 2) ** 2, np.sin(theta_B / 2) ** 2
    tb = np.cos(theta_A / 2) / np.cos(theta_B / 2)
    fA, fB = tb * wb, wa / tb
    rA, rB = (float(np.clip(f / width, RHO_MIN, 1.0)) for f in (fA, fB))
    if not curve:
        return {"A": (rA, 1.0), "B": (rB, 1.0)}
    # node_curve: the partner's apex is held by this tube's touch-down nodes (their rows are
    # the well-conditioned side), one of ours maps onto f of the partner's arc: two of ours
    # per partner apex segment
    return {"A": (rA, float(np.clip(rB / fB / 2, RHO_MIN, 1.0))),
            "B": (rB, float(np.clip(rA / fA / 2, RHO_MIN, 1.0)))}


def graded_segments(length: float, touchdown: float, ratios: tuple[float, float], h: float,
                    rate: float) -> np.ndarray:
    """Segment lengths of a half tube of at least ``length`` graded into s = 0 and s =
    ``touchdown`` (see the module docstring).

    Parameters
    ----------
    length:
        Arc length to cover (contact plus straight strand), D.
    touchdown:
        Estimated touch-down arc length, D.
    ratios:
        Spacing at the apex and at the touch-down relative to h (:func:`corner_ratios`).
    h:
        Mesh size (largest segment), D.
    rate:
        ``grading_rate`` g.
    """
    corners = (0.0, touchdown)

    def spacing(s: float) -> float:
        return min(h, *(h * r + rate * h * abs(s - c)
                        for r, c in zip(ratios, corners, strict=True)))

    segs, s = [], 0.0
    while s < length - 1e-12:
        step = spacing(s + 0.5 * spacing(s))
        segs.append(step)
        s += step
    return np.asarray(segs)
