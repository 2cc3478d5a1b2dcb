r"""Symbolic contact NLP of the ideal clasp (CasADi SX, exact derivatives).

Lengths are in units of D and forces in units of T_A inside this module.

Each tube is an inextensible polygon of segment length h with *lifted* variables: node positions
and segment directions, linked by equality constraints (sparse Jacobian and Hessian). The
end loads are dead loads, so the potential energy is linear in the end positions,

.. math:: \Pi = -T_A\,\mathbf d_A^\pm\cdot\mathbf r_A^{\rm end,\pm} - T_B\,\mathbf d_B^\pm\cdot
          \mathbf r_B^{\rm end,\pm},

with the strand directions fixed by the opening angles, ``d_A = (-cos θA/2, ±sin θA/2, 0)``,
``d_B = (cos θB/2, 0, ±sin θB/2)`` and ``T_B = T_A cos(θA/2)/cos(θB/2)`` (zero net load, so the
translation pin carries no force at equilibrium). Non-penetration is imposed on a list of
candidate pairs (``distance ** 2 >= 1``), one of

``node_node``
    |r_A,i − r_B,j| ≥ D between nodes (under-constrains: the polygons may overlap between nodes);
``node_segment``
    distance from every node to the segments of the other tube ≥ D (over-constrains: the chords
    of a polygon lie on the concave side of the curve, where the contact is).

Two variants:

``planar`` (``Layout2D``)
    the semi-inverse problem of SI Sec. 4.D: one half of each tube in its own plane (A in x-y, B
    in x-z), the other half its mirror image. Variables per tube: x, y (or z) at the nodes and
    the tangent angle φ of each segment; the mirror chords give identical distances, so one
    constraint per pair covers all four copies.
``3d`` (``Layout3D``)
    both tubes in full, nodes in R³ and unit segment tangents (``|t|² = 1``), no planarity or
    symmetry imposed. Gauge: B's middle node at the origin (translation) and A's middle node on
    the x axis (the two zero-energy modes of a tube sliding along itself).

The ``thickness`` effect adds the discrete non-self-intersection condition: the circle through
three consecutive nodes has radius ``h / (2 sin(α/2)) ≥ D/2``, i.e. the turning angle α at a node
obeys ``α ≤ 2 arcsin(h/D)`` (linear in φ for ``planar``, ``t_k·t_{k+1} ≥ cos α`` for ``3d``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..numerics.ipopt import ipopt_options

__all__ = ["Loads", "Layout2D", "Layout3D", "Pairs", "build", "max_turning"]


@dataclass(frozen=True)
class Loads:
    """Strand directions and tension ratio (T_A = 1)."""

    theta_A: float
    theta_B: float

    @property
    def tension_B(self) -> float:
        return float(np.cos(self.theta_A / 2) / np.cos(self.theta_B / 2))

    def dir_A(self, sign: float = 1.0) -> np.ndarray:
        return np.array([-np.cos(self.theta_A / 2), sign * np.sin(self.theta_A / 2), 0.0])

    def dir_B(self, sign: float = 1.0) -> np.ndarray:
        return np.array([np.cos(self.theta_B / 2), 0.0, sign * np.sin(self.theta_B / 2)])


@dataclass
class Pairs:
    """Candidate contact pairs: ``nn`` (A node, B node), ``a_on_b`` (A node, B segment),
    ``b_on_a`` (B node, A segment); each an integer array of shape (k, 2)."""

    nn: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), int))
    a_on_b: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), int))
    b_on_a: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), int))

    @property
    def count(self) -> int:
        return len(self.nn) + len(self.a_on_b) + len(self.b_on_a)

    def keys(self) -> list[tuple[int, int, int]]:
        return [(k, int(i), int(j)) for k, arr in enumerate((self.nn, self.a_on_b, self.b_on_a))
                for i, j in arr]


def max_turning(h: float) -> float:
    """Largest turning angle at a node of a polygon of step h (D = 1) with radius ≥ 1/2."""
    return float(2 * np.arcsin(min(h, 1.0)))


class Layout2D:
    """Planar, two-fold symmetric half tubes: A+ (nodes 0..nA, node 0 = apex), B+ likewise."""

    variant = "planar"

    def __init__(self, nA: int, nB: int, hA: float, hB: float):
        self.nA, self.nB, self.hA, self.hB = nA, nB, hA, hB
        sizes = [nA + 1, nA + 1, nA, nB + 1, nB + 1, nB]
        off = np.concatenate([[0], np.cumsum(sizes)])
        self.sl = {k: slice(int(off[i]), int(off[i + 1]))
                   for i, k in enumerate(("xA", "yA", "pA", "xB", "zB", "pB"))}
        self.nx = int(off[-1])

    def positions(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Node positions (n+1, 3) of A+ and B+."""
        s = self.sl
        rA = np.stack([x[s["xA"]], x[s["yA"]], 0 * x[s["xA"]]], 1)
        rB = np.stack([x[s["xB"]], 0 * x[s["xB"]], x[s["zB"]]], 1)
        return rA, rB

    def from_positions(self, rA: np.ndarray, rB: np.ndarray) -> np.ndarray:
        x = np.zeros(self.nx)
        s = self.sl
        x[s["xA"]], x[s["yA"]] = rA[:, 0], rA[:, 1]
        x[s["xB"]], x[s["zB"]] = rB[:, 0], rB[:, 2]
        dA, dB = np.diff(rA, axis=0), np.diff(rB, axis=0)
        x[s["pA"]] = np.unwrap(np.arctan2(dA[:, 1], dA[:, 0]))
        x[s["pB"]] = np.unwrap(np.arctan2(dB[:, 2], dB[:, 0]))
        return x


