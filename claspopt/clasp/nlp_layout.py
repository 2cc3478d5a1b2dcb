r"""Variables of the contact NLP: loads, candidate pairs, and the two layouts (D = 1, T_A = 1).

A layout says where each tube's lifted variables (node positions, segment directions) sit in
the NLP's vector x, converts to and from node positions, and gives a *symbolic view* of x
(:class:`PlanarTubes`, :class:`SpatialTubes`): the node coordinates and the kinematic
expressions the terms of :mod:`claspopt.clasp.nlp_terms` are made of. Each variant states its
own expressions in its own view, so the builder never branches on the variant.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import casadi as ca
import numpy as np

__all__ = ["Loads", "Pairs", "Row", "Layout2D", "Layout3D", "PlanarTubes", "SpatialTubes",
           "max_turning"]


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
    ``b_on_a`` (B node, A segment); each an integer array of shape (k, 2). ``curve``: the
    segment pairs are against sample points of the other tube's C^1 curve, a third column
    holding the sample (:mod:`claspopt.clasp.nlp_curve`), not the line of the segment."""

    nn: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), int))
    a_on_b: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), int))
    b_on_a: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), int))
    curve: bool = False

    @property
    def count(self) -> int:
        return len(self.nn) + len(self.a_on_b) + len(self.b_on_a)

    def keys(self) -> list[tuple[int, int, int]]:
        return [(k, *map(int, row)) for k, arr in enumerate((self.nn, self.a_on_b, self.b_on_a))
                for row in arr]


class Row(NamedTuple):
    """A block of constraint rows ``lo <= expr <= hi`` under its name."""

    name: str
    expr: object
    lo: object
    hi: object


def max_turning(h: float) -> float:
    """Largest turning angle at a node of a polygon of step h (D = 1) with radius ≥ 1/2."""
    return float(2 * np.arcsin(min(h, 1.0)))


def _slices(names: tuple[str, ...], sizes: list[int]) -> tuple[dict[str, slice], int]:
    off = np.concatenate([[0], np.cumsum(sizes)])
    return {k: slice(int(off[i]), int(off[i + 1])) for i, k in enumerate(names)}, int(off[-1])


def _steps(n: int, h) -> np.ndarray:
    """Segment lengths of a polygon of n segments: a scalar h (uniform) or n given lengths."""
    seg = np.array(np.broadcast_to(np.asarray(h, float), (n,)))
    if np.any(seg <= 0):
        raise ValueError(f"clasp nlp: segment lengths must be > 0, got min {seg.min():g}")
    return seg


class Layout2D:
    """Planar, two-fold symmetric half tubes: A+ (nodes 0..nA, node 0 = apex), B+ likewise.

    ``hA``, ``hB``: the segment length (uniform mesh) or the ``nA`` (``nB``) segment lengths
    from the apex (graded mesh, :mod:`claspopt.clasp.nlp_mesh`). Attributes ``segA``, ``segB``
    hold the lengths, ``sA``, ``sB`` the nodes' arc lengths from the apex, and ``hA``, ``hB``
    the largest segment (the mesh size h).
    """

    variant = "planar"
    #: the variable blocks, as ``(name, kind)`` pairs, in the order of x
    variables = (("xA", "node"), ("yA", "node"), ("pA", "segment"),
                 ("xB", "node"), ("zB", "node"), ("pB", "segment"))

    def __init__(self, nA: int, nB: int, hA, hB):
        self.nA, self.nB = nA, nB
        self.segA, self.segB = _steps(nA, hA), _steps(nB, hB)
        self.hA, self.hB = float(self.segA.max()), float(self.segB.max())
        self.sA = np.concatenate([[0.0], np.cumsum(self.segA)])
        self.sB = np.concatenate([[0.0], np.cumsum(self.segB)])
        sizes = [nA + 1, nA + 1, nA, nB + 1, nB + 1, nB]
        self.sl, self.nx = _slices(tuple(k for k, _ in self.variables), sizes)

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

    def symbolic(self, X: ca.SX) -> PlanarTubes:
        """The symbolic view of the variables ``X``."""
        return PlanarTubes(self, X)


