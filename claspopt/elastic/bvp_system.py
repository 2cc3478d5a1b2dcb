"""The multipoint BVP of method ``bvp``: two symmetric half-rods with point contacts.

Contact pairs of the half-rods (by the symmetry of the frictionless clasp each pair stands for
its mirror images; :class:`Contacts` says which are active):

* ``apex_apex``: A's apex on B's apex, force ``f0`` on each apex (the whole rod's);
* ``B_apex_on_A`` (``a``): B's apex touches A at ``s_A = +-a``, force ``f_a`` at each point;
* ``A_apex_on_B`` (``b``): A's apex touches B at ``s_B = +-b``, force ``f_b`` at each point.

Each half-rod is two segments, apex to ``a`` (``b``) and on to the clamp, each mapped to
``tau in [0, 1]`` with its reference length as a parameter (an inactive split sits at a fixed
arc length and carries no force). The force of a point contact acts along the line of centres
``r_A - r_B`` (unit length at contact), so the half-rod's internal force jumps by
``-f_a (r_A(a) - r_B(0))`` at ``a`` and its apex value is half the whole apex force:
``n_zA(0+) = -(f0 (z_A0 - z_B0) + 2 f_b (z_A0 - z_B(b)))/2``, and the same for B.

Unknown parameters ``p = (a, b, f0, f_a, f_b, h, f_z)``; extra equations: the clamp force
``n_zA = f_z``, the control (``f_z``, ``h``, ``a`` or ``b`` prescribed), and per active pair the
contact distance 1 and, off the apex, the stationarity of the distance
``(r_A(a) - r_B(0)) . t_A(a) = 0``; per inactive pair ``f = 0`` and the split fixed.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from scipy.integrate import solve_bvp

from ..result import SolverError, Status
from .bvp_rod import RodLaw, arc_rhs, arc_rhs_jac, rhs, rhs_jac

__all__ = ["Contacts", "Problem", "State", "solve_state", "P_NAMES"]

P_NAMES = ("a", "b", "f0", "f_a", "f_b", "h", "f_z")
IA, IB, IF0, IFA, IFB, IH, IFZ = range(7)
A1, A2, B1, B2 = (slice(0, 6), slice(6, 12), slice(12, 18), slice(18, 24))


@dataclass(frozen=True)
class Contacts:
    """Which contact pairs are active, and where the split of an inactive one sits."""

    apex_apex: bool = True
    a: bool = False
    b: bool = False
    a_fixed: float = 1.0
    b_fixed: float = 1.0
    arc_A: bool = False
    arc_B: bool = False

    @property
    def name(self) -> str:
        """The contact type as reported in ``contact_type``."""
        if self.arc_A or self.arc_B:
            return "+".join((["A_wraps_B_apex"] if self.arc_A else [])
                            + (["B_wraps_A_apex"] if self.arc_B else []))
        parts = (["apex_apex"] if self.apex_apex else []) + (
            ["B_apex_on_A"] if self.a else []) + (["A_apex_on_B"] if self.b else [])
        if self.a and self.b and not self.apex_apex:
            return "diamond"
        return "+".join(parts) or "none"


@dataclass(frozen=True)
class Problem:
    """Geometry and laws of the two half-rods (lengths in D, angles in radians)."""

    half_A: float
    half_B: float
    w_A: float
    w_B: float
    clamp_A: float
    clamp_B: float
    law_A: RodLaw
    law_B: RodLaw
    rigid_A: bool = False
    rigid_B: bool = False

    def seg_lengths(self, p: np.ndarray) -> tuple[float, float, float, float]:
        return p[IA], self.half_A - p[IA], p[IB], self.half_B - p[IB]


@dataclass
class State:
    """A ``solve_bvp`` solution (or a first iterate: ``sol`` is ``None``)."""

    x: np.ndarray
    y: np.ndarray
    p: np.ndarray
    contacts: Contacts
    sol: Any = None
    info: dict = field(default_factory=dict)

    def value(self, name: str) -> float:
        return float(self.p[P_NAMES.index(name)])

    def with_contacts(self, contacts: Contacts) -> State:
        return replace(self, contacts=contacts, sol=None)


def _rhs(Y: np.ndarray, law: RodLaw, rigid: bool, arc: bool = False) -> np.ndarray:
    """The rod's ``d/ds``; a rigid straight rod (inextensible, as long as its clamp distance)
    has ``u' = 1`` and nothing else changes; a wrapped segment follows :func:`arc_rhs`."""
    if arc:
        return arc_rhs(Y, law)
    if not rigid:
        return rhs(Y, law)
    out = np.zeros_like(Y)
    out[0] = 1.0
    return out


