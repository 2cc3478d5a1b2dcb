"""Benchmark of the elastic clasp's methods: accuracy versus time per mesh or tolerance, and
the cost of a theta(f_z) curve (issue 13's performance goal: a 40-point curve of one
configuration with all effects in <= 10 s on 2 cores; the paper's FEM takes 40 h per sweep).

Accuracy: configuration 3 (l_A = 20, w_A = 2, l_B = 7.5, w_B = 2) with extensible rods at
``f_z = 0.05``, each method from its cold start with its default continuation. The reference is
method ``bvp`` at ``tol = 1e-10`` (``solve_bvp``'s 4th-order collocation on its adaptive mesh;
its rigid-B oracle error is 1.6e-7 deg, README), so the nlp's rows measure its error against
the other method, not against its own finest mesh. Errors: ``max |theta - theta_ref|`` over
A and B at the extreme contact point (``error``) and at the surface gap 0.01 D
(``error_eps01``), and ``|h - h_ref|``. The nlp rows are without the halved-mesh check (that
check is one more solve on the next row's mesh). Every row is one cold call (no warm-up: each
solve builds its own problem, as a user's ``solve()`` does).

Curve: ``nlp.curve`` of configuration 3 over geometric loads 0.002 ... 0.2 (40 points, 8 in the
quick run) with every effect set of :data:`claspopt.elastic.curves.EFFECT_SETS` that method
``bvp`` supports too, and the same curve by ``bvp.curve`` (the baseline in the same process,
the ratio printed), the same nlp curve with IPOPT at every load (``newton=False``: before the
active-set Newton corrector of :mod:`claspopt.elastic.nlp_newton`) and with CasADi's own
derivatives (``rowwise=False``, the ratios printed); the all-effects curve
(``compliant_contact``, ``thinning``: nlp only) with and without the corrector, against the
goal. Exposes :data:`BENCHES` for ``claspopt bench``.

Which mesh (the goal's "at the mesh where theta is converged to 0.1 deg"): the curves run at
the nlp's default ``mesh = 0.05``. Measured for the all-effects curve against the same
40-point curve at mesh 0.025 (each continued on its own mesh): theta(eps) for eps = 0.01,
0.02, 0.05 D differs by at most 0.075 deg (all 40 loads within 0.1 deg), theta at the
overlap edge by at most 0.22 deg (5 of 80 angles above 0.1), and theta at the extreme
contact pair by up to 2.6 deg: with ``compliant_contact`` that pair is the outermost node
pair of positive overlap, so it moves in steps of one node (about 5 deg per node at mesh
0.05, 2.7 at 0.025) and converges only like the mesh itself (its halved-mesh check,
``theta_tol_deg``, fails at 32 of the 40 loads). The goal is met for theta(eps) at this
mesh; no affordable mesh meets it for the extreme-contact angle of a compliant contact.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from ..benchcase import BenchSection, Column, Measured
from ..numerics.timing import median_time
from ..scene import load_scene

__all__ = ["BENCHES", "measure", "measure_curve"]

PARAMS = {"l_A": 20.0, "w_A": 2.0, "l_B": 7.5, "w_B": 2.0, "f_z": 0.05}
EFFECTS = ("bending", "extensible")
MESHES = (0.1, 0.05, 0.025)
BVP_TOLS = (1e-4, 1e-6, 1e-8)
REF_TOL = 1e-10
#: the issue's goal for a 40-point curve with all effects (seconds, 2 cores)
CURVE_GOAL_S = 10.0
ALL_EFFECTS = ("bending", "extensible", "neo_hookean", "thinning", "shearable",
               "compliant_contact")
BVP_EFFECTS = ("bending", "extensible", "neo_hookean")


def _scene(method: str, effects: tuple[str, ...] = EFFECTS, **options: Any) -> Any:
    return load_scene({"model": "elastic_clasp", "method": method, "effects": list(effects),
                       "params": PARAMS, "options": {method: options}})


def _solve(method: str, **options: Any) -> Any:
    from .. import solve

    return solve(_scene(method, **options))


def _row(method: str, setting: str, key: float, r: Any, seconds: float) -> dict[str, Any]:
    return {"case": "conf3 f_z=0.05", "method": method, "setting": setting, "key": key,
            "theta_A": r.theta_A_deg, "theta_B": r.theta_B_deg,
            "eps_A": r.values["theta_A_eps01_deg"], "eps_B": r.values["theta_B_eps01_deg"],
            "h": r.h, "t": seconds, "time_s": seconds}


#: ``claspopt reproduce``'s size of the study: one row per method, against bvp at 1e-8
#: (measured at stop 12: tol = 1e-8 within 5.3e-10 deg and 1e-12 D in h of tol = 1e-10, at a
#: fifth of its cost)
REPRODUCE = {"meshes": MESHES[:1], "tols": BVP_TOLS[:1], "ref_tol": 1e-8}


def measure(quick: bool = False, meshes: tuple[float, ...] | None = None,
            tols: tuple[float, ...] | None = None, ref_tol: float = REF_TOL) -> Measured:
    """One row per nlp mesh and per bvp tolerance, errors against bvp at ``ref_tol``;
    ``meshes``, ``tols`` override ``quick``'s choice (:data:`REPRODUCE`)."""
    ref = _solve("bvp", tol=ref_tol)
    rows = []
    if meshes is None:
        meshes = MESHES[:2] if quick else MESHES
    if tols is None:
        tols = BVP_TOLS[:2] if quick else BVP_TOLS
    for m in meshes:
        t = median_time(lambda m=m: _solve("nlp", mesh=m, check_mesh=False), repeat=1,
                        warmup=False)
        rows.append(_row("nlp", f"mesh={m:g}", m, t.value, t.seconds))
    for tol in tols:
        t = median_time(lambda tol=tol: _solve("bvp", tol=tol), repeat=1, warmup=False)
        rows.append(_row("bvp", f"tol={tol:g}", tol, t.value, t.seconds))
    for row in rows:
        row["error"] = max(abs(row["theta_A"] - ref.theta_A_deg),
                           abs(row["theta_B"] - ref.theta_B_deg))
        row["error_eps01"] = max(abs(row["eps_A"] - ref.values["theta_A_eps01_deg"]),
                                 abs(row["eps_B"] - ref.values["theta_B_eps01_deg"]))
        row["error_h"] = abs(row["h"] - ref.h)
    return Measured(rows, {"ref_theta_A": ref.theta_A_deg, "ref_theta_B": ref.theta_B_deg,
                           "ref_h": ref.h, "ref_tol": ref_tol})


