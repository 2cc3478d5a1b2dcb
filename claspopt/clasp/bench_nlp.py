"""Benchmarks of the clasp ``nlp`` method: error versus mesh versus wall time.

``BENCHES`` maps a name to ``bench(out_dir, quick) -> markdown section``; ``claspopt bench``
runs them. Times are measured on the machine that runs the bench; tests never assert them.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..reporting.bench import record_rows

__all__ = ["BENCHES", "convergence", "scaling", "profiles"]

CASE = (46.5, 27.0)


def _run(mesh: float, distance: str, extrapolation: bool = True,
         case: tuple[float, float] = CASE) -> dict:
    import claspopt

    scene = {"model": "ideal_clasp", "method": "nlp",
             "params": {"theta_A_deg": case[0], "theta_B_deg": case[1]},
             "options": {"nlp": {"mesh_size": mesh, "distance": distance,
                                 "extrapolation": extrapolation}}}
    t0 = time.perf_counter()
    res = claspopt.solve(scene)
    wall = time.perf_counter() - t0
    raw = res.stats.get("unextrapolated", {})
    return {"mesh_size": mesh, "distance": distance, "wall_s": wall,
            "build_s": res.stats["build_time_s"], "solve_s": res.stats["solve_time_s"],
            "iterations": res.stats["iterations"],
            "nodes_A": int(round(res.values["contact_halflength_A"] / mesh)),
            "levels": res.stats["levels"],
            "L_A": raw.get("contact_halflength_A", res.values["contact_halflength_A"]),
            "L_A_extrapolated": res.values["contact_halflength_A"],
            "tip_gap": raw.get("tip_gap", res.values["tip_gap"]),
            "tip_gap_extrapolated": res.values["tip_gap"]}


def convergence(out_dir: Path, quick: bool) -> str:
    """Error of ``contact_halflength_A`` and ``tip_gap`` versus h, cost split, per model."""
    import claspopt

    ref = claspopt.solve({"model": "ideal_clasp",
                          "params": {"theta_A_deg": CASE[0], "theta_B_deg": CASE[1]}}).values
    meshes = {"node_node": [0.025, 0.0125, 0.00625] + ([] if quick else [0.003125]),
              "node_segment": [0.025, 0.0125] + ([] if quick else [0.00625])}
    rows = []
    for distance, hs in meshes.items():
        for h in hs:
            r = _run(h, distance)
            r["err_L_A"] = r["L_A"] - ref["contact_halflength_A"]
            r["err_L_A_extrap"] = r["L_A_extrapolated"] - ref["contact_halflength_A"]
            r["err_gap"] = r["tip_gap"] - ref["tip_gap"]
            r["err_gap_extrap"] = r["tip_gap_extrapolated"] - ref["tip_gap"]
            rows.append(r)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "clasp_nlp_convergence.json").write_text(json.dumps(rows, indent=1))
    record_rows(out_dir, "clasp_nlp", "ideal_clasp",
                [{"case": f"({CASE[0]}, {CASE[1]}) deg", "method": f"nlp {r['distance']}"
                  + (" extrap." if ex else ""), "setting": f"h={r['mesh_size']:g}",
                  "error": abs(r["err_L_A_extrap" if ex else "err_L_A"]),
                  "time_s": r["wall_s"]} for ex in (False, True) for r in rows])
    lines = [
        f"### Clasp NLP: error versus mesh and time, ({CASE[0]}°, {CASE[1]}°)",
        "",
        "Errors against shooting; *extrap.* = Richardson (4 Q_h − Q_2h)/3 from the last two "
        "levels (same solve). Times in s for the whole coarse-to-fine sequence.",
        "",
        "| distance | h/D | nodes on A's contact | err L_A | err L_A extrap. | err tip gap "
        "| err gap extrap. | build | solve | wall | IPOPT it. |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['distance']} | {r['mesh_size']:g} | {r['nodes_A']} | {r['err_L_A']:+.2e} "
            f"| {r['err_L_A_extrap']:+.2e} | {r['err_gap']:+.2e} | {r['err_gap_extrap']:+.2e} "
            f"| {r['build_s']:.2f} | {r['solve_s']:.2f} | {r['wall_s']:.2f} "
            f"| {r['iterations']} |")
    return "\n".join(lines) + "\n"


def scaling(out_dir: Path, quick: bool) -> str:
    """Cost per level versus number of nodes (node_node): fitted exponent of build and solve."""
    r = _run(0.00625 if quick else 0.0015625, "node_node", extrapolation=False)
    lv = r["levels"][1:]  # the first level starts from the hairpin guess: not comparable
    n = np.array([x["nodes"] for x in lv], float)
    b = np.array([x["build_time_s"] for x in lv])
    s = np.array([x["solve_time_s"] for x in lv])
    pairs = np.array([x["pairs"] for x in lv], float)
    fit = {k: float(np.polyfit(np.log(n[-3:]), np.log(v[-3:]), 1)[0])
           for k, v in (("build", b), ("solve", s), ("pairs", pairs))}
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "clasp_nlp_scaling.json").write_text(json.dumps({"levels": lv, "fit": fit},
                                                               indent=1))
    lines = [
        "### Clasp NLP: cost versus problem size (node_node, warm-started levels)",
        "",
        "| h/D | variables | candidate pairs | rounds | IPOPT it. | build s | solve s |",
        "|---|---|---|---|---|---|---|",
    ]
    for x in lv:
        lines.append(f"| {x['mesh_size']:.5g} | {x['nodes']} | {x['pairs']} | {x['rounds']} "
                     f"| {x['iterations']} | {x['build_time_s']:.3f} | "
                     f"{x['solve_time_s']:.3f} |")
    lines += ["", f"Fitted exponents over the last three levels (cost ∝ N^p): pairs "
              f"p = {fit['pairs']:.2f}, build p = {fit['build']:.2f}, "
              f"solve p = {fit['solve']:.2f}."]
    return "\n".join(lines) + "\n"


def profiles(out_dir: Path, quick: bool) -> str:
    """Figure: smoothed NLP profiles (and raw nodal values) against shooting; contact set."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    import claspopt

    base = {"model": "ideal_clasp", "params": {"theta_A_deg": CASE[0], "theta_B_deg": CASE[1]}}
    ref = claspopt.solve(base)
    h = 0.0125 if quick else 0.003125
    res = claspopt.solve({**base, "method": "nlp", "options": {"nlp": {"mesh_size": h}}})
    fig, ax = plt.subplots(2, 2, figsize=(10, 7.5))
    for k, t in enumerate("AB"):
        a = ax[0, k]
        s_ref = ref[f"s_{t}"]
        a.plot(s_ref, ref[f"line_pressure_{t}"], "k-", lw=1.5, label="shooting")
        F = res[f"nodal_force_{t}"]
        w = np.ones(len(F))
        w[0] = 0.5
        a.plot(h * np.arange(len(F)), F / (h * w), "-", color="0.7", lw=0.6,
               label="NLP raw nodal force / h")
        a.plot(res[f"s_{t}"], res[f"line_pressure_{t}"], "r--", lw=1.2,
               label="NLP smoothed")
        a.set_xlim(0, 1.1 * res.values[f"contact_halflength_{t}"])
        a.set_ylim(0, 1.15 * ref.values[f"max_line_pressure_{t}"])
        a.set_xlabel(f"s_{t} / D (from the apex)")
        a.set_ylabel(f"line pressure Λ_{t} · D / T_A")
        a.legend(fontsize=8)
    a = ax[1, 0]
    a.plot(ref.s_A, ref.curvature_A, "k-", label="κ_A shooting")
    a.plot(res.s_A, res.curvature_A, "r--", label="κ_A NLP smoothed")
    a.plot(ref.s_B, ref.curvature_B, "b-", label="κ_B shooting")
    a.plot(res.s_B, res.curvature_B, "c--", label="κ_B NLP smoothed")
    a.set_xlabel("s / D")
    a.set_ylabel("curvature · D")
    a.legend(fontsize=8)
    a = ax[1, 1]
    cs = ref.contact_set
    a.plot(cs[:, 0], cs[:, 1], "k-", lw=1.5, label="shooting")
    c2 = res.contact_set
    a.plot(c2[:, 0], c2[:, 1], "r.", ms=2, label="NLP chord map")
    a.set_xlabel("s_A / D")
    a.set_ylabel("s_B / D")
    a.set_aspect("equal")
    a.legend(fontsize=8)
    fig.suptitle(f"ideal clasp ({CASE[0]}°, {CASE[1]}°): contact NLP (node_node, h = {h} D) "
                 "vs shooting")
    fig.tight_layout()
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / "clasp_nlp_profiles.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return (f"### Clasp NLP: profiles against shooting\n\n![profiles]({path.name})\n\n"
            f"Smoothed line pressures and curvatures (window w = 0.5 h^(1/3)), raw nodal "
            f"forces, and the contact set, h = {h} D.\n")


BENCHES: dict[str, Callable[[Path, bool], str]] = {
    "clasp_nlp_profiles": profiles,
    "clasp_nlp_convergence": convergence,
    "clasp_nlp_scaling": scaling,
}
