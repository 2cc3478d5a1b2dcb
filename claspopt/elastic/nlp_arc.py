"""The end of a wrapped arc, read from the rod's first integral (method ``nlp``, issue 13).

Where rod X wraps the other rod's apex point (or a rigid straight rod B) along an arc, X's
centreline lies on the circle of radius ``R = D`` about that point in X's plane, and X leaves
it with a continuous curvature (``kappa = 1/R``, as in ``rod_on_cylinder``'s arc BVP) but a
point force: the surface gap grows like the cube of the distance from the lift-off point.
The discrete minimum's extreme contact row therefore does not locate the end: the rows
beside it sit at gaps of 1e-7 D and which of them carries the point force is decided by
O(h^4) bumps of the C^1 curve (measured, rod A on a rigid B at f_z = 0.05: theta at the
extreme row 126.112 / 125.187 / 124.716 deg on meshes 0.1 / 0.05 / 0.025 against
rod_on_cylinder's 125.719, i.e. diverging).

Read-out (formulation). A frictionless contact force is normal to the centreline, so the
first integral of the planar rod, per reference length,

    H = EI phi'^2 / 2 + lambda N - W(lambda),   N = n . t,   N/EA = W'(lambda)

(``phi`` the tangent angle, ``n`` the internal force, ``W`` the stretching energy density;
``lambda = 1`` and ``W = 0`` for an inextensible rod) is the same on the free strand, across
the point force (normal to ``t``) and on the arc. The free strand between the arc's end and
the clamp carries no load, so there ``n`` is constant: its vertical component is the load
``f_z`` (own frame of the rod, rising from its apex), and the horizontal one ``n_u`` and
``H`` are the least-squares fit of the discrete nodal values (curvature from the turning of
the segment angles over the node length, tangent the mean of the two segment angles, both
O(h^2)) over the free strand's interior nodes. At the end of the arc the curvature is
``1/R``, so ``phi' = lambda_e / R`` and

    EI lambda_e^2 / (2 R^2) + lambda_e N_e - W(lambda_e) = H,   N_e = n . t(phi_e),

which gives ``lambda_e`` (the left side rises monotonically with it) and then ``phi_e``, the
root nearest the extreme row's tangent angle. ``theta = 180 - 2 phi_e``. The condition
number is ``1 / (n . nu)`` at the end, the inverse of the point force there.

Assumptions, each checked before the read-out is used (otherwise ``None``: the caller keeps
the extreme row): hard contact, no ``thinning`` (R would follow the stretch) and no
``shearable`` (phi would not be the tangent angle); X's apex node and every node up to the
extreme contact, at least ``MIN_ARC_NODES`` off the apex, lie on the circle (gap below h^3,
:func:`_on_arc`); the free strand has at least ``MIN_FREE_NODES`` interior nodes beyond the
arc and every contact of X. A contact whose nodes all sit within h^3 of the circle is read as
an arc: rod A on a rigid B at f_z = 0.0305, two points 0.136 D from the apex just before the
arc forms (rod_on_cylinder), passes that test at mesh 0.05 and reads 164.396 against 164.405
deg (the extreme row 164.346). The fit's largest residual is reported
(``arc_end_fit_residual_*``), and so is the free strand's shear at the end, the point force
(``arc_end_point_force_*``).

Measured (mesh 0.1 / 0.05 / 0.025 D, on 2 loaded cores): rod A on a rigid B, f_z = 0.05:
125.813 / 125.744 / 125.727 against 125.719 (errors 0.094 / 0.025 / 0.0076 deg; point force
0.046476 / 0.046479 / 0.046479 against 0.046479); configuration 4, Kirchhoff, f_z = 0.1:
168.495 at 0.05 and 168.504 at 0.025 against 168.506 (at 0.1 the arc is shorter than a segment
and the extreme row is kept). The same read-out on rod_on_cylinder's own solution sampled
at h: errors 0.050 / 0.014 / 0.0047 deg (tests/unit/test_elastic_nlp_arc.py).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.optimize import brentq

__all__ = ["arc_end", "end_from_first_integral", "MIN_ARC_NODES", "MIN_FREE_NODES",
           "END_MARGIN"]

#: nodes of the wrapping rod (off its apex) in contact with the other rod's apex point
MIN_ARC_NODES = 1
#: interior nodes of the free strand used in the fit
MIN_FREE_NODES = 8
#: free-strand nodes closer than this many fine segments to the arc's end are left out (the
#: discrete point force there is spread over the rows beside the end)
END_MARGIN = 3
_APEX_S = 1e-9
#: a node's contact point on the other rod this close to that rod's apex, in segments, is
#: the apex: the node's row projects on the other rod's first chord, which slopes by half
#: its turning, so a node on the circle about the apex projects ``d0 sin(beta) < h/2`` off
#: it where the apex is the closest point of the smooth rod (curvature radius > D)
_AT_APEX = 0.5


def _on_arc(session: Any, c: dict[str, Any], rod: str, s_end: float) -> bool:
    """Whether ``rod`` wraps the other rod's apex point from its own apex to ``s_end``:
    its apex node and every node up to ``s_end`` (at least ``MIN_ARC_NODES`` off the apex)
    lie on the circle about that point. A discrete arc's nodes float O(h^4) off the circle
    (the C^1 curve between them dips inside it and its rows bind), and which of them carry
    a force is not decided by the physics (the arc's pressure is shared between the node
    rows and the other apex's curve rows), so the test is geometric: a gap below h^3."""
    n_a = int(c["a_rows"])
    rows = np.arange(c["s_A"].size)
    mine = rows < n_a if rod == "A" else rows >= n_a
    other = "B" if rod == "A" else "A"
    at_apex = mine & (np.abs(c[f"s_{other}"]) <= _AT_APEX * session.mesh)
    s, gap = c[f"s_{rod}"][at_apex], c["gap"][at_apex]
    nodes = (session.mesh_A if rod == "A" else session.mesh_B).nodes
    inside = nodes[nodes <= s_end + 1e-12]
    if inside.size < MIN_ARC_NODES + 1:
        return False
    for node in inside:
        g = gap[np.abs(s - node) <= 1e-12]
        if g.size == 0 or float(np.min(g)) > session.mesh ** 3:
            return False
    return True


def _nodal(session: Any, sol: dict[str, Any], rod: str) -> dict[str, np.ndarray]:
    """Interior nodes of a half-rod: reference ``s``, turning rate ``phi'``, tangent angle
    and stretch (own frame: the rod rises from its apex)."""
    mesh = session.mesh_A if rod == "A" else session.mesh_B
    phi = np.asarray(sol[rod]["phi"], dtype=float)
    h = np.asarray(mesh.h, dtype=float)
    lam = np.asarray(sol[rod].get("stretch", np.ones_like(phi)), dtype=float)
    return {"s": mesh.nodes[1:-1], "dphi": (phi[1:] - phi[:-1]) / (0.5 * (h[1:] + h[:-1])),
            "phi": 0.5 * (phi[1:] + phi[:-1]), "lam": 0.5 * (lam[1:] + lam[:-1])}


def _laws(session: Any, rod: str) -> tuple[float, Any, Any]:
    """``EI`` and the stretching energy density and axial force of ``rod`` (EA of A = 1)."""
    p, terms = session.params, session.terms
    k = 1.0 if rod == "A" else float(p["stiffness_ratio_B"])
    ei = k * float(p["bending_ratio"])
    if not terms.has("extensible"):
        return ei, None, None
    ext = terms.get("extensible")
    return (ei, lambda lam: k * float(ext.energy_density(lam)),
            lambda lam: k * float(ext.axial_force(lam)))


def _end_stretch(ei: float, radius: float, energy: Any, force: Any, H: float) -> float | None:
    """``lambda_e`` of the matching condition (module docstring); 1 if inextensible."""
    if energy is None:
        return 1.0

    def g(lam: float) -> float:
        return ei * lam ** 2 / (2 * radius ** 2) + lam * force(lam) - energy(lam) - H

    lo, hi = 0.2, 5.0
    if g(lo) * g(hi) > 0:
        return None
    return float(brentq(g, lo, hi, xtol=1e-14))


def arc_end(session: Any, state: dict[str, Any], c: dict[str, Any], on: np.ndarray,
            rod: str, s_end: float, f_z: float, theta_raw: float) -> dict[str, float] | None:
    """theta at the end of the arc that ``rod`` wraps (module docstring), with the fit's
    residual and the fitted ``H`` and ``n_u``; ``None`` where an assumption fails."""
    terms = session.terms
    if session.compliant or terms.has("thinning") or terms.has("shearable"):
        return None
    if s_end <= _APEX_S or not _on_arc(session, c, rod, s_end):
        return None
    nod = _nodal(session, state["sol"], rod)
    # free strand: beyond the arc's end (and beyond every contact of this rod), off the clamp
    s_last = float(np.max(c[f"s_{rod}"][on], initial=0.0))
    start = max(s_end, s_last) + END_MARGIN * session.mesh
    free = nod["s"] > start
    if int(np.sum(free)) < MIN_FREE_NODES:
        return None
    ei, energy, force = _laws(session, rod)
    return end_from_first_integral({k: v[free] for k, v in nod.items()}, ei, f_z, theta_raw,
                                   energy, force)


def end_from_first_integral(free: dict[str, np.ndarray], ei: float, f_z: float,
                            theta_raw: float, energy: Any = None, force: Any = None,
                            radius: float = 1.0) -> dict[str, float] | None:
    """theta at the end of an arc of radius ``radius`` from the free strand's nodal values
    ``free`` (``phi`` tangent angle, ``dphi`` its rate per reference length, ``lam``
    stretch; own frame, vertical internal force ``f_z``): fit ``n_u`` and ``H``, solve the
    matching condition (module docstring) for the root nearest ``theta_raw``. ``energy``,
    ``force``: the stretching law ``W(lambda)``, ``N(lambda)`` (``None``: inextensible).
    ``None`` if the condition has no root in [0, 90] deg of turning."""
    lam, ph, dphi = free["lam"], free["phi"], free["dphi"]
    w = 0.0 if energy is None else np.array([energy(v) for v in lam])
    # H - lam (n_u cos phi) = EI phi'^2/2 - W + lam f_z sin phi, unknowns (n_u, H)
    M = np.column_stack([-lam * np.cos(ph), np.ones_like(ph)])
    rhs = ei * dphi ** 2 / 2 - w + lam * f_z * np.sin(ph)
    (n_u, H), *_ = np.linalg.lstsq(M, rhs, rcond=None)
    resid = float(np.max(np.abs(M @ np.array([n_u, H]) - rhs)))
    lam_e = _end_stretch(ei, radius, energy, force, float(H))
    if lam_e is None:
        return None
    n_e = float(H) - ei / (2.0 * radius ** 2) if force is None else force(lam_e)
    norm = math.hypot(n_u, f_z)
    if norm <= 0.0 or abs(n_e) > norm:
        return None
    base, half = math.atan2(f_z, n_u), math.acos(n_e / norm)
    phi_raw = math.radians(180.0 - theta_raw) / 2.0
    roots = [r for r in (base - half, base + half) if 0.0 <= r <= math.pi / 2 + 1e-12]
    if not roots:
        return None
    phi_e = min(roots, key=lambda r: abs(r - phi_raw))
    return {"theta_deg": 180.0 - 2.0 * math.degrees(phi_e), "residual": resid,
            "hamiltonian": float(H), "n_u": float(n_u), "stretch": lam_e, "phi": phi_e,
            "point_force": float(-n_u * math.sin(phi_e) + f_z * math.cos(phi_e))}
