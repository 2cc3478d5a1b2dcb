"""The NLP of method ``nlp_3d``: two whole elastic rods as 3D polylines in frictionless
contact (CasADi + IPOPT), built once per contact-pair set.

Decision vector: the node positions of rod A (``3 (n_A + 1)``, node by node), of rod B, the
wall distance ``h``, then the copies of the contact rows' points (9 per row). No angles:
every term is a function of the positions.

Energy (units EA of rod A and D; rod B's terms times ``stiffness_ratio_B``):

* bending (isotropic sections), the turning-angle form:
  ``Bbar sum_i psi_i^2 / (h_{i-1} + h_i)`` over the interior vertices (``Bbar/2 psi^2`` per
  vertex length), ``psi_i`` the angle between the edges ``e_{i-1}``, ``e_i``; at a clamp the
  clamp tangent is a ghost edge and the vertex length is ``h/2`` (the term is
  ``Bbar psi^2 / h``). Reference lengths in the denominators. This is the planar method's
  discrete bending energy written in positions (second order): at a planar symmetric state
  the two discrete functionals coincide, so the planar solution is a stationary point of
  this problem and a return to it can be checked to the solver's precision, not the mesh
  error. ``psi^2`` is computed smoothly from the curvature binormal of Bergou et al. (2008),
  ``q = |kb|^2 = 4 |e1 x e2|^2 / (|e1| |e2| + e1.e2)^2 = (2 tan(psi/2))^2``, as
  ``psi^2 = 4 atan(sqrt(q)/2)^2`` (its series ``q - q^2/6 + 23 q^3/720`` below
  ``q = 1e-6``, where the square root's derivative would blow up).
* stretching (effect ``extensible``): ``sum_k W(lambda_k) h_k`` with ``lambda_k = |e_k| / h_k``
  and the linear law :func:`claspopt.elastic.constitutive.linear_energy`; without it the
  segment lengths are equality constraints ``|e_k|^2 / h_k^2 - 1 = 0``.
* the load: ``- 2 f_z h`` (each of A's two clamps moves by ``h`` against ``f_z``), so the
  objective is the whole clasp's potential, twice the planar method's half potential.

Twist is left out: the rods are isotropic, the frictionless contact forces act along the
line of the centres (through both centrelines) and the clamps are untwisted, so no torque
about the tangent acts and the twisting moment is constant; for the planar symmetric shape
the untwisted (parallel-transported) frame meets both clamp frames, so it is zero there.
For an out-of-plane shape the clamps impose a twist whose energy is >= 0 and vanishes at
the planar solution: leaving it out can only make a non-planar state *cheaper*, so a return
to the planar state without it is the stricter check. The check is one of bending and
stretching kinematics.

Constraints, in order: A's clamp heights ``z_0 = z_n = h`` (2 rows; the clamp x, y and all of
B's clamp coordinates are fixed by bounds), the segment lengths (inextensible rods), the
copies of the contact rows' points (9 per row, see :meth:`Problem3D._gather`; 15 for curve
rows), then the contact rows ``d - 1 >= 0``: each windowed node of A against a segment of B,
then each node of B against a segment of A, ``d`` the 3D distance of the point to the
segment with the clamped projection (C^1 in the points), or (``curve=True``) to the other
rod's C^1 curve, the cubic Hermite segment with unit bisector tangents at its nodes
(:func:`point_curve_3d`, the planar method's curve rows of :mod:`claspopt.elastic.nlp_curve`
in 3D). Why the curve: on the polyline the feasible set has a ridge at every vertex of the
other rod, so a contact that should slide past a vertex is held (configuration 2, f_z =
0.05, mesh 0.05: the diamond stayed shifted 2.5e-3 D along B, 2.8e-7 above the symmetric
potential, the path back 6e-7 D infeasible); on the C^1 curve the distance to the union of
the segments is C^1 in the node positions where the closest point passes a node. Node motion
is bounded by a box of half-width ``trust`` about the start (NUMERICS.md: tubes must not pass
through each other between iterates).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from ..numerics.ipopt import ipopt_options, warm_start_options
from ..numerics.rowwise import RowFamily, derivative_functions
from ..numerics.rowwise import rows as rowwise_rows
from .constitutive import linear_energy

__all__ = ["Rods3D", "Problem3D", "Pairs3D", "kb2", "psi2", "point_curve_3d", "extended"]


@dataclass(frozen=True)
class Pairs3D:
    """Contact rows: ``a_nodes`` (node of A, segment of B) and ``b_nodes`` (node of B,
    segment of A)."""

    a_nodes: tuple[tuple[int, int], ...] = ()
    b_nodes: tuple[tuple[int, int], ...] = ()

    def union(self, other: Pairs3D) -> Pairs3D:
        """The rows of both sets (sorted)."""
        return Pairs3D(tuple(sorted(set(self.a_nodes) | set(other.a_nodes))),
                       tuple(sorted(set(self.b_nodes) | set(other.b_nodes))))

    def covers(self, other: Pairs3D) -> bool:
        """Whether every row of ``other`` is in this set."""
        return set(other.a_nodes) <= set(self.a_nodes) and \
            set(other.b_nodes) <= set(self.b_nodes)


@dataclass(frozen=True)
class Rods3D:
    """Geometry and constants of the two whole rods: reference segment lengths (clamp to
    clamp, apex node in the middle), clamp positions and unit clamp tangents (in the
    direction of increasing arc length), ``Bbar``, ``EA_B/EA_A`` and the effects."""

    h_A: np.ndarray
    h_B: np.ndarray
    ends_A: tuple[np.ndarray, np.ndarray]
    ends_B: tuple[np.ndarray, np.ndarray]
    tangents_A: tuple[np.ndarray, np.ndarray]
    tangents_B: tuple[np.ndarray, np.ndarray]
    bending: float
    ratio_B: float
    extensible: bool

    @property
    def n(self) -> tuple[int, int]:
        """Segments of A and B."""
        return len(self.h_A), len(self.h_B)


def _edges(P: Any) -> Any:
    return P[:, 1:] - P[:, :-1]


def kb2(e1: Any, e2: Any) -> Any:
    """``|kb|^2 = 4 |e1 x e2|^2 / (|e1| |e2| + e1.e2)^2`` column by column."""
    c = ca.vertcat(e1[1, :] * e2[2, :] - e1[2, :] * e2[1, :],
                   e1[2, :] * e2[0, :] - e1[0, :] * e2[2, :],
                   e1[0, :] * e2[1, :] - e1[1, :] * e2[0, :])
    n1, n2 = ca.sqrt(ca.sum1(e1 ** 2)), ca.sqrt(ca.sum1(e2 ** 2))
    return 4 * ca.sum1(c ** 2) / (n1 * n2 + ca.sum1(e1 * e2)) ** 2


def psi2(q: Any) -> Any:
    """The squared turning angle from ``q = (2 tan(psi/2))^2`` (module docstring)."""
    small = q < 1e-6
    safe = ca.if_else(small, 1.0, q)
    return ca.if_else(small, q - q ** 2 / 6 + 23 * q ** 3 / 720,
                      4 * ca.atan(ca.sqrt(safe) / 2) ** 2)


def rod_energy(P: Any, h: np.ndarray, tangents: tuple[np.ndarray, np.ndarray],
               bending: float, extensible: bool) -> Any:
    """Bending (and stretching) energy of one rod of node positions ``P`` (3 x (n+1))."""
    e = _edges(P)
    n = len(h)
    t0, t1 = (ca.DM(np.asarray(t, dtype=float).reshape(3, 1)) for t in tangents)
    inner = psi2(kb2(e[:, :n - 1], e[:, 1:])) / ca.DM(h[:-1] + h[1:]).T
    ends = psi2(kb2(t0, e[:, 0])) / h[0] + psi2(kb2(e[:, n - 1], t1)) / h[-1]
    out = bending * (ca.sum2(inner) + ends)
    if extensible:
        lam = ca.sqrt(ca.sum1(e ** 2)) / ca.DM(h).T
        out = out + ca.sum2(linear_energy(lam) * ca.DM(h).T)
    return out


def point_segment_3d(p: Any, q0: Any, q1: Any, lib: Any = ca) -> tuple[Any, Any]:
    """Squared distance of points ``p`` to segments ``q0 q1`` (3 x m columns) and the clamped
    projection parameters (C^1 in all points)."""
    s1 = ca.sum1 if lib is ca else (lambda a: np.sum(a, axis=0))
    e = q1 - q0
    t = s1((p - q0) * e) / s1(e * e)
    t = ca.fmin(ca.fmax(t, 0.0), 1.0) if lib is ca else np.clip(t, 0.0, 1.0)
    r = p - q0 - (t * e if lib is np else ca.repmat(t, 3, 1) * e)
    return s1(r * r), t


#: Newton steps and curvature floor of the closest point on a Hermite segment (as the planar
#: method's curve rows, :mod:`claspopt.elastic.nlp_curve`)
NEWTON_3D = 3
FLOOR_3D = 0.01
#: barrier parameter of a warm start (a re-solve from a nearby minimum)
WARM_MU = 1e-6


def _unit_cols(v: Any, lib: Any) -> Any:
    s1 = ca.sum1 if lib is ca else (lambda a: np.sum(a, axis=0))
    n = s1(v * v) ** 0.5
    return v / (ca.repmat(n, 3, 1) if lib is ca else n)


def point_curve_3d(p: Any, qm: Any, q0: Any, q1: Any, qp: Any, lib: Any = ca
                   ) -> tuple[Any, Any]:
    """Squared distance of points ``p`` to the cubic Hermite segments from ``q0`` to ``q1``
    (3 x m columns) and the closest-point parameters. Nodal tangents: unit bisectors of the
    adjacent chords (``qm`` before ``q0``, ``qp`` after ``q1``), so consecutive segments join
    with a continuous tangent (a C^1 curve through the nodes). Parameter: the clamped chord
    projection, then :data:`NEWTON_3D` Newton steps on ``|C(t) - p|^2`` with the curvature
    term floored at ``FLOOR_3D |C'|^2`` and the parameter clamped to [0, 1]."""
    s1 = ca.sum1 if lib is ca else (lambda a: np.sum(a, axis=0))
    rep = (lambda a: ca.repmat(a, 3, 1)) if lib is ca else (lambda a: a)
    clamp = ((lambda a: ca.fmin(ca.fmax(a, 0.0), 1.0)) if lib is ca
             else (lambda a: np.clip(a, 0.0, 1.0)))
    fmax = ca.fmax if lib is ca else np.maximum
    e = q1 - q0
    L = s1(e * e) ** 0.5
    c = _unit_cols(e, lib)
    m0 = rep(L) * _unit_cols(_unit_cols(q0 - qm, lib) + c, lib)
    m1 = rep(L) * _unit_cols(c + _unit_cols(qp - q1, lib), lib)

    def curve(t: Any) -> tuple[Any, Any, Any]:
        t2, t3 = t * t, t * t * t
        pts = rep(2 * t3 - 3 * t2 + 1) * q0 + rep(t3 - 2 * t2 + t) * m0 \
            + rep(-2 * t3 + 3 * t2) * q1 + rep(t3 - t2) * m1
        d1 = rep(6 * t2 - 6 * t) * q0 + rep(3 * t2 - 4 * t + 1) * m0 \
            + rep(-6 * t2 + 6 * t) * q1 + rep(3 * t2 - 2 * t) * m1
        d2 = rep(12 * t - 6) * q0 + rep(6 * t - 4) * m0 + rep(-12 * t + 6) * q1 \
            + rep(6 * t - 2) * m1
        return pts, d1, d2

    t = clamp(s1((p - q0) * e) / s1(e * e))
    for _ in range(NEWTON_3D):
        pts, d1, d2 = curve(t)
        r = pts - p
        speed = s1(d1 * d1)
        t = clamp(t - s1(r * d1) / fmax(speed + s1(r * d2), FLOOR_3D * speed))
    r = curve(t)[0] - p
    return s1(r * r), t


