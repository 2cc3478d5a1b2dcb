"""Benchmark of ``sliding_clasp``: method ``max_tension`` on two meshes, configuration 1 at
t0 = 0.05 with mu = 0.32, and the frictionless case (K = 1 exactly in the continuum).
Baseline, in the same run: the same solve on mesh 0.2 with CasADi's own derivatives of the
same NLP (option ``rowwise = false``) instead of the term-by-term assembly of
:mod:`claspopt.sliding_clasp.vector_rows`.

Error of the frictional K: against the finer mesh (no exact value is known); of the
frictionless K: |K - 1|. Time: one cold solve including the planar start and the NLP builds
(no warm-up: a solve builds its NLPs afresh).

Curve rows (issue 14's goal: a K(t0) curve of 20 loads in <= 30 s on 2 cores): method
``max_tension``'s :func:`~claspopt.sliding_clasp.max_tension.curve`, 20 loads
``geomspace(0.01, 0.1)``, configurations 1 and 4 on mesh 0.2 (and 0.1 without ``quick``),
with the triggered branch check; baseline in the same run: the former curve (a cold solve
at every later load, ``branch_check="every"``) on the first
:data:`BASELINE_LOADS` loads only, its time scaled to 20 loads by 20 / BASELINE_LOADS (a
later load, continued plus cold, costs about as much as the first). Wall and CPU time (the
machine is shared); error: the largest |K - K_old| over the loads both computed. Exposes
:data:`BENCHES` for ``claspopt bench``.

K table (issue 14's closing note; not a bench section: about 40 CPU minutes):
:func:`k_table_rows` runs :func:`~claspopt.sliding_clasp.max_tension.curve` (continuation,
triggered branch check, polish) for configurations 1-4 at t0 = 0.01, 0.02, 0.05, 0.1 on mesh
0.2 and the same curve on mesh 0.4 as the mesh check; :func:`write_k_table` writes the CSV
and a markdown table (``python -m claspopt.sliding_clasp.bench OUT.csv [configs]``; the
committed output: ``claspopt/sliding_clasp/k_table.csv`` / ``.md``).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from ..benchcase import BenchSection, Column, Measured, Row
from ..numerics.timing import median_time
from ..scene import bundled_scenes, load_scene
from . import max_tension

__all__ = ["BENCHES", "measure", "curve_rows"]

MESHES = (0.2, 0.1)
#: the curve rows' loads
CURVE_LOADS = tuple(float(t) for t in np.geomspace(0.01, 0.1, 20))
#: loads of the old curve computed as the baseline (its time scaled to 20 loads)
BASELINE_LOADS = 5


def _scene(mesh: float, friction: bool, rowwise: bool = True, config: int = 1):
    sc = load_scene(bundled_scenes()[f"sliding_clasp_conf{config}"])
    d = sc.to_dict(defaults=False)
    d["effects"] = ["friction", "bending", "extensible"] if friction else ["bending",
                                                                           "extensible"]
    d["options"] = {"max_tension": {"mesh": mesh, "mesh_check": False, "rowwise": rowwise}}
    return load_scene(d)


def measure(quick: bool = False) -> Measured:
    """Rows (case, mesh, K, error, time) for ``claspopt bench``."""
    rows: list[Row] = []
    base = median_time(lambda: max_tension.solve(_scene(MESHES[0], True, False)), 1,
                       warmup=False)
    for friction in (True, False):
        ks = {}
        for mesh in MESHES[:1] if quick else MESHES:
            timed = median_time(lambda m=mesh, f=friction: max_tension.solve(_scene(m, f)), 1,
                                warmup=False)
            ks[mesh] = timed.value.tension_ratio
            rows.append({"case": "mu = 0.32" if friction else "mu = 0", "mesh": mesh,
                         "derivatives": "row families", "K": ks[mesh],
                         "time_s": timed.seconds, "status": str(timed.value.status)})
        for r in rows[-len(ks):]:
            r["error"] = (abs(r["K"] - 1.0) if not friction else
                          abs(r["K"] - ks[min(ks)]) if len(ks) > 1 and r["mesh"] != min(ks)
                          else None)
    k_base = base.value.tension_ratio
    rows.append({"case": "mu = 0.32", "mesh": MESHES[0], "derivatives": "CasADi (baseline)",
                 "K": k_base, "time_s": base.seconds, "status": str(base.value.status),
                 "error": abs(k_base - rows[1]["K"]) if not quick else None})
    rows += curve_rows(meshes=MESHES[:1] if quick else MESHES, baseline=True)
    return Measured(rows, {})


def _timed_curve(scene, loads, branch_check) -> tuple[list, float, float]:
    """The curve's results, its wall and its CPU time (the one timer, twice)."""
    cpu: dict = {}

    def run():
        cpu["t"] = median_time(lambda: max_tension.curve(scene, loads, branch_check), 1,
                               warmup=False, clock=time.process_time)
    wall = median_time(run, 1, warmup=False)
    return cpu["t"].value, wall.seconds, cpu["t"].seconds