def _segments(prob: Problem, c: Contacts, p: np.ndarray) -> tuple:
    la1, la2, lb1, lb2 = prob.seg_lengths(p)
    return ((A1, la1, prob.law_A, IA, 1.0, prob.rigid_A, c.arc_A),
            (A2, la2, prob.law_A, IA, -1.0, prob.rigid_A, False),
            (B1, lb1, prob.law_B, IB, 1.0, prob.rigid_B, c.arc_B),
            (B2, lb2, prob.law_B, IB, -1.0, prob.rigid_B, False))


def _fun(prob: Problem, c: Contacts):
    def fun(tau, Y, p):
        return np.vstack([ln * _rhs(Y[blk], law, rigid, arc)
                          for blk, ln, law, _, _, rigid, arc in _segments(prob, c, p)])
    return fun


def _fun_jac(prob: Problem, c: Contacts):
    def jac(tau, Y, p):
        m = Y.shape[1]
        dfdy = np.zeros((24, 24, m))
        dfdp = np.zeros((24, len(P_NAMES), m))
        for blk, ln, law, ip, sign, rigid, arc in _segments(prob, c, p):
            if arc:
                dfdy[blk, blk] = ln * arc_rhs_jac(Y[blk], law)
            elif not rigid:
                dfdy[blk, blk] = ln * rhs_jac(Y[blk], law)
            dfdp[blk, ip] = sign * _rhs(Y[blk], law, rigid, arc)
        return dfdy, dfdp
    return jac


def _continuity(end: np.ndarray, start: np.ndarray, f: float, du: float, dz: float) -> list:
    """Position, angle and curvature continuous; ``n`` jumps by ``-f (du, dz)``."""
    return [start[0] - end[0], start[1] - end[1], start[2] - end[2], start[3] - end[3],
            start[4] - (end[4] - f * du), start[5] - (end[5] - f * dz)]


def _pair(c: Contacts, which: str, p: np.ndarray, r: tuple, y: np.ndarray,
          law: RodLaw) -> list:
    """Contact equations of pair ``which`` (``a`` or ``b``): ``r`` the in-plane vector from
    the other rod's apex to the contact point, ``y`` the state there (its centreline tangent
    ``r'``, which with shear is not ``d3``)."""
    i, f, fixed = (IA, IFA, c.a_fixed) if which == "a" else (IB, IFB, c.b_fixed)
    if (c.arc_A and which == "a") or (c.arc_B and which == "b"):
        return []  # the arc's own conditions (see _arc) replace distance and stationarity
    if getattr(c, which):
        t = rhs(y[:, None], law)[:2, 0]
        return [r[0] ** 2 + r[1] ** 2 - 1.0, r[0] * t[0] + r[1] * t[1]]
    return [p[i] - fixed, p[f]]


def _rod_bc(first: np.ndarray, first_end: np.ndarray, second: np.ndarray,
            second_end: np.ndarray, apex_nz: float, jump: tuple, clamp: tuple,
            rigid: bool, z_rigid: float) -> list:
    """Apex symmetry, the point force at the split, the clamp; a rigid rod is pinned along
    its chord instead (its clamp conditions then hold identically)."""
    if rigid:
        res = [first[0], first[1] - z_rigid, first[2], first[3], first[4], first[5] + apex_nz]
        return res + _continuity(first_end, second, *jump)
    res = [first[0], first[2], first[5] + apex_nz] + _continuity(first_end, second, *jump)
    return res + [second_end[0] - clamp[0], second_end[1] - clamp[1], second_end[2] - clamp[2]]


def _arc(prob: Problem, c: Contacts, a1: np.ndarray, b1: np.ndarray) -> list:
    """A wrapped apex segment starts one diameter from the partner's apex with the circle's
    curvature ``+-e`` (then it stays on the circle: :func:`arc_rhs`)."""
    res = []
    for on, y, other, law, sign in ((c.arc_A, a1, b1, prob.law_A, 1.0),
                                    (c.arc_B, b1, a1, prob.law_B, -1.0)):
        if on:
            e = law.stretch(np.array([y[4]]))[0]  # N = n_u at the apex (theta = 0)
            res += [y[1] - (other[1] - sign), y[3] - sign * e]
    return res


