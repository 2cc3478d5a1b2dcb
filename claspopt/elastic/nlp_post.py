"""Outputs and checks of a method-``nlp`` solution (the output contract of
:mod:`claspopt.elastic.spec`).

Contact forces: the multipliers of the node-to-segment rows. A row of the half problem stands
for the four mirror images of its pair in the whole clasp, of which two coincide when the
node is an apex and all four when both are, and the half problem's potential is half of the
clasp's: the physical force of a pair (per contact point of the clasp) is the multiplier for
a row at an apex node, half of it otherwise, and twice it apex on apex (before stop 10 the
apex-on-apex force was reported at half its value). ``contact_force_apex_*`` is the vertical
resultant at the apex point (the output contract), comparable with method ``bvp``'s.
A pair is *in contact* when its force exceeds ``ACTIVE`` times the
largest one (IPOPT's inactive multipliers are ~mu/gap, 1e-7 of the active ones here). The
location of an apex row is the local closest point of the other rod's C^1 curve
(:mod:`claspopt.elastic.nlp_curve`, the curve the row acts on; the rows of the neighbour
segments of a flat, nearly conformal minimum name the same point), so the corner contacts of
the frictionless clasp (an apex against the other rod) are located sub-grid and continuously,
and theta at the extreme contact point is read from the tangent of the same curve. A
non-apex node that is the extreme contact point is located between the nodes on the spline
gap (:func:`refine_end`).

Checks (a failed one makes ``success=False`` with the status naming it): the complementarity
residual ``max |force * gap|``, the force signs, and the gap of the rods' C^1 curves resampled 8
times per segment against ``GAP_TOL_FACTOR * h^2 * kappa_max`` (between the nodes only the
apex rows act on the curve: the safeguard rows allow a node's polyline gap to fall by the
sagitta ``h^2 kappa / 8``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..result import Status
from .geometry import Halves, assemble, gap_at
from .ideal_reference import diamond_distances
from .nlp_arc import arc_end
from .nlp_curve import closest_on_segments, curve_tangent_angle, node_tangents
from .nlp_pairs import worst_curve_gap
from .terms import point_segment

__all__ = ["contacts", "outputs", "checks", "ACTIVE", "GAP_TOL_FACTOR"]

ACTIVE = 1e-3
#: a hard contact row is in contact at a gap of at most this times the solver tolerance (the
#: active rows' gaps are 2-4 tol, those of the rows beside a nearly conformal contact 1e-7 D
#: and more)
GAP_ON_FACTOR = 100.0
GAP_TOL_FACTOR = 0.25
_COMPL_TOL = 1e-6
#: contact points this close to the apex are the apex (the contact type ``apex``)
_APEX_S = 1e-9


def contacts(session: Any, state: dict[str, Any]) -> dict[str, np.ndarray]:
    """Contact pairs ``(s_A, s_B)`` with their physical forces and gaps (all rows)."""
    nlp = session.problem(state["pairs"])
    sol, sA, sB = state["sol"], session.mesh_A.nodes, session.mesh_B.nodes
    lam = -state["lam_g"][nlp.i_contact:]
    rows = {"s_A": [], "s_B": [], "force": [], "raw": lam}
    n_a = len(nlp.pairs.a_nodes)
    rows["on_curve"] = []
    for pairs, p, q, sp, sq, a_side in ((nlp.pairs.a_nodes, sol["A"], sol["B"], sA, sB, True),
                                        (nlp.pairs.b_nodes, sol["B"], sol["A"], sB, sA, False)):
        if not pairs:
            continue
        i, j = (np.asarray(v, dtype=int) for v in zip(*pairs, strict=True))
        t = _row_parameters(session, p, q, i, j)
        here, there = sp[i], sq[j] + t * (sq[j + 1] - sq[j])
        rows["s_A"].extend(here if a_side else there)
        rows["s_B"].extend(there if a_side else here)
        # the row's point on the other rod's curve: exact (sub-grid) on that rod's side
        rows["on_curve"].extend(np.full(i.size, "B" if a_side else "A"))
    for k, (i, _) in enumerate(nlp.pairs.a_nodes + nlp.pairs.b_nodes):
        # the half problem's row stands for the pair's four mirror images and carries half
        # the clasp's potential: 4 distinct points carry lam/2 each, 2 (an apex node) lam
        # each, and apex on apex (all four one point) carries 2 lam
        partner = rows["s_B"][k] if k < n_a else rows["s_A"][k]
        factor = 0.5 if i != 0 else (2.0 if abs(partner) <= _APEX_S else 1.0)
        rows["force"].append(lam[k] * factor)
    out = {k: np.asarray(v, dtype=float) for k, v in rows.items() if k != "on_curve"}
    out["on_curve"] = np.asarray(rows["on_curve"], dtype=str)
    out["gap"] = np.asarray(state["g"][nlp.i_contact:], dtype=float)
    out["a_rows"] = n_a
    return out


def _row_parameters(session: Any, p: dict, q: dict, i: np.ndarray, j: np.ndarray
                    ) -> np.ndarray:
    """The closest-point parameters of the rows (node ``i`` of rod p, segment ``j`` of rod
    q), as the NLP's rows compute them: on q's C^1 curve for an apex node in hard contact,
    on q's polyline otherwise (:func:`~claspopt.elastic.nlp_curve.apex_and_safeguard_rows`)."""
    qu, qz = np.asarray(q["u"]), np.asarray(q["z"])
    pz = np.asarray(p["z"])[i]
    _, t = point_segment(0.0, pz, qu[j], qz[j], qu[j + 1], qz[j + 1])
    t = np.asarray(t, dtype=float)
    if session.compliant:
        return t
    apex = np.nonzero(i == 0)[0]
    if apex.size:
        # an apex row's contact is the local closest point of the curve: the rows of the
        # neighbour segments, nearly active at a flat (nearly conformal) minimum, name it too
        # (segments j - 1, j, j + 1 of q, those that exist; the first nearest one wins)
        n_q = len(qu) - 1
        cand = j[apex][:, None] + np.arange(-1, 2)[None, :]
        valid = (cand >= 0) & (cand <= n_q - 1)
        d2, tc = closest_on_segments(0.0, pz[apex][:, None], qu, qz, node_tangents(qu, qz),
                                     np.clip(cand, 0, n_q - 1), newton=8)
        best = np.argmin(np.where(valid, d2, np.inf), axis=1)
        rows = np.arange(apex.size)
        t[apex] = cand[rows, best] + tc[rows, best] - j[apex]
    return t


