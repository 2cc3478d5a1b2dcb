r"""Ideal orthogonal clasp as a contact-constrained equilibrium, solved by IPOPT (method ``nlp``).

Two inextensible, perfectly flexible tubes of diameter D under dead end loads T_A, T_B along the
strand directions fixed by the opening angles minimise their load potential subject to
non-penetration ``|r_A − r_B| ≥ D`` between the discretised centrelines (see
:mod:`claspopt.clasp.nlp_model`); the contact forces are the Lagrange multipliers. Nothing of the
EQT structure is imposed: with ``variant = "3d"`` not even planarity or symmetry.

Pipeline: a coarse uniform mesh from a hooked-hairpin guess, then the mesh size is halved down
to ``mesh_size``, each level warm-started from the previous one, each solved by the active-set
loop of :mod:`claspopt.clasp.nlp_solver`. The fine levels are uniform or, with ``mesh =
"graded"`` (the default of ``planar``), graded into both apices by the force ratio of the
apex to the partner's touch-down (:mod:`claspopt.clasp.nlp_mesh`); ``mesh_size`` h is then
the largest segment, and every segment halves from level to level. Outputs
(:mod:`claspopt.clasp.nlp_post`): contact extent from the touch-down geometry, smoothed line
pressures and curvatures, the contact set and contact line. With ``extrapolation`` the O(h²)
outputs (contact half-lengths, tip gap) are Richardson-extrapolated from the last two levels.

Corner values (apex and touch-down curvature and line pressure) come from fits to the nodes'
cell means (:mod:`claspopt.clasp.nlp_recovery`). Self-checks: KKT and complementarity
residuals, the contact multipliers' sign and, with ``mesh_check``, the two-mesh indicator of the
corner values (the previous level, no extra solve; the observed order of the last three levels
credited up to 1); a failed check gives ``success = False`` with the status and a message
naming the check and the remedy. The fine levels use IPOPT tol ≤ :data:`FINE_TOL` (the barrier
must not share an apex's force among the partner's nearly equidistant touch-down nodes).
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np

from ..numerics.collocation import richardson
from ..result import Result, SolverError, Status
from ..scene import Scene
from ..spec import SceneError
from . import nlp_post as post
from . import nlp_recovery as rec
from .nlp_curve import curve_feet
from .nlp_mesh import corner_ratios, graded_segments
from .nlp_model import Layout2D, Layout3D, Loads
from .nlp_post import local_slope
from .nlp_recovery import CELLS, corner_values, mesh_indicator, self_checks
from .nlp_result import arrays_of, kkt_values, scaled_values, solve_stats, symmetry_values
from .nlp_solver import Level, initial_guess, projection, refine, solve_level

__all__ = ["solve", "solve_levels", "level_values", "EXTRAPOLATED"]

#: IPOPT tolerance of the fine levels (at most ``tol``): the barrier parameter ends at about
#: tol/10, and at an apex (the focal point of the partner's touch-down arc) a dozen partner nodes
#: lie within 1e-7 D of contact; with tol = 1e-10 the barrier shared the apex force among them
#: and the apex values diverged under refinement (module docstring of ``nlp_recovery``)
FINE_TOL = 1e-14

#: outputs converging as O(h²), Richardson-extrapolated when ``extrapolation = true``
EXTRAPOLATED = ("contact_halflength_A", "contact_halflength_B", "tip_gap")


def solve_levels(theta_A: float, theta_B: float, opts: dict,
                 effects: Sequence[str] = ()) -> list[Level]:
    """Solve the contact NLP on all mesh levels, coarse to fine (D = 1, T_A = 1).

    Parameters
    ----------
    theta_A, theta_B:
        Opening angles in radians.
    opts:
        The scene's ``[options.nlp]`` with defaults filled in.
    effects:
        The scene's effects; each adds its term (:mod:`claspopt.clasp.nlp_terms`), e.g.
        ``thickness`` the tube non-self-intersection rows.

    Returns
    -------
    list of Level
        The converged level of every mesh; the last one is the finest. If a level's active-set
        loop did not settle the list ends with it (``settled = False``).
    """
    loads = Loads(theta_A, theta_B)
    if opts["distance"] == "node_curve" and opts["variant"] == "3d":
        raise SceneError("options.nlp.distance: got 'node_curve' with variant '3d', expected "
                         "'node_node' or 'node_segment' (the C^1 curve rows are written for "
                         "the planar half tubes)")
    graded = mesh_kind(opts) == "graded"
    Lay = Layout3D if opts["variant"] == "3d" else Layout2D
    h_fine = opts["mesh_size"]
    k = 0
    while h_fine * 2 ** (k + 1) <= opts["coarse_mesh_size"] + 1e-12:
        k += 1
    h0 = h_fine * 2**k
    ell = opts["chain_halflength"]
    n0 = max(int(np.ceil(ell / h0)), 4)
    lay = Lay(n0, n0, ell / n0, ell / n0)
    x0 = initial_guess(lay, loads, perturb=opts["perturbation"], seed=opts["seed"])
    # the coarse level is only a start unless it is the only one (k = 0): FINE_TOL otherwise
    common = dict(distance=opts["distance"], window=opts["window"], effects=tuple(effects),
                  tol=opts["tol"] if k > 0 else min(opts["tol"], FINE_TOL))
    # the coarse level from the hooked hairpins moves far: node-node rows there (the curve
    # rows' closest points are re-solved to a fixed point, which needs a close start)
    level = solve_level(lay, loads, x0, band=0.5, **{**common, "distance": (
        "node_node" if common["distance"] == "node_curve" else common["distance"])})
    levels = [level]
    if k == 0 or not level.settled:
        return levels
    # trim the chains to the contact plus a margin: the strands beyond carry no information
    LA, LB = _touchdowns(level)
    nA, nB = (int(np.ceil((L + opts["strand_margin"]) / h0)) for L in (LA, LB))
    ratios = corner_ratios(theta_A, theta_B, opts["grading_width"],
                           curve=opts["distance"] == "node_curve")
    for m in range(1, k + 1):
        h = h0 / 2**m
        if graded:  # corners at the apex and at the previous level's touch-down
            sA, sB = (graded_segments(n * h0, L, ratios[t], h, opts["grading_rate"])
                      for t, n, L in (("A", nA, LA), ("B", nB, LB)))
            lay = Lay(len(sA), len(sB), sA, sB)
        else:
            lay = Lay(nA * 2**m, nB * 2**m, h, h)
        # primal warm start close to the optimum: a small barrier parameter saves iterations
        level = solve_level(lay, loads, refine(level, lay), band=opts["band"] * h,
                            mu_init=1e-4, **{**common, "tol": min(opts["tol"], FINE_TOL)})
        levels.append(level)
        if not level.settled:
            break
        if graded:
            LA, LB = _touchdowns(level)
    return levels


def _touchdowns(level: Level) -> tuple[float, float]:
    """Touch-down arc lengths of A and B on a level (the graded mesh's corners)."""
    H = _halves(level)
    return (post.touchdown_arclength(H["half_A"], H["hA"], H["half_B"][0])[0],
            post.touchdown_arclength(H["half_B"], H["hB"], H["half_A"][0])[0])


def mesh_kind(opts: dict) -> str:
    """The mesh of the fine levels: ``auto`` is ``graded`` for ``planar``, ``uniform`` for
    ``3d`` (the 3D layout has uniform segments only)."""
    if opts["mesh"] == "auto":
        return "uniform" if opts["variant"] == "3d" else "graded"
    if opts["mesh"] == "graded" and opts["variant"] == "3d":
        raise SceneError("options.nlp.mesh: got 'graded' with variant '3d', expected 'uniform' "
                         "or 'auto' (the 3D layout has uniform segments only)")
    return opts["mesh"]


def _halves(level: Level):
    """A+ and B+ half tubes from the apex, per-line nodal forces, contact force totals.

    A pair with multiplier μ pushes along its chord with 2|μ|D; the force per contact line on a
    node is Σ|μ| D (split (1 − t), t on the two nodes of a segment). In the planar half problem
    the apex node carries the chords of both mirror halves (factor 2) and the total force on a
    tube is 4 Σ|μ| (2 Σ|μ| for full 3D tubes).
    """
    lay = level.layout
    x, rows = level.x, level.built.rows
    lam = np.maximum(-level.lam_g[rows["contact"]], 0.0)
    rA, rB = lay.positions(x)
    pr = level.pairs
    planar = lay.variant == "planar"
    FA, FB = np.zeros(len(rA)), np.zeros(len(rB))
    rec_w, rec_len = [], []
    fx = 0.0
    k0 = 0
    for kind, arr in (("nn", pr.nn), ("ab", pr.a_on_b), ("ba", pr.b_on_a)):
        if not len(arr):
            continue
        w = lam[k0:k0 + len(arr)]
        k0 += len(arr)
        if kind == "nn":
            i, j = arr[:, 0], arr[:, 1]
            pA, pB = rA[i], rB[j]
            np.add.at(FA, i, w)
            np.add.at(FB, j, w)
        elif kind == "ab":
            i, j = arr[:, 0], arr[:, 1]
            if pr.curve:
                _, t, pB = curve_feet(lay, x, arr, True)
            else:
                t = projection(arr, rA, rB)
                pB = rB[j] + t[:, None] * (rB[j + 1] - rB[j])
            pA = rA[i]
            np.add.at(FA, i, w)
            np.add.at(FB, j, w * (1 - t))
            np.add.at(FB, j + 1, w * t)
        else:
            j, i = arr[:, 0], arr[:, 1]
            if pr.curve:
                _, t, pA = curve_feet(lay, x, arr, False)
            else:
                t = projection(arr, rB, rA)
                pA = rA[i] + t[:, None] * (rA[i + 1] - rA[i])
            pB = rB[j]
            np.add.at(FA, i, w * (1 - t))
            np.add.at(FA, i + 1, w * t)
            np.add.at(FB, j, w)
        fx += float(np.sum(2 * w * (pA[:, 0] - pB[:, 0])))
        rec_w.append(w)
        rec_len.append(np.linalg.norm(pA - pB, axis=1))
    rw = np.concatenate(rec_w)
    length = np.concatenate(rec_len)
    active = rw > 1e-4 * max(rw.max(), 1e-300)  # multiplier-active chords
    chord_err = float(np.max(np.abs(length[active] - 1.0), initial=0.0))
    n_active = int(np.sum(active))
    if planar:
        FA[0] *= 2  # the apex node carries the chords of both mirror halves
        FB[0] *= 2
        hA, hB = lay.segA, lay.segB
        half_A, half_B = rA, rB
        total = 4 * float(np.sum(lam))
        fx *= 2
    else:
        nA, nB = lay.nA, lay.nB
        hA, hB = lay.hA, lay.hB
        half_A, half_B = rA[nA:], rB[nB:]
        FA, FB = FA[nA:], FB[nB:]
        total = 2 * float(np.sum(lam))
    return dict(rA=rA, rB=rB, half_A=half_A, half_B=half_B, hA=hA, hB=hB, FA=FA, FB=FB,
                total=total, fx=fx, lam=lam, chord_err=chord_err, n_active=n_active)


def level_values(level: Level, loads: Loads, rho: float, smoothing: float,
                 check: bool = True) -> dict:
    """Outputs of one level (D = 1, T_A = 1): values and arrays in one dict.

    Parameters
    ----------
    level:
        A converged level from :func:`solve_levels`.
    loads:
        Strand directions and tension ratio.
    rho:
        R_A / D (unused here; the contact line is built in the arrays).
    smoothing:
        Window factor: half width w = smoothing·h^{1/3}.
    check:
        Raise :class:`SolverError` if the contact reaches the end of a chain.

    Returns
    -------
    dict
        Scalar outputs under their public names (lengths in D, forces in T_A) and arrays
        under private ``_`` keys.
    """
    H = _halves(level)
    hA, hB, hA_, hB_ = H["half_A"], H["half_B"], H["hA"], H["hB"]
    LA, freeA = post.touchdown_arclength(hA, hA_, hB[0])
    LB, freeB = post.touchdown_arclength(hB, hB_, hA[0])
    if check and min(freeA, freeB) < 2:
        raise SolverError("clasp nlp: the contact reaches the end of a chain; increase "
                          "chain_halflength or strand_margin", Status.CHAIN_TOO_SHORT)
    h = max(level.layout.hA, level.layout.hB)
    w = smoothing * h ** (1 / 3)
    out: dict = {"contact_halflength_A": LA, "contact_halflength_B": LB,
                 "tip_gap": float(np.linalg.norm(hA[0] - hB[0]) - 1.0)}
    for tube, half, hh, F, L in (("A", hA, hA_, H["FA"], LA), ("B", hB, hB_, H["FB"], LB)):
        out.update(_tube_values(tube, half, hh, F, L, w))
    # chord map on A+: for every A+ node carrying contact force, the nearest point of the B+
    # polygon (the contact chord is normal to B there); a force-weighted partner would be
    # biased near the apices, where many B nodes share the force (focal degeneracy)
    F = H["FA"]
    SA, SB = (post.dual_cells(hh, len(r) - 1)[0] for hh, r in ((hA_, hA), (hB_, hB)))
    nodes = np.flatnonzero((F > 1e-4 * F.max()) & (SA <= LA + 1e-12))
    pA = np.abs(hA[nodes])
    sB_raw = post.nearest_on_polygon(pA, np.abs(hB), SB)
    # the nearest point is ill-conditioned where the contact is conformal (the distance varies
    # only at second order along the partner): smooth the chord map like the profiles
    sB = local_slope(SA[nodes], sB_raw, SA[nodes], w, 0.0, LA, cusp_at_lo=True, value=True)
    sB = np.clip(sB, 0.0, LB)
    pB = np.stack([np.interp(sB, SB, c) for c in np.abs(hB).T], 1)
    out.update({"_map_sA": SA[nodes], "_map_sB": sB, "_map_pA": pA, "_map_pB": pB,
                "chord_length_error": H["chord_err"],
                "total_contact_force": H["total"],
                "contact_force_x": H["fx"],
                "x_force_error": abs(H["fx"] - 2 * np.cos(loads.theta_A / 2))
                / (2 * np.cos(loads.theta_A / 2)),
                "n_active_contacts": H["n_active"],
                "min_contact_multiplier": float(-np.max(level.lam_g[level.built.rows["contact"]],
                                                        initial=0.0)),
                "_rA": H["rA"], "_rB": H["rB"]})
    out.update(kkt_values(level))
    if level.layout.variant == "3d":
        out.update(symmetry_values(level))
    return out


def _tube_values(tube: str, half: np.ndarray, hh, F: np.ndarray, L: float,
                 w: float) -> dict:
    """Profiles and corner values of one half tube (see :func:`level_values`); ``hh``: the
    segment length or lengths."""
    s_nodes, lo, hi = post.dual_cells(hh, len(half) - 1)
    s_eval = np.concatenate([s_nodes[s_nodes < L], [L]])
    prof = post.half_profiles(half, hh, F, L, w, s_eval)
    lp, kap = prof["line_pressure"], prof["curvature"]
    # the corners from the nodes' cell means (nlp_recovery), not the window fits, which
    # overshoot at the apex cusp; the peaks are taken over both
    cv = corner_values(half, hh, F, L)
    inner = s_eval >= s_nodes[min(CELLS, len(s_nodes) - 1)]
    lp[0], kap[0] = cv["line_pressure_apex"], cv["curvature_apex"]
    lp[-1], kap[-1] = cv["line_pressure_touchdown"], cv["curvature_touchdown"]
    return {
        f"curvature_{tube}_apex": float(kap[0]),
        f"curvature_{tube}_touchdown": float(kap[-1]),
        f"line_pressure_{tube}_apex": float(lp[0]),
        f"line_pressure_{tube}_touchdown": float(lp[-1]),
        f"max_curvature_{tube}": float(max(kap[0], kap[inner].max(initial=0.0))),
        f"max_line_pressure_{tube}": float(max(lp[0], lp[inner].max(initial=0.0))),
        f"max_nodal_curvature_{tube}": prof["max_nodal_curvature"],
        f"_s_{tube}": s_eval, f"_lp_{tube}": lp, f"_kappa_{tube}": kap,
        f"_cum_s_{tube}": prof["cumulative_s"], f"_cum_{tube}": prof["cumulative_force"],
        f"_nodal_{tube}": F, f"_nodal_lp_{tube}": F / (hi - lo), f"_half_{tube}": half,
    }


def _failure(scene: Scene, levels: list[Level], t0: float, message: str,
             status: Status) -> Result:
    """The failed Result with the last iterate: the nodes of the finest level reached (half
    tubes from the apex for ``planar``), in units of D, and the statistics so far."""
    D = scene.params["diameter"]
    last = levels[-1]
    rA, rB = last.layout.positions(last.x)
    return Result(model=scene.model, method=scene.method, effects=scene.effects,
                  params=dict(scene.params), success=False, status=status, message=message,
                  values={"mesh_size": float(last.layout.hA) * D},
                  arrays={"nodes_A": rA * D, "nodes_B": rB * D}, stats=solve_stats(levels, t0))


def solve(scene: Scene) -> Result:
    """Solve an ``ideal_clasp`` scene by the contact NLP. See the module docstring.

    Parameters
    ----------
    scene:
        A validated scene with ``method = "nlp"``; effect ``thickness`` optional.

    Returns
    -------
    Result
        Values: the shooting keys plus ``kkt_residual``, ``complementarity_residual``,
        ``pin_reaction``, ``n_active_contacts`` and the extras listed in the README section;
        arrays: per-tube profiles, contact set, contact line, centrelines. ``success`` is
        false if a self-check fails (status ``mesh_not_converged``, ``multiplier_sign``,
        ``complementarity_violated`` or ``not_converged`` for the KKT residual).

    Raises
    ------
    SolverError
        If IPOPT fails, the active-set loop does not settle or a chain is too short; in the
        last two cases its ``result`` holds the last iterate (``nodes_A``, ``nodes_B``).
    """
    prm = scene.params
    opts = scene.method_options("nlp")
    t0 = time.perf_counter()
    thA, thB = np.radians(prm["theta_A_deg"]), np.radians(prm["theta_B_deg"])
    D, TA, rho = prm["diameter"], prm["tension_A"], prm["radius_ratio_A"]
    loads = Loads(thA, thB)
    levels = solve_levels(thA, thB, opts, scene.effects)
    if not levels[-1].settled:
        msg = f"clasp nlp: active-set loop did not settle in {levels[-1].rounds} rounds"
        status = Status.ACTIVE_SET_NOT_CONVERGED
        raise SolverError(msg, status, _failure(scene, levels, t0, msg, status))
    extrap, vc, vcc = {}, None, None
    try:
        v = level_values(levels[-1], loads, rho, opts["smoothing"])
        if len(levels) >= 2:  # the previous level is the two-mesh check, at no extra solve
            vc = level_values(levels[-2], loads, rho, opts["smoothing"], check=False)
        if len(levels) >= 3:  # and the one before gives the observed order
            vcc = level_values(levels[-3], loads, rho, opts["smoothing"], check=False)
        if opts["extrapolation"] and vc is not None:
            extrap = {key: richardson(vc[key], v[key], order=2) for key in EXTRAPOLATED}
    except SolverError as exc:  # a chain too short: hand back the iterate
        exc.result = _failure(scene, levels, t0, str(exc), exc.status)
        raise
    indicator = mesh_indicator(v, vc)
    orders = rec.observed_orders(v, vc, vcc)
    failed, why = self_checks(v, indicator, opts["corner_tolerance"], opts["mesh_check"],
                              orders)
    values = scaled_values(v, extrap, loads, D, TA, levels[-1])
    if vc is not None:  # one level: no indicator (the message says so)
        values["mesh_indicator"] = max(indicator.values())
        values["corner_error_estimate"] = max(rec.error_estimates(indicator, orders).values())
    arrays = arrays_of(v, D, TA, rho, prm["strand_length"], loads)
    stats = solve_stats(levels, t0)
    if extrap:
        stats["unextrapolated"] = {k: v[k] * D for k in EXTRAPOLATED}
    stats["mesh_indicator"] = indicator
    stats["corner_orders"] = orders
    status = Status[failed] if failed else Status.SUCCESS
    return Result(model=scene.model, method=scene.method, effects=scene.effects,
                  params=dict(prm), success=failed is None, status=status,
                  message=(f"contact NLP ({opts['variant']}, {opts['distance']}, h = "
                           f"{levels[-1].layout.hA:.4g} D, {len(levels)} levels)"
                           + (f": {why}" if failed else "")
                           + ("" if vc is not None else "; corner values not mesh-checked "
                              "(one level: lower mesh_size below coarse_mesh_size)")),
                  values=values, arrays=arrays, stats=stats)
