"""Active-set loop and coarse-to-fine mesh sequencing for the contact NLP (D = 1, T_A = 1).

One *round* builds the NLP with the candidate pairs closer than ``1 + band`` and bounds every
node coordinate to ``± band / (2√3)`` around the round's start, so no pair left out can be
violated during the round (two nodes approach by at most ``band``). The round is repeated from
its result until the trust region is inactive; then an all-pairs check (KD-tree, O(N log N))
confirms feasibility. Each finer level (h halved) starts from the coarser solution, its segment
directions interpolated in arc length.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from ..numerics.ipopt import solve_checked, warm_start_options
from .nlp_curve import SAMPLES
from .nlp_model import Built, Layout2D, Layout3D, Loads, Pairs, build, nlp_terms

__all__ = ["Level", "find_pairs", "initial_guess", "solve_level", "refine"]

#: a node-line row is kept while the node's foot lies within SLACK*h beyond its segment: there
#: the line distance undercuts the segment distance by at most (SLACK h)^2 / 2 ~ 1e-3 h^2, far
#: below the O(h^2/8) sagitta error of the polygon itself
SLACK = 0.05


@dataclass
class Level:
    """The solution on one mesh: converged, or the last round's iterate if ``settled`` is
    false (the active-set loop reached its round limit)."""

    layout: Layout2D | Layout3D
    x: np.ndarray
    lam_g: np.ndarray
    lam_x: np.ndarray
    pairs: Pairs
    built: Built
    rounds: int
    iterations: int
    build_time_s: float
    solve_time_s: float
    stats: list[dict] = field(default_factory=list)
    settled: bool = True


def find_pairs(rA: np.ndarray, rB: np.ndarray, distance: str, radius: float, window: int,
               extra: np.ndarray | None = None, drop: tuple[set, set] | None = None,
               halves3d: bool = False) -> Pairs:
    """Candidate pairs: per node, the ``±window`` nodes around its nearest partner that are
    closer than ``radius`` (KD-tree, O(N log N)); plus the node pairs ``extra``.

    For ``node_segment`` every node pair (i, j) also yields the segments on both sides of j
    (node i of A against B's segments) and of i (node j of B against A's segments) onto which
    the node projects inside the segment; pairs in ``drop`` are left out.
    """
    offs = np.arange(-window, window + 1)
    parts = []
    for rp, rq, swap in ((rA, rB, False), (rB, rA, True)):
        nq = len(rq) - 1
        # full tubes (3d): the nearest partner on *each* half of the other tube (the EQT
        # double contact), otherwise on the half tube
        halves = [(0, nq // 2), (nq // 2, nq)] if halves3d else [(0, nq)]
        for lo, hi in halves:
            star = lo + cKDTree(rq[lo:hi + 1]).query(rp)[1]
            p = np.repeat(np.arange(len(rp)), len(offs))
            q = np.clip(np.repeat(star, len(offs)) + np.tile(offs, len(rp)), 0, nq)
            parts.append(np.stack([q, p], 1) if swap else np.stack([p, q], 1))
    nn = np.concatenate(parts)
    d = np.linalg.norm(rA[nn[:, 0]] - rB[nn[:, 1]], axis=1)
    nn = nn[d < radius]
    if extra is not None and len(extra):
        nn = np.concatenate([nn, extra])
    nn = np.unique(nn, axis=0) if len(nn) else np.zeros((0, 2), int)
    if distance == "node_node":
        return Pairs(nn=nn)
    if distance == "node_curve":  # the curve samples of the segments next to a partner
        keep_A, keep_B = conditioned_side(rA, rB)
        nn_rows = np.unique(extra, axis=0) if extra is not None and len(extra) else nn[:0]
        return Pairs(nn=nn_rows,
                     a_on_b=_samples(_segments_of(nn[keep_A[nn[:, 0]]], len(rB) - 1)),
                     b_on_a=_samples(_segments_of(nn[keep_B[nn[:, 1]]][:, ::-1],
                                                  len(rA) - 1)), curve=True)
    a_on_b = _interior(np.concatenate([nn, nn - [0, 1]]), rA, rB)
    b_on_a = _interior(np.concatenate([nn[:, ::-1], nn[:, ::-1] - [0, 1]]), rB, rA)
    if drop is not None:
        a_on_b = _without(a_on_b, drop[0])
        b_on_a = _without(b_on_a, drop[1])
    # node-node rows only where a violation was found: on the contact (concave) side a node
    # projects inside the segments next to its nearest partner, so they are redundant there
    nn_rows = np.unique(extra, axis=0) if extra is not None and len(extra) else nn[:0]
    return Pairs(nn=nn_rows, a_on_b=a_on_b, b_on_a=b_on_a)


def _nodal_curvature(r: np.ndarray) -> np.ndarray:
    """Turning angle over the dual cell at each node of a half tube from its apex (the apex:
    twice its first segment's angle to the apex tangent, which is normal to x)."""
    d = np.diff(r, axis=0)
    seg = np.linalg.norm(d, axis=1)
    t = d / seg[:, None]
    turn = np.arccos(np.clip(np.sum(t[1:] * t[:-1], 1), -1, 1))
    apex = 2 * np.arcsin(np.clip(abs(t[0, 0]), 0.0, 1.0))
    cell = np.concatenate([[seg[0]], (seg[1:] + seg[:-1]) / 2, [seg[-1] / 2]])
    return np.concatenate([[apex], turn, [0.0]]) / cell


def conditioned_side(rA: np.ndarray, rB: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Which nodes get curve rows: per node the focal ratio ``q = κ_Q d_in`` against its
    nearest partner node (κ_Q the partner's curvature, ``d_in`` the distance from the node's
    projection on the partner's plane to the partner: the node is at the partner curve's
    centre of curvature when q = 1, where its distance to the curve is flat and the rows are
    degenerate); a node keeps its rows if its q is below its partner's.

    At A's apex q_A → κ_B(L_B) D = 1 (the focal point of B's touch-down arc) while B's
    touch-down nodes project onto A's apex (q_B → 0): there B's nodes carry the rows; at the
    other corner the roles swap. The two families meet at the chord where the ratios agree.
    """
    kA, kB = _nodal_curvature(rA), _nodal_curvature(rB)
    jB = cKDTree(rB).query(rA)[1]
    iA = cKDTree(rA).query(rB)[1]
    # d_in: A node (x, y, 0) against B (x, 0, z) in B's plane, and the reverse
    qA = kB[jB] * np.hypot(rA[:, 0] - rB[jB, 0], rB[jB, 2])
    qB = kA[iA] * np.hypot(rB[:, 0] - rA[iA, 0], rA[iA, 1])
    return qA <= qB[jB], qB < qA[iA]


def _samples(seg_pairs: np.ndarray) -> np.ndarray:
    """(node, segment, k) for the :data:`~claspopt.clasp.nlp_curve.SAMPLES` sample points
    t = k/SAMPLES of each (node, segment) pair."""
    k = np.arange(SAMPLES)
    out = np.concatenate([np.repeat(seg_pairs, SAMPLES, axis=0),
                          np.tile(k, len(seg_pairs))[:, None]], 1)
    return out.reshape(-1, 3)


def _segments_of(nn: np.ndarray, n_seg: int) -> np.ndarray:
    """The segments j − 1 and j of the partner node j of each node pair (i, j), unique."""
    cand = np.concatenate([nn, nn - [0, 1]])
    cand = cand[(cand[:, 1] >= 0) & (cand[:, 1] < n_seg)]
    return np.unique(cand, axis=0) if len(cand) else np.zeros((0, 2), int)


def projection(pairs: np.ndarray, rp: np.ndarray, rq: np.ndarray) -> np.ndarray:
    """Projection parameter t of node ``rp[i]`` on segment ``[rq[j], rq[j+1]]`` per pair (i, j)."""
    a, e = rq[pairs[:, 1]], rq[pairs[:, 1] + 1] - rq[pairs[:, 1]]
    return np.sum((rp[pairs[:, 0]] - a) * e, 1) / np.sum(e * e, 1)


def _interior(cand: np.ndarray, rp: np.ndarray, rq: np.ndarray, slack: float = SLACK):
    cand = cand[(cand[:, 1] >= 0) & (cand[:, 1] < len(rq) - 1)]
    if not len(cand):
        return np.zeros((0, 2), int)
    cand = np.unique(cand, axis=0)
    t = projection(cand, rp, rq)
    return cand[(t >= -slack) & (t <= 1 + slack)]


def _without(pairs: np.ndarray, drop: set) -> np.ndarray:
    if not drop or not len(pairs):
        return pairs
    keep = [tuple(p) not in drop for p in pairs.tolist()]
    return pairs[np.array(keep, bool)]


def violations(rA: np.ndarray, rB: np.ndarray, distance: str, h: float,
               tol: float = 1e-7) -> np.ndarray:
    """All node pairs (i, j) whose node or node-segment distance is below 1 − tol (the node
    distance for ``node_curve``: its rows hold the curve's sample points, the nodes too)."""
    tA, tB = cKDTree(rA), cKDTree(rB)
    near = tA.sparse_distance_matrix(tB, 1.0 + h, output_type="ndarray")
    if not len(near):
        return np.zeros((0, 2), int)
    i, j = near["i"].astype(int), near["j"].astype(int)
    bad = near["v"] < 1.0 - tol
    if distance == "node_segment":
        for p, q, rp, rq in ((i, j, rA, rB), (j, i, rB, rA)):
            for k in (q - 1, q):
                ok = (k >= 0) & (k < len(rq) - 1)
                kk = np.clip(k, 0, len(rq) - 2)
                a, e = rq[kk], rq[kk + 1] - rq[kk]
                t = np.clip(np.sum((rp[p] - a) * e, 1) / np.sum(e * e, 1), 0, 1)
                dist = np.linalg.norm(rp[p] - a - t[:, None] * e, axis=1)
                bad |= ok & (dist < 1.0 - tol)
    return np.stack([i[bad], j[bad]], 1)


def _half_polygon(n: int, h: float, start_angle: float, end_angle: float, R0: float):
    """Angles of a half hairpin: turning at rate 1/R0 from start_angle to end_angle."""
    s = h * (np.arange(n) + 0.5)
    sign = np.sign(end_angle - start_angle)
    phi = start_angle + sign * s / R0
    return np.where(sign * (phi - end_angle) > 0, end_angle, phi)


def _positions(origin: np.ndarray, angles: np.ndarray, h, plane: int) -> np.ndarray:
    """Nodes from ``origin`` along segments of lengths h (scalar or one per segment)."""
    steps = np.zeros((len(angles), 3))
    steps[:, 0], steps[:, plane] = h * np.cos(angles), h * np.sin(angles)
    return origin + np.vstack([np.zeros(3), np.cumsum(steps, 0)])


def _min_distance(rA: np.ndarray, rB: np.ndarray) -> float:
    return float(cKDTree(rB).query(rA)[0].min())


def initial_guess(layout: Layout2D | Layout3D, loads: Loads, R0: float = 1.0,
                  perturb: float = 0.0, seed: int = 0) -> np.ndarray:
    """Two hooked hairpins with the final strand directions, apices moved apart to clear D.

    ``perturb`` (3D only) tilts and bends the tubes out of their planes asymmetrically.
    """
    nA, nB, hA, hB = layout.nA, layout.nB, layout.hA, layout.hB
    pA = _half_polygon(nA, hA, np.pi / 2, np.pi - loads.theta_A / 2, R0)
    pB = _half_polygon(nB, hB, np.pi / 2, loads.theta_B / 2, R0)
    rB = _positions(np.zeros(3), pB, hB, 2)
    rng = np.random.default_rng(seed)
    if layout.variant == "3d":
        def full(half, mirror):
            return np.vstack([(half * mirror)[::-1], half[1:]])
        rA0 = _positions(np.zeros(3), pA, hA, 1)
        A, B = full(rA0, [1, -1, 1]), full(rB, [1, 1, -1])
        if perturb:
            A, B = _perturb(A, hA, perturb, rng), _perturb(B, hB, perturb, rng)
            B -= B[nB]
            A -= A[nA] * [0, 1, 1]
    else:
        A, B = _positions(np.zeros(3), pA, hA, 1), rB
    for a in np.arange(0.0, 6.0, 0.01):
        if _min_distance(A + [a, 0, 0], B) >= 1.05:
            break
    return layout.from_positions(A + [a, 0, 0], B)


def _perturb(r: np.ndarray, h: float, eps: float, rng: np.random.Generator) -> np.ndarray:
    """Rotate the segment directions by smooth random small angles (keeps the step h)."""
    t = np.diff(r, axis=0) / h
    s = np.linspace(-1, 1, len(t))
    for axis in range(3):
        c = rng.normal(size=3)
        ang = eps * (c[0] + c[1] * s + c[2] * s**2)
        ca_, sa_ = np.cos(ang), np.sin(ang)
        i, j = [k for k in range(3) if k != axis]
        ti, tj = t[:, i].copy(), t[:, j].copy()
        t[:, i], t[:, j] = ca_ * ti - sa_ * tj, sa_ * ti + ca_ * tj
    mid = len(t) // 2
    out = np.zeros_like(r)
    out[mid + 1:] = np.cumsum(h * t[mid:], 0)
    out[:mid] = -np.cumsum(h * t[:mid][::-1], 0)[::-1]
    return out


def solve_level(layout: Layout2D | Layout3D, loads: Loads, x0: np.ndarray, *, distance: str,
                band: float, window: int, effects: Sequence[str] = (), max_rounds: int = 60,
                tol: float = 1e-10, lam0: dict | None = None,
                mu_init: float | None = None, ipopt_extra: dict | None = None) -> Level:
    """Active-set rounds on one mesh until the trust region is inactive and all pairs clear D.

    Parameters
    ----------
    layout, loads:
        The mesh and the loads.
    x0:
        Initial point (from :func:`initial_guess` or :func:`refine`).
    distance:
        ``"node_node"`` or ``"node_segment"``.
    band, window:
        Candidate radius D + band and partner window (see :func:`find_pairs`); the trust
        region is band/(2√3) per coordinate.
    effects:
        The scene's effects (terms of :mod:`claspopt.clasp.nlp_terms`).
    max_rounds, tol, lam0, mu_init:
        Round limit, IPOPT tolerance, multipliers to warm-start from, initial barrier.
    ipopt_extra:
        Further IPOPT options (the corner rounds of :mod:`claspopt.clasp.nlp_adapt` pass
        ``obj_scaling_factor``).

    Returns
    -------
    Level
        Converged, or with ``settled = False`` the iterate of the last round if the rounds
        did not settle within ``max_rounds``.

    Raises
    ------
    SolverError
        If IPOPT fails.
    """
    x = np.asarray(x0, float).copy()
    trust = band / (2 * np.sqrt(3.0))
    prev: dict | None = lam0
    build_t = solve_t = 0.0
    iters = 0
    stats = []
    extra = np.zeros((0, 2), int)
    drop: tuple[set, set] = (set(), set())
    h = max(layout.hA, layout.hB)  # the all-pairs check looks within D + h
    for rnd in range(1, max_rounds + 1):
        rA, rB = layout.positions(x)
        pairs = find_pairs(rA, rB, distance, 1.0 + band, window, extra, drop,
                           halves3d=layout.variant == "3d")
        # IPOPT's barrier parameter stops at max(tol/10, mu_min): mu_min below that floor
        ipopt = {"tol": tol, "mu_min": tol / 100,
                 **(warm_start_options(1e-6) if prev is not None else
                    {"mu_init": mu_init} if mu_init else {}), **(ipopt_extra or {})}
        built = build(layout, nlp_terms(layout, loads, pairs, effects), centre=x, trust=trust,
                      ipopt=ipopt)
        build_t += built.build_time_s
        args = {"x0": x, "lbx": built.lbx, "ubx": built.ubx, "lbg": built.lbg,
                "ubg": built.ubg}
        if prev is not None:
            args["lam_g0"] = _map_duals(prev, built, pairs)
            args["lam_x0"] = np.zeros(layout.nx)
        sol, st = solve_checked(built.solver, args, f"clasp nlp round {rnd}")
        solve_t += st["solve_time_s"]
        iters += st["iterations"]
        stats.append({**st, "pairs": pairs.count, "build_time_s": built.build_time_s})
        x_new = sol["x"]
        free = built.lbx < built.ubx
        active = np.any(free & ((x_new <= built.lbx + 1e-7 * trust)
                                | (x_new >= built.ubx - 1e-7 * trust)) & np.isfinite(built.lbx))
        x = x_new
        prev = {"keys": pairs.keys(), "lam_g": sol["lam_g"], "rows": built.rows}
        rA, rB = layout.positions(x)
        bad = violations(rA, rB, distance, h)
        extra = np.unique(np.concatenate([extra, bad]), axis=0)
        left = _left_segment(pairs, built, sol["lam_g"], rA, rB, drop)
        settled = not active and not len(bad) and not left
        if settled or rnd == max_rounds:
            break
    return Level(layout, x, sol["lam_g"], sol["lam_x"], pairs, built, rnd, iters, build_t,
                 solve_t, stats, settled)


def _left_segment(pairs: Pairs, built: Built, lam_g: np.ndarray, rA, rB, drop) -> bool:
    """Record active node-line pairs whose projection has left the segment; True if any."""
    if pairs.curve:  # clamped feet: every curve row is valid, none leaves its segment
        return False
    c = lam_g[built.rows["contact"]]
    k0 = len(pairs.nn)
    found = False
    for side, arr, rp, rq in ((0, pairs.a_on_b, rA, rB), (1, pairs.b_on_a, rB, rA)):
        if len(arr):
            t = projection(arr, rp, rq)
            lam = c[k0:k0 + len(arr)]
            out = (np.abs(lam) > 1e-9) & ((t < -SLACK) | (t > 1 + SLACK))
            for p in arr[out].tolist():
                drop[side].add(tuple(p))
                found = True
        k0 += len(arr)
    return found


def _map_duals(prev: dict, built: Built, pairs: Pairs) -> np.ndarray:
    """Carry the multipliers of the previous round over to the rows of the new one."""
    lam = np.zeros(len(built.lbg))
    for name, sl in built.rows.items():
        if name != "contact" and name in prev["rows"]:
            old = prev["lam_g"][prev["rows"][name]]
            if len(old) == sl.stop - sl.start:
                lam[sl] = old
    old_c = dict(zip(prev["keys"], prev["lam_g"][prev["rows"]["contact"]], strict=True))
    c = built.rows["contact"]
    lam[c] = [old_c.get(k, 0.0) for k in pairs.keys()]
    return lam


def refine(level: Level, layout: Layout2D | Layout3D) -> np.ndarray:
    """Initial point on ``layout`` from a coarser solution: directions interpolated in s."""
    old = level.layout
    rA, rB = old.positions(level.x)
    if old.variant == "planar":
        new = []
        for r, so, sn, seg, plane in ((rA, old.sA, layout.sA, layout.segA, 1),
                                      (rB, old.sB, layout.sB, layout.segB, 2)):
            d = np.diff(r, axis=0)
            ang = np.unwrap(np.arctan2(d[:, plane], d[:, 0]))
            s_old, s_new = (so[1:] + so[:-1]) / 2, (sn[1:] + sn[:-1]) / 2
            new.append(_positions(r[0], np.interp(s_new, s_old, ang), seg, plane))
        return layout.from_positions(*new)
    new = []
    for r, h_old, h_new, n_new in ((rA, old.hA, layout.hA, layout.nA),
                                   (rB, old.hB, layout.hB, layout.nB)):
        t = np.diff(r, axis=0) / h_old
        n_old = len(t) // 2
        s_old = h_old * (np.arange(2 * n_old) - n_old + 0.5)
        s_new = h_new * (np.arange(2 * n_new) - n_new + 0.5)
        tn = np.stack([np.interp(s_new, s_old, t[:, k]) for k in range(3)], 1)
        tn /= np.linalg.norm(tn, axis=1, keepdims=True)
        mid = r[n_old]
        out = np.zeros((2 * n_new + 1, 3))
        out[n_new + 1:] = np.cumsum(h_new * tn[n_new:], 0)
        out[:n_new] = -np.cumsum(h_new * tn[:n_new][::-1], 0)[::-1]
        new.append(out + mid)
    return layout.from_positions(*new)

