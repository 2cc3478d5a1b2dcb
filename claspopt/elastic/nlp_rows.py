"""The contact rows of method ``nlp`` as row families (:mod:`claspopt.numerics.rowwise`).

Every node-to-segment row of :class:`~claspopt.elastic.nlp_model.ElasticNLP` depends on a few
variables only: the node (``u_p, z_p``) of rod p, the nodes of rod q that define segment ``j``
and its nodal tangents, and, with ``thinning``, the stretches that set the contact distance.
Each row is therefore ``fun(x[idx], p)`` with ``fun`` one of a handful of small SX functions
(built once per process, :func:`row_function`), and its gradient and Hessian are assembled
row by row. CasADi's own Hessian of the same rows (one SX graph, coloured) cost 0.7-3.8
million instructions per evaluation at configuration 3's pair sets, 40-60 ms per IPOPT
iteration and 5-10 s per build (elperf, issue 13).

Row kinds (the same expressions as
:func:`~claspopt.elastic.nlp_curve.apex_and_safeguard_rows` and the polyline row, evaluated
on a local piece of rod q):

``curve``
    an apex node (``i = 0``) against q's C^1 curve: no relaxation;
``safe``
    another node against q's polyline, relaxed by the segment's sagitta;
``poly``
    the plain polyline row (``smooth = False``: the cold-start twin; the safeguard rows of
    ``compliant_contact``).

The local piece (``where``) of the ``curve`` and ``safe`` rows carries the nodal tangents of
segment ``j``: ``mid`` (``1 <= j <= n_q - 2``) the nodes ``j - 1 .. j + 2`` (both tangents
interior bisectors), ``first`` (``j = 0``) the nodes ``0 .. 2`` (the mirror tangent at q's
apex), ``last`` (``j = n_q - 1``) the nodes ``n_q - 2 .. n_q`` (the last chord's tangent at the
clamp). A ``poly`` row needs the segment's two nodes only.

Contact distance ``dc``: ``scale`` without ``thinning``; with it ``scale`` times the mean of the
two local diameters, node ``i`` of p at the mean of its adjacent segments' stretches (the
first or the last one twice at the ends) and segment ``j`` of q at its own stretch.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from ..numerics.rowwise import RowFamily
from .contact_law import HERTZ_K
from .nlp_curve import apex_and_safeguard_rows, node_tangents, sagitta
from .terms import ElasticTerms, point_segment

__all__ = ["row_function", "row_layout", "row_indices", "families_of", "pair_families", "KINDS"]

KINDS = ("curve", "safe", "poly", "dist", "sag")
_LOCAL_J = {"first": 0, "mid": 1, "last": 1}
_CACHE: dict[tuple, ca.Function] = {}


def _q_nodes(kind: str, where: str) -> int:
    return 2 if kind in ("poly", "dist") else (4 if where == "mid" else 3)


def row_function(kind: str, where: str, scale: float, terms: ElasticTerms,
                 n_params: int) -> ca.Function:
    """The SX function ``(a, p) -> d - dc (+ relax)`` of one row (module docstring);
    ``a = (u_p, z_p, u_q[nodes], z_q[nodes] (, lam_p[i-1], lam_p[i], lam_q[j]))``."""
    thin = terms.has("thinning")
    key = (kind, where, float(scale), thin, n_params)
    if key in _CACHE:
        return _CACHE[key]
    m = _q_nodes(kind, where)
    p = ca.SX.sym("p", n_params)
    if kind == "sag":  # the relaxation of the safeguard rows: a term of segment j alone
        b = ca.SX.sym("b", 2 * m)
        qu, qz = b[:m], b[m:]
        val = sagitta(qu, qz, node_tangents(qu, qz, ca), np.array([_LOCAL_J[where]]), ca)
        _CACHE[key] = ca.Function(f"row_sag_{where}", [b, p], [val])
        return _CACHE[key]
    a = ca.SX.sym("a", 2 + 2 * m + (3 if thin else 0))
    qu, qz = a[2:2 + m], a[2 + m:2 + 2 * m]
    dc: Any = float(scale)
    if thin:
        lp0, lp1, lq = a[2 + 2 * m], a[3 + 2 * m], a[4 + 2 * m]
        dc = scale * (terms.diameter((lp0 + lp1) / 2) + terms.diameter(lq)) / 2
    if kind in ("poly", "dist"):
        d2, _ = point_segment(0.0, a[1], qu[0], qz[0], qu[1], qz[1], ca)
        val = ca.sqrt(a[0] ** 2 + d2) - dc
    else:
        # the node as the apex (curve) or as the second node of a two-node rod (safe)
        i_loc = 0 if kind == "curve" else 1
        pu = a[0] if kind == "curve" else ca.vertcat(0.0, a[0])
        pz = a[1] if kind == "curve" else ca.vertcat(0.0, a[1])
        d, relax = apex_and_safeguard_rows(pu, pz, qu, qz, np.array([i_loc]),
                                           np.array([_LOCAL_J[where]]), ca)
        val = d - dc + relax
    _CACHE[key] = ca.Function(f"row_{kind}_{where}", [a, p], [val])
    return _CACHE[key]


def row_layout(i: np.ndarray, j: np.ndarray, n_q: int, smooth: bool
               ) -> list[tuple[str, str, np.ndarray]]:
    """The rows (positions in ``i, j``) of each ``(kind, where)`` group, in a fixed order."""
    if n_q < 2:
        raise ValueError(f"n_q: a rod of {n_q} segment(s); the contact rows need >= 2")
    out = []
    if not smooth:
        return [("poly", "mid", np.arange(len(i)))]
    where_of = np.where(j == 0, 0, np.where(j == n_q - 1, 2, 1))
    for kind, is_kind in (("curve", i == 0), ("safe", i > 0)):
        for w, name in enumerate(("first", "mid", "last")):
            at = np.nonzero(is_kind & (where_of == w))[0]
            if at.size:
                out.append((kind, name, at))
    return out


def row_indices(kind: str, where: str, i: np.ndarray, j: np.ndarray, n_p: int, n_q: int,
                p_slices: Any, q_slices: Any, thinning: bool) -> np.ndarray:
    """``idx`` of the rows ``(i, j)`` of one group: decision-vector positions of ``a``."""
    m = _q_nodes(kind, where)
    if kind in ("poly", "dist"):
        base = j
    else:
        base = {"first": np.zeros_like(j), "mid": j - 1,
                "last": np.full_like(j, n_q - 2)}[where]
    nodes = base[:, None] + np.arange(m)[None, :]
    cols = [(p_slices.u.start + i)[:, None], (p_slices.z.start + i)[:, None],
            q_slices.u.start + nodes, q_slices.z.start + nodes]
    if thinning:
        sp, sq = p_slices.seg["stretch"].start, q_slices.seg["stretch"].start
        cols += [(sp + np.maximum(i - 1, 0))[:, None], (sp + np.minimum(i, n_p - 1))[:, None],
                 (sq + j)[:, None]]
    return np.hstack(cols).astype(np.int64)


def families_of(kind: str, where: str, i: np.ndarray, j: np.ndarray, positions: np.ndarray,
                n: tuple[int, int], slices: tuple[Any, Any], scale: float,
                terms: ElasticTerms, n_params: int) -> list[RowFamily]:
    """The row families whose terms sum to the rows ``(i, j)`` of one group at ``positions``
    of ``g`` (``n``, ``slices``: segments and variable slices of rods p and q). A ``safe``
    row is its polyline distance (one evaluation per row) plus the sagitta of its segment
    (one evaluation per segment, shared by every node against it): the same sum
    ``(d - dc) + relax``, with the sagitta's Hessian evaluated once per segment."""
    thin = terms.has("thinning")
    args = (i, j, n[0], n[1], slices[0], slices[1], thin)
    if kind != "safe":
        return [RowFamily(row_function(kind, where, scale, terms, n_params),
                          row_indices(kind, where, *args), positions)]
    dist = RowFamily(row_function("dist", where, scale, terms, n_params),
                     row_indices("dist", where, *args), positions)
    segs, of = np.unique(j, return_inverse=True)
    nodes = row_indices("curve", where, np.zeros_like(segs), segs, n[0], n[1], slices[0],
                        slices[1], False)[:, 2:]
    sag = RowFamily(row_function("sag", where, scale, terms, n_params), nodes, positions,
                    of.ravel())
    return [dist, sag]


