r"""Method ``saturated``: the saturated-friction free-boundary problem of the semi-infinite
inextensible rod, for the contact type it admits (an independent check of ``max_tension``:
no discretisation, closed forms and a scalar root find).

Each free strand carries the constant force of its dead load, so it is a homoclinic elastica:
with ``theta`` the tangent's angle from the strand's load direction,
``B kappa^2 = 4 T sin^2(theta/2)``, ``N = T cos(theta)``, ``Q = T sin(theta)`` (normal force).
The moment ``m = B kappa`` is continuous everywhere (no point moments), the shear force jumps
at a contact end by the point force ``F`` it transmits, and friction at impending slip towards
the high end is saturated wherever the cylinder pushes: ``f_t = -mu p`` on an arc and a point
friction ``mu F`` on a point force (the tension jumps by ``mu F``).

Arc ``[a, b]``: ``kappa = 1/R`` there, so ``m`` is constant, the shear vanishes, ``p = N/R`` and
``N' = mu p``: ``N(b-) = N(a+) exp(mu phi)``. Continuity of ``m`` at the ends fixes the strands'
angles ``theta_a``, ``theta_b`` at touch-down and lift-off, ``2 sqrt(T/B) sin(theta/2) = 1/R``;
the point forces are ``F = T sin theta``, so

    N(a+) = T0 (cos theta_a + mu sin theta_a),   T1 (cos theta_b - mu sin theta_b) = N(b-),

and the contact's wrap ``phi = W - theta_a - theta_b``: one equation for ``T1`` (``brentq``).
Admissible if ``phi >= 0``, ``N(a+) >= 0`` (``p >= 0``), the point forces are ``>= 0`` and
both strands stay outside the cylinder (:func:`tails_clear`, closed-form strand curves).

Point (one point, no arc): ``theta_a + theta_b = W``; continuity of ``m``:
``T0 sin^2(theta_a/2) = T1 sin^2(theta_b/2)``; the tension jump
``T1 cos theta_b - T0 cos theta_a = mu (T0 sin theta_a + T1 sin theta_b)``. Admissible if the
common curvature is ``<= 1/R`` and the strands clear the cylinder. With ``mu = 0`` both
give ``T1 = T0``: with semi-infinite strands ``N + B kappa^2/2`` is conserved across normal
forces (Singh 2022 needs a *finite* rod for unequal frictionless loads; see
``length``/``t1`` of ``max_tension``).

Two-point contact and the extensible rod are not covered (``inadmissible_contact``).
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
from scipy.optimize import brentq

from ..result import Result, Status
from ..scene import Scene
from .problem import Problem

__all__ = ["solve", "arc_solution", "point_solution", "tail_curve", "tails_clear"]


def _strand_angle(tension: float, prob: Problem) -> float:
    """Angle of a homoclinic strand where its curvature is 1/R (nan if it never is)."""
    q = math.sqrt(prob.bending / tension) / (2 * prob.radius)
    return 2 * math.asin(q) if q <= 1.0 else math.nan


def tail_curve(theta: float, tension: float, prob: Problem, n: int = 400) -> np.ndarray:
    """Points of a homoclinic strand, from its contact end (strand angle ``theta``) out to
    where its angle is ``1e-8 theta``, relative to the contact end, in the frame of its load
    direction, walking away from the cylinder (closed form: ``dy/dphi = lam cos(phi/2)``,
    ``dx/dphi = lam cos(phi)/(2 sin(phi/2))``, ``lam = sqrt(B/T)``)."""
    lam = math.sqrt(prob.bending / tension)
    u = theta * np.geomspace(1e-8, 1.0, n)[::-1]

    def prim(a):
        return np.log(np.tan(a / 4)) + 2 * np.cos(a / 2)

    return np.array([lam * (prim(u) - prim(theta)), 2 * lam * (np.sin(u / 2)
                                                               - np.sin(theta / 2))])


def tails_clear(prob: Problem, t1: float, ta: float, tb: float, psi_a: float,
                psi_b: float) -> bool:
    """Whether both strands stay outside the cylinder: the incoming one walked backwards from
    the touch-down at polar angle ``psi_a`` (its angle falls from ``ta`` to 0 as ``x`` goes to
    -infinity), the outgoing one forwards from the lift-off ``psi_b`` (the mirror image)."""
    R = prob.radius
    inc = tail_curve(ta, prob.t0, prob)
    out = tail_curve(tb, t1, prob)
    out[0] = -out[0]
    pts = []
    for (cx, cy), curve, rot in (((math.cos(psi_a), math.sin(psi_a)), inc, 0.0),
                                 ((math.cos(psi_b), math.sin(psi_b)), out, prob.wrap)):
        c, s = math.cos(rot), math.sin(rot)
        pts.append(np.array([R * cx + c * curve[0] - s * curve[1],
                             R * cy + s * curve[0] + c * curve[1]]))
    return all(np.all(np.hypot(*q[:, 1:]) >= R * (1 - 1e-9)) for q in pts)


def arc_solution(prob: Problem, xtol: float = 1e-14) -> dict[str, Any] | None:
    """The saturated arc solution, or None if none is admissible."""
    t0, mu, W = prob.t0, prob.mu, prob.wrap
    ta = _strand_angle(t0, prob)
    if math.isnan(ta):
        return None
    n_a = t0 * (math.cos(ta) + mu * math.sin(ta))

    def residual(t1: float) -> float:
        tb = _strand_angle(t1, prob)
        return t1 * (math.cos(tb) - mu * math.sin(tb)) - n_a * math.exp(mu * (W - ta - tb))

    lo = prob.bending / (4 * prob.radius**2) * (1 + 1e-12)
    hi = max(t0, lo) * 10 * math.exp(mu * W) + 1.0
    if n_a < 0 or residual(lo) * residual(hi) > 0:
        return None
    t1 = brentq(residual, lo, hi, xtol=xtol * t0, rtol=4 * np.finfo(float).eps)
    tb = _strand_angle(t1, prob)
    phi = W - ta - tb
    f_a, f_b = t0 * math.sin(ta), t1 * math.sin(tb)
    if phi < 0 or f_a < 0 or f_b < 0 or not tails_clear(prob, t1, ta, tb, ta - math.pi / 2,
                                                         ta + phi - math.pi / 2):
        return None
    return {"contact_type": "arc", "t1": t1, "theta_touchdown": ta, "theta_liftoff": tb,
            "wrap_contact": phi, "touchdown_force": f_a, "liftoff_force": f_b,
            "tension_arc_start": n_a, "tension_arc_end": n_a * math.exp(mu * phi),
            "touchdown_deg": math.degrees(ta) - 90.0,
            "liftoff_deg": math.degrees(ta + phi) - 90.0}


def point_solution(prob: Problem, xtol: float = 1e-14) -> dict[str, Any] | None:
    """The saturated one-point solution, or None if none is admissible."""
    t0, mu, W = prob.t0, prob.mu, prob.wrap
    if W >= 2 * math.pi:
        return None

    def t1_of(ta: float) -> float:
        return t0 * (math.sin(ta / 2) / math.sin((W - ta) / 2)) ** 2

    def residual(ta: float) -> float:
        tb, t1 = W - ta, t1_of(ta)
        return (t1 * math.cos(tb) - t0 * math.cos(ta)
                - mu * (t0 * math.sin(ta) + t1 * math.sin(tb)))

    eps = 1e-12
    lo, hi = max(W - 2 * math.pi, 0.0) + eps, min(W, 2 * math.pi) - eps
    if residual(lo) * residual(hi) > 0:
        return None
    ta = brentq(residual, lo, hi, xtol=xtol, rtol=4 * np.finfo(float).eps)
    tb, t1 = W - ta, t1_of(ta)
    kappa = 2 * math.sqrt(t0 / prob.bending) * math.sin(ta / 2)
    force = t0 * math.sin(ta) + t1 * math.sin(tb)
    psi = ta - math.pi / 2
    if (kappa > 1 / prob.radius * (1 + 1e-12) or force < 0
            or not tails_clear(prob, t1, ta, tb, psi, psi)):
        return None
    return {"contact_type": "point", "t1": t1, "theta_touchdown": ta, "theta_liftoff": tb,
            "wrap_contact": 0.0, "contact_curvature": kappa, "point_force": force,
            "touchdown_deg": math.degrees(ta) - 90.0, "liftoff_deg": math.degrees(ta) - 90.0}


def solve(scene: Scene) -> Result:
    """Solve an ``elastic_capstan`` scene by the saturated free-boundary problem."""
    t_start = time.perf_counter()
    prob = Problem.from_params(scene.params, scene.effects)
    xtol = scene.method_options("saturated")["xtol"]
    arc, point = arc_solution(prob, xtol), point_solution(prob, xtol)
    sols = [s for s in (arc, point) if s is not None]
    base = {"model": scene.model, "method": "saturated", "effects": scene.effects,
            "params": dict(scene.params)}
    if len(sols) != 1:
        why = ("both an arc and a one-point solution are admissible" if sols else
               "neither an arc nor a one-point contact is admissible (two points?)")
        return Result(**base, success=False, status=Status.INADMISSIBLE_CONTACT,
                      message=why + "; use method 'max_tension'",
                      stats={"wall_time_s": time.perf_counter() - t_start})
    sol = sols[0]
    vals: dict[str, Any] = {"t0": prob.t0, "t1": sol["t1"], "tension_ratio": sol["t1"] / prob.t0,
                            "capstan_ratio": prob.capstan_ratio}
    for k, v in sol.items():
        vals[k] = math.degrees(v) if k in ("theta_touchdown", "theta_liftoff",
                                            "wrap_contact") else v
    vals["wrap_contact_deg"] = vals.pop("wrap_contact")
    vals["capstan_ratio_contact"] = math.exp(prob.mu * sol["wrap_contact"])
    res = Result(**base, success=True, status=Status.SUCCESS, values=vals,
                 stats={"wall_time_s": time.perf_counter() - t_start})
    res.check_finite(throw=False)
    return res