def extended(Q: Any, lib: Any = ca) -> Any:
    """The nodes (3 x (n+1) columns) with a ghost node reflected beyond each end
    (``2 q_0 - q_1``, ``2 q_n - q_{n-1}``): an end node's bisector tangent is its chord."""
    n = Q.shape[1]
    first, last = 2 * Q[:, 0] - Q[:, 1], 2 * Q[:, n - 1] - Q[:, n - 2]
    return ca.horzcat(first, Q, last) if lib is ca else np.column_stack([first, Q, last])


@dataclass
class Problem3D:
    """The symbolic problem of one pair set (module docstring)."""

    rods: Rods3D
    pairs: Pairs3D
    tol: float = 1e-9
    max_iter: int = 3000
    curve: bool = False
    nlp: dict = field(init=False)

    @property
    def row_size(self) -> int:
        """Coordinates copied per contact row: node and segment (9), with the segment's
        outer neighbours for the C^1 curve rows (15)."""
        return 15 if self.curve else 9

    def __post_init__(self) -> None:
        nA, nB = self.rods.n
        A, B = ca.SX.sym("A", 3, nA + 1), ca.SX.sym("B", 3, nB + 1)
        h, f_z = ca.SX.sym("h"), ca.SX.sym("f_z")
        self.n_rows = len(self.pairs.a_nodes) + len(self.pairs.b_nodes)
        Z = ca.SX.sym("Z", self.row_size, self.n_rows)
        x = ca.vertcat(ca.vec(A), ca.vec(B), h, ca.vec(Z))
        r = self.rods
        energy = (rod_energy(A, r.h_A, r.tangents_A, r.bending, r.extensible)
                  + r.ratio_B * rod_energy(B, r.h_B, r.tangents_B, r.bending,
                                           r.extensible))
        g = [A[2, 0] - h, A[2, nA] - h]
        if not r.extensible:
            for P, hh in ((A, r.h_A), (B, r.h_B)):
                g.append((ca.sum1(_edges(P) ** 2) / ca.DM(hh ** 2).T - 1.0).T)
        if self.n_rows:
            g.append(ca.vec(Z - self._gather(A, B)))
        self.i_contact = int(sum(gi.numel() for gi in g))
        self.families: list[RowFamily] = []
        if self.n_rows:
            self.families = [self._row_family(int(x.numel()) - Z.numel())]
            g += rowwise_rows(x, f_z, self.families)
        self.n_x = int(x.numel())
        self.i_h = 3 * (nA + nB + 2)
        self.nlp = {"x": x, "p": f_z, "f": energy - 2 * f_z * h, "g": ca.vertcat(*g)}
        self.n_g = int(self.nlp["g"].numel())
        self._energy = ca.Function("energy", [x], [energy])
        self._solvers: dict[bool, Any] = {}
        self._derivatives: dict | None = None

    def _row_family(self, i_z: int) -> RowFamily:
        """The contact rows as one row family (:mod:`claspopt.numerics.rowwise`): row ``k`` is
        ``d - 1`` of its own copied coordinates (9 on the polyline, 15 on the curve); its
        gradient and Hessian are derived once (CasADi's automatic Hessian of the unrolled
        Newton steps took 23 s for 400 curve rows, 10 times the polyline rows'; for 4700
        polyline rows at mesh 0.05 the SX Hessian took 13 s CPU per build)."""
        k = self.row_size
        a, p = ca.SX.sym("a", k), ca.SX.sym("p")
        pts = [a[i:i + 3] for i in range(0, k, 3)]
        d2, _ = point_curve_3d(*pts) if self.curve else point_segment_3d(*pts)
        fun = ca.Function("curve_row_3d" if self.curve else "segment_row_3d", [a, p],
                          [ca.sqrt(d2) - 1.0])
        idx = i_z + k * np.arange(self.n_rows)[:, None] + np.arange(k)[None, :]
        return RowFamily(fun, idx, self.i_contact + np.arange(self.n_rows))

    def _gather(self, A: Any, B: Any) -> Any:
        """The points of every contact row (node; segment start; segment end), 9 x rows.
        Each row gets its own copy of its three points (equality constraints): the rows'
        Hessian is then block diagonal, and CasADi builds it in time linear in the rows
        (with shared node variables the SX Hessian took 20 s for 1500 rows)."""
        cols = []
        for P, Q, pairs in ((A, B, self.pairs.a_nodes), (B, A, self.pairs.b_nodes)):
            if not pairs:
                continue
            i, j = (list(v) for v in zip(*pairs, strict=True))
            if self.curve:
                Qe = extended(Q)
                cols.append(ca.vertcat(P[:, i], *(Qe[:, [k + d for k in j]] for d in range(4))))
            else:
                cols.append(ca.vertcat(P[:, i], Q[:, j], Q[:, [k + 1 for k in j]]))
        return ca.horzcat(*cols)

    def solver(self, warm: bool = False) -> Any:
        """The IPOPT ``nlpsol`` (built on first use); ``warm``: the one started from a
        primal-dual point (:func:`claspopt.numerics.ipopt.warm_start_options`)."""
        if warm not in self._solvers:
            opts = ipopt_options(tol=self.tol, max_iter=self.max_iter)
            if warm:
                opts.update(warm_start_options(WARM_MU))
            nlp = self.nlp
            if self.families:
                if self._derivatives is None:
                    self._derivatives = derivative_functions(nlp["x"], nlp["p"], nlp["f"],
                                                             nlp["g"], self.families)
                opts.update(self._derivatives)
                nlp = self._oracle()
            self._solvers[warm] = ca.nlpsol("elastic_clasp_3d", "ipopt", nlp, opts)
        return self._solvers[warm]

    def row_gradients(self, x: np.ndarray) -> np.ndarray:
        """The gradient of every contact row in its copied coordinates (rows x row_size)."""
        if not self.families:
            return np.zeros((0, self.row_size))
        fam = self.families[0]
        a, p = ca.SX.sym("a", self.row_size), ca.SX.sym("p")
        grad = ca.Function("row_grad_3d", [a, p], [ca.gradient(fam.fun(a, p), a)])
        args = np.asarray(x, dtype=float)[fam.idx].T
        return np.asarray(grad.map(fam.n)(args, 0.0)).T

    def _oracle(self) -> dict:
        """The same NLP as an MX graph: the energy and the rows before the contact rows as
        one SX function, the contact rows as the ``map`` of their row function. ``nlpsol``
        then never sees the rows' inlined SX graph (1.2 M nodes for 2,250 curve rows), whose
        set-up took 8-23 s CPU per build while the derivatives it would give are passed in
        (``jac_g``, ``hess_lag``); the iterates are the SX oracle's to 1e-14."""
        x, p = self.nlp["x"], self.nlp["p"]
        head = ca.Function("nlp3d_head", [x, p], [self.nlp["f"],
                                                  self.nlp["g"][:self.i_contact]])
        X, P = ca.MX.sym("x", x.sparsity()), ca.MX.sym("p", p.sparsity())
        f, g0 = head(X, P)
        return {"x": X, "p": P, "f": f, "g": ca.vertcat(g0, *rowwise_rows(X, P,
                                                                          self.families))}

    def bounds(self, x0: np.ndarray, trust: float, fixed_h: float | None
               ) -> tuple[np.ndarray, ...]:
        """``lbx, ubx, lbg, ubg``: the trust box about ``x0``, the clamps fixed, ``h`` free
        (or fixed), equalities, contact rows ``>= 0``."""
        lbx, ubx = x0 - trust, x0 + trust
        lbx[self.i_h + 1:], ubx[self.i_h + 1:] = -np.inf, np.inf
        nA, nB = self.rods.n
        r = self.rods
        for off, n, ends, free_z in ((0, nA, r.ends_A, True), (3 * (nA + 1), nB, r.ends_B,
                                                                False)):
            for node, pos in ((0, ends[0]), (n, ends[1])):
                k = off + 3 * node
                for c in range(3):
                    if c == 2 and free_z:
                        continue
                    lbx[k + c] = ubx[k + c] = pos[c]
        lbx[self.i_h], ubx[self.i_h] = (-np.inf, np.inf) if fixed_h is None else (fixed_h,
                                                                                  fixed_h)
        lbg, ubg = np.zeros(self.n_g), np.zeros(self.n_g)
        ubg[self.i_contact:] = np.inf
        return lbx, ubx, lbg, ubg

    def energy(self, x: np.ndarray) -> float:
        """Stored energy of the whole clasp (without the load term)."""
        return float(self._energy(x))

    def unpack(self, x: np.ndarray) -> dict[str, Any]:
        """Node positions ``A`` (n_A+1 x 3), ``B`` and ``h``."""
        nA, nB = self.rods.n
        k = 3 * (nA + 1)
        return {"A": np.asarray(x[:k]).reshape(nA + 1, 3),
                "B": np.asarray(x[k:k + 3 * (nB + 1)]).reshape(nB + 1, 3),
                "h": float(x[self.i_h])}

    def pack(self, state: dict[str, Any]) -> np.ndarray:
        """The inverse of :meth:`unpack` (the rows' point copies from the nodes)."""
        A, B = np.asarray(state["A"]), np.asarray(state["B"])
        cols = []
        for P, Q, pairs in ((A, B, self.pairs.a_nodes), (B, A, self.pairs.b_nodes)):
            if pairs:
                i, j = (np.asarray(v, dtype=int) for v in zip(*pairs, strict=True))
                if self.curve:
                    Qe = extended(Q.T, np).T
                    cols.append(np.hstack([P[i]] + [Qe[j + d] for d in range(4)]))
                else:
                    cols.append(np.hstack([P[i], Q[j], Q[j + 1]]))
        Z = np.vstack(cols).ravel() if cols else np.zeros(0)
        return np.concatenate([A.ravel(), B.ravel(), [state["h"]], Z])
