"""First iterates of method ``bvp``: the string-like shape of each half-rod, or another
solution (e.g. the ``nlp`` result) resampled onto the segments.

The shape of a half-rod with clamp tangent angle ``theta_c``: a circular arc of radius ``r``
from the apex (tangent horizontal) turning to ``theta_c``, then straight to the clamp, with
``r`` from the clamp distance, ``r (sin theta_c - theta_c cos theta_c) + (L/2) cos theta_c =
w/2`` (for vertical clamps ``r = w/2``: the high-load limit of a rod hanging over a thin
partner; straight for a rod as long as its clamp distance). Rod B is the same shape upside
down, A's apex one diameter below B's, apex force ``2 f_z``.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import cumulative_trapezoid

from .bvp_system import P_NAMES, Contacts, Problem, State

__all__ = ["half_shape", "shape_guess", "guess_from_arrays"]


def half_shape(half: float, w2: float, theta_c: float, s: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(u, z, theta, kappa)`` at arc lengths ``s`` of the arc-plus-strand shape (module
    docstring), ``z`` upwards from the apex."""
    den = math.sin(theta_c) - theta_c * math.cos(theta_c)
    r = (w2 - half * math.cos(theta_c)) / den if den > 1e-12 else math.inf
    if not (0.0 < r < math.inf) or r * theta_c > half:
        r = max(w2, 0.5)  # no arc-plus-strand shape: an arc that turns by half / r
        theta_c = min(half / r, math.pi)
    s_arc = r * theta_c if math.isfinite(r) else 0.0
    kappa = np.where(s < s_arc, 1.0 / r if math.isfinite(r) else 0.0, 0.0)
    theta = np.where(s < s_arc, s * kappa, theta_c)
    fine = np.linspace(0.0, half, 2001)
    th_f = np.interp(fine, s, theta)
    u = np.interp(s, fine, cumulative_trapezoid(np.cos(th_f), fine, initial=0.0))
    z = np.interp(s, fine, cumulative_trapezoid(np.sin(th_f), fine, initial=0.0))
    return u, z, theta, kappa


def _blocks(half: float, split: float, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return split * tau, split + (half - split) * tau


def shape_guess(prob: Problem, f_z: float, contacts: Contacts | None = None,
                n: int = 201) -> State:
    """The first iterate of the arc-plus-strand shapes at load ``f_z``."""
    c = contacts or Contacts()
    tau = np.linspace(0.0, 1.0, n)
    end_A = half_shape(prob.half_A, prob.w_A / 2, prob.clamp_A, np.array([prob.half_A]))
    end_B = half_shape(prob.half_B, prob.w_B / 2, prob.clamp_B, np.array([prob.half_B]))
    zB0 = float(end_B[1][0])
    zA0 = zB0 - 1.0
    h = zA0 + float(end_A[1][0])
    rows = []
    for half, w2, thc, split, sign, z0, nz in (
            (prob.half_A, prob.w_A / 2, prob.clamp_A, c.a_fixed, 1.0, zA0, f_z),
            (prob.half_B, prob.w_B / 2, prob.clamp_B, c.b_fixed, -1.0, zB0, -f_z)):
        for s in _blocks(half, split, tau):
            u, z, th, ka = half_shape(half, w2, thc, s)
            rows += [u, z0 + sign * z, sign * th, sign * ka, 0 * u, nz + 0 * u]
    p = np.zeros(len(P_NAMES))
    p[:] = [c.a_fixed, c.b_fixed, 2 * f_z, 0.0, 0.0, h, f_z]
    return State(tau, np.array(rows), p, c)


def guess_from_arrays(prob: Problem, contacts: Contacts, arrays: dict, p: dict,
                      n: int = 201) -> State:
    """A first iterate from sampled half-rods (``s_A, x_A, z_A, s_B, y_B, z_B`` as in the
    output contract, e.g. another method's result), with forces and the unknowns of ``p``
    (names of :data:`P_NAMES`; missing ones are taken from the shape guess)."""
    base = shape_guess(prob, p.get("f_z", 0.01), contacts, n)
    tau = base.x
    rows = []
    for rod, half, split, u_key in (("A", prob.half_A, contacts.a_fixed, "x_A"),
                                    ("B", prob.half_B, contacts.b_fixed, "y_B")):
        s_ref = np.asarray(arrays[f"s_{rod}"], dtype=float)
        u_ref, z_ref = np.asarray(arrays[u_key]), np.asarray(arrays[f"z_{rod}"])
        th_ref = np.unwrap(np.arctan2(np.gradient(z_ref, s_ref), np.gradient(u_ref, s_ref)))
        ka_ref = np.gradient(th_ref, s_ref)
        nz = p.get("f_z", 0.01) * (1 if rod == "A" else -1)
        for s in _blocks(half, split if split > 0 else 1e-3, tau):
            rows += [np.interp(s, s_ref, u_ref), np.interp(s, s_ref, z_ref),
                     np.interp(s, s_ref, th_ref), np.interp(s, s_ref, ka_ref),
                     0 * s, nz + 0 * s]
    pv = base.p.copy()
    for k, v in p.items():
        if k in P_NAMES:
            pv[P_NAMES.index(k)] = v
    return State(tau, np.array(rows), pv, contacts)
