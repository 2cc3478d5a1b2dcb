"""Outputs and checks of a method-``nlp_3d`` solution (whole rods in 3D).

Contact forces: minus the multipliers of the node-to-segment rows (the objective is the whole
clasp's potential, so they are the forces per contact point). A row is *in contact* when its
force exceeds ``ACTIVE`` times the largest one. A contact's location on the node's rod is the
node, on the other rod the clamped projection on the segment.

Opening angle of a rod: 180 deg minus the angle between the centreline tangents at its two
extreme contact points (the touch-down at negative s and the lift-off at positive s; the
planar method's ``180 - 2 phi(s_c)`` when the rod is symmetric). Tangents and curvatures come
from a cubic spline of the whole rod's nodes in its reference arc length (the planar
method's mirrored spline for a symmetric rod, up to the clamp end conditions). The extreme
contact point is refined sub-grid: within one segment of the nodal location, the point of
the spline (129 points over two segments) farthest from the apex whose surface gap to the
other rod's spline (closest point: nearest of 32 samples per segment, then Newton steps) is
within ``_END_TOL`` = 1e-8 D of the smallest gap there, as the planar method's read-out.

Checks (a failed one makes ``success=False`` with the status naming it): the complementarity
residual ``max |force * gap|`` (relative to the largest force), the force signs, and the
surface gap of the whole polylines resampled 8 times per segment against
``GAP_TOL_FACTOR h^2 kappa_max`` (the polygon's sagitta is ``h^2 kappa / 8``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.interpolate import CubicSpline

from ..result import Status
from .nlp3d_solver import contact_rows, distance_table_3d
from .nlp_post import force_checks

__all__ = ["outputs", "checks", "ACTIVE", "GAP_TOL_FACTOR"]

ACTIVE = 1e-3
GAP_TOL_FACTOR = 0.25
_END_TOL = 1e-8
_NEWTON = 4


def _splines(state: dict[str, Any], s: dict[str, np.ndarray]) -> dict[str, CubicSpline]:
    return {r: CubicSpline(s[r], state["sol"][r], axis=0) for r in ("A", "B")}


def _locations(rows: dict[str, np.ndarray], s: dict[str, np.ndarray]
               ) -> dict[str, np.ndarray]:
    """Arc length of every row's contact on A and on B."""
    out = {}
    for k, rod in enumerate(("A", "B")):
        own = rows["rod"] == k
        sr = s[rod]
        loc = np.empty(rows["rod"].size)
        loc[own] = sr[rows["node"][own]]
        seg, t = rows["seg"][~own], rows["t"][~own]
        loc[~own] = sr[seg] + t * (sr[np.minimum(seg + 1, sr.size - 1)] - sr[seg])
        out[rod] = loc
    return out


def _refine(spl: dict[str, CubicSpline], s: dict[str, np.ndarray], rod: str, s0: float
            ) -> float:
    """Sub-grid extreme contact point on one side of the apex (module docstring)."""
    if s0 == 0.0:
        return 0.0
    sr = s[rod]
    k = int(np.argmin(np.abs(sr - s0)))
    hloc = float(np.max(np.diff(sr[max(k - 1, 0):k + 2])))
    side = np.sign(s0)
    lo, hi = ((max(0.0, s0 - hloc), min(sr[-1], s0 + hloc)) if side > 0
              else (max(sr[0], s0 - hloc), min(0.0, s0 + hloc)))
    grid = np.linspace(lo, hi, 129)
    other = "B" if rod == "A" else "A"
    gap = _closest_distance(spl[other], s[other], spl[rod](grid)) - 1.0
    near = grid[gap <= gap.min() + _END_TOL]
    return float(near.max() if side > 0 else near.min())