def _timed_curve(method: str, effects: tuple[str, ...], loads: np.ndarray,
                 rowwise: bool = True, newton: bool = True) -> dict[str, Any]:
    from . import bvp, nlp

    sc = _scene(method, effects, **({"check_mesh": False} if method == "nlp" else {}))
    cpu0 = time.process_time()
    t = median_time(lambda: (nlp.curve(sc, list(loads), check_mesh=False, rowwise=rowwise,
                                       newton=newton)
                             if method == "nlp" else bvp.curve(sc, loads)),
                    repeat=1, warmup=False)
    cpu = time.process_time() - cpu0
    res, seconds = t.value, t.seconds
    cost = {k: sum(r.stats.get(f"cost_{k}", 0) for r in res)
            for k in ("iterations", "solve_s", "solvers", "build_s", "newton_s")}
    name = {(True, True): "nlp", (True, False): "nlp (IPOPT at every load)",
            (False, False): "nlp (CasADi derivatives, IPOPT)"}.get((rowwise, newton), "nlp")
    nlp_ = method == "nlp"
    first = res[0].stats.get("wall_time_s") if nlp_ and res[0].stats else None
    checked = [r.stats.get("wall_time_s") for r in res if "branch_check_load" in r.stats]
    return {"method": name if nlp_ else method, "newton": newton and nlp_,
            "effects": "+".join(e for e in effects if e != "bending") or "Kirchhoff",
            "points": len(loads), "converged": sum(r.success for r in res),
            "t": seconds, "cpu": cpu, "per_point": seconds / len(loads),
            "first_s": first, "check_s": checked[0] if checked else None,
            "newton_share": (sum(bool(r.stats.get("newton")) for r in res[1:])
                             / max(len(res) - 1, 1) if nlp_ else None),
            "newton_s": cost["newton_s"] if nlp_ else None,
            "iterations": cost["iterations"] if nlp_ else None,
            "per_iteration_ms": (1e3 * cost["solve_s"] / cost["iterations"]
                                 if nlp_ and cost["iterations"] else None),
            "builds": cost["solvers"] if nlp_ else None,
            "per_build_s": (cost["build_s"] / cost["solvers"]
                            if nlp_ and cost["solvers"] else None),
            "results": res}


def _curve_differences(a: list, b: list) -> float:
    """Largest difference of theta_A, theta_B (deg) between two curves' converged points."""
    d = [abs(x.values[k] - y.values[k]) for x, y in zip(a, b, strict=True)
         if x.values and y.values for k in ("theta_A_deg", "theta_B_deg")]
    return max(d, default=float("nan"))