def refine_end(halves: Halves, rod: str, s0: float, h: float, n: int = 129,
               tol: float = 1e-8) -> float:
    """Sub-grid location of an extreme contact point: the largest ``s`` within one segment
    of ``s0`` where the spline surface gap (:func:`claspopt.elastic.geometry.gap_at`) is
    within ``tol`` of its minimum there (the touching point of a point contact, the end of
    a wrapped arc). The nodal locations are only O(h): a polyline vertex carries the force
    of a contact point that lies between two nodes."""
    s = np.linspace(max(0.0, s0 - h), s0 + h, n)
    gap, _ = gap_at(halves, rod, s)
    return float(np.max(s[gap <= np.min(gap) + tol]))


def compliant_contacts(session: Any, state: dict[str, Any]) -> dict[str, np.ndarray]:
    """Node pairs of the compliant law that overlap, with their pair forces
    ``w_i w_j k (1.5 x^(1/2)/r + x^(3/2)/r^2)``, ``r = d/dc``, ``x = 1 - r`` (the
    derivative of :func:`claspopt.elastic.contact_law.pair_energy` in ``d``)."""
    from .contact_law import pair_prefactor

    sol = state["sol"]
    nodes = state["pairs"].nodes
    a, b = sol["A"], sol["B"]
    i = np.array([p[0] for p in nodes], dtype=int)
    j = np.array([p[1] for p in nodes], dtype=int)
    dA, dB = session.diameters(sol)
    dc = 1.0 if dA is None else 0.5 * (dA[i] + dB[j])
    d = np.sqrt(a["u"][i] ** 2 + b["u"][j] ** 2 + (a["z"][i] - b["z"][j]) ** 2)
    r = d / dc
    x = np.maximum(1.0 - r, 0.0)
    w = []
    for mesh, lam, idx in ((session.mesh_A, a.get("stretch"), i),
                           (session.mesh_B, b.get("stretch"), j)):
        h = np.asarray(mesh.h)
        wt = np.concatenate([[h[0] / 2], (h[:-1] + h[1:]) / 2, [h[-1] / 2]])
        if lam is not None:
            lam = np.asarray(lam)
            wt = wt * np.concatenate([lam[:1], (lam[:-1] + lam[1:]) / 2, lam[-1:]])
        w.append(wt[idx])
    k = pair_prefactor(session.params["stiffness_ratio_B"])
    force = w[0] * w[1] * k * (1.5 * np.sqrt(x) / r + x ** 1.5 / r ** 2)
    on = x > 0
    return {"s_A": session.mesh_A.nodes[i][on], "s_B": session.mesh_B.nodes[j][on],
            "force": force[on]}


