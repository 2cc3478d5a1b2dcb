"""Bench of the corner-refinement study (:mod:`claspopt.clasp.nlp_adapt`): per pair and round,
nodes, IPOPT iterations, the worst of the 8 corner values against the closed forms, the order
of the worst error against the previous round, the method's own estimate from the local
sequence, and the CPU time (``time.process_time``, cumulative from the start of the solve).

Run ``python -m claspopt.clasp.bench_nlp_adapt [a b ...]`` (pairs in degrees; default
:data:`PAIRS`). Not registered with ``claspopt bench``: each pair costs 8–17 s CPU
(4 rounds from h = 0.0125, measured on the loaded 2-core machine).
"""

from __future__ import annotations

import sys
import time

import numpy as np

from .bench_nlp import closed_corners

__all__ = ["measure", "PAIRS"]

#: the pairs of the study (issue 10's hard pairs and the paper's example)
PAIRS = ((10.0, 90.0), (10.0, 170.0), (30.0, 160.0), (46.5, 27.0), (100.0, 15.0))


def measure(a: float, b: float, mesh_size: float = 0.0125, rounds: int = 4,
            radius: float = 0.1, obj_scale: float | None = None) -> list[dict]:
    """Rows (one per graded level from ``mesh_size``·4 and per round) for one pair."""
    from claspopt import load_scene

    from . import nlp_adapt as ad
    from .nlp import solve_levels
    from .nlp_model import Loads

    scene = load_scene({"model": "ideal_clasp", "method": "nlp",
                        "params": {"theta_A_deg": a, "theta_B_deg": b},
                        "options": {"nlp": {"mesh_size": mesh_size}}})
    opts = scene.method_options("nlp")
    loads = Loads(np.radians(a), np.radians(b))
    exact = closed_corners(a, b)
    c0 = time.process_time()
    levels = solve_levels(loads.theta_A, loads.theta_B, opts)
    seq = levels[-3:]
    cpu = [time.process_time() - c0] * len(seq)
    scale = ad.OBJ_SCALE if obj_scale is None else obj_scale
    for _ in range(rounds):  # one round at a time: the CPU time after each
        seq += ad.refine_corners(seq[-1], loads, opts, 1, radius, scale)
        cpu.append(time.process_time() - c0)
    rows, prev = [], None
    for k, lv in enumerate(seq):
        chk = ad.sequence_checks(seq[max(k - 2, 0):k + 1], loads, opts)
        err = {key: (chk["values"][key] - x) / x for key, x in exact.items()}
        worst = max(err, key=lambda key: abs(err[key]))
        order = (float(np.log2(abs(prev) / abs(err[worst]))) if prev is not None
                 else float("nan"))
        prev = err[worst]
        rows.append({"pair": (a, b), "level": f"h={lv.layout.hA:g}" if k < 3 else
                     f"round {k - 2}", "nodes": lv.layout.nA + lv.layout.nB,
                     "iterations": lv.iterations, "worst": worst, "error": err[worst],
                     "order": order, "estimate": max(chk["estimates"].values()),
                     "status": (chk["failed"] or "SUCCESS") if k else "-", "cpu_s": cpu[k]})
    return rows


def main(argv: list[str]) -> None:
    """Print the table for the pairs in ``argv`` (a b a b ...) or :data:`PAIRS`."""
    nums = [float(x) for x in argv]
    pairs = list(zip(nums[::2], nums[1::2], strict=True)) if nums else PAIRS
    print("| pair | level | nodes | it | worst value | error | order | estimate | status | CPU s |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for a, b in pairs:
        for r in measure(a, b):
            print(f"| ({a:g}, {b:g}) | {r['level']} | {r['nodes']} | {r['iterations']} | "
                  f"{r['worst']} | {r['error']:+.2e} | {r['order']:.2f} | "
                  f"{r['estimate']:.2e} | {r['status']} | {r['cpu_s']:.1f} |",
                  flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