def _bc(prob: Problem, c: Contacts, control: tuple[str, float]):
    def bc(ya, yb, p):
        a1, a1e, a2, a2e = ya[A1], yb[A1], ya[A2], yb[A2]
        b1, b1e, b2, b2e = ya[B1], yb[B1], ya[B2], yb[B2]
        zA0, zB0 = a1[1], b1[1]
        f0, fa, fb = p[IF0], p[IFA], p[IFB]
        rA = (a1e[0], a1e[1] - zB0)  # A(a) from B's apex, in A's plane
        rB = (b1e[0], b1e[1] - zA0)  # B(b) from A's apex, in B's plane
        # the apex's n_z: half the apex point forces; a partner wrapped on this apex loads
        # it with its whole contact force, -n_z of the partner beyond its touch-down
        nzA = b2[5] if c.arc_B else (f0 * (zA0 - zB0) - 2 * fb * rB[1]) / 2
        nzB = (a2[5] if c.arc_A else (f0 * (zB0 - zA0) - 2 * fa * rA[1]) / 2)
        res = _rod_bc(a1, a1e, a2, a2e, nzA, (fa, *rA),
                      (prob.w_A / 2, p[IH], prob.clamp_A), prob.rigid_A, p[IH])
        res += _rod_bc(b1, b1e, b2, b2e, nzB, (fb, *rB),
                       (prob.w_B / 2, 0.0, -prob.clamp_B), prob.rigid_B, 0.0)
        res += _arc(prob, c, a1, b1)
        res += [a2e[5] - p[IFZ], p[P_NAMES.index(control[0])] - control[1]]
        res += [zB0 - zA0 - 1.0] if c.apex_apex else [f0]
        res += _pair(c, "a", p, rA, a1e, prob.law_A) + _pair(c, "b", p, rB, b1e, prob.law_B)
        return np.array(res)
    return bc


#: nodes of the uniform mesh every solve starts from (solve_bvp only ever adds nodes: a mesh
#: inherited from a rough first iterate stays needlessly fine)
START_NODES = 301
#: residual tolerance of the preliminary solve from a first iterate that is not a solution
ROUGH_TOL = 1e-3


def _solve(prob: Problem, c: Contacts, control: tuple[str, float], x0: np.ndarray,
           y0: np.ndarray, p0: np.ndarray, tol: float, max_nodes: int):
    sol = solve_bvp(_fun(prob, c), _bc(prob, c, control), x0, y0, p=p0, tol=tol,
                    max_nodes=max_nodes, bc_tol=tol, fun_jac=_fun_jac(prob, c))
    if sol.status != 0:
        raise SolverError(f"elastic_clasp/bvp: solve_bvp failed ({c.name}, "
                          f"{control[0]} = {control[1]:g}): {sol.message}",
                          Status.SOLVE_BVP_FAILED)
    return sol


def solve_state(prob: Problem, start: State, control: tuple[str, float], tol: float,
                max_nodes: int) -> State:
    """One ``solve_bvp`` solve from ``start`` with its contact set and the control
    ``(name, value)`` prescribed (``name`` one of ``f_z``, ``h``, ``a``, ``b``). A start that
    is a first iterate (no ``sol``) is solved at :data:`ROUGH_TOL` first; every final solve
    starts from the previous solution resampled on :data:`START_NODES` uniform nodes."""
    c = start.contacts
    p0 = np.array(start.p, dtype=float)
    if not c.a:
        p0[IA], p0[IFA] = c.a_fixed, 0.0
    if not c.b:
        p0[IB], p0[IFB] = c.b_fixed, 0.0
    if not c.apex_apex:
        p0[IF0] = 0.0
    p0[P_NAMES.index(control[0])] = control[1]
    niter = 0
    if start.sol is None and tol < ROUGH_TOL:
        rough = _solve(prob, c, control, start.x, start.y, p0, ROUGH_TOL, max_nodes)
        fine_from, p0, niter = rough.sol, rough.p, int(rough.niter)
    else:
        fine_from = start.sol.sol if start.sol is not None else None
    x0 = np.linspace(0.0, 1.0, START_NODES)
    y0 = fine_from(x0) if fine_from is not None else start.y
    if fine_from is None:
        x0 = start.x
    sol = _solve(prob, c, control, x0, y0, p0, tol, max_nodes)
    return State(sol.x, sol.y, sol.p, c, sol, {"niter": niter + int(sol.niter),
                                                "n_nodes": int(sol.x.size)})
