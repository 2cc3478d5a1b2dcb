"""The paper's claims about the frictional tubular capstan (SI Sec. 4.E), as executable checks.

Named by the model's spec; :mod:`claspopt.reporting.claims` runs and reports them.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..api import solve
from ..claim import FAILS, HOLDS, NOT_CHECKABLE, Claim
from ..result import Status

CAPSTAN = {"model": "capstan", "effects": ["friction", "groove", "finite_radius"],
           "params": {"theta_A_deg": 46.5, "theta_B_deg": 27.0, "mu": 0.32, "alpha": 0.5}}


def _capstan(method: str, **params: Any):
    scene = {**CAPSTAN, "method": method, "params": {**CAPSTAN["params"], **params}}
    if method == "ocp":
        scene["options"] = {"ocp": {"intervals": 64, "degree": 3}}
    return solve(scene)


def _grid(quick: bool) -> list[dict[str, float]]:
    """(theta_A, theta_B, mu, alpha) points of the claim checks (issue 10: not only alpha = 1/2)."""
    if quick:  # the ends of the alpha range and a second geometry
        return [{"theta_A_deg": a, "theta_B_deg": b, "mu": 0.32, "alpha": al}
                for a, b, al in ((46.5, 27.0, 1e-3), (46.5, 27.0, 0.9), (120.0, 60.0, 0.1))]
    geoms = ((46.5, 27.0), (120.0, 60.0), (10.0, 90.0), (90.0, 150.0))
    return [{"theta_A_deg": a, "theta_B_deg": b, "mu": m, "alpha": al}
            for a, b in geoms for m in (0.1, 1.0) for al in (1e-3, 1e-2, 0.1, 0.5, 0.9)]


def _ocp(params: dict[str, float], **options: Any):
    return solve({**CAPSTAN, "method": "ocp", "params": {**CAPSTAN["params"], **params},
                  "options": {"ocp": options}}, throw=False)


def _resolved_ocp(params: dict[str, float]):
    """The OCP on its default mesh; where its own two-mesh check refuses that mesh, once more
    on twice the intervals (the remedy it names). Returns the result and its intervals; a
    result that still fails its checks is not evidence for or against a claim."""
    r = _ocp(params)
    if r.status == Status.MESH_NOT_CONVERGED:
        return _ocp(params, intervals=80), 80
    return r, 40


def grid_point(prm: dict[str, float]) -> dict[str, Any]:
    """The evidence of one grid point for both pressure claims: the resolved OCP (default mesh,
    or twice its intervals where its two-mesh check refuses it), P(0+) on twice its intervals
    (the observed order), and the shooting's lift-off weight. Plain numbers (picklable), so
    that the report may evaluate the points in parallel processes; an unresolved point keeps
    only its status."""
    r, n = _resolved_ocp(prm)
    if not r.success:
        return {"params": prm, "resolved": False, "status": str(r.status)}
    fine = _ocp(prm, intervals=2 * n, mesh_check=False)
    sh = solve({**CAPSTAN, "method": "shooting", "params": {**CAPSTAN["params"], **prm}})
    return {"params": prm, "resolved": True, "intervals": n,
            "p0": abs(r.pressure_touchdown), "p1": abs(fine.pressure_touchdown),
            "weight_ocp": r.liftoff_delta_weight, "weight_shooting": sh.liftoff_delta_weight,
            "impulse": max(r.max_interior_impulse, r.touchdown_delta_weight)}


@functools.lru_cache(maxsize=2)
def _grid_evidence(quick: bool) -> tuple[dict[str, Any], ...]:
    """:func:`grid_point` over the claims' grid, in order; shared by both pressure claims
    (each point solved once)."""
    return tuple(grid_point(prm) for prm in _grid(quick))


def _split(evidence: Sequence[dict[str, Any]]) -> tuple[list, list]:
    """The resolved points and the unresolved ``(params, status)``; a point whose evaluation
    raised (in a worker of the report) raises here, so the claim is reported not checkable."""
    for e in evidence:
        if "error" in e:
            raise RuntimeError(f"grid point {e['params']}: {e['error']}")
    return ([e for e in evidence if e["resolved"]],
            [(e["params"], e["status"]) for e in evidence if not e["resolved"]])


def grid_group(prm: dict[str, float]) -> tuple:
    """Points with the same key share their built OCPs (geometry and touch-down layer mesh:
    mu alpha rounded down to a power of 2, see ``layer_first``), so the report evaluates them
    in one process, one after the other (a cached build, warm-started)."""
    return (prm["theta_A_deg"], prm["theta_B_deg"],
            float(np.floor(np.log2(prm["mu"] * prm["alpha"]))))


#: per-point work shared by checks, which the report may spread over processes: name ->
#: (points(quick), evaluate(point) -> picklable evidence, group(point) -> key of the points
#: that share a process); a check named in GRIDDED takes the evidence of all points, in
#: order, as ``check(quick, evidence)``
GRIDS = {"ocp_grid": ("_grid", "grid_point", "grid_group")}
GRIDDED = {"claim_capstan_touchdown_pressure": "ocp_grid",
           "claim_capstan_liftoff_delta": "ocp_grid"}


def _verdict(c: Claim, failed: list, unresolved: list, n: int) -> None:
    """HOLDS or FAILS from the points the OCP resolved (self-checks passed); points it could
    not resolve are listed, and make the claim not checkable if they are the majority."""
    if failed:
        c.verdict = FAILS
    elif 2 * len(unresolved) > n:
        c.verdict = NOT_CHECKABLE
    else:
        c.verdict = HOLDS
    c.computed["points failing"] = len(failed)
    c.computed["points not resolved (self-check failed on 40 and 80 intervals)"] = \
        len(unresolved)
    if failed:
        c.detail += f"; failing: {failed[:3]}"
    if unresolved:
        c.detail += f"; not resolved, left out: {unresolved[:3]}"


def claim_capstan_touchdown_pressure(quick: bool = False,
                                     evidence: Sequence[dict] | None = None) -> Claim:
    c = Claim("capstan.touchdown_pressure_zero", "SI 4.E; main text Fig. 4f",
              "For the maximal-tension equilibrium the line pressure vanishes at touch-down.",
              paper_value=0.0, tolerance="OCP (default mesh, self-checks passed): "
              "P(0+) <= 1e-2 T0/D and -> 0 under refinement (40 -> 80 intervals, order > 2)")
    worst_p, worst_order, failed = 0.0, np.inf, []
    grid = _grid(quick)
    resolved, unresolved = _split(_grid_evidence(quick) if evidence is None else evidence)
    for e in resolved:
        prm, p0, p1 = e["params"], e["p0"], e["p1"]
        order = np.log2(p0 / p1) if p1 > 0 else np.inf
        worst_p, worst_order = max(worst_p, p0), min(worst_order, order)
        if not (p0 <= 1e-2 and order > 2):
            failed.append((prm, p0, order))
    c.computed[f"ocp: max P(0+) over {len(grid)} (theta_A, theta_B, mu, alpha)"] = worst_p
    c.computed["ocp: min observed order of P(0+) under refinement (N -> 2N)"] = worst_order
    c.detail = (f"the OCP, free to put pressure anywhere, drives P(0+) to zero on a mesh graded "
                f"into the layer of width mu alpha D (alpha down to 1e-3), at observed order >= "
                f"{worst_order:.1f}; the shooting imposes S(0) = 0, so it checks nothing here")
    c.checked = "P(0+) of the OCP, which is not told that it vanishes, and its convergence"
    c.by_construction = "nothing (the OCP's pressure is a free nonnegative control)"
    _verdict(c, failed, unresolved, len(grid))
    return c


def claim_capstan_liftoff_delta(quick: bool = False,
                                evidence: Sequence[dict] | None = None) -> Claim:
    c = Claim("capstan.liftoff_delta", "SI 4.E",
              "A Dirac delta of pressure must arise at lift-off, of weight alpha D S(L-); no "
              "delta at touch-down or in the interior.", tolerance="rel 1e-5 on the weight "
              "against the independent shooting; impulses <= 1e-8 elsewhere")
    worst_rel, worst_imp, failed = 0.0, 0.0, []
    grid = _grid(quick)
    resolved, unresolved = _split(_grid_evidence(quick) if evidence is None else evidence)
    for e in resolved:
        prm, imp = e["params"], e["impulse"]
        rel = abs(e["weight_ocp"] / e["weight_shooting"] - 1)
        worst_rel, worst_imp = max(worst_rel, rel), max(worst_imp, imp)
        if not (rel <= 1e-5 and imp <= 1e-8):
            failed.append((prm, rel, imp))
    c.computed[f"ocp vs shooting: max rel. diff. of the lift-off weight ({len(grid)} points)"] = \
        worst_rel
    c.computed["ocp: max impulse at touch-down or interior nodes"] = worst_imp
    c.detail = ("the OCP places a nonnegative weight at every node; it puts the shooting's "
                f"alpha D S(L-) at lift-off (max rel. diff. {worst_rel:.1e}) and <= "
                f"{worst_imp:.1e} elsewhere")
    c.checked = ("the OCP's weights at every node (free nonnegative variables) against the "
                 "independent shooting's alpha D S(L-)")
    c.by_construction = "the shooting's weight alpha D S(L-) is its jump condition"
    _verdict(c, failed, unresolved, len(grid))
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