class Layout3D:
    """Full tubes in R³: nodes 0..2n, middle node n; unit tangents per segment."""

    variant = "3d"
    #: the variable blocks, as ``(name, kind)`` pairs, in the order of x
    variables = (("rA", "node"), ("tA", "segment"), ("rB", "node"), ("tB", "segment"))

    def __init__(self, nA: int, nB: int, hA: float, hB: float):
        self.nA, self.nB, self.hA, self.hB = nA, nB, float(hA), float(hB)
        self.segA, self.segB = _steps(2 * nA, hA), _steps(2 * nB, hB)
        sizes = [3 * (2 * nA + 1), 3 * 2 * nA, 3 * (2 * nB + 1), 3 * 2 * nB]
        self.sl, self.nx = _slices(tuple(k for k, _ in self.variables), sizes)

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

    def symbolic(self, X: ca.SX) -> SpatialTubes:
        """The symbolic view of the variables ``X``."""
        return SpatialTubes(self, X)


class PlanarTubes:
    """Symbolic half tubes of a :class:`Layout2D`: A+ in x-y with tangent angles φA, B+ in x-z.

    Attributes ``nodes_A``, ``nodes_B`` (node coordinate triples), ``coords`` (the slices of x
    that are node coordinates, for the trust region) and the expressions below.
    """

    def __init__(self, layout: Layout2D, X: ca.SX):
        s = self.sl = layout.sl
        self.layout = layout
        self.xA, self.yA, self.pA = X[s["xA"]], X[s["yA"]], X[s["pA"]]
        self.xB, self.zB, self.pB = X[s["xB"]], X[s["zB"]], X[s["pB"]]
        self.nodes_A = (self.xA, self.yA, ca.SX.zeros(layout.nA + 1))
        self.nodes_B = (self.xB, ca.SX.zeros(layout.nB + 1), self.zB)
        self.coords = [s["xA"], s["yA"], s["xB"], s["zB"]]

    def inextensibility(self) -> list[Row]:
        """Links node k+1 = node k + h (cos φ, sin φ) of both tubes."""
        xA, yA, pA, xB, zB, pB = self.xA, self.yA, self.pA, self.xB, self.zB, self.pB
        hA, hB = ca.DM(self.layout.segA), ca.DM(self.layout.segB)
        links = ca.vertcat(xA[1:] - xA[:-1] - hA * ca.cos(pA), yA[1:] - yA[:-1] - hA * ca.sin(pA),
                           xB[1:] - xB[:-1] - hB * ca.cos(pB), zB[1:] - zB[:-1] - hB * ca.sin(pB))
        return [Row("links", links, 0.0, 0.0)]

    def pin(self) -> ca.SX:
        """B's apex at x = 0: the translation along x (the only one the symmetry leaves)."""
        return self.xB[0]

    def fixed(self) -> list[int]:
        """Variables fixed to zero by the mirror symmetry: the apices lie on the axis."""
        return [self.sl["yA"].start, self.sl["zB"].start]

    def load_potential(self, loads: Loads) -> ca.SX:
        """Π = −d_A·r_A,end − T_B d_B·r_B,end of the + halves (the − halves mirror it)."""
        nA, nB = self.layout.nA, self.layout.nB
        dA, dB = loads.dir_A(), loads.dir_B()
        return (-(dA[0] * self.xA[nA] + dA[1] * self.yA[nA])
                - loads.tension_B * (dB[0] * self.xB[nB] + dB[2] * self.zB[nB]))

    def turning(self, alpha: float | None = None) -> tuple[ca.SX, np.ndarray, np.ndarray]:
        """Turning angles at the apices (mirror included) and interior nodes, in ±alpha.

        Without ``alpha`` each node's bound is :func:`max_turning` of the shorter of its two
        segments (the circle through three nodes at unequal spacings a ≤ b has a radius ≥ that
        of spacing a, so the bound is conservative on a graded mesh).
        """
        pA, pB = self.pA, self.pB
        turn = ca.vertcat(2 * pA[0] - np.pi, pA[1:] - pA[:-1], np.pi - 2 * pB[0], pB[:-1] - pB[1:])
        if alpha is not None:
            return turn, -alpha, alpha
        bound = np.array([max_turning(h) for h in np.concatenate(
            [[self.layout.segA[0]], np.minimum(self.layout.segA[1:], self.layout.segA[:-1]),
             [self.layout.segB[0]], np.minimum(self.layout.segB[1:], self.layout.segB[:-1])])])
        return turn, -bound, bound


