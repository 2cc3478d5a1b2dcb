"""Benchmarks of the clasp ``nlp`` method: error versus mesh versus wall time, cost per level,
profiles against shooting. Exposes :data:`BENCHES` (sections of ``claspopt bench``).

Times are measured on the machine that runs the bench; tests never assert them.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..benchcase import BenchSection, Column, Figure, Measured, Row
from ..numerics.timing import median_time

__all__ = ["BENCHES", "CASE", "CORNER_PAIRS", "closed_corners", "measure_convergence",
           "measure_scaling", "measure_profiles", "measure_corners", "CURVE_PAIRS"]

CASE = (46.5, 27.0)
BASE = {"model": "ideal_clasp", "params": {"theta_A_deg": CASE[0], "theta_B_deg": CASE[1]}}


def _scene(mesh: float, distance: str, extrapolation: bool = True) -> dict:
    # integral outputs only: the corner values are checked in the corners section
    return {**BASE, "method": "nlp", "options": {"nlp": {
        "mesh_size": mesh, "distance": distance, "extrapolation": extrapolation,
        "mesh_check": False}}}


def _timed_run(mesh: float, distance: str) -> Row:
    """One NLP solve (the whole coarse-to-fine sequence), timed; build and solve times are
    the solver's own, of the timed run."""
    import claspopt

    t = median_time(lambda: claspopt.solve(_scene(mesh, distance)), repeat=1)
    res = t.value
    raw = res.stats.get("unextrapolated", {})
    return {"mesh_size": mesh, "distance": distance, "wall_s": t.seconds,
            "build_s": res.stats["build_time_s"], "solve_s": res.stats["solve_time_s"],
            "iterations": res.stats["iterations"],
            "nodes_A": int(round(res.values["contact_halflength_A"] / mesh)),
            "levels": res.stats["levels"],
            "L_A": raw.get("contact_halflength_A", res.values["contact_halflength_A"]),
            "L_A_extrapolated": res.values["contact_halflength_A"],
            "tip_gap": raw.get("tip_gap", res.values["tip_gap"]),
            "tip_gap_extrapolated": res.values["tip_gap"]}


#: ``claspopt reproduce``'s size of the convergence study: node_segment (4-10 s per solve) on
#: its coarsest mesh only
REPRODUCE_MESHES = {"node_node": [0.025, 0.0125, 0.00625], "node_segment": [0.025]}


def measure_convergence(quick: bool, meshes: dict[str, list[float]] | None = None) -> Measured:
    """Errors of ``contact_halflength_A`` and ``tip_gap`` (raw and extrapolated) against
    shooting, and the cost split, for both distance models over a sequence of meshes
    (``meshes`` overrides ``quick``'s choice, e.g. :data:`REPRODUCE_MESHES`)."""
    import claspopt

    ref = claspopt.solve(BASE).values
    if meshes is None:
        meshes = {"node_node": [0.025, 0.0125, 0.00625] + ([] if quick else [0.003125]),
                  "node_segment": [0.025, 0.0125] + ([] if quick else [0.00625])}
    rows = []
    for distance, hs in meshes.items():
        for h in hs:
            r = _timed_run(h, distance)
            r["err_L_A"] = r["L_A"] - ref["contact_halflength_A"]
            r["err_L_A_extrap"] = r["L_A_extrapolated"] - ref["contact_halflength_A"]
            r["err_gap"] = r["tip_gap"] - ref["tip_gap"]
            r["err_gap_extrap"] = r["tip_gap_extrapolated"] - ref["tip_gap"]
            rows.append(r)
    return Measured(rows)


def _convergence_accuracy(m: Measured) -> list[Row]:
    return [{"case": f"({CASE[0]}, {CASE[1]}) deg",
             "method": f"nlp {r['distance']}" + (" extrap." if ex else ""),
             "setting": f"h={r['mesh_size']:g}",
             "error": abs(r["err_L_A_extrap" if ex else "err_L_A"]), "time_s": r["wall_s"]}
            for ex in (False, True) for r in m.rows]


