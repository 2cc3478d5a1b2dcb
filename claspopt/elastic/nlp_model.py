"""The built NLP of method ``nlp``: two planar symmetric half-rods and their contact.

Decision vector, per rod (A then B): node coordinates ``u`` (x for A, y for B) and ``z``
(``n + 1`` each), then the terms' segment variables (``phi``; ``stretch`` with
``extensible``; ``shear`` with ``shearable``), then the wall distance ``h``. Lifted node
positions with the increments as equality constraints keep the Jacobian sparse
(NUMERICS.md). Parameters ``p = (w_A, w_B, clamp_A, clamp_B, f_z, Bbar, EA_B/EA_A)``.

Constraints, in order: the increments of A (``2 n_A``), A's apex and clamp
(``u_0 = 0, u_n = w_A/2, z_n = h``), the same for B (clamp at ``z = 0``), then the hard
contact rows: every node of A in its window against every segment of B in its window, then
B's nodes against A's segments, ``d - dc (+ relax) >= 0``. For points in orthogonal planes
``d^2 = x_A^2 + dist2((0, z_A), segment of B in the (y, z) plane)`` (and the same with A and B
exchanged). The rows of the two apex nodes measure the distance to the other rod's C^1 curve
(cubic Hermite through its nodes, :mod:`claspopt.elastic.nlp_curve`): the contacts of the
frictionless clasp are each rod's apex against the other rod, and on a curve whose normal
turns continuously their location, and theta there, converge at O(h^2) instead of sticking
to the polyline's vertices. The other nodes' rows use the clamped projection on the polyline
(exact, C^1), relaxed by the segment's sagitta so that they stay a safeguard and do not bind
before the curve rows. The mirror halves need no rows: a point on the other rod's symmetry
axis is as far from a segment as from its mirror image.

Objective (half of the clasp's potential): ``U_A + U_B (+ 2 C_quarter) - f_z h``.

Derivatives: every contact row, and every term of the compliant pair energy, is a row family
of :mod:`claspopt.elastic.nlp_rows` whose gradient and Hessian are assembled row by row
(:mod:`claspopt.numerics.rowwise`); CasADi differentiates the rest (kinematics, ends, rod
energies). Measured at configuration 3 (extensible, f_z = 0.05, mesh 0.05, 673 variables,
1,942 rows): CasADi's own Hessian of the same NLP was 3.8 million instructions per
evaluation, the assembled one 1.7 million (14 instead of 41 ms per call), and a compliant
problem's build 33 s of CasADi Hessian (``rowwise=False`` keeps CasADi's derivatives: the
baseline of the bench and of the tests).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from ..numerics.ipopt import NO_NLP_GRAD, ipopt_options, nlpsol_without_lam_p, warm_start_options
from ..numerics.rowwise import RowFamily, derivative_functions, objective_gradient
from ..numerics.rowwise import rows as rowwise_rows
from .nlp_mesh import Mesh
from .nlp_pairs import Pairs
from .nlp_rows import families_of, pair_families, row_layout
from .terms import ElasticTerms, RodView

__all__ = ["ElasticNLP", "RodSlices", "N_PARAMS", "NO_NLP_GRAD"]

N_PARAMS = 7
#: with ``compliant_contact`` the node-to-segment rows stay as a safeguard at this fraction
#: of the contact distance: inactive at the solution (the Hertz overlap is ~0.1 D at
#: f_z = 0.05), they keep the iterates from tunnelling through the other tube, where the
#: pair energy is zero again (a cold compliant solve did that and never converged)
COMPLIANT_FLOOR = 0.5
#: orientation of the rods' z increments: A rises from its apex, B falls from it
SIGN = {"A": 1.0, "B": -1.0}


@dataclass
class RodSlices:
    """Where one rod's variables sit in the decision vector."""

    u: slice
    z: slice
    seg: dict[str, slice]


