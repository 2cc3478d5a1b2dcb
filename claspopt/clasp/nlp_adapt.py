r"""A-posteriori corner refinement of the planar contact NLP (study API; D = 1, T_A = 1).

Rounds of local bisection
    After the graded levels of :func:`claspopt.clasp.nlp.solve_levels` down to ``mesh_size``
    h, each *round* bisects every segment inside fixed corner patches and re-solves from the
    previous round (:func:`~claspopt.clasp.nlp_solver.refine`). A corner of the diamond couples
    two patches: A's apex with B's touch-down (their chords are shared; a unit of B's arc
    there carries the force of ``f_A = T_B sin²(θ_B/2)/T_A`` units of A's), and B's apex with
    A's touch-down. The two arcs of a corner map onto each other with the ratio f: the
    longer side gets the patch radius ``radius`` = P and the shorter one the mapped length
    (:func:`patch_masks`; at least two apex cells of the start mesh). The patches are fixed in arc
    length, so every round halves the local spacing there and the rounds are a sequence in
    the local h: their observed order is an order in it, and the two-mesh check of
    :mod:`claspopt.clasp.nlp_recovery` (indicator of the last two rounds, order of the last
    three clipped to [0.5, 1]) applies to the local sequence unchanged
    (:func:`sequence_checks`).

The barrier comes back under local refinement (measured)
    At an apex (the focal point of the partner's touch-down arc) the partner's nodes lie
    within ~κ h_loc² of contact, and IPOPT's final barrier μ_b gives each of them a multiplier
    ~μ_b/slack: relative to the nodal force Λ h_loc that share grows like h_loc⁻³. With the
    fine levels' tol 1e-14 (:data:`claspopt.clasp.nlp.FINE_TOL`) the share of B's apex force
    at (10°, 90°) beyond its three largest pairs was 0.04 % on the graded h = 0.00625 level,
    then 0.4, 6.2, 44 % over three rounds (tol 1e-15: 0.04, 0.6, 13 %), and the apex values
    stalled or crossed (Λ_A(apex) at (100°, 15°): −2.0, −0.72, −0.65 %; κ_B(apex) at
    (10°, 90°): −2.1, −1.0, +1.1 %). IPOPT's ``obj_scaling_factor`` K divides the physical
    barrier by K (its stopping test is on the scaled problem; CasADi returns the unscaled
    multipliers): with :data:`OBJ_SCALE` = 1e3 the share at (10°, 90°) is 0.006, 0.18 % after
    rounds 2 and 3 and the apex values converge monotonically (−3.5, −1.33, −0.28 %).

Measured (:func:`solve_adaptive`, graded start h = 0.0125, at most 4 rounds, P = 0.1,
K = 1e3, carried multipliers; worst of the 8 corner values; CPU = ``time.process_time`` of
the whole solve on the loaded 2-core machine)
    within 1 % and certified (success) at 10 of issue 10's 13 pairs: (46.5°, 27°) −0.41 %
    (3 rounds, 6.1 s), (60°, 120°) +0.08 % (4, 7.6 s), (90°, 90°) +0.04 % (4, 7.7 s),
    (100°, 15°) −0.43 % (4, 12.4 s), (20°, 20°) +0.37 % (3, 8.1 s), (150°, 150°) −0.08 % (1,
    1.1 s), (30°, 160°) +0.09 % (4, 13.0 s), (120°, 45°) −0.22 % (3, 5.3 s), (170°, 170°)
    −0.10 % (1, 0.6 s), (10°, 90°) +0.64 % (4, 15.0 s); within 1 % but not certified:
    (10°, 10°) −0.58 % (estimate 1.6 %, 13.7 s); not met: (170°, 10°) −1.27 % (15.5 s),
    (10°, 170°) +2.9 % (κ_B(apex) crosses the closed form, 18.5 s). No wrong success; the
    worst estimate is at least the worst error in every row. ≤ 3 s per solve only at
    (150°, 150°) and (170°, 170°): each round builds and solves the whole NLP again, 32–100
    IPOPT iterations (the scaled barrier needs more). Without the carried multipliers the
    values are the same but (10°, 170°) took 101 s and (170°, 10°) 44 s. More rounds do not
    rescue the extremes: with 6 rounds (10°, 10°) is −0.26 % (estimate 1.1 %, 42 s), but
    (170°, 10°) and (10°, 170°) diverge (κ apex +23 %, +56 %), flagged mesh_not_converged;
    K = 1e4 gave (170°, 10°) κ_A +3.3 % after 4 rounds.
"""