def measure_scaling(quick: bool) -> Measured:
    """Per-level cost (the solver's own build and solve times) of one fine node_node solve,
    and the exponents p of cost ~ N^p fitted over the last three levels."""
    import claspopt

    res = claspopt.solve(_scene(0.00625 if quick else 0.0015625, "node_node",
                                extrapolation=False))
    lv = res.stats["levels"][1:]  # the first level starts from the hairpin guess: not comparable
    log_n = np.log([x["nodes"] for x in lv][-3:])
    fit = {k: float(np.polyfit(log_n, np.log([x[key] for x in lv][-3:]), 1)[0])
           for k, key in (("build", "build_time_s"), ("solve", "solve_time_s"),
                          ("pairs", "pairs"))}
    return Measured(lv, {"fit": fit})


def _scaling_notes(rows: list[Row], info: dict) -> list[str]:
    fit = info["fit"]
    return [f"Fitted exponents over the last three levels (cost ∝ N^p): pairs "
            f"p = {fit['pairs']:.2f}, build p = {fit['build']:.2f}, "
            f"solve p = {fit['solve']:.2f}."]


def measure_profiles(quick: bool) -> Measured:
    """The shooting solution and one NLP solution (node_node) for the profiles figure."""
    import claspopt

    h = 0.0125 if quick else 0.003125
    res = claspopt.solve({**BASE, "method": "nlp",
                          "options": {"nlp": {"mesh_check": False, "mesh_size": h}}})
    return Measured([], {"ref": claspopt.solve(BASE), "res": res, "h": h, "a": CASE[0],
                         "b": CASE[1]})


def _draw_pressures(ax: Any, ref: Any, res: Any, h: float, t: str) -> None:
    ax.plot(ref[f"s_{t}"], ref[f"line_pressure_{t}"], "k-", lw=1.5, label="shooting")
    # each node's force over its own dual cell (graded meshes: cells differ), at the cell's
    # centre: the cumulative force's increments over the cell boundaries
    s_cum, cum = res[f"cumulative_s_{t}"], res[f"cumulative_force_{t}"]
    ax.plot((s_cum[1:] + s_cum[:-1]) / 2, np.diff(cum) / np.diff(s_cum), "-", color="0.7",
            lw=0.6, label="NLP raw: nodal force / its cell")
    ax.plot(res[f"s_{t}"], res[f"line_pressure_{t}"], "r--", lw=1.2, label="NLP smoothed")
    ax.set_xlim(0, 1.1 * res.values[f"contact_halflength_{t}"])
    ax.set_ylim(0, 1.15 * ref.values[f"max_line_pressure_{t}"])
    ax.set_xlabel(f"s_{t} / D (from the apex)")
    ax.set_ylabel(f"line pressure Λ_{t} · D / T_A")


def _draw_profiles(m: Measured, fig: Any) -> None:
    """Smoothed NLP profiles (and raw nodal values) against shooting; the contact set."""
    ref, res, h = m.info["ref"], m.info["res"], m.info["h"]
    ax = fig.subplots(2, 2)
    for k, t in enumerate("AB"):
        _draw_pressures(ax[0, k], ref, res, h, t)
    a = ax[1, 0]
    a.plot(ref.s_A, ref.curvature_A, "k-", label="κ_A shooting")
    a.plot(res.s_A, res.curvature_A, "r--", label="κ_A NLP smoothed")
    a.plot(ref.s_B, ref.curvature_B, "b-", label="κ_B shooting")
    a.plot(res.s_B, res.curvature_B, "c--", label="κ_B NLP smoothed")
    a.set_xlabel("s / D")
    a.set_ylabel("curvature · D")
    a = ax[1, 1]
    cs, c2 = ref.contact_set, res.contact_set
    a.plot(cs[:, 0], cs[:, 1], "k-", lw=1.5, label="shooting")
    a.plot(c2[:, 0], c2[:, 1], "r.", ms=2, label="NLP chord map")
    a.set_xlabel("s_A / D")
    a.set_ylabel("s_B / D")
    a.set_aspect("equal")
    for a in ax.flat:
        a.legend(fontsize=8)


