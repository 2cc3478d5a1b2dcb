"""The discrete sliding clasp shared by its solvers: both whole rods as 3D polylines.

Rod A: ``n_A + 1`` nodes from the low pulley's guide point ``(x_A - w_A/2, 0, h)`` to the
high one's ``(x_A + w_A/2, 0, h)``, reference segment lengths ``L f_k`` with fixed fractions
``f_k`` and the unknown material length ``L`` between the guides. Rod B: ``n_B + 1`` nodes
clamp to clamp with fixed reference lengths. Energy (units EA, D), via
:func:`claspopt.elastic.nlp3d_model.rod_energy`
(the turning-angle bending energy, the guide/clamp tangent as a ghost edge):

* A: the same bending energy (its vertex terms, ``psi2``/``kb2`` of
  :mod:`claspopt.elastic.nlp3d_model`) with the reference lengths ``ell_k = L f_k``, plus the
  stretching energy ``sum_k W(|e_k| / ell_k) ell_k`` (``W``: the linear law, or with
  ``neo_hookean`` the neo-Hookean one, :mod:`claspopt.elastic.constitutive`, for both rods);
* B: ``stiffness_ratio_B rod_energy(B, h_B, clamps, Bbar, extensible=True)`` (EA_B/EA_A; a
  large ratio makes B rigid, the ``elastic_capstan``'s cylinder when B is straight).

Contact rows (:class:`claspopt.elastic.nlp3d_model.Pairs3D`): a node of one rod against a
segment of the other, surface gap ``|p - q(t)| - 1`` with the clamped projection ``t``
(:func:`claspopt.elastic.nlp3d_model.point_segment_3d`). Row forces: a normal force
``t0 p_i`` along the gradient of the gap, a friction force ``t0 f_i`` along A's unit tangent at
the contact (at A's node: the chord of its two neighbours; on A's segment: the segment),
acting on A and, opposite, on B (split ``1 - t``, ``t`` over a segment's nodes). Without effect
``surface_moment`` twist is left out (both rods isotropic, the friction acts on the
centrelines); with it, rod B has one material angle per edge, a twist energy and the friction's
moment about the centrelines (:mod:`claspopt.sliding_clasp.twist`). With effect ``thinning``
(:mod:`claspopt.sliding_clasp.thinning`, the ``elastic_clasp``'s law) every bending term of
both rods is scaled by ``EI(lambda)/EI = lambda^-2`` at the vertex's mean stretch (an end term
at its segment's), a row's gap is ``|p - q(t)| - dc`` with ``dc`` the mean of the two local
diameters ``D/sqrt(lambda)``, and its normal force ``p grad gap`` includes ``-p grad dc``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from ..elastic.constitutive import linear_energy, neo_hookean_energy, thinned_bending
from ..elastic.nlp3d_model import Pairs3D, kb2, point_segment_3d, psi2, rod_energy
from ..elastic.nlp3d_start import clamp_tangents
from .thinning import contact_distance, stretch_args, thinning_forces

__all__ = ["Geometry", "Symbols", "energy", "gather", "gather_numeric", "row_gaps", "row_forces",
           "contact_gaps",
           "tangent_at_rows", "guide_potential", "angle_between"]


@dataclass(frozen=True)
class Geometry:
    """The numbers of one discretisation: A's fractions, B's reference lengths, end points
    and tangents (direction of increasing node index), ``Bbar``."""

    frac_A: np.ndarray
    h_B: np.ndarray
    ends_A: tuple[np.ndarray, np.ndarray]
    ends_B: tuple[np.ndarray, np.ndarray]
    tangents_A: tuple[np.ndarray, np.ndarray]
    tangents_B: tuple[np.ndarray, np.ndarray]
    bending: float
    ratio_B: float = 1.0
    surface_moment: bool = False
    neo_hookean: bool = False  # W of both rods: the neo-Hookean law, else the linear one
    thinning: bool = False  # D/sqrt(lambda) in the rows' contact distance, EI/lambda^2

    @property
    def n(self) -> tuple[int, int]:
        """Segments of A and B."""
        return len(self.frac_A), len(self.h_B)

    @classmethod
    def build(cls, w_A: float, h: float, guide_deg: float, l_B: float, w_B: float,
              clamp_B_deg: float, bending: float, n_A: int, n_B: int, ratio_B: float = 1.0,
              x_A: float = 0.0, surface_moment: bool = False,
              neo_hookean: bool = False, thinning: bool = False) -> Geometry:
        """Uniform meshes of ``n_A`` and ``n_B`` segments (``ratio_B``: EA_B/EA_A; ``x_A``:
        the guides' midpoint; ``surface_moment``: B's twist and the friction's surface
        moment, :mod:`claspopt.sliding_clasp.twist`; ``thinning``:
        :mod:`claspopt.sliding_clasp.thinning`)."""
        return cls(frac_A=np.full(n_A, 1.0 / n_A), h_B=np.full(n_B, l_B / n_B),
                   ends_A=(np.array([x_A - w_A / 2, 0.0, h]), np.array([x_A + w_A / 2, 0.0, h])),
                   ends_B=(np.array([0.0, -w_B / 2, 0.0]), np.array([0.0, w_B / 2, 0.0])),
                   tangents_A=clamp_tangents("A", guide_deg),
                   tangents_B=clamp_tangents("B", clamp_B_deg), bending=bending,
                   ratio_B=ratio_B, surface_moment=surface_moment,
                   neo_hookean=neo_hookean, thinning=thinning)

    def s_A(self, L: float) -> np.ndarray:
        """Reference arc length of A's nodes from its middle, for the length ``L``."""
        c = np.concatenate([[0.0], np.cumsum(self.frac_A)]) * L
        return c - L / 2

    def s_B(self) -> np.ndarray:
        """Reference arc length of B's nodes from its middle."""
        c = np.concatenate([[0.0], np.cumsum(self.h_B)])
        return c - c[-1] / 2