def measure_curve(quick: bool = False) -> Measured:
    """The curve timings (module docstring); one call each (a curve is minutes, not ms).
    Baselines in the same run: the same nlp curve with IPOPT at every load (``newton=False``,
    as before the Newton corrector), with CasADi's own derivatives of the same NLP
    (``rowwise=False``, IPOPT at every load: as before issue 13's performance work) and
    method ``bvp``. Wall and CPU seconds (the machine is shared: wall times are inflated by
    the load, CPU times less so)."""
    loads = np.geomspace(0.002, 0.2, 8 if quick else 40)
    rows = [_timed_curve("nlp", BVP_EFFECTS, loads),
            _timed_curve("nlp", BVP_EFFECTS, loads, newton=False),
            _timed_curve("nlp", BVP_EFFECTS, loads, rowwise=False, newton=False),
            _timed_curve("bvp", BVP_EFFECTS, loads),
            _timed_curve("nlp", ALL_EFFECTS, loads),
            _timed_curve("nlp", ALL_EFFECTS, loads, newton=False)]
    for r, base in ((rows[0], rows[1]), (rows[4], rows[5])):
        r["ratio_ipopt"] = base["t"] / r["t"]
        r["ratio_ipopt_cpu"] = base["cpu"] / r["cpu"]
        r["theta_change"] = _curve_differences(r["results"], base["results"])
    rows[0]["ratio_auto"] = rows[2]["t"] / rows[0]["t"]
    rows[0]["ratio"] = rows[3]["t"] / rows[0]["t"]
    for r in rows:
        r.pop("results")
        r["goal_ratio"] = r["t"] / CURVE_GOAL_S * 40 / r["points"]
        r["goal_ratio_cpu"] = r["cpu"] / CURVE_GOAL_S * 40 / r["points"]
    return Measured(rows, {"points": len(loads), "goal": CURVE_GOAL_S})


def _accuracy(m: Measured) -> list[dict]:
    return [{**r, "error": r["error_eps01"]} for r in m.rows]


BENCHES: dict[str, BenchSection] = {
    "elastic_clasp_accuracy": BenchSection(
        title="## elastic_clasp: accuracy versus time (nlp per mesh, bvp per tolerance)",
        measure=measure,
        reproduce=lambda: measure(**REPRODUCE),
        intro="Configuration 3 with extensible rods at f_z = 0.05, cold start and default "
              "continuation per row; reference: method bvp at tol = {ref_tol:g} (theta_A = "
              "{ref_theta_A:.6f}, theta_B = {ref_theta_B:.6f} deg, h = {ref_h:.8f}).",
        columns=(Column("method", "method"), Column("setting", "setting"),
                 Column("theta_A (deg)", "theta_A", ".4f"),
                 Column("theta_B (deg)", "theta_B", ".4f"),
                 Column("error extreme (deg)", "error", ".3g"),
                 Column("error theta(0.01 D) (deg)", "error_eps01", ".3g"),
                 Column("error h", "error_h", ".2e"), Column("time (s)", "t", ".3g")),
        accuracy=_accuracy,
    ),
    "elastic_clasp_curve": BenchSection(
        title="## elastic_clasp: cost of a theta(f_z) curve",
        measure=measure_curve,
        intro="Configuration 3, {points} geometric loads 0.002 ... 0.2, one call each, wall "
              "and CPU seconds (a shared machine: wall is inflated by the load); nlp: the "
              "active-set Newton corrector at every later load, IPOPT where it refuses "
              "(Newton share: the later loads it took); the baselines in this run: IPOPT "
              "at every load (speed vs IPOPT, wall and CPU; change: the largest theta "
              "difference between the two curves), CasADi's own Hessian and Jacobian of "
              "the same NLP (speed vs CasADi derivatives), bvp (speed vs bvp); first point: "
              "the cold start; branch check load: the curve's first load >= 0.02, where "
              "its branch check (one more cold start) runs; per iteration: "
              "IPOPT's wall time over its iterations; per build: one IPOPT solver (model, "
              "derivatives, nlpsol); goal: 40 points with all effects in {goal:g} s (time / "
              "goal: scaled to 40 points).",
        columns=(Column("method", "method"), Column("effects", "effects"),
                 Column("points", "points", "d"), Column("converged", "converged", "d"),
                 Column("time (s)", "t", ".3g"), Column("CPU (s)", "cpu", ".3g"),
                 Column("first point (s)", "first_s", ".3g"),
                 Column("branch check load (s)", "check_s", ".3g"),
                 Column("Newton share", "newton_share", ".2f"),
                 Column("Newton (s)", "newton_s", ".3g"),
                 Column("iterations", "iterations", "d"),
                 Column("per iteration (ms)", "per_iteration_ms", ".3g"),
                 Column("builds", "builds", "d"), Column("per build (s)", "per_build_s", ".3g"),
                 Column("speed vs IPOPT", "ratio_ipopt", ".3g"),
                 Column("speed vs IPOPT (CPU)", "ratio_ipopt_cpu", ".3g"),
                 Column("theta change (deg)", "theta_change", ".2g"),
                 Column("speed vs CasADi derivatives", "ratio_auto", ".3g"),
                 Column("speed vs bvp", "ratio", ".3g"),
                 Column("time / goal", "goal_ratio", ".3g"),
                 Column("CPU / goal", "goal_ratio_cpu", ".3g")),
    ),
}
