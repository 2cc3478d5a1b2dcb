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
from .bvp_rod import RodLaw, rhs, rhs_jac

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

    @property
    def name(self) -> str:
        """The contact type as reported in ``contact_type``."""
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


def _fun(prob: Problem):
    def fun(tau, Y, p):
        la1, la2, lb1, lb2 = prob.seg_lengths(p)
        return np.vstack([la1 * rhs(Y[A1], prob.law_A), la2 * rhs(Y[A2], prob.law_A),
                          lb1 * rhs(Y[B1], prob.law_B), lb2 * rhs(Y[B2], prob.law_B)])
    return fun


def _fun_jac(prob: Problem):
    def jac(tau, Y, p):
        la1, la2, lb1, lb2 = prob.seg_lengths(p)
        m = Y.shape[1]
        dfdy = np.zeros((24, 24, m))
        dfdp = np.zeros((24, len(P_NAMES), m))
        for blk, ln, law, ip, sign in ((A1, la1, prob.law_A, IA, 1.0),
                                       (A2, la2, prob.law_A, IA, -1.0),
                                       (B1, lb1, prob.law_B, IB, 1.0),
                                       (B2, lb2, prob.law_B, IB, -1.0)):
            dfdy[blk, blk] = ln * rhs_jac(Y[blk], law)
            dfdp[blk, ip] = sign * rhs(Y[blk], law)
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
    if getattr(c, which):
        t = rhs(y[:, None], law)[:2, 0]
        return [r[0] ** 2 + r[1] ** 2 - 1.0, r[0] * t[0] + r[1] * t[1]]
    return [p[i] - fixed, p[f]]


def _bc(prob: Problem, c: Contacts, control: tuple[str, float]):
    def bc(ya, yb, p):
        a1, a1e, a2, a2e = ya[A1], yb[A1], ya[A2], yb[A2]
        b1, b1e, b2, b2e = ya[B1], yb[B1], ya[B2], yb[B2]
        zA0, zB0 = a1[1], b1[1]
        f0, fa, fb = p[IF0], p[IFA], p[IFB]
        rA = (a1e[0], a1e[1] - zB0)  # A(a) from B's apex, in A's plane
        rB = (b1e[0], b1e[1] - zA0)  # B(b) from A's apex, in B's plane
        res = [a1[0], a1[2], a1[5] + (f0 * (zA0 - zB0) - 2 * fb * rB[1]) / 2]
        res += _continuity(a1e, a2, fa, *rA)
        res += [a2e[0] - prob.w_A / 2, a2e[1] - p[IH], a2e[2] - prob.clamp_A]
        res += [b1[0], b1[2], b1[5] + (f0 * (zB0 - zA0) - 2 * fa * rA[1]) / 2]
        res += _continuity(b1e, b2, fb, *rB)
        res += [b2e[0] - prob.w_B / 2, b2e[1], b2e[2] + prob.clamp_B]
        res += [a2e[5] - p[IFZ], p[P_NAMES.index(control[0])] - control[1]]
        res += [zB0 - zA0 - 1.0] if c.apex_apex else [f0]
        res += _pair(c, "a", p, rA, a1e, prob.law_A) + _pair(c, "b", p, rB, b1e, prob.law_B)
        return np.array(res)
    return bc


def solve_state(prob: Problem, start: State, control: tuple[str, float], tol: float,
                max_nodes: int) -> State:
    """One ``solve_bvp`` solve from ``start`` with its contact set and the control
    ``(name, value)`` prescribed (``name`` one of ``f_z``, ``h``, ``a``, ``b``)."""
    c = start.contacts
    p0 = np.array(start.p, dtype=float)
    if not c.a:
        p0[IA], p0[IFA] = c.a_fixed, 0.0
    if not c.b:
        p0[IB], p0[IFB] = c.b_fixed, 0.0
    if not c.apex_apex:
        p0[IF0] = 0.0
    p0[P_NAMES.index(control[0])] = control[1]
    y0 = start.y if start.sol is None else start.sol.sol(start.x)
    sol = solve_bvp(_fun(prob), _bc(prob, c, control), start.x, y0, p=p0, tol=tol,
                    max_nodes=max_nodes, bc_tol=tol, fun_jac=_fun_jac(prob))
    if sol.status != 0:
        raise SolverError(f"elastic_clasp/bvp: solve_bvp failed ({c.name}, "
                          f"{control[0]} = {control[1]:g}): {sol.message}",
                          Status.SOLVE_BVP_FAILED)
    return State(sol.x, sol.y, sol.p, c, sol, {"niter": int(sol.niter),
                                                "n_nodes": int(sol.x.size)})
