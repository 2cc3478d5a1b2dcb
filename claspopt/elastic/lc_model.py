"""The line-contact boundary-value problem of two thinned half-rods, collocated (CasADi).

Two planar symmetric half-rods (rod A in y = 0 from its apex to the clamp at (w_A/2, h), rod B
in x = 0 from its apex to (w_B/2, 0), as method ``bvp``), states ``(u, z, theta, m, n_u,
n_z)`` per rod with the bending moment ``m`` (not the curvature: the thinned ``EI/lam^2``,
:mod:`claspopt.elastic.lc_law`). The contact is a curve in the ``(s_A, s_B)`` plane from
A's apex against ``s_B = b`` (``t = 0``) to B's apex against ``s_A = a`` (``t = 1``), run by
one parameter with ``s_A' = alpha``, ``s_B' = -beta``, ``alpha + beta = a + b`` (so the curve
may leave an end vertically or horizontally: one rod wrapping the other's apex). On it both
rods' balance laws hold on the common parameter with the pressure ``rho`` per unit ``t``
(``rho/alpha`` per length of A, ``rho/beta`` of B) along the line of centres, and (``W``
the linear or the neo-Hookean axial law, ``LineProblem.neo_hookean``, :mod:`lc_law`)

* A's axial relation with the contact's term, ``alpha (W'(lam_A) - m^2 lam_A/EI - N_A) +
  rho D'(lam_A)/2 = 0``, for the algebraic ``lam_A``;
* B's, solved for the pressure: ``rho = -2 beta B_B / D'(lam_B)``, ``B_B = W'(lam_B) -
  m_B^2 lam_B/EI - N_B``, with ``lam_B`` a state;
* the tangency ``dG/ds_B = 0`` (``G`` the surface gap with the thinned diameters), solved for
  ``lam_B' = -2 beta (dd/ds_B) / D'(lam_B)``; with the contact ``G = 0`` (for the algebraic
  ``beta``) it makes ``dG/ds_A = 0`` as well: the gap is stationary across the curve.

This is an index-1 DAE: ``G = 0`` depends on ``beta`` through ``rho`` and ``lam_A`` (the
thinning's local release of the contact; without thinning the problem is of high index and
its solutions are point contacts, method ``bvp``). Off the curve each rod is free (``n``
constant, ``lam`` explicit, or Newton steps for the neo-Hookean law) to its clamp. Unknowns
``(a, b, h)`` with ``f_z`` imposed (or ``(a, b, f_z)`` with ``h`` imposed).
Conditions: apex symmetry (``u = 0``, ``theta = 0``, ``n_z = 0``: no point force at an apex,
inadmissible with thinning), ``s_A(0) = 0``, ``s_A(1) = a``, ``s_B(0) = b`` (``s_B(1) = 0``
follows), continuity into the free parts, the clamps, and the two contact ends: the
pressure on B at ``s_B = b`` vanishes (``B_B(0) = 0``) and so does A's at ``s_A = a``
(``G(1) = 0`` with A's free stretch), else a stretch jump at the end of the pressure would
make the thinned rods overlap just beyond it. 30 conditions for 30 unknowns.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from . import lc_law as law
from .lc_colloc import Grid, Part

__all__ = ["LineProblem", "LineModel", "rod_rhs", "axial", "pressure"]


@dataclass(frozen=True)
class LineProblem:
    """Geometry, laws and load of the two half-rods (lengths in D, forces in EA of A)."""

    half_A: float
    half_B: float
    w_A: float
    w_B: float
    clamp_A: float
    clamp_B: float
    EA_A: float
    EI_A: float
    EA_B: float
    EI_B: float
    f_z: float | None
    h: float | None = None
    neo_hookean: bool = False   # the axial law W (lc_law): neo-Hookean, else linear


def rod_rhs(y, lam, EI: float):
    """``d/ds`` of ``(u, z, theta, m, n_u, n_z)`` without distributed load."""
    c, s = ca.cos(y[2]), ca.sin(y[2])
    n1 = -y[4] * s + y[5] * c
    return ca.vertcat(lam * c, lam * s, law.curvature(y[3], lam, EI), -lam * n1, 0, 0)


def axial(y):
    """``N = n . d3``."""
    return y[4] * ca.cos(y[2]) + y[5] * ca.sin(y[2])


def _grad(yA, yB):
    """Centreline distance and its gradients in A's and B's planes."""
    dz = yA[1] - yB[1]
    d = ca.sqrt(yA[0] ** 2 + yB[0] ** 2 + dz ** 2)
    return d, ca.vertcat(yA[0], dz) / d, ca.vertcat(yB[0], -dz) / d


def pressure(yB, lamB, beta, EA: float, EI: float, neo: bool = False):
    """``rho = -2 beta B_B / D'(lam_B)`` (module docstring)."""
    bracket = law.axial_force(lamB, EA, neo) - yB[3] ** 2 * lamB / EI - axial(yB)
    return -2.0 * beta * bracket / law.diameter_rate(lamB)