def _halves(session: Any, sol: dict[str, Any]) -> Halves:
    dA, dB = session.diameters(sol)
    return Halves(session.mesh_A.nodes, sol["A"]["u"], sol["A"]["z"], session.mesh_B.nodes,
                  sol["B"]["u"], sol["B"]["z"], dA, dB)


def outputs(session: Any, state: dict[str, Any], f_z: float) -> tuple[dict, dict]:
    """``(values, arrays)`` of a solution at the load ``f_z`` (the reaction, with ``h``
    prescribed)."""
    sol = state["sol"]
    c = contacts(session, state)
    if session.compliant:
        cc = compliant_contacts(session, state)
        c.update(s_A=cc["s_A"], s_B=cc["s_B"], force=cc["force"], a_rows=cc["force"].size)
    on = c["force"] > ACTIVE * max(float(np.max(c["force"], initial=0.0)), 1e-300)
    if not session.compliant:
        # and at the contact distance: at a nearly conformal contact the rows next to it sit
        # at gaps of 1e-7..1e-6 D with the interior point's mu/gap multipliers, 1e-3 of the
        # contact force (seen: rod A on a rigid B, two points), which are no contacts
        # relative to the strongest row's own gap, which with `thinning` sits at 2.6e-7 D
        # (100 tol would leave no contact at all; seen: configuration 3, f_z = 0.002)
        strongest = float(c["gap"][int(np.argmax(c["force"]))]) if c["force"].size else 0.0
        on &= c["gap"] <= max(GAP_ON_FACTOR * session.tol, 10.0 * strongest)
    if not np.any(on):
        on = np.zeros_like(on)
    halves = _halves(session, sol)
    cs_A, cs_B = c["s_A"][on].copy(), c["s_B"][on].copy()
    for rod, cs in (("A", cs_A), ("B", cs_B)):
        if cs.size and not session.compliant:
            k = int(np.argmax(cs))
            if c["on_curve"][on][k] != rod and cs[k] > 0.0:
                # a node of this rod is the extreme contact: locate it between the nodes
                cs[k] = refine_end(halves, rod, float(cs[k]), session.mesh)
    values, arrays = assemble(halves, cs_A, cs_B, c["force"][on],
                              compliant=session.compliant)
    if not session.compliant:
        _curve_angles(session, state, values, (cs_A, cs_B), (c, on, f_z))
    apex_force = _apex_resultants(session, sol, c, on)
    nlp = session.problem(state["pairs"])
    p = session.parameters(f_z)
    values.update({
        "f_z": float(f_z), "h": float(sol["h"]),
        "contact_force_apex_A": apex_force["A"],
        "contact_force_apex_B": apex_force["B"],
        "energy": 2.0 * nlp.energy(state["x"], np.asarray(p)),
        "contact_type": _contact_type(values),
        "max_strain": _max_abs(sol, "stretch", 1.0),
        "max_shear": _max_abs(sol, "shear", 0.0),
        "n_contacts": int(np.sum(on)),
    })
    for rod in ("A", "B"):
        values[f"max_line_pressure_{rod}"] = _nodal_pressure(session, c, on, rod)
    arrays.update({f"phi_{r}": np.asarray(sol[r]["phi"]) for r in ("A", "B")})
    for r in ("A", "B"):
        if "stretch" in sol[r]:
            arrays[f"stretch_{r}"] = np.asarray(sol[r]["stretch"])
    return values, arrays


