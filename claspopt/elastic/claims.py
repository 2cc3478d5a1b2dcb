"""The paper's claims about the elastic orthogonal clasp (main text Fig. 2), checked with the
two-rod model ``elastic_clasp`` (beyond the paper: its own checks are experiments and FEM).

Named by the model's spec; :mod:`claspopt.reporting.claims` runs and reports them. The three
checks share one set of curves (:func:`claspopt.elastic.curves.study_rows`).

Resolution: the paper calls curves "nearly identical" and a prediction "rather poor" by eye on
its Fig. 2; here two angle curves count as the same when they differ by at most
:data:`SAME_DEG` = 5 deg at every load (about the scatter of the measured angles of Fig. 2e,f),
a value fixed before any curve was computed.
"""

from __future__ import annotations

from collections import defaultdict
from typing import Any

import numpy as np

from ..claim import FAILS, HOLDS, NOT_CHECKABLE, Claim
from .curves import curve_point, grid_points

__all__ = ["CHECKS", "GRIDS", "GRIDDED", "curve_point", "DEFAULT_SETS", "reproduce_points",
           "SAME_DEG", "MONOTONE_SLACK_DEG", "ANGLE"]

#: the angle the verdicts use: theta where the surface gap first exceeds 0.01 D, what the
#: paper's images show as touching (README: which angle); the extreme-contact angle, ill-
#: conditioned for these nearly conformal contacts, is reported beside it
ANGLE = "theta_{rod}_eps01_deg"
EXTREME = "theta_{rod}_deg"

#: two angle curves closer than this at every load are "nearly identical" (degrees)
SAME_DEG = 5.0
#: an increase of an angle by less than this between loads is within the mesh error (the
#: nlp method's two-mesh check refuses theta errors above 0.1 deg)
MONOTONE_SLACK_DEG = 0.1


#: the effect sets (the first of :data:`claspopt.elastic.curves.EFFECT_SETS`: Kirchhoff and
#: + extensible) of the default ``reproduce``; ``reproduce --full`` draws all five
DEFAULT_SETS = 2


def reproduce_points(quick: bool, full: bool = False) -> list[tuple]:
    """The grid the checks share (:func:`claspopt.elastic.curves.grid_points`): the first
    :data:`DEFAULT_SETS` effect sets unless ``full`` (``reproduce --full``); the quick grid's
    own sets with ``quick``."""
    return [p for p in grid_points(quick)
            if full or quick or p[0] == "cylinder" or p[1] < DEFAULT_SETS]


#: the per-point work the checks share (see claspopt.capstan.claims.GRIDS); reproduce runs
#: each point once (its study asks for the same points)
GRIDS = {"curves": ("reproduce_points", "curve_point")}


_COMPUTED: dict[bool, list[Any]] = {}


def _evidence(quick: bool, evidence: Any) -> list[Any]:
    """The grid's values: given (reproduce computes them once, in its workers), or computed
    here once per process and shared by the three checks (``run_claims``)."""
    if evidence is None:
        if quick not in _COMPUTED:
            _COMPUTED[quick] = [curve_point(p) for p in reproduce_points(quick)]
        evidence = _COMPUTED[quick]
    return list(evidence)


def _curves(quick: bool, evidence: Any = None) -> dict[tuple[int, str], list[dict[str, Any]]]:
    out: dict[tuple[int, str], list[dict[str, Any]]] = defaultdict(list)
    for value in _evidence(quick, evidence):
        if isinstance(value, list):
            for row in value:
                out[(row["config"], row["effects"])].append(row)
    return out


def _cylinders(quick: bool, evidence: Any = None) -> dict[float, dict[str, Any]]:
    return {v["w_A"]: v for v in _evidence(quick, evidence)
            if isinstance(v, dict) and "w_A" in v}


