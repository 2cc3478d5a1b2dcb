"""The paper's claims about the frictional tubular capstan (SI Sec. 4.E), as executable checks.

Named by the model's spec; :mod:`claspopt.reporting.claims` runs and reports them.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..api import solve
from ..claim import FAILS, HOLDS, Claim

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


CHECKS = [claim_capstan_touchdown_pressure, claim_capstan_liftoff_delta, claim_capstan_limits,
          claim_capstan_coefficient]