def pair_families(nodes: tuple[tuple[int, int], ...], weights: tuple[np.ndarray, np.ndarray],
                  n: tuple[int, int], slices: tuple[Any, Any], terms: ElasticTerms,
                  n_params: int) -> list[RowFamily]:
    """The compliant pair energy of the node pairs ``(i, j)`` (node of A, node of B) as
    objective families: one term per pair, twice the quarter clasp's
    :meth:`~claspopt.elastic.terms.CompliantContact.contact_energy` with the trapezoid
    weights (``weights``: reference weights of A's and B's nodes) times the node stretches,
    the contact distance of :func:`row_function` and Hertz's prefactor of the pair
    (``p[6]`` = EA_B/EA_A). One family per distinct pair of reference weights (a constant
    of the function); ``a = (u_A, z_A, u_B, z_B (, lam_A[i-1], lam_A[i], lam_B[j-1],
    lam_B[j]))``."""
    if not nodes:
        return []
    i, j = (np.asarray(v, dtype=np.int64) for v in zip(*nodes, strict=True))
    ext = "stretch" in slices[0].seg
    wA, wB = np.asarray(weights[0])[i], np.asarray(weights[1])[j]
    out = []
    for w0, w1 in sorted(set(zip(wA.tolist(), wB.tolist(), strict=True))):
        at = np.nonzero((wA == w0) & (wB == w1))[0]
        cols = [slices[0].u.start + i[at], slices[0].z.start + i[at],
                slices[1].u.start + j[at], slices[1].z.start + j[at]]
        if ext:
            for (k, m), sl in ((i[at], n[0]), slices[0]), ((j[at], n[1]), slices[1]):
                s0 = sl.seg["stretch"].start
                cols += [s0 + np.maximum(k - 1, 0), s0 + np.minimum(k, m - 1)]
        out.append(RowFamily(_pair_function(w0, w1, ext, terms, n_params),
                             np.stack(cols, axis=1), at))
    return out


def _pair_function(w0: float, w1: float, ext: bool, terms: ElasticTerms, n_params: int
                   ) -> ca.Function:
    thin = terms.has("thinning")
    key = ("pair", w0, w1, ext, thin, n_params)
    if key in _CACHE:
        return _CACHE[key]
    a, p = ca.SX.sym("a", 8 if ext else 4), ca.SX.sym("p", n_params)
    d = ca.sqrt(a[0] ** 2 + a[2] ** 2 + (a[1] - a[3]) ** 2)
    lA, lB = ((a[4] + a[5]) / 2, (a[6] + a[7]) / 2) if ext else (1.0, 1.0)
    dc: Any = 1.0
    if thin:
        dc = (terms.diameter(lA) + terms.diameter(lB)) / 2
    r = p[6]  # Hertz's E* of the pair (contact_law.pair_prefactor)
    e = terms.get("compliant_contact").contact_energy(d, dc, (w0 * lA) * (w1 * lB), ca,
                                                      HERTZ_K * 2 * r / (1 + r))
    _CACHE[key] = ca.Function("pair_energy", [a, p], [2 * e])
    return _CACHE[key]
