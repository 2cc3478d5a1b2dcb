"""The paper's claims as executable checks.

Each check solves what it needs and returns a :class:`Claim`: an id, the paper's statement
(paraphrased, with its section), the value the paper prints (if any), the values computed by
each method, the tolerance, a verdict (``holds``, ``fails`` or ``not checkable``) and a detail
saying where and by how much a claim fails. A claim that fails is a result, reported as such.

Checks are registered per model in :data:`CHECKS`; :func:`run_claims` runs them all.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import brentq

from .api import solve
from .result import SolverError

__all__ = ["Claim", "CHECKS", "run_claims", "claims_markdown", "write_claims"]

HOLDS, FAILS, NOT_CHECKABLE = "holds", "fails", "not checkable"


@dataclass
class Claim:
    """One claim of the paper and what we computed for it."""

    id: str
    section: str
    statement: str
    paper_value: Any = None
    computed: dict[str, Any] = field(default_factory=dict)
    tolerance: Any = None
    verdict: str = NOT_CHECKABLE
    detail: str = ""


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
    return c


def _grid(quick: bool) -> list[float]:
    return [1.0, 10.0, 46.5, 90.0, 150.0, 179.0] if quick else \
        [1.0, 2.0, 5.0, 10.0, 20.0, 27.0, 46.5, 60.0, 90.0, 120.0, 150.0, 170.0, 178.0, 179.0]


def claim_diamond_with_gap(quick: bool = False) -> Claim:
    c = Claim("clasp.diamond_gap", "main text; SI 4.D",
              "For every pair of opening angles in (0, 180 deg) the contact set is a closed "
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
                f"theta -> 180 deg)" + (f"; fails at {bad}" if bad else ""))
    return c


def claim_pressure_peaks_at_corners(quick: bool = False) -> Claim:
    c = Claim("clasp.pressure_peaks_corners", "main text (pressure maps)",
              "The pressure peaks lie near the four corners of the diamond.",
              tolerance="max line pressure of each tube at a corner, rel 1e-9")
    grid = _grid(quick)
    off = []
    for a in grid:
        for b in grid:
            r = _clasp(a, b)
            peak_A = r.tension_A / (2 * r.params["diameter"] * np.sin(np.radians(b) / 2) ** 2)
            if abs(r.max_line_pressure_A - peak_A) > 1e-9 * peak_A:
                off.append((a, b))
    c.computed["shooting: pairs checked"] = len(grid) ** 2
    c.verdict = HOLDS if not off else FAILS
    c.detail = ("in the ideal clasp each tube's line pressure peaks at its own apex, which is a "
                "corner of the diamond (s_A = 0, s_B = +-L_B for tube A), with the closed form "
                "Lambda_A = T_A / (2 D sin^2(theta_B/2))" + (f"; not at {off}" if off else ""))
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
    c.verdict = FAILS if fails else HOLDS
    c.detail = ("; ".join(fails) + ". Closed form: kappa_A(apex) = 1/(D sin(theta_B/2)), so "
                "tube A self-intersects at its apex whenever theta_B < 60 deg; (60, 120) "
                "has kappa_B D = 2 exactly at B's apex (the limit)")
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
    return c


CAPSTAN = {"model": "capstan", "effects": ["friction", "groove", "finite_radius"],
           "params": {"theta_A_deg": 46.5, "theta_B_deg": 27.0, "mu": 0.32, "alpha": 0.5}}


def _capstan(method: str, **params: Any):
    scene = {**CAPSTAN, "method": method, "params": {**CAPSTAN["params"], **params}}
    if method == "ocp":
        scene["options"] = {"ocp": {"intervals": 64, "degree": 3}}
    return solve(scene)


def claim_capstan_touchdown_pressure(quick: bool = False) -> Claim:
    c = Claim("capstan.touchdown_pressure_zero", "SI 4.E; main text Fig. 4f",
              "For the maximal-tension equilibrium the line pressure vanishes at touch-down.",
              paper_value=0.0, tolerance="OCP: P(0+) -> 0 under mesh refinement (order > 1)")
    sh = _capstan("shooting")
    vals = []
    for n in (16, 32, 64):
        r = solve({**CAPSTAN, "method": "ocp", "options": {"ocp": {"intervals": n}}})
        vals.append(r.pressure_touchdown)
    c.computed["shooting (S(0) = 0 imposed)"] = sh.pressure_touchdown
    c.computed["ocp, 16/32/64 intervals"] = ", ".join(f"{v:.2e}" for v in vals)
    order = np.log2(vals[1] / vals[2]) if vals[2] > 0 else np.inf
    c.verdict = HOLDS if vals[0] > vals[1] > vals[2] >= 0 and order > 1 else FAILS
    c.detail = (f"the OCP, free to put pressure anywhere, drives P(0+) to zero at observed "
                f"order {order:.1f}; the shooting starts from S(0) = 0, so P(0+) = S(0)/mu = 0")
    return c


def claim_capstan_liftoff_delta(quick: bool = False) -> Claim:
    c = Claim("capstan.liftoff_delta", "SI 4.E",
              "A Dirac delta of pressure must arise at lift-off, of weight alpha D S(L-); no "
              "delta at touch-down or in the interior.", tolerance="rel 1e-6 on the weight; "
              "impulses <= 1e-8")
    sh, oc = _capstan("shooting"), _capstan("ocp")
    D, alpha = CAPSTAN["params"].get("diameter", 1.0), CAPSTAN["params"]["alpha"]
    c.computed["shooting: alpha D S(L-)"] = alpha * D * sh.shear_liftoff
    c.computed["ocp: lift-off weight"] = oc.liftoff_delta_weight
    c.computed["ocp: max interior impulse"] = oc.max_interior_impulse
    c.computed["ocp: touch-down weight"] = oc.touchdown_delta_weight
    rel = abs(oc.liftoff_delta_weight / (alpha * D * sh.shear_liftoff) - 1)
    ok = rel <= 1e-6 and oc.max_interior_impulse <= 1e-8 and oc.touchdown_delta_weight <= 1e-8
    c.verdict = HOLDS if ok else FAILS
    c.detail = (f"the OCP places a nonnegative weight at every node and puts "
                f"{oc.liftoff_delta_weight:.6f} at lift-off (rel. diff. to alpha D S(L-) of "
                f"shooting {rel:.1e}), "
                f"<= {max(oc.max_interior_impulse, oc.touchdown_delta_weight):.1e} elsewhere")
    return c


def claim_capstan_limits(quick: bool = False) -> Claim:
    c = Claim("capstan.limits", "SI 4.E; main text eq. 1",
              "alpha -> 0 gives the grooved capstan exp(mu int kappa sec(beta/2) ds); "
              "without the groove, the classic exp(mu phi).",
              tolerance="rel 1e-12 (reduced models vs closed forms); O(alpha) for alpha -> 0")
    base = {**CAPSTAN, "method": "shooting"}
    grooved = solve({**base, "effects": ["friction", "groove"]})
    classic = solve({**base, "effects": ["friction"]})
    small = [solve({**base, "params": {**CAPSTAN["params"], "alpha": a}}).tension_liftoff
             for a in (1e-2, 1e-3)]
    e_g = abs(grooved.tension_liftoff / grooved.tension_ratio_alpha0 - 1)
    e_c = abs(classic.tension_liftoff / classic.tension_ratio_classic - 1)
    gaps = [abs(v - grooved.tension_liftoff) for v in small]
    c.computed["grooved reduced model vs closed form"] = e_g
    c.computed["classic model vs exp(mu phi)"] = e_c
    c.computed["|T(L; alpha) - T_alpha0| at alpha = 1e-2, 1e-3"] = ", ".join(
        f"{g:.2e}" for g in gaps)
    ok = e_g <= 1e-12 and e_c <= 1e-12 and 5 < gaps[0] / gaps[1] < 20
    c.verdict = HOLDS if ok else FAILS
    c.detail = (f"T_alpha0 = {grooved.tension_liftoff:.6f}, classic {classic.tension_liftoff:.6f}; "
                f"the finite-radius T(L) approaches T_alpha0 linearly in alpha (ratio "
                f"{gaps[0] / gaps[1]:.1f} for a factor 10 in alpha)")
    return c


def claim_capstan_coefficient(quick: bool = False) -> Claim:
    c = Claim("capstan.coefficient_sign", "SI 4.E",
              "The coefficient sec(beta/2) - alpha kappa D of the tension balance is "
              "non-negative for 0 < alpha < 1/2 (argued from 1 - kappa D/2 >= 0).",
              tolerance=">= 0")
    worst = []
    for a, b in ((46.5, 27.0), (10.0, 170.0), (170.0, 5.0), (2.0, 2.0)):
        for alpha in (0.25, 0.5, 0.9):
            r = solve({**CAPSTAN, "method": "shooting",
                       "params": {**CAPSTAN["params"], "theta_A_deg": a, "theta_B_deg": b,
                                  "alpha": alpha}})
            worst.append((r.min_capstan_coefficient, alpha, (a, b)))
    m = min(worst)
    c.computed["min over 4 geometries x alpha in {0.25, 0.5, 0.9}"] = m[0]
    c.verdict = HOLDS if m[0] >= 0 else FAILS
    c.detail = ("holds, and more widely than argued: sec(beta/2) >= kappa D along the whole "
                "contact (equality at touch-down and apex), so the coefficient is >= (1 - alpha) "
                "kappa D > 0 for every alpha < 1, although the premise 1 - kappa D/2 >= 0 fails "
                "near the apex of the paper's example (clasp.non_self_intersection); minimum "
                f"{m[0]:.4f} at alpha = {m[1]}, angles {m[2]} deg")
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
               "options": {"nlp": {"variant": "3d", "mesh_size": 0.05,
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
    return c


def claim_rod_circular_arc(quick: bool = False) -> Claim:
    from .rod.curves import FIG2_RODS

    c = Claim("rod.circular_arc_contact", "SI 4.C; main text Fig. 2 (dashed lines)",
              "Each rod of Fig. 2 is assumed to touch the rigid cylinder along one circular "
              "arc over the loads 0.002 <= f_z <= 0.2.",
              tolerance="the arc BVP solution admissible (contact angle, arc pressure, point "
                        "forces >= 0) and the complementarity method finding an arc")
    loads = (0.005, 0.15) if quick else (0.005, 0.05, 0.15)
    fails = []
    for case in FIG2_RODS:
        kinds = []
        for fz in loads:
            try:
                arc_status = solve(case.scene(fz, "collocation"), throw=False).status
            except SolverError as exc:  # the arc branch does not reach this load at all
                arc_status = f"no arc solution ({exc.status})"
            comp = solve(case.scene(fz, "complementarity"))
            kinds.append(comp.contact)
            if arc_status != "success" or comp.contact != "arc":
                fails.append(f"{case.name} at f_z = {fz}: complementarity finds "
                             f"{comp.contact!r}; arc BVP: {arc_status}")
        c.computed[case.name] = ", ".join(f"{fz}: {k}" for fz, k in zip(loads, kinds,
                                                                        strict=True))
    c.verdict = FAILS if fails else HOLDS
    c.detail = ("; ".join(fails) + ". The contact-type load ranges and exact transition loads "
                "are in rod_contact_ranges.txt and the README")
    return c


def claim_rod_boundary_layer(quick: bool = False) -> Claim:
    from .rod.curves import FIG2_RODS

    c = Claim("rod.boundary_layer_scaling", "SI 4.B",
              "The boundary layer next to the contact has the elastica scaling "
              "lambda = sqrt(Bbar/|n|) ~ |n|^(-1/2); with the 5 % criterion the FEM gives "
              "lambda1 = 1/(2.63 sqrt n).",
              paper_value="1/(2.63 sqrt n)",
              tolerance="local exponent -> -1/2 (within 0.01 at the largest load); "
                        "1/(lambda1 sqrt n) within 5 % of 2.63 for 0.05 <= f_z <= 0.2")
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
        detail="with the paper's vertical clamps no inextensible rod with l = w can reach the "
               "cylinder (geometric lock, a SceneError), and the paper does not say how its "
               "dashed line for this rod was computed; claspopt computes it with clamps along "
               "the chord (clamp_angle_deg = 0) and the extensible effect")


#: the checks, per model; other model packages extend this mapping
CHECKS: dict[str, list[Callable[[bool], Claim]]] = {
    "ideal_clasp": [claim_contact_length, claim_tension_ratio_schematic,
                    claim_tension_ratio_pressure_figure, claim_diamond_with_gap,
                    claim_pressure_peaks_at_corners, claim_tube_non_self_intersection,
                    claim_four_fold, claim_two_fold_symmetry],
    "capstan": [claim_capstan_touchdown_pressure, claim_capstan_liftoff_delta,
                claim_capstan_limits, claim_capstan_coefficient],
    "rod_on_cylinder": [claim_rod_circular_arc, claim_rod_boundary_layer, claim_rod_b_straight],
}


def run_claims(quick: bool = False, progress: Callable[[str], None] | None = None
               ) -> list[Claim]:
    """Run every registered check; a check that raises becomes ``not checkable``."""
    out = []
    for model, checks in CHECKS.items():
        for check in checks:
            if progress:
                progress(check.__name__)
            try:
                out.append(check(quick))
            except Exception as exc:  # report, do not hide
                out.append(Claim(f"{model}.{check.__name__}", "?", check.__doc__ or "",
                                 verdict=NOT_CHECKABLE,
                                 detail=f"check raised {type(exc).__name__}: {exc}"))
    return out


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    return "" if v is None else str(v)


def claims_markdown(claims: list[Claim]) -> str:
    """The claims table (Markdown)."""
    lines = ["| id | section | claim | paper | computed | tolerance | verdict | detail |",
             "|---|---|---|---|---|---|---|---|"]
    for c in claims:
        comp = "; ".join(f"{k}: {_fmt(v)}" for k, v in c.computed.items())
        lines.append(f"| {c.id} | {c.section} | {c.statement} | {_fmt(c.paper_value)} | "
                     f"{comp} | {_fmt(c.tolerance)} | **{c.verdict}** | {c.detail} |")
    return "\n".join(lines)


def write_claims(claims: list[Claim], out: Path) -> None:
    """Write ``claims.md`` and ``claims.json`` into ``out``."""
    (out / "claims.md").write_text("# The paper's claims, checked\n\n"
                                   + claims_markdown(claims) + "\n")
    (out / "claims.json").write_text(json.dumps([asdict(c) for c in claims], indent=1,
                                                default=float))