@dataclass
class ElasticNLP:
    """The symbolic problem for one pair of meshes and one effect set (built once)."""

    terms: ElasticTerms
    mesh_A: Mesh
    mesh_B: Mesh
    pairs: Pairs
    tol: float = 1e-9
    max_iter: int = 3000
    #: hard rows against the C^1 curve (False: the plain polyline rows, the cold start)
    smooth: bool = True
    #: derivatives of the row families row by row (False: CasADi's own of the same f and g)
    rowwise: bool = True
    nlp: dict = field(init=False)

    def __post_init__(self) -> None:
        p = ca.SX.sym("p", N_PARAMS)
        self.slices: dict[str, RodSlices] = {}
        parts, o = [], 0
        rods: dict[str, tuple[ca.SX, ca.SX, RodView]] = {}
        for name, mesh in (("A", self.mesh_A), ("B", self.mesh_B)):
            u, z, view, o = self._rod_symbols(name, mesh, p, o, parts)
            rods[name] = (u, z, view)
        wall = ca.SX.sym("h")
        parts.append(wall)
        self.i_h = o
        x = ca.vertcat(*parts)
        g, self.i_bc = [], {}
        self.views = rods
        for name, (u, z, view) in rods.items():
            g += self._kinematics(u, z, view, SIGN[name])
            self.i_bc[name] = sum(int(gi.numel()) for gi in g)
            w = p[0] if name == "A" else p[1]
            g += [u[0], u[-1] - w / 2, z[-1] - (wall if name == "A" else 0.0)]
        self.i_contact = sum(int(gi.numel()) for gi in g)
        self.x_sym, self.p_sym, self.i_contact_start = x, p, self.i_contact
        self.families: list[RowFamily] = []
        self.objective: list[RowFamily] = []
        self._row_counts: list[int] = []
        energy = self.terms.rod_energy(rods["A"][2]) + self.terms.rod_energy(rods["B"][2])
        contact = self._contact(rods)
        g += contact["rows"]
        self.n_contact = len(contact["rows"])
        # the objective families' terms (the compliant pair energy, both quarters) are
        # differentiated row by row, the rest of f by CasADi
        self._f_rest = energy - p[4] * wall
        f = self._f_rest
        if contact["energy"] is not None:
            f = f + contact["energy"]
        self.nlp = {"x": x, "p": p, "f": f, "g": ca.vertcat(*g)}
        self.n_x, self.n_g = int(x.numel()), int(self.nlp["g"].numel())
        self._energy = ca.Function("energy", [x, p], [energy + (
            0 if contact["energy"] is None else contact["energy"])])
        self._solvers: dict[bool, Any] = {}
        self._derivatives: dict[str, Any] | None = None

    def _rod_symbols(self, name: str, mesh: Mesh, p: ca.SX, o: int, parts: list
                     ) -> tuple[ca.SX, ca.SX, RodView, int]:
        n = mesh.n
        u, z = ca.SX.sym(f"u_{name}", n + 1), ca.SX.sym(f"z_{name}", n + 1)
        parts += [u, z]
        sl = RodSlices(u=slice(o, o + n + 1), z=slice(o + n + 1, o + 2 * n + 2), seg={})
        o += 2 * n + 2
        seg = {}
        for var in self.terms.segment_variables:
            seg[var] = ca.SX.sym(f"{var}_{name}", n)
            parts.append(seg[var])
            sl.seg[var] = slice(o, o + n)
            o += n
        self.slices[name] = sl
        ratio = 1.0 if name == "A" else p[6]
        view = RodView(h=np.asarray(mesh.h), phi=seg["phi"], stretch=seg.get("stretch"),
                       shear=seg.get("shear"), clamp_angle=p[2] if name == "A" else p[3],
                       stiffness=ratio, bending=p[5])
        return u, z, view, o

    def _kinematics(self, u: ca.SX, z: ca.SX, view: RodView, sign: float) -> list:
        n = len(view.h)
        a, b = ElasticTerms.increment(view, ca)
        return [u[1:] - u[:n] - a, z[1:] - z[:n] - sign * b]

    def _contact(self, rods: dict) -> dict[str, Any]:
        """Hard rows (node-to-segment, both directions) or the compliant pair energy."""
        terms = self.terms
        if terms.has("compliant_contact"):
            rows = self._segment_rows(rods, COMPLIANT_FLOOR, smooth=False)
            self.objective = pair_families(
                self.pairs.nodes, (_trapezoid(self.mesh_A), _trapezoid(self.mesh_B)),
                (self.mesh_A.n, self.mesh_B.n), (self.slices["A"], self.slices["B"]),
                terms, N_PARAMS)
            terms_f = rowwise_rows(self.x_sym, self.p_sym, self.objective)
            return {"rows": rows, "energy": ca.sum1(ca.vertcat(*terms_f)) if terms_f
                    else ca.SX(0.0)}
        return {"rows": self._segment_rows(rods, 1.0, self.smooth), "energy": None}

    def _segment_rows(self, rods: dict, scale: float, smooth: bool = True) -> list:
        """``d - scale * dc`` of the node-to-segment pairs in both directions (``scale`` 1:
        hard contact; ``COMPLIANT_FLOOR``: the safeguard of the compliant contact). With
        ``smooth`` (hard contact) the rows of each apex node are written against the other
        rod's C^1 curve and the other nodes' rows against its polyline relaxed by the
        segment's sagitta (:func:`~claspopt.elastic.nlp_curve.apex_and_safeguard_rows`);
        without, every row against the polyline. Every row is one of the row families of
        :mod:`claspopt.elastic.nlp_rows` (derivatives assembled row by row)."""
        rows = []
        for direction, pairs in enumerate((self.pairs.a_nodes, self.pairs.b_nodes)):
            if not pairs:
                continue
            i, j = (np.asarray(v, dtype=int) for v in zip(*pairs, strict=True))
            rows.append(self._family_rows(i, j, scale, smooth, direction))
        if self.terms.has("non_penetration"):
            rows = self.terms.get("non_penetration").contact_constraints(ca.vertcat(*rows),
                                                                         0.0)
        return rows

    def _family_rows(self, i: np.ndarray, j: np.ndarray, scale: float, smooth: bool,
                     direction: int) -> ca.SX:
        """The rows of one direction (node ``i`` of rod p against segment ``j`` of rod q),
        grouped into :class:`~claspopt.numerics.rowwise.RowFamily` objects by their kind and
        local piece (:func:`~claspopt.elastic.nlp_rows.row_layout`), in the pairs' order."""
        names = ("A", "B") if direction == 0 else ("B", "A")
        sp, sq = self.slices[names[0]], self.slices[names[1]]
        meshes = {"A": self.mesh_A, "B": self.mesh_B}
        n_p, n_q = meshes[names[0]].n, meshes[names[1]].n
        offset = self.i_contact_start + sum(self._row_counts)
        out: list[Any] = [None] * len(i)
        for kind, where, at in row_layout(i, j, n_q, smooth):
            fams = families_of(kind, where, i[at], j[at], offset + at, (n_p, n_q), (sp, sq),
                               scale, self.terms, N_PARAMS)
            self.families += fams
            terms = rowwise_rows(self.x_sym, self.p_sym, fams)
            total = terms[0] if len(terms) == 1 else terms[0] + terms[1]
            for k, r in zip(at, ca.vertsplit(total), strict=True):
                out[k] = r
        self._row_counts.append(len(i))
        return ca.vertcat(*out)

    @property
    def n_pairs(self) -> tuple[int, int]:
        """Rows of A's nodes against B's segments, and of B's nodes against A's."""
        return len(self.pairs.a_nodes), len(self.pairs.b_nodes)

    def solver(self, warm: bool) -> Any:
        """The IPOPT ``nlpsol`` (cold or warm-start options), built on first use. With
        ``rowwise`` the solvers are given the problem's :meth:`functions` and the NLP as one
        call of an SX function in an MX graph. Measured at configuration 3 with all effects
        (1,010 variables, CasADi 3.8, CPU seconds in one process on a loaded machine):
        ``nlpsol`` of the SX expressions given the derivative functions, 2.0 s per solver;
        of this MX call, 0.7 s: that was ``nlpsol``'s ``nlp_grad``, the reverse derivative
        of ``f`` and ``g`` (``SXFunction::init`` of the NLP's adjoint: ``reverse(1)`` of the
        call alone took 0.77 s) for the multipliers of the parameters, which nothing reads;
        :data:`NO_NLP_GRAD` drops it: 0.77 -> 0.003 s per solver, the same solution (unit
        test)."""
        if warm not in self._solvers:
            opts = ipopt_options(tol=self.tol, max_iter=self.max_iter,
                                 **(warm_start_options() if warm else {}))
            problem = self.nlp
            if self.rowwise and (self.families or self.objective):
                opts.update(self.functions())
                problem = self._mx_nlp()
            self._solvers[warm] = nlpsol_without_lam_p("elastic_clasp", problem, opts)
        return self._solvers[warm]

    def functions(self) -> dict[str, Any]:
        """``grad_f``, ``jac_g`` and ``hess_lag`` of the problem in ``nlpsol``'s signatures
        (built once; shared by the cold and the warm solver and by the Newton corrector,
        :mod:`claspopt.elastic.nlp_newton`, which so needs no solver). With ``rowwise`` the
        row families' derivatives of :func:`~claspopt.numerics.rowwise.derivative_functions`
        and the gradient of ``f`` (with objective families, the compliant pair energy,
        assembled by :func:`~claspopt.numerics.rowwise.objective_gradient`; else CasADi's SX
        gradient); without, the warm solver's own functions."""
        if self._derivatives is None:
            if not (self.rowwise and (self.families or self.objective)):
                s = self.solver(True)
                return {k: s.get_function(f"nlp_{n}") for k, n in
                        (("grad_f", "grad_f"), ("jac_g", "jac_g"), ("hess_lag", "hess_l"))}
            x, p, f = self.nlp["x"], self.nlp["p"], self.nlp["f"]
            der = derivative_functions(x, p, f, self.nlp["g"], self.families,
                                       self.objective, self._f_rest)
            der["grad_f"] = (objective_gradient(x, p, self._f_rest, self.objective)
                             if self.objective else
                             ca.Function("grad_f", [x, p], [f, ca.gradient(f, x)],
                                         ["x", "p"], ["f", "grad_f_x"]))
            self._derivatives = der
        return self._derivatives

    def _mx_nlp(self) -> dict[str, Any]:
        """The NLP as one call of the SX function ``(x, p) -> (f, g)`` (``nlpsol`` of the SX
        expressions spent about 1 s more per solver, given every derivative)."""
        fg = ca.Function("nlp_fg", [self.nlp["x"], self.nlp["p"]],
                         [self.nlp["f"], self.nlp["g"]])
        x, p = ca.MX.sym("x", self.n_x), ca.MX.sym("p", N_PARAMS)
        f, g = fg(x, p)
        return {"x": x, "p": p, "f": f, "g": g}

    @property
    def n_solvers(self) -> int:
        """IPOPT solvers built so far (cold and warm options: at most 2)."""
        return len(self._solvers)

    def bounds(self, fixed_h: float | None) -> tuple[np.ndarray, ...]:
        """``lbx, ubx, lbg, ubg``: stretches in [0.2, 5], the wall distance fixed or free,
        equalities for kinematics and ends, contact rows ``>= 0``."""
        lbx, ubx = np.full(self.n_x, -np.inf), np.full(self.n_x, np.inf)
        for sl in self.slices.values():
            if "stretch" in sl.seg:
                lbx[sl.seg["stretch"]], ubx[sl.seg["stretch"]] = 0.2, 5.0
        if fixed_h is not None:
            lbx[self.i_h] = ubx[self.i_h] = fixed_h
        lbg, ubg = np.zeros(self.n_g), np.zeros(self.n_g)
        ubg[self.i_contact:] = np.inf
        return lbx, ubx, lbg, ubg

    def energy(self, x: np.ndarray, p: np.ndarray) -> float:
        """Stored energy of the two half-rods (and twice the quarter contact energy)."""
        return float(self._energy(x, p))

    def unpack(self, x: np.ndarray) -> dict[str, dict[str, np.ndarray]]:
        """Per rod: ``u``, ``z`` and the segment variables; and ``h``."""
        out: dict[str, Any] = {"h": float(x[self.i_h])}
        for name, sl in self.slices.items():
            out[name] = {"u": x[sl.u], "z": x[sl.z],
                         **{k: x[v] for k, v in sl.seg.items()}}
        return out

    def pack(self, state: dict[str, Any]) -> np.ndarray:
        """The inverse of :meth:`unpack` (missing segment variables: 1 for a stretch, else
        0)."""
        x = np.zeros(self.n_x)
        x[self.i_h] = state["h"]
        for name, sl in self.slices.items():
            x[sl.u], x[sl.z] = state[name]["u"], state[name]["z"]
            for k, v in sl.seg.items():
                x[v] = state[name].get(k, 1.0 if k == "stretch" else 0.0)
        return x


def _trapezoid(mesh: Mesh) -> np.ndarray:
    """Trapezoid weights (reference length) of the nodes, half weight at the apex."""
    h = np.asarray(mesh.h)
    return np.concatenate([[h[0] / 2], (h[:-1] + h[1:]) / 2, [h[-1] / 2]])