def _ok(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    return [r for r in rows if r["success"]]


def claim_theta_A_independent_of_B(quick: bool = False, evidence: Any = None) -> Claim:
    c = Claim("elastic.theta_A_independent_of_B", "main text Fig. 2e",
              "In configurations 1, 2 and 3 rod A has the same boundary conditions and, in "
              "contact with different rods B, exhibits a nearly identical theta_A(f_z) curve.",
              paper_value="nearly identical (experiments and FEM)",
              tolerance=f"spread of theta_A over configurations 1-3 <= {SAME_DEG:g} deg at "
                        "every load where all three converged",
              checked="theta_A of three independent two-rod equilibria per load (nlp "
                      "method, its own two-mesh and complementarity checks)",
              by_construction="rod A's clamps and load are the same in the three scenes")
    curves = _curves(quick, evidence)
    labels = sorted({e for _, e in curves}, key=list(dict.fromkeys(e for _, e in curves)).index)
    verdicts = []
    for label in labels:
        for angle in (ANGLE, EXTREME):
            key = angle.format(rod="A")
            per = [{r["f_z"]: r[key] for r in _ok(curves.get((k, label), []))}
                   for k in (1, 2, 3)]
            common = sorted(set(per[0]) & set(per[1]) & set(per[2]))
            name = f"{label}, {key}"
            if not common:
                c.computed[name] = "no load converged in all three configurations"
                continue
            spread = [max(p[q] for p in per) - min(p[q] for p in per) for q in common]
            worst = int(np.argmax(spread))
            c.computed[name] = (f"max spread {spread[worst]:.2f} deg at f_z = "
                                f"{common[worst]:.3g} ({len(common)} loads)")
            if angle == ANGLE:
                verdicts.append(spread[worst] <= SAME_DEG)
    c.verdict = NOT_CHECKABLE if not verdicts else (HOLDS if all(verdicts) else FAILS)
    c.detail = "per effect set: " + "; ".join(f"{k}: {v}" for k, v in c.computed.items())
    return c


def claim_angles_decrease(quick: bool = False, evidence: Any = None) -> Claim:
    c = Claim("elastic.angles_decrease", "main text Fig. 2e,f",
              "In all four configurations the opening angles of rods A and B decrease "
              "monotonically as f_z increases.",
              tolerance=f"no increase larger than {MONOTONE_SLACK_DEG:g} deg (the nlp "
                        "method's theta mesh tolerance) between successive loads",
              checked="theta_A and theta_B along each continuation curve, read from the "
                      "extreme contact points of each equilibrium",
              by_construction="nothing: the continuation does not constrain theta (it "
                              "flags a rise as invariant_violated; flagged steps are kept "
                              "as evidence)")
    bad, n = [], 0
    for (config, label), rows in _curves(quick, evidence).items():
        # the nlp curve marks a step whose angle rises as ``invariant_violated`` (a possible
        # branch jump): such steps are evidence here, not dropped
        ok = sorted((r for r in rows if r["success"] or r["status"] == "invariant_violated"),
                    key=lambda r: r["f_z"])
        for key in [a.format(rod=r) for a in (ANGLE, EXTREME) for r in "AB"]:
            th = np.array([r[key] for r in ok], dtype=float)
            n += 1
            rise = np.diff(th)
            if th.size > 1 and rise.max() > MONOTONE_SLACK_DEG:
                k = int(np.argmax(rise))
                bad.append(f"conf. {config} {label} {key}: +{rise[k]:.2f} deg from "
                           f"f_z = {ok[k]['f_z']:.3g} to {ok[k + 1]['f_z']:.3g}")
    c.computed = {"curves": n, "not monotone": len(bad)}
    c.verdict = NOT_CHECKABLE if n == 0 else (FAILS if bad else HOLDS)
    c.detail = "; ".join(bad) if bad else f"{n} curves decrease monotonically"
    return c


def claim_rod_on_cylinder(quick: bool = False, evidence: Any = None) -> Claim:
    c = Claim("elastic.rod_on_cylinder_inadequate", "main text Fig. 2e (dashed lines)",
              "A single Kirchhoff rod wrapped on a rigid straight cylinder delivers rather "
              "poor predictions of theta_A.",
              paper_value="significant mismatch with experiments and FEM",
              tolerance=f"the two-rod model's theta_A differs from the rod-on-cylinder phi by "
                        f"more than {SAME_DEG:g} deg at some load (the rigid cylinder is "
                        "inadequate within Kirchhoff theory itself); otherwise the mismatch "
                        "must come from effects beyond rod B's compliance",
              checked="theta_A of the elastic clasp (extensible Kirchhoff rods, rod B "
                      "elastic; the image-like theta(0.01 D) for the verdict, as the paper "
                      "compares phi with measured angles, and the extreme-contact theta "
                      "beside it) against phi of the rod_on_cylinder model (extensible), "
                      "same rod A, clamps and f_z",
              by_construction="nothing (with inextensible rods a straight rod B, l_B = w_B, "
                              "cannot deform: there the two models coincide, which is a test "
                              "of the elastic clasp, not of this claim, so the extensible "
                              "rods are compared)")
    curves, cylinders = _curves(quick, evidence), _cylinders(quick, evidence)
    from .curves import CONFIGS

    differences = []
    for config, geo in CONFIGS.items():
        rows = _ok(curves.get((config, "+ extensible"), []))
        if not rows:
            c.computed[f"conf. {config}"] = "no converged load"
            continue
        cyl = cylinders.get(geo["w_A"])
        if cyl is None:
            c.computed[f"conf. {config}"] = "no rod-on-cylinder curve"
            continue
        phi = {round(q, 12): t for q, t in zip(cyl["f_z"], cyl["theta_deg"], strict=True)}
        for angle in (ANGLE, EXTREME):
            key = angle.format(rod="A")
            diff = [r[key] - phi[round(r["f_z"], 12)] for r in rows
                    if np.isfinite(phi.get(round(r["f_z"], 12), np.nan))]
            if diff:
                k = int(np.argmax(np.abs(diff)))
                c.computed[f"conf. {config}, {key}"] = (
                    f"max |theta_A - phi| = {abs(diff[k]):.2f} deg at f_z = "
                    f"{rows[k]['f_z']:.3g}")
                if angle == ANGLE:
                    differences.append(abs(diff[k]))
    c.verdict = (NOT_CHECKABLE if not differences
                 else HOLDS if max(differences) > SAME_DEG else FAILS)
    c.detail = "; ".join(f"{k}: {v}" for k, v in c.computed.items())
    return c


CHECKS = [claim_theta_A_independent_of_B, claim_angles_decrease, claim_rod_on_cylinder]
GRIDDED = {"claim_theta_A_independent_of_B": "curves", "claim_angles_decrease": "curves",
           "claim_rod_on_cylinder": "curves"}