class SpatialTubes:
    """Symbolic full tubes of a :class:`Layout3D`: node rows r (n, 3), unit tangents t."""

    def __init__(self, layout: Layout3D, X: ca.SX):
        s, nA, nB = layout.sl, layout.nA, layout.nB
        self.layout = layout
        self.rA = ca.reshape(X[s["rA"]], 3, 2 * nA + 1).T
        self.tA = ca.reshape(X[s["tA"]], 3, 2 * nA).T
        self.rB = ca.reshape(X[s["rB"]], 3, 2 * nB + 1).T
        self.tB = ca.reshape(X[s["tB"]], 3, 2 * nB).T
        self.nodes_A = tuple(self.rA[:, k] for k in range(3))
        self.nodes_B = tuple(self.rB[:, k] for k in range(3))
        self.coords = [s["rA"], s["rB"]]

    def inextensibility(self) -> list[Row]:
        """Links node k+1 = node k + h t_k, and |t_k|² = 1."""
        rA, tA, rB, tB = self.rA, self.tA, self.rB, self.tB
        hA, hB = self.layout.hA, self.layout.hB
        links = ca.vertcat(ca.vec(rA[1:, :] - rA[:-1, :] - hA * tA),
                           ca.vec(rB[1:, :] - rB[:-1, :] - hB * tB))
        return [Row("links", links, 0.0, 0.0),
                Row("unit", ca.vertcat(ca.sum2(tA**2), ca.sum2(tB**2)), 1.0, 1.0)]

    def pin(self) -> ca.SX:
        """Gauge: B's middle node at the origin, A's middle node on the x axis."""
        nA, nB, rA, rB = self.layout.nA, self.layout.nB, self.rA, self.rB
        return ca.vertcat(rB[nB, 0], rB[nB, 1], rB[nB, 2], rA[nA, 1], rA[nA, 2])

    def fixed(self) -> list[int]:
        """No variable is fixed: nothing of the symmetry is imposed."""
        return []

    def load_potential(self, loads: Loads) -> ca.SX:
        """Π = −Σ± d_A±·r_A,end± − T_B Σ± d_B±·r_B,end± over the four strand ends."""
        nA, nB, TB = self.layout.nA, self.layout.nB, loads.tension_B
        f = 0
        for sign, end in ((1.0, 2 * nA), (-1.0, 0)):
            f -= ca.dot(ca.DM(loads.dir_A(sign)), self.rA[end, :].T)
        for sign, end in ((1.0, 2 * nB), (-1.0, 0)):
            f -= TB * ca.dot(ca.DM(loads.dir_B(sign)), self.rB[end, :].T)
        return f

    def turning(self, alpha: float) -> tuple[ca.SX, float, float]:
        """Cosines of the turning angles at the interior nodes, t_k·t_{k+1} ≥ cos alpha."""
        tA, tB = self.tA, self.tB
        turn = ca.vertcat(ca.sum2(tA[1:, :] * tA[:-1, :]), ca.sum2(tB[1:, :] * tB[:-1, :]))
        return turn, float(np.cos(alpha)), np.inf
