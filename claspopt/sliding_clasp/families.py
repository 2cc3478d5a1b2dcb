"""The equilibrium rows of method ``max_tension`` as vector row families
(:mod:`claspopt.sliding_clasp.vector_rows`): their Jacobian and Hessian assembled term by term.

The equilibrium of a node is a sum of local terms: the partial derivatives of the energy
terms of :mod:`claspopt.sliding_clasp.discrete` (a vertex's bending, a segment's stretch)
that contain the node, and the contact rows' forces on it. CasADi's own Hessian of the same
rows (``gradient`` of the whole energy, then the Hessian of the Lagrangian: third
derivatives coloured over the whole graph) took 15-40 s to build per row set and 1.5 million
instructions per evaluation (profile in the README). Here each term kind is one small SX
function of its local arguments whose outputs, the components of its gradient (or of a row's
force on its three nodes), add to the equilibrium rows of those nodes and coordinates: one
:class:`~claspopt.sliding_clasp.vector_rows.VectorFamily` per term kind.

Term kinds (``a`` the local argument vector; positions first, 3 per node):

``inner``  vertex bending ``c Bbar psi^2(e0, e1) / (l0 + l1)``, ``a = (P0, P1, P2, l0, l1)``;
``first``  ``c Bbar psi^2(t_start, e) / l``, ``a = (P0, P1, l)``;
``last``   ``c Bbar psi^2(e, t_end) / l``, ``a = (P0, P1, l)``;
``stretch`` ``c W(|P1 - P0| / l) l`` (the linear law, or the neo-Hookean one),
``a = (P0, P1, l)``;
``contact`` the force ``V = p n + s f tau`` of a row on its node, ``-(1 - t) V`` and ``-t V``
on its segment's nodes (:func:`claspopt.sliding_clasp.discrete.row_forces`),
``a = (Z (9), p, f, T0, T1)`` with A's tangent ``tau = unit(T1 - T0)``.

With effect ``thinning`` the bending kinds carry ``EI/lambda^2`` (their stretches are in
``a``), the ``contact`` kind takes nine more arguments (the node's neighbours, the reference
lengths of its two segments and of the other rod's segment: ``a = (..., N0, N2, l0, l1, lq)``,
26) and adds ``-p grad dc`` on five nodes (15 outputs), and the gap rows are
``|p - q| - dc`` (:mod:`claspopt.sliding_clasp.thinning`).

``c`` is 1 for A and ``stiffness_ratio_B`` for B; B's reference lengths are decision
variables fixed by their bounds so that both rods share the functions. Energy partials are
divided by ``t0`` (NLP parameter 0): the rows are the nodal force residuals over ``t0``, as in
:mod:`claspopt.sliding_clasp.equilibrium`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import casadi as ca
import numpy as np

from ..elastic.constitutive import linear_energy, neo_hookean_energy, thinned_bending
from ..elastic.nlp3d_model import kb2, point_segment_3d, psi2
from .thinning import N_STRETCH, local_distance
from .twist import moment_term_function, torsional_stiffness, twist_term_function
from .vector_rows import VectorFamily

__all__ = ["term_function", "energy_families", "contact_families", "equilibrium_families",
           "thinning_args", "twist_families", "moment_families", "N_PAR"]

N_PAR = 3  # NLP parameters (t0, mu, rho)
_CACHE: dict[tuple, ca.Function] = {}


def _col(v: Any) -> Any:
    return ca.reshape(v, 3, 1)


def _term(kind: str, a: Any, bending: float, tangents: tuple[np.ndarray, np.ndarray],
          neo_hookean: bool = False, thinning: bool = False) -> Any:
    """The energy term of one kind (module docstring), without the factor ``c``; with
    ``thinning`` a bending term times ``EI(lambda)/EI`` (the vertex's mean stretch)."""
    t_start, t_end = (ca.DM(np.asarray(t, dtype=float).reshape(3, 1)) for t in tangents)
    if kind == "inner":
        e0, e1 = _col(a[3:6] - a[0:3]), _col(a[6:9] - a[3:6])
        fac = (thinned_bending((ca.norm_2(e0) / a[9] + ca.norm_2(e1) / a[10]) / 2)
               if thinning else 1.0)
        return fac * bending * psi2(kb2(e0, e1)) / (a[9] + a[10])
    e = _col(a[3:6] - a[0:3])
    fac = thinned_bending(ca.norm_2(e) / a[6]) if thinning else 1.0
    if kind == "first":
        return fac * bending * psi2(kb2(t_start, e)) / a[6]
    if kind == "last":
        return fac * bending * psi2(kb2(e, t_end)) / a[6]
    W = neo_hookean_energy if neo_hookean else linear_energy
    return W(ca.norm_2(e) / a[6]) * a[6]


def _contact_force(a: Any, sign: float, thinning: bool = False) -> list[Any]:
    """The nine force components (node, segment start, segment end) of one row; with
    ``thinning`` fifteen (and the node's two neighbours): ``-p grad dc`` added
    (:mod:`claspopt.sliding_clasp.thinning`, its arguments ``a[17:26]``)."""
    d2, t = point_segment_3d(_col(a[0:3]), _col(a[3:6]), _col(a[6:9]))
    r = a[0:3] - a[3:6] - t * (a[6:9] - a[3:6])
    n = r / ca.norm_2(r)
    tau = a[14:17] - a[11:14]
    V = a[9] * n + sign * a[10] * tau / ca.norm_2(tau)
    out = [V[c] for c in range(3)] + [-(1 - t) * V[c] for c in range(3)] + \
        [-t * V[c] for c in range(3)]
    if not thinning:
        return out
    local = ca.vertcat(a[0:9], a[17:26])
    grad = ca.gradient(local_distance(local), local)
    extra = [-a[9] * grad[c] for c in range(15)]
    return [out[c] + extra[c] for c in range(9)] + extra[9:]


def term_function(kind: str, factor: float = 1.0, bending: float = 0.0,
                  tangents: tuple[np.ndarray, np.ndarray] | None = None,
                  sign: float = 1.0, neo_hookean: bool = False,
                  thinning: bool = False) -> ca.Function:
    """The SX function ``(a, par) -> v`` of a term kind: the energy partials ``factor
    d(term)/d a_c / t0`` over its position components, or minus a row's nine force
    components (node, segment start, segment end)."""
    tg = tuple(np.zeros(3) for _ in range(2)) if tangents is None else tangents
    key = (kind, float(factor), float(bending), tuple(np.ravel(tg).tolist()), float(sign),
           bool(neo_hookean), bool(thinning))
    if key in _CACHE:
        return _CACHE[key]
    size = {"inner": 11, "contact": 26 if thinning else 17}.get(kind, 7)
    a, par = ca.SX.sym("a", size), ca.SX.sym("par", N_PAR)
    if kind == "contact":
        v = -ca.vertcat(*_contact_force(a, sign, thinning))
    else:
        grad = ca.gradient(factor * _term(kind, a, bending, tg, neo_hookean, thinning), a)
        v = grad[:size - (2 if kind == "inner" else 1)] / par[0]
    _CACHE[key] = ca.Function(kind, [a, par], [v])
    return _CACHE[key]


def _family(fun: ca.Function, idx: np.ndarray, nodes: np.ndarray,
            row_of: Callable[[np.ndarray, int], np.ndarray]) -> VectorFamily:
    """Output ``c`` of evaluation ``k`` adds to the row ``row_of(nodes[k, c // 3], c % 3)``
    (``-1``: the node has no row)."""
    k_out = fun.size1_out(0)
    rows = np.stack([row_of(nodes[:, c // 3], c % 3) for c in range(k_out)], axis=1)
    return VectorFamily(fun, idx, rows)


def energy_families(pos: np.ndarray, ell: np.ndarray, factor: float, bending: float,
                    tangents: tuple[np.ndarray, np.ndarray],
                    row_of: Callable[[np.ndarray, int], np.ndarray], neo_hookean: bool = False,
                    thinning: bool = False) -> list[VectorFamily]:
    """The families of one rod's energy: ``pos`` (nodes x 3) and ``ell`` (segments) are the
    decision-vector positions of its node coordinates and reference lengths, ``row_of`` maps
    (node indices, coordinate) to equilibrium rows (``-1``: none, a clamped node),
    ``neo_hookean`` selects the stretch's law, ``thinning`` scales the bending terms."""
    n = len(ell)
    k = np.arange(n)
    seg = np.hstack([pos[:-1], pos[1:], ell[:, None]])
    inner = np.hstack([pos[:-2], pos[1:-1], pos[2:], ell[:-1, None], ell[1:, None]])
    out: list[VectorFamily] = []
    for kind, idx, nodes in (
            ("inner", inner, np.stack([k[:-1], k[:-1] + 1, k[:-1] + 2], axis=1)),
            ("first", seg[:1], np.array([[0, 1]])),
            ("last", seg[-1:], np.array([[n - 1, n]])),
            ("stretch", seg, np.stack([k, k + 1], axis=1))):
        out.append(_family(term_function(kind, factor, bending, tangents,
                                         neo_hookean=neo_hookean, thinning=thinning), idx,
                           nodes, row_of))
    return out


def contact_families(idx: np.ndarray, nodes: np.ndarray, sign: float,
                     row_of: Callable[[np.ndarray, int], np.ndarray],
                     thinning: bool = False) -> list[VectorFamily]:
    """The family of the rows of one side: ``idx`` (rows x 17, the arguments ``a`` of the
    module docstring; with ``thinning`` rows x 26, :mod:`.thinning`'s nine appended),
    ``nodes`` (rows x 3: the global node numbers, A's nodes first, of the node and the
    segment's two nodes; with ``thinning`` rows x 5, the node's neighbours appended) and
    ``sign`` (+1: the node is A's)."""
    return [_family(term_function("contact", sign=sign, thinning=thinning), idx, nodes,
                    row_of)]


def _gap_functions(thinning: bool = False) -> tuple[ca.Function, ca.Function]:
    """``(P, Q0, Q1) -> gap`` and ``(P, Q0, Q1, p) -> rho p gap`` (the penalty term); with
    ``thinning`` ``(P, Q0, Q1, N0, N2, l0, l1, lq)`` and the contact distance of
    :mod:`claspopt.sliding_clasp.thinning`."""
    key = "gap_thin" if thinning else "gap"
    if key not in _CACHE:
        b = ca.SX.sym("b", 9 + (N_STRETCH if thinning else 0))
        q, par = ca.SX.sym("q"), ca.SX.sym("par", N_PAR)
        d2, _ = point_segment_3d(_col(b[0:3]), _col(b[3:6]), _col(b[6:9]))
        gap = ca.sqrt(d2) - (local_distance(b) if thinning else 1.0)
        _CACHE[key] = ca.Function("gap", [b, par], [gap])
        _CACHE[key + "_penalty"] = ca.Function("penalty", [ca.vertcat(b, q), par],
                                               [par[2] * q * gap])
    return _CACHE[key], _CACHE[key + "_penalty"]


def row_nodes(geo: Any, pairs: Any) -> tuple[np.ndarray, np.ndarray]:
    """Per contact row (A's nodes first): the global node numbers (A ``0..n_A``, B after)
    of its node and its segment's two nodes, and of A's two nodes that give its tangent."""
    nA = geo.n[0]
    nodes, tau = [], []
    if pairs.a_nodes:  # node i of A, segment j of B; A's tangent from nodes i -+ 1
        i, j = (np.asarray(v, dtype=np.int64) for v in zip(*pairs.a_nodes, strict=True))
        nodes.append(np.stack([i, nA + 1 + j, nA + 2 + j], axis=1))
        tau.append(np.stack([i - 1, i + 1], axis=1))
    if pairs.b_nodes:  # node i of B, segment j of A
        i, j = (np.asarray(v, dtype=np.int64) for v in zip(*pairs.b_nodes, strict=True))
        nodes.append(np.stack([nA + 1 + i, j, j + 1], axis=1))
        tau.append(np.stack([j, j + 1], axis=1))
    if not nodes:
        return np.zeros((0, 3), dtype=np.int64), np.zeros((0, 2), dtype=np.int64)
    return np.vstack(nodes), np.vstack(tau)


def equilibrium_families(geo: Any, pairs: Any, lay: dict[str, int]
                         ) -> tuple[list[VectorFamily], list[VectorFamily]]:
    """The row families of :class:`~claspopt.sliding_clasp.equilibrium.MaxTension` (its
    layout ``lay``: first positions of ``p``, ``f``, ``ell_A``, ``R``, ``ell_B`` in ``x`` and
    of the rows ``eq``, ``gap`` in ``g``) and its objective's penalty family. Equilibrium rows
    ``eq + 3 k + c`` for A's nodes ``k = 0 .. n_A``, then B's interior nodes; A's end rows also
    take ``-R`` (the guides' forces)."""
    nA, nB = geo.n
    na = len(pairs.a_nodes)
    i_eq = lay["eq"]

    def row_of(nodes: np.ndarray, c: int) -> np.ndarray:
        b = nodes - (nA + 1)
        return np.where(nodes <= nA, i_eq + 3 * nodes + c,
                        np.where((b >= 1) & (b < nB), i_eq + 3 * (nA + 1) + 3 * (b - 1) + c,
                                 -1))

    glob = 3 * np.arange(nA + nB + 2)[:, None] + np.arange(3)[None, :]
    out = energy_families(glob[:nA + 1], lay["ell_A"] + np.arange(nA), 1.0, geo.bending,
                          geo.tangents_A, lambda k, c: row_of(k, c), geo.neo_hookean,
                          geo.thinning)
    out += energy_families(glob[nA + 1:], lay["ell_B"] + np.arange(nB), geo.ratio_B,
                           geo.bending, geo.tangents_B, lambda k, c: row_of(k + nA + 1, c),
                           geo.neo_hookean, geo.thinning)
    nodes, tau = row_nodes(geo, pairs)
    m = len(nodes)
    pts = glob[nodes].reshape(m, 9)
    r = np.arange(m)
    pf = np.stack([lay["p"] + r, lay["f"] + r], axis=1)
    args = np.hstack([pts, pf, glob[tau].reshape(m, 6)])
    thin, cargs, cnodes, gpts = geo.thinning, args, nodes, pts
    if thin:
        stretch, extra = thinning_args(geo, lay, glob, nodes, na)
        cargs, cnodes = np.hstack([args, stretch]), np.hstack([nodes, extra])
        gpts = np.hstack([pts, stretch])
    for sel, sign in ((r < na, 1.0), (r >= na, -1.0)):
        if np.any(sel):
            out += contact_families(cargs[sel], cnodes[sel], sign, row_of, thin)
    if geo.surface_moment:
        out += twist_families(geo, lay, glob, row_of)
        out += moment_families(geo, lay, glob, args, nodes, tau, na, row_of)
    a = ca.SX.sym("a", 1)
    minus = ca.Function("minus_R", [a, ca.SX.sym("par", N_PAR)], [-a])
    ends = np.r_[i_eq + np.arange(3), i_eq + 3 * nA + np.arange(3)]
    out.append(VectorFamily(minus, (lay["R"] + np.arange(6))[:, None], ends[:, None]))
    gap, penalty = _gap_functions(thin)
    objective = []
    if m:
        out.append(VectorFamily(gap, gpts, (lay["gap"] + r)[:, None]))
        objective.append(VectorFamily(penalty, np.hstack([gpts, pf[:, :1]]),
                                      np.zeros((m, 1), dtype=np.int64)))
    return out, objective


def thinning_args(geo: Any, lay: dict[str, int], glob: np.ndarray, nodes: np.ndarray,
                  na: int) -> tuple[np.ndarray, np.ndarray]:
    """Effect ``thinning``: per row (``nodes`` of :func:`row_nodes`, the first ``na`` A's)
    the decision-vector positions of :func:`claspopt.sliding_clasp.thinning.stretch_args`
    (the node's neighbours ``N0``, ``N2``, the reference lengths ``l0``, ``l1`` of its two
    segments and ``lq`` of the other rod's segment; rows x 9) and the global node numbers of
    ``N0``, ``N2`` (rows x 2)."""
    nA = geo.n[0]
    node, seg = nodes[:, 0], nodes[:, 1]
    a_row = np.arange(len(nodes)) < na
    own = np.where(a_row, lay["ell_A"] + node, lay["ell_B"] + node - (nA + 1))
    other = np.where(a_row, lay["ell_B"] + seg - (nA + 1), lay["ell_A"] + seg)
    extra = np.stack([node - 1, node + 1], axis=1)
    lengths = np.stack([own - 1, own, other], axis=1)
    return np.hstack([glob[extra].reshape(-1, 6), lengths]), extra


def twist_families(geo: Any, lay: dict[str, int], glob: np.ndarray,
                   row_of: Callable[[np.ndarray, int], np.ndarray]) -> list[VectorFamily]:
    """B's twist energy (:mod:`claspopt.sliding_clasp.twist`): one family per vertex kind,
    outputs to the equilibrium rows of the vertex's nodes and to the twist rows
    ``lay["twist"] + k`` of its edges' angles ``x[lay["theta"] + k]``."""
    nA, nB = geo.n
    gj = torsional_stiffness(geo.bending, geo.ratio_B)
    pos, th = glob[nA + 1:], lay["theta"] + np.arange(nB)
    ell, tw = lay["ell_B"] + np.arange(nB), lay["twist"] + np.arange(nB)
    k = np.arange(1, nB)
    node = nA + 1 + np.arange(nB + 1)

    def pos_rows(nodes: np.ndarray) -> np.ndarray:
        return np.stack([row_of(nodes[:, c // 3], c % 3) for c in range(3 * nodes.shape[1])],
                        axis=1)

    inner = np.hstack([pos[k - 1], pos[k], pos[k + 1], th[k - 1, None], th[k, None],
                       ell[k - 1, None], ell[k, None]])
    inner_rows = np.hstack([pos_rows(np.stack([node[k - 1], node[k], node[k + 1]], axis=1)),
                            tw[k - 1, None], tw[k, None]])
    out = [VectorFamily(twist_term_function("twist_inner", gj, geo.tangents_B, N_PAR), inner,
                        inner_rows)]
    for kind, e in (("twist_first", 0), ("twist_last", nB - 1)):
        idx = np.r_[pos[e], pos[e + 1], th[e], ell[e]][None, :]
        rows = np.r_[pos_rows(np.array([[node[e], node[e + 1]]]))[0], tw[e]][None, :]
        out.append(VectorFamily(twist_term_function(kind, gj, geo.tangents_B, N_PAR), idx,
                                rows))
    return out


def moment_families(geo: Any, lay: dict[str, int], glob: np.ndarray, args: np.ndarray,
                    nodes: np.ndarray, tau: np.ndarray, na: int,
                    row_of: Callable[[np.ndarray, int], np.ndarray]) -> list[VectorFamily]:
    """The surface moments of the contact rows (``args``, ``nodes``, ``tau`` of
    :func:`equilibrium_families`; the first ``na`` rows are A's nodes):
    :func:`claspopt.sliding_clasp.twist.moment_term_function` for each side."""
    nA = geo.n[0]
    out = []
    for sel, sign in ((np.arange(len(nodes)) < na, 1.0), (np.arange(len(nodes)) >= na, -1.0)):
        if not np.any(sel):
            continue
        nd, tn, ar = nodes[sel], tau[sel], args[sel]
        if sign > 0:  # A_i-1, A_i, A_i+1, B_j, B_j+1; theta_j
            carried = np.stack([tn[:, 0], nd[:, 0], tn[:, 1], nd[:, 1], nd[:, 2]], axis=1)
            angles = (nd[:, 1] - nA - 1)[:, None]
        else:  # B_b-1, B_b, B_b+1, A_j, A_j+1; theta_b-1, theta_b
            b = nd[:, 0]
            carried = np.stack([b - 1, b, b + 1, nd[:, 1], nd[:, 2]], axis=1)
            ar = np.hstack([ar, glob[b - 1], glob[b + 1]])
            angles = np.stack([b - nA - 2, b - nA - 1], axis=1)
        rows = np.hstack([np.stack([row_of(carried[:, c // 3], c % 3) for c in range(15)],
                                   axis=1), lay["twist"] + angles])
        out.append(VectorFamily(moment_term_function(sign, N_PAR), ar, rows))
    return out
