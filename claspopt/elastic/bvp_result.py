"""The :class:`~claspopt.result.Result` of method ``bvp``: the output contract of
:mod:`claspopt.elastic.spec` evaluated on the dense ``solve_bvp`` solution.

The geometric outputs (theta(eps), tip gap, the ideal-clasp distance, gaps along both rods)
come from the shared :mod:`claspopt.elastic.geometry` on ``n_points`` samples of each half-rod
(reference arc length). ``theta_A_deg`` and ``theta_B_deg`` are read from the solution's own
centreline tangent at the extreme contact points ``a`` and ``b`` (the apex when the pair is
open), which the BVP locates exactly; the forces are the BVP's unknowns.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import simpson

from ..result import Result, Status
from ..scene import Scene
from .bvp_checks import Diagnosis, Evaluator
from .bvp_rod import energy_density, forces, rhs
from .bvp_system import IA, IB, IF0, IFA, IFB, IFZ, IH, Problem, State
from .geometry import Halves, assemble

__all__ = ["build_result", "turning"]


def turning(prob: Problem, ev: Evaluator, rod: str, s: float) -> float:
    """Turning (radians, >= 0) of rod ``rod``'s centreline tangent from the apex to ``s``."""
    y = ev.A(np.array([s])) if rod == "A" else ev.B(np.array([s]))
    law = prob.law_A if rod == "A" else prob.law_B
    t = rhs(y, law)[:2, 0]
    return abs(math.atan2(t[1], t[0]))


def _contacts(st: State, ev: Evaluator) -> tuple[list, list, list]:
    """Contact pairs of the half-rods ``(s_A, s_B, force)``, forces per point."""
    c, p = st.contacts, st.p
    sA, sB, f = [], [], []
    if c.apex_apex:
        sA, sB, f = [0.0], [0.0], [float(p[IF0])]
    if c.arc_A or c.arc_B:  # the wrapped arc's pairs (its load is in line_pressure_*)
        arc = np.linspace(0.0, float(p[IA] if c.arc_A else p[IB]), 41)[:-1]
        zeros = [0.0] * arc.size
        sA, sB = (list(arc), zeros) if c.arc_A else (zeros, list(arc))
        f = zeros
    if c.a:
        sA, sB, f = sA + [float(p[IA])], sB + [0.0], f + [float(p[IFA])]
    if c.b:
        sA, sB, f = sA + [0.0], sB + [float(p[IB])], f + [float(p[IFB])]
    return sA, sB, f


def _pressures(prob: Problem, ev: Evaluator, st: State, halves: Halves,
               arrays: dict) -> dict:
    """Line pressure (per reference length, ``N e`` on a wrapped arc, 0 elsewhere: the point
    forces are in ``contact_force``) along both rods, and its maxima."""
    out = {}
    for rod, on, end, s, fn, law in (("A", st.contacts.arc_A, ev.a, halves.s_A, ev.A,
                                      prob.law_A),
                                     ("B", st.contacts.arc_B, ev.b, halves.s_B, ev.B,
                                      prob.law_B)):
        p = np.zeros_like(s)
        if on:
            N, _ = forces(fn(s))
            p = np.where(s <= end, N * law.stretch(N), 0.0)
        arrays[f"line_pressure_{rod}"] = p
        out[f"max_line_pressure_{rod}"] = float(p.max())
    return out


def _mechanics(prob: Problem, ev: Evaluator, n: int) -> dict:
    """Energy (whole clasp), strains, shear, curvature along the rods."""
    out = {"energy": 0.0, "max_strain": 0.0, "max_shear": 0.0}
    for rod, half, law, rigid in (("A", prob.half_A, prob.law_A, prob.rigid_A),
                                  ("B", prob.half_B, prob.law_B, prob.rigid_B)):
        s = np.linspace(0.0, half, 4 * n + 1)
        y = ev.A(s) if rod == "A" else ev.B(s)
        N, n1 = forces(y)
        e = law.stretch(N) if not rigid else np.ones_like(N)
        g = law.shear(n1) if not rigid else np.zeros_like(N)
        if not rigid:
            out["energy"] += 2.0 * simpson(energy_density(y, law), x=s)
        out["max_strain"] = max(out["max_strain"], float(np.max(np.abs(e - 1.0))))
        out["max_shear"] = max(out["max_shear"], float(np.max(np.abs(g))))
        out[f"curvature_{rod}"] = np.abs(y[3]) / e
    return out


def _halves(prob: Problem, ev: Evaluator, n: int) -> Halves:
    sA = np.linspace(0.0, prob.half_A, n)
    sB = np.linspace(0.0, prob.half_B, n)
    ya, yb = ev.A(sA), ev.B(sB)
    return Halves(sA, ya[0], ya[1], sB, yb[0], yb[1])


def build_result(scene: Scene, prob: Problem, st: State, diag: Diagnosis,
                 stats: dict) -> Result:
    """The scene's Result: ``success`` iff the checks of ``diag`` passed."""
    n = int(scene.params["n_points"])
    ev = Evaluator(prob, st)
    sA, sB, f = _contacts(st, ev)
    halves = _halves(prob, ev, n)
    mech = _mechanics(prob, ev, n)
    values, arrays = assemble(halves, sA, sB, f, curvature_A=mech.pop("curvature_A"),
                              curvature_B=mech.pop("curvature_B"))
    values.update(mech)
    c = st.contacts
    a_end = float(st.p[IA]) if c.a else 0.0
    b_end = float(st.p[IB]) if c.b else 0.0
    values["theta_A_deg"] = 180.0 - 2.0 * math.degrees(turning(prob, ev, "A", a_end))
    values["theta_B_deg"] = 180.0 - 2.0 * math.degrees(turning(prob, ev, "B", b_end))
    values["contact_halflength_A"], values["contact_halflength_B"] = a_end, b_end
    f0, fa, fb = (float(st.p[i]) for i in (IF0, IFA, IFB))
    # the point force on each apex (whole rod) is twice the half-rod's n_z jump there; an
    # apex wrapped by the partner gets the partner's whole contact force
    values["contact_force_apex_A"] = 2.0 * float(ev.A(np.array([0.0]))[5, 0])
    values["contact_force_apex_B"] = -2.0 * float(ev.B(np.array([0.0]))[5, 0])
    values["contact_force_a"], values["contact_force_b"] = fa, fb
    values.update({"f_z": float(st.p[IFZ]), "h": float(st.p[IH]),
                   **_pressures(prob, ev, st, halves, arrays),
                   "contact_type": c.name, "min_gap": float(diag.checked.get("min_gap",
                                                                           np.nan))})
    for k, v in diag.checked.items():
        values[f"check_{k}"] = float(v)
    ok = diag.status == Status.SUCCESS
    message = "; ".join(diag.messages) if diag.messages else (
        f"converged; contact {c.name}; checks passed (min surface gap "
        f"{values['min_gap']:.2g}, forces >= 0, invariants)")
    stats = {**stats, **st.info}
    return Result(model=scene.model, method=scene.method, effects=scene.effects,
                  params=dict(scene.params), success=ok, status=diag.status, message=message,
                  values=values, arrays=arrays, stats=stats)
