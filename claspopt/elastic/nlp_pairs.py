"""Windowed contact pairs of method ``nlp`` (NUMERICS.md: all pairs grow as N^2).

Per node of one rod, the pairs are the segments of the other rod in a band of ``band``
segments either side of every local minimum of the node-to-segment distance whose gap is
below ``cutoff`` (a node far from the other rod gets none). The pairs are read off a state
with NumPy; after a solve the required pairs are read again and the problem is re-built and
re-solved if one is missing (an active-set loop whose sets only grow within a solve).
The check :func:`worst_gap` looks at every node against every segment of the whole rods.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .nlp_curve import sample_curve
from .terms import point_segment

__all__ = ["Pairs", "select_pairs", "distance_table", "worst_gap", "worst_curve_gap"]


@dataclass(frozen=True)
class Pairs:
    """Contact pairs: ``a_nodes`` (node of A, segment of B), ``b_nodes`` (node of B,
    segment of A), ``nodes`` (node of A, node of B; the compliant pair energy)."""

    a_nodes: tuple[tuple[int, int], ...] = ()
    b_nodes: tuple[tuple[int, int], ...] = ()
    nodes: tuple[tuple[int, int], ...] = ()

    def union(self, other: Pairs) -> Pairs:
        """The pairs of both sets (sorted)."""
        return Pairs(*(tuple(sorted(set(a) | set(b))) for a, b in
                       zip((self.a_nodes, self.b_nodes, self.nodes),
                           (other.a_nodes, other.b_nodes, other.nodes), strict=True)))

    def covers(self, other: Pairs) -> bool:
        """Whether every pair of ``other`` is in this set."""
        return (set(other.a_nodes) <= set(self.a_nodes)
                and set(other.b_nodes) <= set(self.b_nodes)
                and set(other.nodes) <= set(self.nodes))

    @property
    def size(self) -> int:
        """Total number of pairs."""
        return len(self.a_nodes) + len(self.b_nodes) + len(self.nodes)


def distance_table(p: dict[str, np.ndarray], q: dict[str, np.ndarray],
                   n_p: int | None = None, n_q: int | None = None
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Centreline distance of the first ``n_p + 1`` nodes of rod ``p`` to the first ``n_q``
    segments of rod ``q`` (rods in orthogonal planes, ``u``/``z`` arrays), and the
    projection parameters."""
    pu, pz = p["u"][:None if n_p is None else n_p + 1], p["z"][:None if n_p is None
                                                              else n_p + 1]
    m = len(q["u"]) - 1 if n_q is None else n_q
    qu, qz = q["u"][:m + 1], q["z"][:m + 1]
    d2, t = point_segment(0.0, pz[:, None], qu[None, :-1], qz[None, :-1], qu[None, 1:],
                          qz[None, 1:])
    return np.sqrt(pu[:, None] ** 2 + d2), t


def _bands(d: np.ndarray, gap_of: np.ndarray, cutoff: float, band: int
           ) -> list[tuple[int, int]]:
    """Pairs (row, column) in bands about the rows' local minima with a small gap."""
    out: set[tuple[int, int]] = set()
    m = d.shape[1]
    for i in range(d.shape[0]):
        row, gap = d[i], gap_of[i]
        left = np.concatenate([[np.inf], row[:-1]])
        right = np.concatenate([row[1:], [np.inf]])
        minima = np.nonzero((row <= left) & (row <= right) & (gap < cutoff))[0]
        for j in minima:
            out.update((i, k) for k in range(max(0, j - band), min(m, j + band + 1)))
    return sorted(out)