#: angle pairs of the corner-accuracy table (both angles in [10°, 170°], with its corners)
CORNER_PAIRS = ((46.5, 27.0), (60.0, 120.0), (90.0, 90.0), (100.0, 15.0), (20.0, 20.0),
                (150.0, 150.0), (30.0, 160.0), (120.0, 45.0), (170.0, 170.0), (10.0, 90.0),
                (10.0, 10.0), (10.0, 170.0), (170.0, 10.0))


def closed_corners(a: float, b: float) -> dict[str, float]:
    """Closed forms (D = T_A = 1) of the apex and touch-down curvature and line pressure."""
    ta, tb = np.radians(a) / 2, np.radians(b) / 2
    TB = np.cos(ta) / np.cos(tb)
    out = {}
    for t, T, other in (("A", 1.0, tb), ("B", TB, ta)):
        out.update({f"curvature_{t}_apex": 1 / np.sin(other),
                    f"line_pressure_{t}_apex": T / (2 * np.sin(other) ** 2),
                    f"curvature_{t}_touchdown": 1.0, f"line_pressure_{t}_touchdown": T / 2})
    return out


#: the hard pairs of issue 10 item 1, also measured with ``distance = "node_curve"``
CURVE_PAIRS = ((100.0, 15.0), (46.5, 27.0), (10.0, 90.0), (20.0, 20.0))


def _corner_series(a: float, b: float, mesh: str, distance: str, hs) -> list[Row]:
    """The corner errors of one pair on one mesh kind and distance model over the meshes hs."""
    import claspopt

    exact = closed_corners(a, b)
    rows, prev = [], None
    for h in hs:
        scene = {"model": "ideal_clasp", "method": "nlp",
                 "params": {"theta_A_deg": a, "theta_B_deg": b},
                 "options": {"nlp": {"mesh_size": h, "mesh": mesh, "distance": distance}}}
        t = median_time(lambda sc=scene: claspopt.solve(sc, throw=False), repeat=1)
        v = t.value.values
        err = {k: abs(v[k] - x) / x for k, x in exact.items()}
        worst = max(err, key=err.get)
        rows.append({"pair": f"({a:g}, {b:g})", "mesh": mesh, "distance": distance,
                     "mesh_size": h, "nodes": t.value.stats["levels"][-1]["nodes"],
                     "worst": worst, "error": err[worst], "indicator": v["mesh_indicator"],
                     "order": float(np.log2(prev / err[worst])) if prev else float("nan"),
                     "status": str(t.value.status), "success": t.value.success,
                     "errors": err, "wall_s": t.seconds})
        prev = err[worst]
    return rows


def measure_corners(quick: bool) -> Measured:
    """Worst relative error of the eight corner values against the closed forms, its observed
    order between successive meshes, the two-mesh indicator, the status and the wall time, on
    the graded (default) and the uniform mesh with ``node_node``, and (full run) on the
    graded mesh with ``node_curve`` for :data:`CURVE_PAIRS` up to h = 0.00625 (its build is
    5-30x slower)."""
    pairs = CORNER_PAIRS[:2] if quick else CORNER_PAIRS
    hs = (0.0125, 0.00625) if quick else (0.0125, 0.00625, 0.003125)
    rows = []
    for a, b in pairs:
        for mesh in ("graded",) if quick else ("graded", "uniform"):
            rows += _corner_series(a, b, mesh, "node_node", hs)
    for a, b in () if quick else CURVE_PAIRS:
        rows += _corner_series(a, b, "graded", "node_curve", (0.0125, 0.00625))
    return Measured(rows)