def curve_theta(session: Any, sol: dict[str, Any], rod: str, s_c: float) -> float:
    """``180 - 2 phi(s_c)`` (degrees) with the tangent turning ``phi`` read from the rod's
    C^1 curve (:mod:`claspopt.elastic.nlp_curve`), the curve the contact rows act on."""
    if s_c <= _APEX_S:
        return 180.0  # an apex contact: the apex tangent is the symmetry tangent
    nodes = (session.mesh_A if rod == "A" else session.mesh_B).nodes
    j = int(np.clip(np.searchsorted(nodes, s_c, side="right") - 1, 0, len(nodes) - 2))
    t = (s_c - nodes[j]) / (nodes[j + 1] - nodes[j])
    u, z = np.asarray(sol[rod]["u"]), np.asarray(sol[rod]["z"])
    turn = curve_tangent_angle(u, z, np.array([j]), np.array([t]))[0]
    return float(180.0 - 2.0 * np.degrees(turn))


def _curve_angles(session: Any, state: dict[str, Any], values: dict[str, Any],
                  cs: tuple[np.ndarray, np.ndarray], rows: tuple) -> None:
    """theta at the extreme contact points from the contact rows' curve (replacing the
    spline's), at the end of a wrapped arc from the rod's first integral
    (:func:`claspopt.elastic.nlp_arc.arc_end`; the extreme row's angle and half-length are
    kept as ``*_extreme_row``), and the distance to the ideal clasp's diamond."""
    c, on, f_z = rows
    for rod in ("A", "B"):
        s_c = values[f"contact_halflength_{rod}"]
        theta = curve_theta(session, state["sol"], rod, s_c)
        values[f"theta_{rod}_deg"] = theta
        end = arc_end(session, state, c, on, rod, s_c, f_z, theta)
        values[f"arc_end_{rod}"] = end is not None
        if end is not None:
            values[f"theta_{rod}_extreme_row_deg"] = theta
            values[f"contact_halflength_{rod}_extreme_row"] = s_c
            values[f"theta_{rod}_deg"] = end["theta_deg"]
            values[f"contact_halflength_{rod}"] = end["phi"] / end["stretch"]
            values[f"arc_end_fit_residual_{rod}"] = end["residual"]
            values[f"arc_end_point_force_{rod}"] = end["point_force"]
    d = diamond_distances(values["theta_A_deg"], values["theta_B_deg"], *cs)
    values["ideal_clasp_distance"] = d["distance"]
    values["ideal_clasp_pair_distance"] = d["pair"]
    values["ideal_clasp_corner_distance"] = max(d["corner_A"], d["corner_B"])


def _apex_resultants(session: Any, sol: dict[str, Any], c: dict[str, Any],
                     on: np.ndarray) -> dict[str, float]:
    """The vertical resultant of the contact forces acting at each rod's apex point (the
    output contract's ``contact_force_apex_*``): every contact pair located at that apex
    (``s = 0``), its force times the vertical cosine of the line of centres, twice when the
    partner point is off its own apex (the pair and its mirror image both act on the apex).
    Apex on apex: both rows (A's apex against B, B's against A) are the one contact."""
    nodes = {"A": session.mesh_A.nodes, "B": session.mesh_B.nodes}
    out = {}
    for rod, other in (("A", "B"), ("B", "A")):
        s_here, s_there = c[f"s_{rod}"], c[f"s_{other}"]
        at = on & (np.abs(s_here) <= _APEX_S)
        z0 = float(sol[rod]["z"][0])
        lat = np.interp(s_there[at], nodes[other], sol[other]["u"])
        z = np.interp(s_there[at], nodes[other], sol[other]["z"])
        cos = np.abs(z - z0) / np.maximum(np.hypot(lat, z - z0), 1e-300)
        twice = np.where(np.abs(s_there[at]) > _APEX_S, 2.0, 1.0)
        out[rod] = float(np.sum(c["force"][at] * cos * twice))
    return out