from __future__ import annotations

import time

import numpy as np

from ..result import Result, SolverError, Status
from ..scene import Scene
from ..spec import SceneError
from . import nlp
from . import nlp_recovery as rec
from .nlp import FINE_TOL, _touchdowns, level_values, mesh_kind, solve_levels
from .nlp_model import Layout2D, Loads
from .nlp_result import arrays_of, scaled_values, solve_stats
from .nlp_solver import Level, refine, solve_level

__all__ = ["solve", "bisect_patches", "carried_duals", "force_ratios", "patch_masks",
           "refine_corners", "sequence_checks", "solve_adaptive", "OBJ_SCALE"]

#: IPOPT ``obj_scaling_factor`` of the refinement rounds: the physical barrier is tol/(10 K)
OBJ_SCALE = 1e3


def force_ratios(theta_A: float, theta_B: float) -> dict[str, float]:
    """``f`` of each apex: ``ds_apex/ds_touchdown`` of the partner's touch-down there (rad)."""
    tb = np.cos(theta_A / 2) / np.cos(theta_B / 2)
    return {"A": float(tb * np.sin(theta_B / 2) ** 2), "B": float(np.sin(theta_A / 2) ** 2 / tb)}


def patch_masks(layout: Layout2D, touchdowns: tuple[float, float], theta_A: float,
                theta_B: float, radius: float,
                td_radius: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Segments of A+ and B+ inside the corner patches (midpoint within the patch).

    Each corner pairs an apex with the partner's touch-down, whose arcs map onto each other
    with the ratio f (:func:`force_ratios`): the longer side gets ``radius`` and the other
    the mapped length, ``radius·min(f, 1)`` at the apex (at least two apex cells) and
    ``radius/max(f, 1)`` at the touch-down (``td_radius`` overrides it; 0: the apices only).
    """
    f = force_ratios(theta_A, theta_B)
    other = {"A": "B", "B": "A"}
    masks = []
    for t, seg, s, L in (("A", layout.segA, layout.sA, touchdowns[0]),
                         ("B", layout.segB, layout.sB, touchdowns[1])):
        mid = (s[1:] + s[:-1]) / 2
        apex = max(radius * min(f[t], 1.0), 2 * seg[0])
        td = radius / max(f[other[t]], 1.0) if td_radius is None else td_radius
        masks.append((mid < apex) | (np.abs(mid - L) < td))
    return masks[0], masks[1]


def bisect_patches(layout: Layout2D, masks: tuple[np.ndarray, np.ndarray]) -> Layout2D:
    """The layout with every masked segment split in two halves."""
    out = []
    for seg, m in ((layout.segA, masks[0]), (layout.segB, masks[1])):
        out.append(np.repeat(seg / np.where(m, 2.0, 1.0), np.where(m, 2, 1)))
    return Layout2D(len(out[0]), len(out[1]), out[0], out[1])


def carried_duals(level: Level, masks: tuple[np.ndarray, np.ndarray]) -> dict:
    """The level's multipliers on the bisected layout, for the warm start of
    :func:`~claspopt.clasp.nlp_solver.solve_level` (``lam0``): a contact pair keeps its
    multiplier under the nodes' new indices, each half of a bisected segment its parent's
    link multipliers (the segment's force), the other rows theirs."""
    new_index, parent = [], []
    for m in masks:
        k = np.where(m, 2, 1)
        new_index.append(np.concatenate([[0], np.cumsum(k)]))
        parent.append(np.repeat(np.arange(len(m)), k))
    rows = level.built.rows
    lam = level.lam_g
    old = lam[rows["links"]]
    nA, nB = len(masks[0]), len(masks[1])
    blocks = (old[:nA], old[nA:2 * nA], old[2 * nA:2 * nA + nB], old[2 * nA + nB:])
    links = np.concatenate([b[parent[0 if i < 2 else 1]] for i, b in enumerate(blocks)])
    keys = [(kind, int(new_index[0][i]), int(new_index[1][j]))
            for kind, i, j in level.pairs.keys()]
    parts, out_rows, start = [], {}, 0
    for name, sl in rows.items():
        block = links if name == "links" else lam[sl]
        out_rows[name] = slice(start, start + len(block))
        start += len(block)
        parts.append(block)
    return {"keys": keys, "lam_g": np.concatenate(parts), "rows": out_rows}


def refine_corners(level: Level, loads: Loads, opts: dict, rounds: int, radius: float = 0.1,
                   obj_scale: float = OBJ_SCALE, td_radius: float | None = None,
                   warm: bool = True, effects: tuple[str, ...] = ()) -> list[Level]:
    """``rounds`` rounds of corner bisection from a graded ``level`` (planar, node_node).

    Parameters
    ----------
    level:
        The finest graded level (:func:`claspopt.clasp.nlp.solve_levels`).
    loads:
        The loads of the scene.
    opts:
        The scene's ``[options.nlp]`` (``band``, ``window``, ``tol``, ``mesh_size``).
    rounds, radius:
        Number of rounds and the touch-down patch radius P (D).
    obj_scale:
        IPOPT ``obj_scaling_factor`` (1 reproduces the barrier-limited rounds).
    td_radius:
        Touch-down patch radius (default ``radius``; 0: the apices only).
    warm:
        Start IPOPT from the previous round's multipliers (:func:`carried_duals`).
    effects:
        The scene's effects (terms of :mod:`claspopt.clasp.nlp_terms`, as on the graded
        levels).

    Returns
    -------
    list of Level
        One level per round (a level that did not settle ends the list).
    """
    out, h = [], max(level.layout.hA, level.layout.hB)
    for _ in range(rounds):
        masks = patch_masks(level.layout, _touchdowns(level), loads.theta_A, loads.theta_B,
                            radius, td_radius)
        lay = bisect_patches(level.layout, masks)
        level = solve_level(lay, loads, refine(level, lay), distance="node_node",
                            band=opts["band"] * h, window=opts["window"], mu_init=1e-4,
                            effects=effects,
                            lam0=carried_duals(level, masks) if warm else None,
                            tol=min(opts["tol"], FINE_TOL),
                            ipopt_extra={"obj_scaling_factor": obj_scale})
        out.append(level)
        if not level.settled:
            break
    return out


def sequence_checks(levels: list[Level], loads: Loads, opts: dict,
                    rho: float = 0.5) -> dict:
    """The method's own checks on the last level of a local sequence (graded start level
    first, then the rounds): the corner values, the two-mesh indicator of the last two, the
    observed orders of the last three, the error estimates, and the failed status (or None)
    with its message (:func:`~claspopt.clasp.nlp_recovery.self_checks`)."""
    vals = [level_values(lv, loads, rho, opts["smoothing"], check=(i == len(levels) - 1))
            for i, lv in enumerate(levels[-3:])]
    fine = vals[-1]
    coarse = vals[-2] if len(vals) >= 2 else None
    coarser = vals[-3] if len(vals) >= 3 else None
    ind = rec.mesh_indicator(fine, coarse)
    orders = rec.observed_orders(fine, coarse, coarser)
    failed, why = rec.self_checks(fine, ind, opts["corner_tolerance"], True, orders)
    return {"values": fine, "indicator": ind, "orders": orders,
            "estimates": rec.error_estimates(ind, orders), "failed": failed, "message": why}


def solve_adaptive(scene: Scene, rounds: int = 4, radius: float = 0.1,
                   obj_scale: float = OBJ_SCALE) -> Result:
    """Solve a planar ``ideal_clasp`` ``nlp`` scene on its graded levels, then refine the
    corner patches round by round until the local sequence's check passes (at most
    ``rounds`` rounds; :func:`sequence_checks`).

    Returns
    -------
    Result
        As :func:`claspopt.clasp.nlp.solve`, with ``values["adaptive_rounds"]`` (rounds
        made), ``mesh_indicator`` and ``corner_error_estimate`` of the local sequence, and
        ``stats["levels"]`` listing the graded levels and the rounds. ``success`` is false
        (status ``mesh_not_converged`` …) if the check still fails after ``rounds`` rounds.

    Raises
    ------
    SceneError
        For ``variant = "3d"``, a uniform mesh or a distance other than ``node_node``.
    SolverError
        If IPOPT fails or an active-set loop does not settle.
    """
    opts = scene.method_options("nlp")
    if opts["variant"] != "planar" or opts["distance"] != "node_node" or (
            mesh_kind(opts) != "graded"):
        raise SceneError("options.nlp: corner refinement needs variant 'planar', distance "
                         f"'node_node' and a graded mesh, got {opts['variant']!r}, "
                         f"{opts['distance']!r}, {opts['mesh']!r}")
    prm = scene.params
    t0 = time.perf_counter()
    loads = Loads(np.radians(prm["theta_A_deg"]), np.radians(prm["theta_B_deg"]))
    levels = solve_levels(loads.theta_A, loads.theta_B, opts, scene.effects)
    made = 0
    while True:
        if not levels[-1].settled:
            raise SolverError("clasp nlp: active-set loop did not settle",
                              Status.ACTIVE_SET_NOT_CONVERGED)
        chk = (sequence_checks(levels, loads, opts, prm["radius_ratio_A"])
               if len(levels) >= 2 else None)
        if made == rounds or (made and chk["failed"] is None):
            break
        levels += refine_corners(levels[-1], loads, opts, 1, radius, obj_scale,
                                 effects=tuple(scene.effects))
        made += 1
    D, TA = prm["diameter"], prm["tension_A"]
    v = chk["values"]
    values = scaled_values(v, {}, loads, D, TA, levels[-1])
    values.update({"adaptive_rounds": made, "mesh_indicator": max(chk["indicator"].values()),
                   "corner_error_estimate": max(chk["estimates"].values())})
    stats = {**solve_stats(levels, t0), "mesh_indicator": chk["indicator"],
             "corner_orders": chk["orders"]}
    failed = chk["failed"]
    return Result(model=scene.model, method=scene.method, effects=scene.effects,
                  params=dict(prm), success=failed is None,
                  status=Status[failed] if failed else Status.SUCCESS,
                  message=(f"contact NLP, graded h = {levels[-1].layout.hA:.4g} D and {made} "
                           "corner rounds" + (f": {chk['message']}" if failed else "")),
                  values=values,
                  arrays=arrays_of(v, D, TA, prm["radius_ratio_A"], prm["strand_length"],
                                   loads), stats=stats)


def solve(scene: Scene) -> Result:
    """Method ``nlp`` of ``ideal_clasp``: :func:`claspopt.clasp.nlp.solve`, followed by
    :func:`solve_adaptive`'s corner rounds when ``[options.nlp] corner_rounds`` > 0."""
    rounds = scene.method_options("nlp")["corner_rounds"]
    return solve_adaptive(scene, rounds=rounds) if rounds else nlp.solve(scene)