def _corner_notes(rows: list[Row], info: dict) -> list[str]:
    ok = [r for r in rows if r["success"]]
    bad = [r for r in ok if r["error"] > 0.01]
    missed = [r for r in rows if r["error"] > 0.01]
    flagged = [r for r in missed if r["status"] == "mesh_not_converged"]
    return [f"{len(ok)} of {len(rows)} solves report success; {len(bad)} of them are more "
            f"than 1 % off; {len(flagged)} of the {len(missed)} solves more than 1 % off report "
            "mesh_not_converged."]


BENCHES: dict[str, BenchSection] = {
    "clasp_nlp_profiles": BenchSection(
        title="### Clasp NLP: profiles against shooting",
        measure=measure_profiles,
        intro="Smoothed line pressures and curvatures (window w = 0.5 h^(1/3)), raw nodal "
              "forces, and the contact set, h = {h} D.",
        figures=(Figure("clasp_nlp_profiles.png", "profiles", draw=_draw_profiles,
                        title="ideal clasp ({a}°, {b}°): contact NLP (node_node, h = {h} D) "
                              "vs shooting", size=(10, 7.5)),)),
    "clasp_nlp_convergence": BenchSection(
        title=f"### Clasp NLP: error versus mesh and time, ({CASE[0]}°, {CASE[1]}°)",
        measure=measure_convergence,
        reproduce=lambda: measure_convergence(True, REPRODUCE_MESHES),
        intro="Errors against shooting; *extrap.* = Richardson (4 Q_h − Q_2h)/3 from the last "
              "two levels (same solve). Times in s for the whole coarse-to-fine sequence "
              "(wall: one run after a warm-up run; build and solve: of that run).",
        columns=(Column("distance", "distance"), Column("h/D", "mesh_size", "g"),
                 Column("nodes on A's contact", "nodes_A"),
                 Column("err L_A", "err_L_A", "+.2e"),
                 Column("err L_A extrap.", "err_L_A_extrap", "+.2e"),
                 Column("err tip gap", "err_gap", "+.2e"),
                 Column("err gap extrap.", "err_gap_extrap", "+.2e"),
                 Column("build", "build_s", ".2f"), Column("solve", "solve_s", ".2f"),
                 Column("wall", "wall_s", ".2f"), Column("IPOPT it.", "iterations")),
        accuracy=_convergence_accuracy,
        save=lambda m: m.rows),
    "clasp_nlp_scaling": BenchSection(
        title="### Clasp NLP: cost versus problem size (node_node, warm-started levels)",
        measure=measure_scaling,
        columns=(Column("h/D", "mesh_size", ".5g"), Column("variables", "nodes"),
                 Column("candidate pairs", "pairs"), Column("rounds", "rounds"),
                 Column("IPOPT it.", "iterations"),
                 Column("build s", "build_time_s", ".3f"),
                 Column("solve s", "solve_time_s", ".3f")),
        notes=_scaling_notes,
        save=lambda m: {"levels": m.rows, "fit": m.info["fit"]}),
}

#: the corner-accuracy table (issue 10's goal: kappa and Lambda at both apices and touch-downs)
CORNERS = BenchSection(
    title="### Clasp NLP: apex and touch-down values against the closed forms",
    measure=measure_corners,
    intro="Worst relative error over kappa and Lambda at both apices and touch-downs "
          "(nodal cell-mean fits, claspopt.clasp.nlp_recovery), observed order against the "
          "previous mesh, the method's own two-mesh indicator (success needs <= 1 %) and "
          "the wall time of the whole coarse-to-fine solve; h/D is the largest segment, "
          "nodes the variables of the finest level.",
    columns=(Column("pair (deg)", "pair"), Column("mesh", "mesh"),
             Column("distance", "distance"),
             Column("h/D", "mesh_size", "g"), Column("variables", "nodes"),
             Column("worst value", "worst"), Column("rel. error", "error", ".2e"),
             Column("order", "order", ".2f"), Column("indicator", "indicator", ".2e"),
             Column("status", "status"), Column("wall s", "wall_s", ".2f")),
    notes=_corner_notes,
    save=lambda m: m.rows)

BENCHES["clasp_nlp_corners"] = CORNERS