@dataclass
class Symbols:
    """The CasADi symbols of the rods: node matrices ``A`` (3 x n_A+1), ``B`` and ``L``."""

    A: Any
    B: Any
    L: Any
    ell: Any

    @classmethod
    def make(cls, geo: Geometry) -> Symbols:
        """Fresh symbols; ``ell`` are A's reference segment lengths, copies of ``L f_k``
        (constraints :meth:`length_rows`: a dense column ``L`` in the equilibrium rows made
        CasADi's Jacobian coloring fail, 36 s for 800 rows)."""
        nA, nB = geo.n
        return cls(ca.SX.sym("A", 3, nA + 1), ca.SX.sym("B", 3, nB + 1), ca.SX.sym("L"),
                   ca.SX.sym("ell", nA))

    def length_rows(self, geo: Geometry) -> Any:
        """``ell_k - L f_k`` (rows ``= 0``)."""
        return self.ell - self.L * ca.DM(geo.frac_A)

    @property
    def x(self) -> Any:
        """The positions, node by node (A then B)."""
        return ca.vertcat(ca.vec(self.A), ca.vec(self.B))


def _rod(P: Any, ell: Any, tangents: tuple[np.ndarray, np.ndarray], bending: float,
         W: Any, thinning: bool) -> Any:
    """Bending and stretching energy of one rod on the reference lengths ``ell`` (a row);
    with ``thinning`` each vertex's term times ``EI(lambda)/EI`` at the mean stretch of its
    two segments, an end's (the guide's or clamp's ghost edge) at its segment's."""
    n = int(P.shape[1]) - 1
    e = P[:, 1:] - P[:, :-1]
    lam = ca.sqrt(ca.sum1(e ** 2)) / ell
    t0, t1 = (ca.DM(np.asarray(t, dtype=float).reshape(3, 1)) for t in tangents)
    inner = psi2(kb2(e[:, :n - 1], e[:, 1:])) / (ell[:n - 1] + ell[1:])
    first, last = psi2(kb2(t0, e[:, 0])) / ell[0], psi2(kb2(e[:, n - 1], t1)) / ell[n - 1]
    if thinning:
        inner = inner * thinned_bending((lam[:n - 1] + lam[1:]) / 2)
        first, last = first * thinned_bending(lam[0]), last * thinned_bending(lam[n - 1])
    return bending * (ca.sum2(inner) + first + last) + ca.sum2(W(lam) * ell)