#: states of the contact part: A (6), B (6), s_A, s_B, lam_B
NS_C = 15


class LineModel:
    """The collocated NLP (a square root-finding problem solved by IPOPT)."""

    def __init__(self, prob: LineProblem, grids: tuple[Grid, Grid, Grid]):
        self.prob = prob
        opti = self.opti = ca.Opti()
        self.a, self.b, self.h = opti.variable(), opti.variable(), opti.variable()
        self.f_z = opti.variable() if prob.f_z is None else prob.f_z
        self.C = Part(opti, grids[0], NS_C, 2)
        self.FA = Part(opti, grids[1], 6, 0)
        self.FB = Part(opti, grids[2], 6, 0)
        self._contact()
        self._free()
        self._boundary()

    def _contact(self) -> None:
        P, c, neo = self.prob, self.a + self.b, self.prob.neo_hookean

        def f(y, z):
            yA, yB, lamB = y[0:6], y[6:12], y[14]
            lamA, beta = ca.exp(z[0]), z[1]
            _, gA, gB = _grad(yA, yB)
            rho = pressure(yB, lamB, beta, P.EA_B, P.EI_B, neo)
            alpha = c - beta
            fA = alpha * rod_rhs(yA, lamA, P.EI_A) - ca.vertcat(0, 0, 0, 0, rho * gA)
            fB = -beta * rod_rhs(yB, lamB, P.EI_B) + ca.vertcat(0, 0, 0, 0, rho * gB)
            tB = lamB * ca.vertcat(ca.cos(yB[2]), ca.sin(yB[2]))
            dlamB = -2.0 * beta * ca.dot(gB, tB) / law.diameter_rate(lamB)
            return ca.vertcat(fA, fB, alpha, -beta, dlamB)

        def g(y, z, zt):
            yA, yB, lamB = y[0:6], y[6:12], y[14]
            lamA, beta = ca.exp(z[0]), z[1]
            d, _, _ = _grad(yA, yB)
            rho = pressure(yB, lamB, beta, P.EA_B, P.EI_B, neo)
            rA = (c - beta) * law.axial_residual(lamA, axial(yA), yA[3], 0.0, P.EA_A, P.EI_A,
                                                 neo)
            return ca.vertcat(rA + law.contact_axial(rho, lamA),
                              d - (law.diameter(lamA) + law.diameter(lamB)) / 2)

        self.C.impose(f, g)

    def _free(self) -> None:
        P = self.prob
        for part, half, split, EA, EI in ((self.FA, P.half_A, self.a, P.EA_A, P.EI_A),
                                          (self.FB, P.half_B, self.b, P.EA_B, P.EI_B)):
            def f(y, z, half=half, split=split, EA=EA, EI=EI):
                lam = law.free_stretch(axial(y), y[3], EA, EI, P.neo_hookean)
                return (half - split) * rod_rhs(y, lam, EI)
            part.impose(f)

    def _boundary(self) -> None:
        P, o, C = self.prob, self.opti, self.C
        c0, c1 = C.start, C.end
        o.subject_to(ca.vertcat(c0[0], c0[2], c0[5]) == 0)          # A's apex
        o.subject_to(ca.vertcat(c1[6], c1[8], c1[11]) == 0)         # B's apex
        o.subject_to(ca.vertcat(c0[12], c1[12] - self.a, c0[13] - self.b) == 0)
        o.subject_to(self.FA.start == c1[0:6])
        o.subject_to(self.FB.start == c0[6:12])
        ea, eb = self.FA.end, self.FB.end
        o.subject_to(ca.vertcat(ea[0] - P.w_A / 2, ea[1] - self.h, ea[2] - P.clamp_A,
                                ea[5] - self.f_z) == 0)
        if P.h is not None:
            o.subject_to(self.h == P.h)
        o.subject_to(ca.vertcat(eb[0] - P.w_B / 2, eb[1], eb[2] + P.clamp_B) == 0)
        # the contact ends: no pressure on B at s_B = b, none on A at s_A = a
        o.subject_to(pressure(c0[6:12], c0[14], 1.0, P.EA_B, P.EI_B, P.neo_hookean) == 0)
        lam_free = law.free_stretch(axial(c1[0:6]), c1[3], P.EA_A, P.EI_A, P.neo_hookean)
        d1, _, _ = _grad(c1[0:6], c1[6:12])
        o.subject_to(d1 - (law.diameter(lam_free) + law.diameter(c1[14])) / 2 == 0)
        o.minimize(0)

    def solve(self, options: dict | None = None):
        """IPOPT on the square system; a failed solve returns the last iterate (``opti.debug``)
        with its status in ``stats()["return_status"]``: the caller checks it."""
        opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.tol": 1e-10, "expand": True,
                "ipopt.max_iter": 300, "ipopt.sb": "yes"}
        opts.update(options or {})
        self.opti.solver("ipopt", opts)
        try:
            return self.opti.solve_limited()
        except RuntimeError:
            return self.opti.debug
