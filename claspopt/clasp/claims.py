"""The paper's claims about the ideal clasp (SI Sec. 4.D, main text), as executable checks.

Named by the model's spec; :mod:`claspopt.reporting.claims` runs and reports them.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.optimize import brentq

from ..api import solve
from ..claim import ASSUMPTION_VIOLATED, FAILS, HOLDS, Claim


def _clasp(a: float, b: float, n_points: int = 201, **params: Any):
    return solve({"model": "ideal_clasp", "params": {"theta_A_deg": a, "theta_B_deg": b,
                                                     **params},
                  "options": {"shooting": {"n_points": n_points}}})


def claim_contact_length(quick: bool = False) -> Claim:
    c = Claim("clasp.contact_length_2362", "SI 4.F",
              "The flexible tube A of the (46.5 deg, 27.0 deg) clasp touches the capstan over "
              "0 < s < L = 2.362.", paper_value=2.362, tolerance=5e-4)
    r = _clasp(46.5, 27.0)
    c.computed["shooting"] = r.contact_length_A
    err = abs(r.contact_length_A - 2.362)
    c.verdict = HOLDS if err <= c.tolerance else FAILS
    c.detail = (f"L = 2 L_A = {r.contact_length_A:.10f}; |L - 2.362| = {err:.1e} "
                "(printed to 4 digits)")
    c.checked = ("the paper's printed L against the shooting's L_A, itself cross-checked "
                 "against the arc-length ODE (1e-11) and the contact NLP (O(h^2)) in the tests")
    return c


def claim_tension_ratio_schematic(quick: bool = False) -> Claim:
    c = Claim("clasp.tension_ratio_1732", "SI 4.D, schematic figure",
              "Opening angles 60 deg (A) and 120 deg (B) come with tensions T_A = 1, "
              "T_B = 1.732.", paper_value=1.732, tolerance=5e-4)
    r = _clasp(60.0, 120.0)
    c.computed["shooting"] = r.tension_B / r.tension_A
    err = abs(c.computed["shooting"] - 1.732)
    c.verdict = HOLDS if err <= c.tolerance else FAILS
    c.detail = f"T_B/T_A = cos(30 deg)/cos(60 deg) = {c.computed['shooting']:.10f}"
    c.checked = "the paper's printed number against the closed form"
    c.by_construction = ("T_B/T_A = cos(theta_A/2)/cos(theta_B/2) is the conserved x-force "
                         "balance, which the shooting imposes")
    return c


def claim_tension_ratio_pressure_figure(quick: bool = False) -> Claim:
    c = Claim("clasp.tension_ratio_1058", "SI 4.F, pressure figure (d)",
              "The frictionless line pressure of the (46.5 deg, 27.0 deg) example is plotted "
              "for the case T_B/T_A = 1.058.", paper_value=1.058, tolerance=5e-4)
    r = _clasp(46.5, 27.0)
    ratio = r.tension_B / r.tension_A
    c.computed["shooting"] = ratio
    c.computed["shooting, inverse T_A/T_B"] = 1 / ratio
    if abs(ratio - 1.058) <= c.tolerance:
        c.verdict = HOLDS
    else:
        c.verdict = FAILS
        c.detail = (f"for theta_A = 46.5 deg, theta_B = 27.0 deg the x-force balance gives "
                    f"T_B/T_A = cos(23.25 deg)/cos(13.5 deg) = {ratio:.4f}; the printed 1.058 "
                    f"is its inverse T_A/T_B = {1 / ratio:.4f} (or the ratio with the angles "
                    "swapped): a labelling slip, the geometry itself is consistent")
    c.checked = "the paper's printed ratio against the x-force balance"
    c.by_construction = "the ratio itself is the closed form cos(theta_A/2)/cos(theta_B/2)"
    return c


def _grid(quick: bool) -> list[float]:
    return [1.0, 10.0, 46.5, 90.0, 150.0, 179.0] if quick else \
        [1.0, 2.0, 5.0, 10.0, 20.0, 27.0, 46.5, 60.0, 90.0, 120.0, 150.0, 170.0, 178.0, 179.0]


def claim_diamond_with_gap(quick: bool = False) -> Claim:
    c = Claim("clasp.diamond_gap", "main text; SI 4.D",
              "For each 0 <= theta_A, theta_B < 180 deg the contact set is a closed "
              "curvilinear diamond line, with a gap between the tube surfaces at the tips.",
              tolerance="tip_gap > 0, closed contact curve with 4 corners")
    grid = _grid(quick)
    worst = (np.inf, None)
    bad = []
    for a in grid:
        for b in grid:
            r = _clasp(a, b)
            cs = r.contact_set
            closed = np.allclose(cs[0], cs[-1])
            corners = (np.isclose(np.abs(cs[:, 0]).max(), r.contact_halflength_A)
                       and np.isclose(np.abs(cs[:, 1]).max(), r.contact_halflength_B))
            if not (closed and corners and r.tip_gap > 0):
                bad.append((a, b))
            if r.tip_gap < worst[0]:
                worst = (r.tip_gap, (a, b))
    c.computed["shooting: pairs checked"] = len(grid) ** 2
    c.computed["shooting: smallest tip gap / D"] = worst[0]
    c.verdict = HOLDS if not bad else FAILS
    c.detail = (f"{len(grid)}x{len(grid)} grid from {grid[0]} to {grid[-1]} deg; smallest tip "
                f"gap {worst[0]:.3g} D at {worst[1]} deg (the gap closes only in the limit "
                f"theta -> 180 deg)" + (f"; fails at {bad}" if bad else "")
                + ". The paper's interval is closed at 0: there the other tube's apex "
                "curvature 1/(D sin(theta/2)) is infinite (its apex becomes a corner), so "
                "theta = 0 is checked as a limit: the half-lengths converge as theta -> 0 "
                "(tests/integration/test_clasp_hard_cases.py, down to 1e-8 deg) and claspopt "
                "accepts angles from 1e-10 deg")
    c.checked = "tip_gap > 0 on every pair of the grid (computed from the integrated chords)"
    c.by_construction = ("the closed curve with four corners: the contact set is assembled "
                         "from the two mirrored chord families, so it closes by construction")
    return c


#: contact-NLP pairs of the claim and their graded mesh (quick, full), refined by at most
#: NLP_ROUNDS corner rounds; the apex values must be within APEX_TOL of the closed forms
#: wherever the NLP's own check (on the local sequence of the rounds) passes
NLP_PAIRS = {True: (((90.0, 90.0), (100.0, 15.0)), 0.0125),
             False: (((90.0, 90.0), (150.0, 150.0), (60.0, 120.0), (100.0, 15.0),
                      (46.5, 27.0), (10.0, 90.0), (30.0, 160.0)), 0.0125)}
NLP_ROUNDS = 4
APEX_TOL = 0.01


def _nlp_peak_nodes(a: float, b: float, h: float, rounds: int = NLP_ROUNDS) -> dict[str, Any]:
    """Contact NLP at graded mesh h with at most ``rounds`` corner rounds
    (:mod:`claspopt.clasp.nlp_adapt`): where each tube's nodal line pressure peaks, its apex
    values' relative errors against the closed forms, its status and two-mesh indicator.

    The nodal pressure (each node's force over its dual cell: the corner rounds make the
    cells unequal, so the force alone peaks elsewhere) comes from the multipliers alone
    (nothing of the EQT structure is imposed), so its argmax is an independent test of where
    the peak lies; the apex values (cell-mean fits, :mod:`claspopt.clasp.nlp_recovery`) test
    its size.
    """
    from .bench_nlp import closed_corners

    r = solve({"model": "ideal_clasp", "method": "nlp",
               "params": {"theta_A_deg": a, "theta_B_deg": b},
               "options": {"nlp": {"mesh_size": h, "corner_rounds": rounds}}}, throw=False)
    exact = closed_corners(a, b)
    out: dict[str, Any] = {"status": str(r.status), "success": r.success,
                           "indicator": r.values.get("mesh_indicator", np.nan)}
    for t in "AB":
        out[f"argmax_{t}"] = int(np.argmax(r.arrays[f"nodal_line_pressure_{t}"]))
        for q in ("curvature", "line_pressure"):
            k = f"{q}_{t}_apex"
            out[k] = r.values[k]
            out[f"err_{k}"] = (r.values[k] - exact[k]) / exact[k]
    return out




def claim_pressure_peaks_at_corners(quick: bool = False) -> Claim:
    c = Claim("clasp.pressure_peaks_corners", "main text (pressure maps)",
              "The pressure peaks lie near the four corners of the diamond.",
              tolerance="shooting: max line pressure at the apex, rel 1e-9; contact NLP: the "
                        "nodal line pressure peaks at the apex node of both tubes, and where "
                        f"its two-mesh check passes its apex values within {APEX_TOL:.0%} of "
                        "the closed forms",
              checked="the paper shows this for its FEM pressure maps; here its ideal-clasp "
                      "analogue: the shooting's maximum against the closed form at the apex, and "
                      "independently the contact NLP (from its multipliers and turning angles): "
                      "the argmax of its nodal pressures at the apex node, and its apex values "
                      "kappa and Lambda against the closed forms where it reports them as "
                      "converged (the apex of A pairs with B's touch-down: a corner)",
              by_construction="the closed form itself is the shooting's apex value")
    grid = _grid(quick)
    off = []
    for a in grid:
        for b in grid:
            r = _clasp(a, b)
            peak_A = r.tension_A / (2 * r.params["diameter"] * np.sin(np.radians(b) / 2) ** 2)
            if abs(r.max_line_pressure_A - peak_A) > 1e-9 * peak_A:
                off.append((a, b))
    c.computed["shooting: pairs checked"] = len(grid) ** 2
    pairs, h = NLP_PAIRS[quick]
    resolved = []
    for a, b in pairs:
        p = _nlp_peak_nodes(a, b, h)
        worst = max((k for k in p if k.startswith("err_")), key=lambda k: abs(p[k]))
        c.computed[f"nlp h={h} + corner rounds ({a:g}, {b:g}): peak node A, B / worst apex "
                   "error / status"] = (
            f"{p['argmax_A']}, {p['argmax_B']} / {worst[4:]} {p[worst]:+.2e} / {p['status']}")
        if p["argmax_A"] or p["argmax_B"]:
            off.append((a, b, "nlp peak"))
        if p["success"]:
            resolved.append((a, b))
            if abs(p[worst]) > APEX_TOL:
                off.append((a, b, f"nlp {worst[4:]}"))
    c.verdict = HOLDS if not off else FAILS
    c.detail = ("in the ideal clasp each tube's line pressure peaks at its own apex, which is a "
                "corner of the diamond (s_A = 0, s_B = +-L_B for tube A), with the closed form "
                "Lambda_A = T_A / (2 D sin^2(theta_B/2)); the contact NLP (graded mesh refined by "
                f"up to {NLP_ROUNDS} rounds of corner bisection) puts the peak of its "
                f"nodal pressures at the apex node too, and its apex values are within "
                f"{APEX_TOL:.0%} of the closed forms on the pairs it resolves ({resolved}); "
                "where it reports mesh_not_converged (a small partner angle: the focal apex "
                "layer) its values are listed but not counted"
                + (f"; not at {off}" if off else ""))
    return c


def _self_intersection(r, tube: str) -> tuple[float, float]:
    """(min of 1 - kappa D/2, arc-length half-width of the region where it is negative)."""
    D = r.params["diameter"]
    k, s = r[f"curvature_{tube}"], r[f"s_{tube}"]
    margin = 1 - k * D / 2
    if margin.min() >= 0:
        return float(margin.min()), 0.0
    f = r.interp(f"curvature_{tube}")
    order = np.argsort(s)
    ss, mm = s[order], margin[order]
    j = int(np.argmax(mm >= 0))  # first point, from the apex, where the margin is >= 0
    width = brentq(lambda x: 1 - f(x) * D / 2, ss[j - 1], ss[j])
    return float(margin.min()), float(width)


def claim_tube_non_self_intersection(quick: bool = False) -> Claim:
    c = Claim("clasp.non_self_intersection", "SI 4.E",
              "A tube of diameter D has no local self-intersection where 1 - kappa D/2 >= 0 "
              "(the tubular string theory is most accurate for alpha kappa D << 1).",
              tolerance=">= 0 everywhere along both tubes")
    fails = []
    for a, b in ((46.5, 27.0), (60.0, 120.0)):
        r = _clasp(a, b, n_points=20001)  # fine enough for the spline root near the apex
        for tube in "AB":
            m, w = _self_intersection(r, tube)
            c.computed[f"({a}, {b}) tube {tube}: min(1 - kappa D/2)"] = m
            if m < -1e-12:
                fails.append(f"({a}, {b}) deg, tube {tube}: 1 - kappa D/2 = {m:.3f} at the "
                             f"apex, negative for |s_{tube}| < {w:.4f} D (of a half-contact of "
                             f"{r[f'contact_halflength_{tube}']:.4f} D)")
    c.verdict = ASSUMPTION_VIOLATED if fails else HOLDS
    c.detail = ("the paper's own friction example violates the condition it states: "
                + "; ".join(fails) + ". Closed form: kappa_A(apex) = 1/(D sin(theta_B/2)), "
                "so tube A self-intersects at its apex whenever theta_B < 60 deg; (60, 120) "
                "has kappa_B D = 2 exactly at B's apex (the limit)")
    c.checked = ("1 - kappa D/2 along both tubes from the shooting's curvature, whose apex "
                 "value matches the closed form 1/(D sin(theta_other/2)) to 1e-14")
    return c


def claim_four_fold(quick: bool = False) -> Claim:
    c = Claim("clasp.four_fold_equal_angles", "SI 4.D (Starostin's case)",
              "theta_A = theta_B gives T_A = T_B and the four-fold symmetric clasp.",
              tolerance="rel 1e-10 on half-lengths and curvature profiles")
    worst = 0.0
    for t in (10.0, 90.0, 160.0):
        r = _clasp(t, t)
        worst = max(worst, abs(r.contact_halflength_A - r.contact_halflength_B)
                    / r.contact_halflength_A,
                    float(np.max(np.abs(r.curvature_A - r.curvature_B[::-1])
                                 / r.curvature_A)))
    c.computed["shooting: max rel. asymmetry"] = worst
    c.verdict = HOLDS if worst <= 1e-10 else FAILS
    c.checked = ("half-lengths and curvature profiles of A and B computed separately by the "
                 "shooting, compared")
    c.by_construction = "T_A = T_B follows from the x-force balance with equal angles"
    return c


def claim_two_fold_symmetry(quick: bool = False) -> Claim:
    c = Claim("clasp.two_fold_symmetry", "SI 4.F, pressure figure (d); main text",
              "Without friction the equilibrium, and with it the pressure, has the same two-fold "
              "symmetry as the contact set (planar centrelines, each tube symmetric in the "
              "other's plane).",
              tolerance="3D NLP from a perturbed guess: distances from planar and symmetric "
                        "<= 1e-8 D")
    # the shooting imposes the symmetry; the full 3D NLP does not
    r = solve({"model": "ideal_clasp", "method": "nlp",
               "params": {"theta_A_deg": 46.5, "theta_B_deg": 27.0},
               "options": {"nlp": {"variant": "3d", "mesh_size": 0.05, "mesh_check": False,
                                   "coarse_mesh_size": 0.1, "perturbation": 0.1,
                                   "seed": 2}}})
    c.computed["nlp 3d: distance from planar / D"] = r.distance_from_planar
    c.computed["nlp 3d: distance from symmetric / D"] = r.distance_from_symmetric
    ok = max(r.distance_from_planar, r.distance_from_symmetric) <= 1e-8
    c.verdict = HOLDS if ok else FAILS
    c.detail = ("the full 3D contact NLP (no planarity or symmetry imposed), started from an "
                "asymmetric out-of-plane guess, converges to the planar two-fold symmetric "
                "clasp; the frictionless line pressure Lambda = T kappa / (2 cos(beta/2)) is a "
                "function of that geometry, so it inherits the symmetry (the NLP's pressure "
                "arrays report one half)")
    c.checked = ("the 3D NLP imposes neither planarity nor symmetry: both are measured "
                 "on its solution from an asymmetric start")
    c.by_construction = "the pressure's symmetry follows from the geometry's"
    return c


CHECKS = [claim_contact_length, claim_tension_ratio_schematic,
          claim_tension_ratio_pressure_figure, claim_diamond_with_gap,
          claim_pressure_peaks_at_corners, claim_tube_non_self_intersection, claim_four_fold,
          claim_two_fold_symmetry]