def energy(geo: Geometry, sym: Symbols) -> Any:
    """Stored energy of both rods (module docstring)."""
    W = neo_hookean_energy if geo.neo_hookean else linear_energy
    rod_A = _rod(sym.A, sym.ell.T, geo.tangents_A, geo.bending, W, geo.thinning)
    if geo.thinning:
        return rod_A + geo.ratio_B * _rod(sym.B, ca.DM(geo.h_B).T, geo.tangents_B,
                                          geo.bending, W, True)
    rod_B = rod_energy(sym.B, geo.h_B, geo.tangents_B, geo.bending, not geo.neo_hookean)
    if geo.neo_hookean:  # rod_energy's stretch is the linear law's
        h = ca.DM(geo.h_B).T
        rod_B += ca.sum2(W(ca.sqrt(ca.sum1((sym.B[:, 1:] - sym.B[:, :-1]) ** 2)) / h) * h)
    return rod_A + geo.ratio_B * rod_B


def gather(A: Any, B: Any, pairs: Pairs3D) -> Any:
    """The points of every row (node; segment start; segment end), 9 x rows. The solvers
    give each row its own copy ``Z`` of them (equality constraints ``Z = gather``): the rows'
    second derivatives are then block diagonal and CasADi builds them in time linear in the
    rows (the device of :mod:`claspopt.elastic.nlp3d_model`)."""
    cols = []
    for P, Q, rows in ((A, B, pairs.a_nodes), (B, A, pairs.b_nodes)):
        if rows:
            i, j = (list(v) for v in zip(*rows, strict=True))
            cols.append(ca.vertcat(P[:, i], Q[:, j], Q[:, [k + 1 for k in j]]))
    return ca.horzcat(*cols)


def gather_numeric(A: np.ndarray, B: np.ndarray, pairs: Pairs3D) -> np.ndarray:
    """:func:`gather` of node arrays (nodes x 3), as the 9 x rows array."""
    cols = []
    for P, Q, rows in ((A, B, pairs.a_nodes), (B, A, pairs.b_nodes)):
        if rows:
            i, j = (np.asarray(v, dtype=int) for v in zip(*rows, strict=True))
            cols.append(np.hstack([P[i], Q[j], Q[j + 1]]).T)
    return np.hstack(cols) if cols else np.zeros((9, 0))


def row_gaps(Z: Any, dc: Any = 1.0) -> tuple[Any, Any]:
    """Surface gaps of the rows (column) and their projection parameters, from the copies;
    ``dc`` the contact distance (1, or a 1 x rows row with ``thinning``)."""
    d2, t = point_segment_3d(Z[0:3, :], Z[3:6, :], Z[6:9, :])
    return (ca.sqrt(d2) - dc).T, t.T


def contact_gaps(geo: Geometry, sym: Symbols, pairs: Pairs3D) -> tuple[Any, Any]:
    """:func:`row_gaps` of the rows at the symbols' nodes, with the contact distance of
    :mod:`claspopt.sliding_clasp.thinning` when the geometry thins."""
    Z = gather(sym.A, sym.B, pairs)
    if not geo.thinning:
        return row_gaps(Z)
    return row_gaps(Z, contact_distance(Z, stretch_args(sym.A, sym.B, sym.ell, geo.h_B,
                                                           pairs)))


def _unit(v: Any) -> Any:
    return v / ca.repmat(ca.sqrt(ca.sum1(v ** 2)), 3, 1)


def tangent_at_rows(A: Any, pairs: Pairs3D) -> Any:
    """A's unit tangent at each row's contact (3 x rows; CasADi or NumPy nodes 3 x n)."""
    cols = []
    if pairs.a_nodes:
        i = [a for a, _ in pairs.a_nodes]
        cols.append(A[:, [k + 1 for k in i]] - A[:, [k - 1 for k in i]])
    if pairs.b_nodes:
        j = [k for _, k in pairs.b_nodes]
        cols.append(A[:, [k + 1 for k in j]] - A[:, j])
    if isinstance(A, np.ndarray):
        v = np.hstack(cols)
        return v / np.linalg.norm(v, axis=0)
    return _unit(ca.horzcat(*cols))