def curve_rows(configs=(1, 4), meshes=(0.2,), baseline: bool = True) -> list[Row]:
    """The curve rows (module docstring)."""
    rows: list[Row] = []
    n = len(CURVE_LOADS)
    for config in configs:
        for mesh in meshes:
            sc = _scene(mesh, True, config=config)
            new, wall, cpu = _timed_curve(sc, CURVE_LOADS, True)
            ks = [r.values.get("tension_ratio", float("nan")) for r in new]
            row = {"case": f"curve conf {config}, {n} loads", "mesh": mesh,
                   "derivatives": "triggered branch check", "K": ks[-1], "time_s": wall,
                   "cpu_s": cpu,
                   "status": f"{sum(r.success for r in new)}/{n} success, "
                             f"{sum(bool(r.values.get('branch_trigger')) for r in new)} cold",
                   "error": None}
            rows.append(row)
            if not baseline:
                continue
            k = BASELINE_LOADS
            old, w_old, c_old = _timed_curve(sc, CURVE_LOADS[:k], "every")
            scale = n / k  # uniform: a later load (continued + cold) costs about a first
            k_old = [r.values.get("tension_ratio", float("nan")) for r in old]
            row["error"] = float(np.nanmax(np.abs(np.subtract(ks[:k], k_old))))
            rows.append({"case": f"curve conf {config}, {k} loads scaled to {n}", "mesh": mesh,
                         "derivatives": "cold check at every load", "K": k_old[-1],
                         "time_s": w_old * scale, "cpu_s": c_old * scale,
                         "status": f"{sum(r.success for r in old)}/{k} success",
                         "error": row["error"]})
    return rows


def _accuracy(m: Measured) -> list[Row]:
    return [{"case": f"sliding_clasp conf 1 {r['case']}", "method": "max_tension",
             "setting": f"mesh={r['mesh']}, {r['derivatives']}", "error": r["error"],
             "time_s": r["time_s"]}
            for r in m.rows if r["error"] is not None and "curve" not in r["case"]]


BENCHES: dict[str, BenchSection] = {"sliding_clasp_max_tension": BenchSection(
    title="## sliding_clasp: max_tension on two meshes",
    measure=measure,
    intro="Configuration 1 (bundled scene sliding_clasp_conf1), t0 = 0.05. Error: mu = 0.32 "
          "against the finer mesh; mu = 0 against K = 1. Time: one cold solve (planar start, "
          "NLP builds and solves). Baseline: mesh 0.2 with CasADi's own derivatives of the "
          "same NLP (rowwise = false). Curve rows: 20 loads geomspace(0.01, 0.1) by "
          "continuation with the triggered branch check (error: max |K - K_old| over the loads "
          "the baseline computed); baseline: a cold check at every load, on its first 5 loads, "
          "its time scaled to 20.",
    columns=(Column("case", "case"), Column("mesh", "mesh", "g"),
             Column("derivatives", "derivatives"), Column("K", "K", ".6f"),
             Column("error", "error", ".1e"), Column("time (s)", "time_s", ".1f"),
             Column("CPU (s)", "cpu_s", ".1f"),
             Column("status", "status")),
    accuracy=_accuracy,
    in_reproduce=False,  # minutes per solve: claspopt bench --only sliding_clasp_max_tension
)}