class Layout3D:
    """Full tubes in R³: nodes 0..2n, middle node n; unit tangents per segment."""

    variant = "3d"

    def __init__(self, nA: int, nB: int, hA: float, hB: float):
        self.nA, self.nB, self.hA, self.hB = nA, nB, hA, hB
        sizes = [3 * (2 * nA + 1), 3 * 2 * nA, 3 * (2 * nB + 1), 3 * 2 * nB]
        off = np.concatenate([[0], np.cumsum(sizes)])
        self.sl = {k: slice(int(off[i]), int(off[i + 1]))
                   for i, k in enumerate(("rA", "tA", "rB", "tB"))}
        self.nx = int(off[-1])

    def positions(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return x[self.sl["rA"]].reshape(-1, 3), x[self.sl["rB"]].reshape(-1, 3)

    def from_positions(self, rA: np.ndarray, rB: np.ndarray) -> np.ndarray:
        x = np.zeros(self.nx)
        x[self.sl["rA"]] = rA.ravel()
        x[self.sl["rB"]] = rB.ravel()
        for r, key in ((rA, "tA"), (rB, "tB")):
            d = np.diff(r, axis=0)
            x[self.sl[key]] = (d / np.linalg.norm(d, axis=1, keepdims=True)).ravel()
        return x


def _dot(u, v):
    return sum(a * b for a, b in zip(u, v, strict=True))


def _d2_node_segment(p, a, b, h2: float):
    """Squared distance from points p to the lines through segments [a, b] (vectorised).

    ``|w|² − (w·e)²/h²`` with ``w = p − a``, ``e = b − a`` and ``|e| = h``: a polynomial, so the
    NLP stays smooth. It equals the distance to the segment while the projection is interior;
    :func:`~claspopt.clasp.nlp_solver.find_pairs` keeps only such pairs and the active-set loop
    drops any active pair whose projection has left the segment.
    """
    w = [pi - ai for pi, ai in zip(p, a, strict=True)]
    e = [bi - ai for bi, ai in zip(b, a, strict=True)]
    return _dot(w, w) - _dot(w, e) ** 2 / h2


def _contact_rows(pA, pB, pairs: Pairs, hA: float, hB: float, nA: int, nB: int):
    """Contact expressions (squared distances) for the candidate pairs.

    ``pA``/``pB`` are tuples of three SX column vectors (node coordinates). Segment k joins
    nodes k and k+1.
    """
    rows = []
    if len(pairs.nn):  # node-node rows (also used by node_segment at the vertices)
        i, j = pairs.nn[:, 0].tolist(), pairs.nn[:, 1].tolist()
        rows.append(sum((pA[k][i] - pB[k][j]) ** 2 for k in range(3)))
    if len(pairs.a_on_b):
        i, j = pairs.a_on_b[:, 0].tolist(), pairs.a_on_b[:, 1].tolist()
        j1 = (pairs.a_on_b[:, 1] + 1).tolist()
        rows.append(_d2_node_segment([c[i] for c in pA], [c[j] for c in pB],
                                     [c[j1] for c in pB], hB**2))
    if len(pairs.b_on_a):
        j, i = pairs.b_on_a[:, 0].tolist(), pairs.b_on_a[:, 1].tolist()
        i1 = (pairs.b_on_a[:, 1] + 1).tolist()
        rows.append(_d2_node_segment([c[j] for c in pB], [c[i] for c in pA],
                                     [c[i1] for c in pA], hA**2))
    return ca.vertcat(*rows) if rows else ca.SX(0, 1)


@dataclass
class Built:
    """A compiled NLP with its bounds and row bookkeeping."""

    solver: ca.Function
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    rows: dict[str, slice]
    grad_lag: ca.Function
    contact: ca.Function
    thickness: ca.Function | None = None
    build_time_s: float = 0.0


def build(layout: Layout2D | Layout3D, loads: Loads, pairs: Pairs, *, thickness: bool,
          centre: np.ndarray | None = None, trust: float = np.inf,
          ipopt: dict | None = None) -> Built:
    """Build the NLP for ``layout`` with the candidate ``pairs`` (CasADi SX, IPOPT).

    Parameters
    ----------
    layout:
        Variable layout (:class:`Layout2D` or :class:`Layout3D`).
    loads:
        Strand directions and tension ratio.
    pairs:
        Candidate contact pairs; one row ``distance² ≥ 1`` each.
    thickness:
        Add the turning-angle rows of the effect ``thickness``; absent otherwise.
    centre, trust:
        Bound every node coordinate to ``centre ± trust`` (trust region of one round).
    ipopt:
        Extra IPOPT options for :func:`~claspopt.numerics.ipopt.ipopt_options`.

    Returns
    -------
    Built
        Solver, bounds and the row slices ``links``, (``unit``), ``pin``, ``contact``,
        (``thickness``).
    """
    import time

    t0 = time.perf_counter()
    X = ca.SX.sym("x", layout.nx)
    lbx, ubx = np.full(layout.nx, -np.inf), np.full(layout.nx, np.inf)
    g, lb, ub, rows = [], [], [], {}
    nA, nB, hA, hB = layout.nA, layout.nB, layout.hA, layout.hB

    def add(name, expr, lo, hi):
        start = sum(int(e.numel()) for e in g)
        g.append(expr)
        n = int(expr.numel())
        lb.append(np.broadcast_to(lo, n))
        ub.append(np.broadcast_to(hi, n))
        rows[name] = slice(start, start + n)

    TB = loads.tension_B
    alpha = max_turning(min(hA, hB))
    if layout.variant == "planar":
        s = layout.sl
        xA, yA, pA = X[s["xA"]], X[s["yA"]], X[s["pA"]]
        xB, zB, pB = X[s["xB"]], X[s["zB"]], X[s["pB"]]
        links = ca.vertcat(xA[1:] - xA[:-1] - hA * ca.cos(pA), yA[1:] - yA[:-1] - hA * ca.sin(pA),
                           xB[1:] - xB[:-1] - hB * ca.cos(pB), zB[1:] - zB[:-1] - hB * ca.sin(pB))
        add("links", links, 0.0, 0.0)
        add("pin", xB[0], 0.0, 0.0)
        lbx[s["yA"].start] = ubx[s["yA"].start] = 0.0  # mirror symmetry: apices on the axis
        lbx[s["zB"].start] = ubx[s["zB"].start] = 0.0
        dA, dB = loads.dir_A(), loads.dir_B()
        f = -(dA[0] * xA[nA] + dA[1] * yA[nA]) - TB * (dB[0] * xB[nB] + dB[2] * zB[nB])
        zero_A, zero_B = ca.SX.zeros(nA + 1), ca.SX.zeros(nB + 1)
        cA, cB = (xA, yA, zero_A), (xB, zero_B, zB)
        add("contact", _contact_rows(cA, cB, pairs, hA, hB, nA, nB), 1.0, np.inf)
        if thickness:
            turn = ca.vertcat(2 * pA[0] - np.pi, pA[1:] - pA[:-1],
                              np.pi - 2 * pB[0], pB[:-1] - pB[1:])
            add("thickness", turn, -alpha, alpha)
        coords = [s["xA"], s["yA"], s["xB"], s["zB"]]
    else:
        s = layout.sl
        rA = ca.reshape(X[s["rA"]], 3, 2 * nA + 1).T
        tA = ca.reshape(X[s["tA"]], 3, 2 * nA).T
        rB = ca.reshape(X[s["rB"]], 3, 2 * nB + 1).T
        tB = ca.reshape(X[s["tB"]], 3, 2 * nB).T
        add("links", ca.vertcat(ca.vec(rA[1:, :] - rA[:-1, :] - hA * tA),
                                ca.vec(rB[1:, :] - rB[:-1, :] - hB * tB)), 0.0, 0.0)
        add("unit", ca.vertcat(ca.sum2(tA**2), ca.sum2(tB**2)), 1.0, 1.0)
        add("pin", ca.vertcat(rB[nB, 0], rB[nB, 1], rB[nB, 2], rA[nA, 1], rA[nA, 2]), 0.0, 0.0)
        f = 0
        for sign, end in ((1.0, 2 * nA), (-1.0, 0)):
            f -= ca.dot(ca.DM(loads.dir_A(sign)), rA[end, :].T)
        for sign, end in ((1.0, 2 * nB), (-1.0, 0)):
            f -= TB * ca.dot(ca.DM(loads.dir_B(sign)), rB[end, :].T)
        cA = tuple(rA[:, k] for k in range(3))
        cB = tuple(rB[:, k] for k in range(3))
        add("contact", _contact_rows(cA, cB, pairs, hA, hB, 2 * nA, 2 * nB), 1.0, np.inf)
        if thickness:
            turn = ca.vertcat(ca.sum2(tA[1:, :] * tA[:-1, :]), ca.sum2(tB[1:, :] * tB[:-1, :]))
            add("thickness", turn, np.cos(alpha), np.inf)
        coords = [s["rA"], s["rB"]]
    if centre is not None and np.isfinite(trust):
        for sl in coords:
            lo, hi = centre[sl] - trust, centre[sl] + trust
            fixed = lbx[sl] == ubx[sl]
            lbx[sl] = np.where(fixed, lbx[sl], lo)
            ubx[sl] = np.where(fixed, ubx[sl], hi)
    G = ca.vertcat(*g)
    opts = ipopt_options(**(ipopt or {}))
    solver = ca.nlpsol("clasp_nlp", "ipopt", {"x": X, "f": f, "g": G}, opts)
    lam = ca.SX.sym("lam", G.numel())
    lag = f + ca.dot(lam, G)
    grad_lag = ca.Function("grad_lag", [X, lam], [ca.gradient(lag, X)])
    contact = ca.Function("contact", [X], [G[rows["contact"]]])
    thick = None
    if "thickness" in rows:  # slack to the nearer bound, >= 0 when feasible
        gt = G[rows["thickness"]]
        lo, hi = np.concatenate(lb)[rows["thickness"]], np.concatenate(ub)[rows["thickness"]]
        slack = gt - lo if np.all(np.isinf(hi)) else ca.fmin(gt - lo, hi - gt)
        thick = ca.Function("thickness_slack", [X], [slack])
    return Built(solver, lbx, ubx, np.concatenate(lb), np.concatenate(ub), rows, grad_lag,
                 contact, thick, time.perf_counter() - t0)