def _scatter(pairs: Pairs3D, n_A: int, n_B: int) -> dict[str, Any]:
    """Constant 0/1 matrices (rows x nodes) taking a row's node-side, segment-start and
    segment-end contributions to the nodes of A and of B."""
    m = len(pairs.a_nodes) + len(pairs.b_nodes)
    S = {k: np.zeros((m, n + 1)) for k, n in (("A0", n_A), ("A1", n_A), ("A2", n_A),
                                              ("B0", n_B), ("B1", n_B), ("B2", n_B),
                                              ("AN0", n_A), ("AN2", n_A), ("BN0", n_B),
                                              ("BN2", n_B))}
    for r, (a, j) in enumerate(pairs.a_nodes):
        S["A0"][r, a] = S["AN0"][r, a - 1] = S["AN2"][r, a + 1] = 1.0
        S["B1"][r, j] = S["B2"][r, j + 1] = 1.0
    for q, (b, k) in enumerate(pairs.b_nodes):
        r = len(pairs.a_nodes) + q
        S["B0"][r, b] = S["BN0"][r, b - 1] = S["BN2"][r, b + 1] = 1.0
        S["A1"][r, k] = S["A2"][r, k + 1] = 1.0
    return {k: ca.DM(ca.Sparsity.triplet(v.shape[0], v.shape[1], *map(list, np.nonzero(v))),
                     v[np.nonzero(v)]) for k, v in S.items()}


def row_forces(geo: Geometry, sym: Symbols, Z: Any, pairs: Pairs3D, p: Any, f: Any
               ) -> Any:
    """Generalised force of the rows on the positions (the vector of :attr:`Symbols.x`).

    Row ``r`` with unit normal ``n`` (from the segment's closest point to the node, the gap's
    gradient with respect to the node) carries ``V = p n + s f tau`` on its node and
    ``-(1 - t) V``, ``-t V`` on its segment's nodes, ``s = +1`` when the node is A's (the
    friction on A is ``f tau``) and ``-1`` when it is B's (module docstring). With
    ``thinning`` also ``-p grad dc`` on the nodes that set the contact distance
    (:mod:`claspopt.sliding_clasp.thinning`)."""
    nA, nB = geo.n
    _, t = row_gaps(Z)
    t = t.T
    r = Z[0:3, :] - Z[3:6, :] - ca.repmat(t, 3, 1) * (Z[6:9, :] - Z[3:6, :])
    n = _unit(r)
    sign = np.r_[np.ones(len(pairs.a_nodes)), -np.ones(len(pairs.b_nodes))]
    tau = tangent_at_rows(sym.A, pairs)
    V = ca.repmat(p.T, 3, 1) * n + ca.repmat((f * ca.DM(sign)).T, 3, 1) * tau
    U0, U1 = -ca.repmat(1 - t, 3, 1) * V, -ca.repmat(t, 3, 1) * V
    S = _scatter(pairs, nA, nB)
    FA = ca.mtimes(V, S["A0"]) + ca.mtimes(U0, S["A1"]) + ca.mtimes(U1, S["A2"])
    FB = ca.mtimes(V, S["B0"]) + ca.mtimes(U0, S["B1"]) + ca.mtimes(U1, S["B2"])
    if geo.thinning:  # node, segment start/end, the node's neighbours (S* pick the rod)
        G = thinning_forces(Z, stretch_args(sym.A, sym.B, sym.ell, geo.h_B, pairs), p)
        node, q0, q1, n0, n2 = (G[3 * c:3 * c + 3, :] for c in range(5))
        FA += (ca.mtimes(node, S["A0"]) + ca.mtimes(q0, S["A1"]) + ca.mtimes(q1, S["A2"])
               + ca.mtimes(n0, S["AN0"]) + ca.mtimes(n2, S["AN2"]))
        FB += (ca.mtimes(node, S["B0"]) + ca.mtimes(q0, S["B1"]) + ca.mtimes(q1, S["B2"])
               + ca.mtimes(n0, S["BN0"]) + ca.mtimes(n2, S["BN2"]))
    return ca.vertcat(ca.vec(FA), ca.vec(FB))


def guide_potential(t0: Any) -> Any:
    """``T0 lambda0 - W(lambda0)`` per reference length drawn through a guide under the dead
    load ``t0`` (linear law: ``t0 + t0^2/2``): the load term of the frictionless start."""
    return t0 + t0 ** 2 / 2


def angle_between(u: np.ndarray, v: np.ndarray) -> float:
    """Angle (degrees) between two vectors."""
    c = float(np.dot(u, v) / (np.linalg.norm(u) * np.linalg.norm(v)))
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))