def select_pairs(state: dict[str, Any], windows: tuple[int, int], compliant: bool,
                 diam: tuple[Any, Any] = (None, None), cutoff: float = 0.5,
                 band: int = 4) -> Pairs:
    """The pairs a state needs (module docstring); ``windows`` are the numbers of window
    segments of A and B, ``diam`` optional local diameters at A's and B's nodes."""
    a, b = state["A"], state["B"]
    nA, nB = windows
    if compliant:
        dA = 1.0 if diam[0] is None else diam[0][:nA + 1, None]
        dB = 1.0 if diam[1] is None else diam[1][None, :nB + 1]
        d = np.sqrt(a["u"][:nA + 1, None] ** 2 + b["u"][None, :nB + 1] ** 2
                    + (a["z"][:nA + 1, None] - b["z"][None, :nB + 1]) ** 2)
        i, j = np.nonzero(d - (dA + dB) / 2 < cutoff)
        nodes = tuple(zip(i.tolist(), j.tolist(), strict=True))
    else:
        nodes = ()
    dab, _ = distance_table(a, b, nA, nB)
    dba, _ = distance_table(b, a, nB, nA)
    return Pairs(a_nodes=tuple(_bands(dab, dab.min(axis=1) - 1.0, cutoff, band)),
                 b_nodes=tuple(_bands(dba, dba.min(axis=1) - 1.0, cutoff, band)),
                 nodes=nodes)


def worst_gap(state: dict[str, Any], diam: tuple[Any, Any] = (None, None),
              refine: int = 1) -> dict[str, Any]:
    """Smallest node-to-segment gap of the whole rods in both directions (``refine`` > 1
    resamples every segment by that many points first: the dense check), with where; the
    contact distance is the mean of the two local diameters (``diam`` at the nodes)."""
    out: dict[str, Any] = {"gap": np.inf}
    for k, (name, p, q) in enumerate((("A", state["A"], state["B"]),
                                      ("B", state["B"], state["A"]))):
        d, _ = distance_table(_resample(p, refine), q)
        dc: Any = 1.0
        if diam[0] is not None:
            dp = _resample_v(np.asarray(diam[k]), refine)
            dq = np.asarray(diam[1 - k])
            dc = 0.5 * (dp[:, None] + 0.5 * (dq[None, :-1] + dq[None, 1:]))
        gap = d - dc
        ij = np.unravel_index(int(np.argmin(gap)), gap.shape)
        if gap[ij] < out["gap"]:
            out = {"gap": float(gap[ij]), "rod": name, "node": int(ij[0]) / refine,
                   "segment": int(ij[1])}
    return out


def worst_curve_gap(state: dict[str, Any], diam: tuple[Any, Any] = (None, None),
                    refine: int = 8) -> dict[str, Any]:
    """Smallest gap between the rods' C^1 curves (:mod:`claspopt.elastic.nlp_curve`, the
    curves the hard contact rows act on), both sampled ``refine`` times per segment: each
    rod's samples against the other's sampled polyline (whose sagitta, ``kappa (h/refine)^2
    / 8``, is below 1e-5 D at h = 0.1 D), with where (``node``: fractional node index)."""
    out: dict[str, Any] = {"gap": np.inf}
    dense = {}
    for name in ("A", "B"):
        u, z, at = sample_curve(np.asarray(state[name]["u"]), np.asarray(state[name]["z"]),
                                refine)
        dense[name] = ({"u": u, "z": z}, at)
    for k, (name, other) in enumerate((("A", "B"), ("B", "A"))):
        (p, at_p), (q, at_q) = dense[name], dense[other]
        d, _ = distance_table(p, q)
        dc: Any = 1.0
        if diam[0] is not None:
            dp = np.interp(at_p, np.arange(len(diam[k])), np.asarray(diam[k]))
            dq = np.interp(at_q, np.arange(len(diam[1 - k])), np.asarray(diam[1 - k]))
            dc = 0.5 * (dp[:, None] + 0.5 * (dq[None, :-1] + dq[None, 1:]))
        gap = d - dc
        ij = np.unravel_index(int(np.argmin(gap)), gap.shape)
        if gap[ij] < out["gap"]:
            out = {"gap": float(gap[ij]), "rod": name, "node": float(at_p[ij[0]]),
                   "segment": int(at_q[ij[1]])}
    return out


def _resample(p: dict[str, np.ndarray], refine: int) -> dict[str, np.ndarray]:
    return {"u": _resample_v(p["u"], refine), "z": _resample_v(p["z"], refine)}


def _resample_v(v: np.ndarray, refine: int) -> np.ndarray:
    if refine <= 1:
        return np.asarray(v)
    t = np.arange(refine) / refine
    body = (v[:-1, None] * (1 - t) + v[1:, None] * t).ravel()
    return np.concatenate([body, v[-1:]])