#: the closing note's K table: configurations x loads (issue 14)
TABLE_LOADS = (0.01, 0.02, 0.05, 0.1)
_TABLE_KEYS = ("config", "t0", "mesh", "K", "success", "status", "polished", "polish_gain",
               "K_unpolished", "K_corrector", "polish_cpu_s", "polish_reason", "n_contacts",
               "branch_trigger", "branch_switched",
               "K_coarse", "mesh_error", "curve_cpu_s", "curve_wall_s")


def _table_scene(config: int, mesh: float):
    sc = load_scene(bundled_scenes()[f"sliding_clasp_conf{config}"])  # its base effects
    d = sc.to_dict(defaults=False)
    d.setdefault("options", {})["max_tension"] = {"mesh": mesh, "mesh_check": False}
    return load_scene(d)


def k_table_rows(configs=(1, 2, 3, 4), loads=TABLE_LOADS, mesh: float = 0.2,
                 coarse: float | None = 0.4, write: Any = None) -> list[Row]:
    """K on ``mesh`` by :func:`max_tension.curve` (continued in t0, the triggered branch
    check, the polish) per configuration and load, with the same curve on ``coarse`` as the
    mesh check (``mesh_error`` relative; ``None``: no check). Wall and CPU time per curve.
    ``write(rows)`` (optional) is called after every curve with the rows so far."""
    rows: list[Row] = []
    for config in configs:
        res, wall, cpu = _timed_curve(_table_scene(config, mesh), loads, True)
        new = []
        for t0, r in zip(loads, res, strict=True):
            v = r.values
            k = v.get("tension_ratio", float("nan"))
            new.append({"config": config, "t0": t0, "mesh": mesh, "K": k,
                        "success": r.success, "status": str(r.status),
                        "polished": v.get("polished", False),
                        "polish_gain": v.get("polish_gain", 0.0),
                        "K_unpolished": v.get("tension_ratio_unpolished", k),
                        "K_corrector": v.get("polish_corrector_K"),
                        "polish_cpu_s": v.get("polish_cpu_s", 0.0),
                        "polish_reason": v.get("polish_reason", ""),
                        "n_contacts": v.get("n_contacts"),
                        "branch_trigger": v.get("branch_trigger", ""),
                        "branch_switched": v.get("branch_switched", False),
                        "K_coarse": None, "mesh_error": None,
                        "curve_cpu_s": cpu, "curve_wall_s": wall})
        rows += new
        if write is not None:
            write(rows)
        if coarse:
            for row, rc in zip(new, max_tension.curve(_table_scene(config, coarse), loads),
                               strict=True):
                row["K_coarse"] = kc = rc.values.get("tension_ratio", float("nan"))
                row["mesh_error"] = abs(row["K"] - kc) / row["K"]
            if write is not None:
                write(rows)
    return rows


def write_k_table(path: str, rows: list[Row]) -> None:
    """``rows`` of :func:`k_table_rows` as CSV (``path``) and a markdown table beside it
    (``path`` with suffix ``.md``)."""
    import csv
    from pathlib import Path

    p = Path(path)
    with open(p, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=_TABLE_KEYS)
        w.writeheader()
        w.writerows(rows)
    lines = ["| configuration | t0 | K (mesh 0.2) | status | polished (gain) | K unpolished "
             "| K mesh 0.4 | mesh error | curve CPU (s) |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        gain = f"yes (+{100 * r['polish_gain']:.2f} %)" if r["polished"] else "no"
        kc = "" if r["K_coarse"] is None else f"{r['K_coarse']:.5f}"
        me = "" if r["mesh_error"] is None else f"{r['mesh_error']:.2e}"
        lines.append(f"| {r['config']} | {r['t0']:g} | {r['K']:.5f} | {r['status']} | {gain} "
                     f"| {r['K_unpolished']:.5f} | {kc} | {me} | {r['curve_cpu_s']:.0f} |")
    p.with_suffix(".md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":  # python -m claspopt.sliding_clasp.bench OUT.csv [configs...]
    import sys

    k_table_rows(tuple(int(c) for c in sys.argv[2:]) or (1, 2, 3, 4),
                 write=lambda rows: write_k_table(sys.argv[1], rows))
