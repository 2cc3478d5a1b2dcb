"""The paper's claims about the Kirchhoff rod on a cylinder (SI Sec. 4.A-4.C), as executable checks.

Named by the model's spec; :mod:`claspopt.reporting.claims` runs and reports them.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..api import solve
from ..claim import ASSUMPTION_VIOLATED, FAILS, HOLDS, NOT_CHECKABLE, Claim
from ..result import SolverError


def _arc_points(quick: bool) -> list[tuple[int, float]]:
    """(rod index in FIG2_RODS, f_z) of the circular-arc check."""
    from .curves import FIG2_RODS

    loads = (0.005, 0.15) if quick else (0.005, 0.05, 0.15)
    return [(i, fz) for i in range(len(FIG2_RODS)) for fz in loads]


def arc_point(point: tuple[int, float]) -> dict[str, Any]:
    """One rod at one load: the arc BVP's status and the contact type the complementarity
    method finds (each solve on its own, from the scene: independent of the other points)."""
    from .curves import FIG2_RODS

    case, fz = FIG2_RODS[point[0]], point[1]
    try:
        arc_status = str(solve(case.scene(fz, "collocation"), throw=False).status)
    except SolverError as exc:  # the arc branch does not reach this load at all
        arc_status = f"no arc solution ({exc.status})"
    comp = solve(case.scene(fz, "complementarity"))
    return {"params": point, "arc_status": arc_status, "contact": comp.contact}


@functools.lru_cache(maxsize=2)
def _arc_evidence(quick: bool) -> tuple[dict[str, Any], ...]:
    return tuple(arc_point(p) for p in _arc_points(quick))


#: per-point work of a check, which the report may spread over processes (see
#: claspopt.capstan.claims.GRIDS)
GRIDS = {"arc_grid": ("_arc_points", "arc_point")}
GRIDDED = {"claim_rod_circular_arc": "arc_grid"}


def claim_rod_circular_arc(quick: bool = False, evidence: Sequence[dict] | None = None
                           ) -> Claim:
    from .curves import FIG2_RODS

    c = Claim("rod.circular_arc_contact", "SI 4.C; main text Fig. 2 (dashed lines)",
              "Each rod of Fig. 2 is assumed to touch the rigid cylinder along one circular "
              "arc over the loads 0.002 <= f_z <= 0.2.",
              tolerance="the arc BVP solution admissible (contact angle, arc pressure, point "
                        "forces >= 0) and the complementarity method finding an arc",
              checked="the contact set, found by the complementarity method (energy minimum "
                      "with non-penetration, no assumption on the contact set), and the "
                      "admissibility of the arc BVP's solution (alpha, arc pressure, point "
                      "force >= 0, no penetration), computed from its solution",
              by_construction="the arc BVP (collocation) imposes one arc: that it returns an "
                              "arc is no test; its admissibility is")
    fails = []
    evidence = _arc_evidence(quick) if evidence is None else evidence
    for e in evidence:
        if "error" in e:
            raise RuntimeError(f"point {e['params']}: {e['error']}")
    for index, case in enumerate(FIG2_RODS):
        mine = [e for e in evidence if e["params"][0] == index]
        for e in mine:
            if e["arc_status"] != "success" or e["contact"] != "arc":
                fails.append(f"{case.name} at f_z = {e['params'][1]}: complementarity finds "
                             f"{e['contact']!r}; arc BVP: {e['arc_status']}")
        c.computed[case.name] = ", ".join(f"{e['params'][1]}: {e['contact']}" for e in mine)
    # the one-arc contact is the paper's modelling assumption (SI 4.C: "we make the following
    # strong simplifying assumption"), not a result: where it fails, it is violated
    c.verdict = ASSUMPTION_VIOLATED if fails else HOLDS
    c.detail = ("; ".join(fails) + ". The contact-type load ranges and exact transition loads "
                "are in rod_contact_ranges.txt and the README")
    return c


def claim_rod_boundary_layer(quick: bool = False) -> Claim:
    from .curves import FIG2_RODS

    c = Claim("rod.boundary_layer_scaling", "SI 4.B",
              "The boundary layer next to the contact has the elastica scaling "
              "lambda = sqrt(Bbar/|n|) ~ |n|^(-1/2); with the 5 % criterion the FEM gives "
              "lambda1 = 1/(2.63 sqrt n).",
              paper_value="1/(2.63 sqrt n)",
              tolerance="local exponent -> -1/2 (within 0.01 at the largest load); "
                        "1/(lambda1 sqrt n) within 5 % of 2.63 for 0.05 <= f_z <= 0.2",
              checked="lambda1 by the paper's 5 % criterion measured on the computed n3(s) of "
                      "the arc BVP (collocation, order-checked against an independent "
                      "solve_bvp oracle in the tests), and its fitted exponent and prefactor",
              by_construction="nothing: the scaling is not imposed; |n| is the computed "
                              "clamp force")
    case = FIG2_RODS[0]
    loads = (0.05, 0.1, 0.2, 0.4, 0.8)
    pts = []
    for fz in loads:
        r = solve(case.scene(fz, "collocation"))
        pts.append((r.internal_force_norm, r.lambda1))
    n, lam1 = np.array(pts).T
    local = np.diff(np.log(lam1)) / np.diff(np.log(n))
    pref = 1 / (lam1 * np.sqrt(n))
    in_range = pref[np.array(loads) <= 0.2]
    c.computed["collocation: local exponents"] = ", ".join(f"{v:.3f}" for v in local)
    c.computed["collocation: 1/(lambda1 sqrt n)"] = ", ".join(f"{v:.3f}" for v in pref)
    ok = abs(local[-1] + 0.5) <= 0.01 and np.all(np.abs(in_range / 2.63 - 1) <= 0.05)
    c.verdict = HOLDS if ok else FAILS
    c.detail = (f"rod A (l = 20, w = 2), f_z = {loads}: the 5 % layer is not an exact power "
                f"law; its local exponent runs from {local[0]:.3f} to {local[-1]:.3f} (-> -1/2 "
                f"as lambda/L -> 0) and 1/(lambda1 sqrt n) from {pref[0]:.3f} to {pref[-1]:.3f}, "
                f"so the FEM fit 2.63 agrees within {np.max(np.abs(in_range / 2.63 - 1)) * 100:.1f}"
                " % over the paper's loads")
    return c


def claim_rod_b_straight(quick: bool = False) -> Claim:
    return Claim(
        "rod.straight_rod_B", "main text Fig. 2a, 2d; SI 4.C",
        "Rod B of configurations 1 and 4 (l = w = 7.5) is computed by the same clamped "
        "rod-on-cylinder model.",
        verdict=NOT_CHECKABLE,
        checked="that an inextensible rod with l = w and vertical clamps is refused (a "
                "SceneError: geometric lock)",
        by_construction="the substitute (clamps along the chord, extensible) is claspopt's "
                        "modelling choice, not the paper's",
        detail="with the paper's vertical clamps no inextensible rod with l = w can reach the "
               "cylinder (geometric lock, a SceneError), and the paper does not say how its "
               "dashed line for this rod was computed; claspopt computes it with clamps along "
               "the chord (clamp_angle_deg = 0) and the extensible effect")


CHECKS = [claim_rod_circular_arc, claim_rod_boundary_layer, claim_rod_b_straight]