def _closest_distance(spl: CubicSpline, s: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """Distance of the points ``Q`` to the spline curve: the nearest of 32 samples per
    segment, then Newton steps on the squared distance (kept in the sample's interval)."""
    u = np.concatenate([np.linspace(a, b, 32, endpoint=False)
                        for a, b in zip(s[:-1], s[1:], strict=True)] + [s[-1:]])
    k = np.argmin(np.linalg.norm(spl(u)[None, :, :] - Q[:, None, :], axis=2), axis=1)
    lo, hi = u[np.maximum(k - 1, 0)], u[np.minimum(k + 1, u.size - 1)]
    at = u[k]
    d1, d2 = spl.derivative(1), spl.derivative(2)
    for _ in range(_NEWTON):
        r = spl(at) - Q
        g = np.einsum("ij,ij->i", r, d1(at))
        H = np.einsum("ij,ij->i", d1(at), d1(at)) + np.einsum("ij,ij->i", r, d2(at))
        at = np.clip(at - np.where(H > 0.0, g / np.where(H > 0.0, H, 1.0), 0.0), lo, hi)
    return np.minimum(np.linalg.norm(spl(at) - Q, axis=1),
                      np.linalg.norm(spl(u[k]) - Q, axis=1))


def _tangent(spl: CubicSpline, at: float) -> np.ndarray:
    t = spl.derivative(1)(at)
    return t / np.linalg.norm(t)


def _curvature(spl: CubicSpline, s: np.ndarray) -> float:
    at = np.concatenate([s, 0.5 * (s[1:] + s[:-1])])
    d1, d2 = spl.derivative(1)(at), spl.derivative(2)(at)
    return float(np.max(np.linalg.norm(np.cross(d1, d2), axis=1)
                        / np.linalg.norm(d1, axis=1) ** 3))


def outputs(state: dict[str, Any], s: dict[str, np.ndarray], f_z: float
            ) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """``(values, arrays)`` of a 3D solution at the load ``f_z`` (``s``: signed reference
    arc lengths of the nodes of A and B)."""
    sol = state["sol"]
    rows = contact_rows(state)
    spl = _splines(state, s)
    on = rows["force"] > ACTIVE * max(float(np.max(rows["force"], initial=0.0)), 1e-300)
    loc = _locations(rows, s)
    values: dict[str, Any] = {"f_z": float(f_z), "h": float(sol["h"]),
                              "energy": state["problem"].energy(state["x"]),
                              "n_contacts": int(np.sum(on))}
    for rod in ("A", "B"):
        c = loc[rod][on]
        plus = _refine(spl, s, rod, float(np.max(c[c >= 0.0], initial=0.0)))
        minus = _refine(spl, s, rod, float(np.min(c[c <= 0.0], initial=0.0)))
        cosang = float(np.clip(np.dot(_tangent(spl[rod], minus), _tangent(spl[rod], plus)),
                               -1.0, 1.0))
        values[f"theta_{rod}_deg"] = 180.0 - float(np.degrees(np.arccos(cosang)))
        values[f"contact_halflength_{rod}"] = 0.5 * (plus - minus)
        values[f"contact_halflength_{rod}_plus"] = plus
        values[f"contact_halflength_{rod}_minus"] = -minus
        values[f"max_curvature_{rod}"] = _curvature(spl[rod], s[rod])
    mA, mB = (len(sol[r]) // 2 for r in ("A", "B"))
    values["tip_gap"] = float(sol["B"][mB, 2] - sol["A"][mA, 2] - 1.0)
    strain = [np.abs(np.linalg.norm(np.diff(sol[r], axis=0), axis=1) / np.diff(s[r]) - 1.0)
              for r in ("A", "B")]
    values["max_strain"] = float(max(np.max(v) for v in strain))
    values["contact_type"] = {(False, False): "apex", (True, False): "corners_A",
                              (False, True): "corners_B", (True, True): "four_corners"}[
        (values["contact_halflength_A"] > 1e-9, values["contact_halflength_B"] > 1e-9)]
    arrays = {"s_A": s["A"], "r_A": sol["A"], "s_B": s["B"], "r_B": sol["B"],
              "contact_s_A": loc["A"][on], "contact_s_B": loc["B"][on],
              "contact_force": rows["force"][on]}
    return values, arrays


def checks(state: dict[str, Any], values: dict[str, Any], mesh: float) -> list[tuple]:
    """Failed checks as ``(status, message)`` pairs (empty: all passed); adds
    ``min_gap_dense`` to ``values``."""
    bad: list[tuple] = []
    rows = contact_rows(state)
    failed, values["complementarity_residual"] = force_checks(rows["force"], rows["gap"])
    bad += failed
    kappa = max(values["max_curvature_A"], values["max_curvature_B"], 1.0)
    tol = GAP_TOL_FACTOR * mesh ** 2 * kappa
    sol = state["sol"]
    t = np.arange(8) / 8
    gap = np.inf
    for P, Q in ((sol["A"], sol["B"]), (sol["B"], sol["A"])):
        dense = np.concatenate([(P[:-1, None, :] * (1 - t)[None, :, None]
                                 + P[1:, None, :] * t[None, :, None]).reshape(-1, 3), P[-1:]])
        gap = min(gap, float(distance_table_3d(dense, Q).min()) - 1.0)
    values["min_gap_dense"] = gap
    if gap < -tol:
        bad.append((Status.INADMISSIBLE_CONTACT,
                    f"the tubes overlap by {-gap:.2e} D on the dense resampling, more than "
                    f"{tol:.2e} = {GAP_TOL_FACTOR} h^2 kappa_max; refine the mesh"))
    return bad