def _contact_type(values: dict[str, Any]) -> str:
    """``apex`` (only the apices touch), ``corners_A``/``corners_B`` (one rod's apex against
    two off-apex points of the other), ``four_corners``."""
    a = values["contact_halflength_A"] > _APEX_S
    b = values["contact_halflength_B"] > _APEX_S
    return {(False, False): "apex", (True, False): "corners_A", (False, True): "corners_B",
            (True, True): "four_corners"}[(a, b)]


def _max_abs(sol: dict[str, Any], key: str, ref: float) -> float:
    vals = [np.max(np.abs(np.asarray(sol[r][key]) - ref)) for r in ("A", "B") if key in sol[r]]
    return float(max(vals)) if vals else 0.0


def _nodal_pressure(session: Any, c: dict[str, Any], on: np.ndarray, rod: str) -> float:
    """Largest force per node length on ``rod`` (a lattice quantity: point contacts give
    ~force/h)."""
    mesh = session.mesh_A if rod == "A" else session.mesh_B
    s = c["s_A"] if rod == "A" else c["s_B"]
    nodes = mesh.nodes
    if not np.any(on):
        return 0.0
    idx = np.clip(np.searchsorted(nodes, s[on]), 0, len(nodes) - 1)
    per = np.bincount(idx, weights=c["force"][on], minlength=len(nodes))
    h = np.asarray(mesh.h)
    length = np.concatenate([[h[0] / 2], (h[:-1] + h[1:]) / 2, [h[-1] / 2]])
    return float(np.max(per / length))


def force_checks(force: np.ndarray, gap: np.ndarray) -> tuple[list[tuple], float]:
    """Failed complementarity and force-sign checks of hard contact rows as ``(status,
    message)`` pairs, and the complementarity residual relative to the largest force."""
    bad: list[tuple] = []
    scale = max(float(np.max(np.abs(force), initial=0.0)), 1e-12)
    resid = float(np.max(np.abs(force * gap), initial=0.0))
    if resid > _COMPL_TOL * scale:
        bad.append((Status.COMPLEMENTARITY_VIOLATED,
                    f"complementarity residual max|force*gap| = {resid:.2e} > "
                    f"{_COMPL_TOL:g} x the largest force"))
    if float(np.min(force, initial=0.0)) < -1e-8 * scale:
        bad.append((Status.MULTIPLIER_SIGN,
                    f"a contact force is negative ({np.min(force):.2e})"))
    return bad, resid / scale


def checks(session: Any, state: dict[str, Any], values: dict[str, Any]) -> list[tuple]:
    """Failed checks as ``(status, message)`` pairs (empty: all passed)."""
    bad: list[tuple] = []
    if session.compliant:
        return bad
    c = contacts(session, state)
    bad += force_checks(c["raw"], c["gap"])[0]
    kappa = max(values["max_curvature_A"], values["max_curvature_B"], 1.0)
    tol = GAP_TOL_FACTOR * session.mesh ** 2 * kappa
    wg = worst_curve_gap(state["sol"], session.diameters(state["sol"]), refine=8)
    values["min_gap_dense"] = wg["gap"]
    if wg["gap"] < -tol:
        bad.append((Status.INADMISSIBLE_CONTACT,
                    f"the tubes overlap by {-wg['gap']:.2e} D on the dense resampling (node "
                    f"{wg['node']:g} of rod {wg['rod']}), more than {tol:.2e} = "
                    f"{GAP_TOL_FACTOR} h^2 kappa_max; refine the mesh"))
    return bad
