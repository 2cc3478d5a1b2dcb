"""Bench row of issue 12 item 3 for the clasp ``nlp``: the time to ``contact_halflength_A``
within 1e-6 of the exact value (goal: <= 0.5 s), with the shooting solve of the same scene as
the baseline timed in the same run.

Each row is one ``solve()`` of the scene with ``mesh_check = false`` (the integral outputs
only; the corner values are the corners section's) on the default mesh (``mesh = "auto"``),
raw and with Richardson extrapolation of the last two levels, one cold call after a warm-up
call (CasADi's function cache is the process's, as a user's second solve sees it). The
error is against the shooting solution (1e-13 on lengths, README). A mesh *reaches* the goal
only if it and every finer mesh of the row family are within 1e-6: the node-node error is
not a monotone function of h (lattice phase, README), so one lucky mesh does not count.
Exposes :data:`BENCHES` for ``claspopt bench``.
"""

from __future__ import annotations

from typing import Any

from ..benchcase import BenchSection, Column, Measured, Row
from ..numerics.timing import median_time

__all__ = ["BENCHES", "measure", "PAIRS", "GOAL_ERROR", "GOAL_S"]

#: the paper's example and two pairs with a small and a large partner angle
PAIRS = ((46.5, 27.0), (90.0, 90.0), (120.0, 45.0))
MESHES = (0.025, 0.0125, 0.00625, 0.003125)
GOAL_ERROR = 1e-6
GOAL_S = 0.5


def _scene(pair: tuple[float, float], method: str, **nlp: Any) -> dict[str, Any]:
    return {"model": "ideal_clasp", "method": method,
            "params": {"theta_A_deg": pair[0], "theta_B_deg": pair[1]},
            **({"options": {"nlp": nlp}} if nlp else {})}


def _rows(pair: tuple[float, float], meshes: tuple[float, ...]) -> list[Row]:
    import claspopt

    shoot = median_time(lambda: claspopt.solve(_scene(pair, "shooting")), repeat=3)
    exact = shoot.value.values["contact_halflength_A"]
    rows = []
    for h in meshes:
        for extrap in (False, True):
            t = median_time(lambda h=h, e=extrap: claspopt.solve(_scene(
                pair, "nlp", mesh_size=h, mesh_check=False, extrapolation=e)), repeat=1)
            err = t.value.values["contact_halflength_A"] - exact
            rows.append({"pair": f"({pair[0]:g}, {pair[1]:g})", "mesh_size": h,
                         "extrapolation": extrap, "error": err, "wall_s": t.seconds,
                         "iterations": t.value.stats["iterations"],
                         "baseline_s": shoot.seconds, "ratio": t.seconds / shoot.seconds})
    return rows


def _reached(rows: list[Row]) -> list[Row]:
    """The rows from which on every finer mesh of the same (pair, extrapolation) stays within
    :data:`GOAL_ERROR`."""
    out = []
    for r in rows:
        finer = [q for q in rows if q["pair"] == r["pair"]
                 and q["extrapolation"] == r["extrapolation"]
                 and q["mesh_size"] <= r["mesh_size"]]
        if all(abs(q["error"]) <= GOAL_ERROR for q in finer):
            out.append(r)
    return out


def measure(quick: bool = False) -> Measured:
    """The rows of every pair (the paper's example only with ``quick``)."""
    rows = []
    for pair in PAIRS[:1] if quick else PAIRS:
        rows += _rows(pair, MESHES[:3] if quick else MESHES)
    return Measured(rows)


def _notes(rows: list[Row], info: dict[str, Any]) -> list[str]:
    lines = []
    for pair in dict.fromkeys(r["pair"] for r in rows):
        mine = [r for r in rows if r["pair"] == pair]
        ok = _reached(mine)
        base = mine[0]["baseline_s"]
        if not ok:
            worst = min(mine, key=lambda r: r["mesh_size"])
            lines.append(f"* {pair}: |err L_A| <= {GOAL_ERROR:g} not reached down to "
                         f"h = {worst['mesh_size']:g} (there {worst['error']:+.2e} raw); goal "
                         f"{GOAL_S:g} s NOT met; shooting {1e3 * base:.2f} ms")
            continue
        best = min(ok, key=lambda r: r["wall_s"])
        met = "met" if best["wall_s"] <= GOAL_S else "NOT met"
        lines.append(f"* {pair}: |err L_A| <= {GOAL_ERROR:g} from h = {best['mesh_size']:g} "
                     f"({'extrapolated' if best['extrapolation'] else 'raw'}) in "
                     f"{best['wall_s']:.2f} s: goal {GOAL_S:g} s {met}; the shooting baseline "
                     f"{1e3 * base:.2f} ms is {best['ratio']:.0f}x faster")
    return lines


BENCHES: dict[str, BenchSection] = {"clasp_nlp_speed": BenchSection(
    title=f"### Clasp NLP: time to L_A within {GOAL_ERROR:g} (goal {GOAL_S:g} s)",
    measure=measure,
    intro="One solve() per row (mesh_check off, default mesh), raw and extrapolated; error "
          "against the shooting solve of the same scene, timed in the same run (median of 3). "
          "A mesh reaches the goal only if every finer mesh of its family does too.",
    columns=(Column("pair (deg)", "pair"), Column("h/D", "mesh_size", "g"),
             Column("extrapolated", "extrapolation"), Column("err L_A", "error", "+.2e"),
             Column("wall s", "wall_s", ".2f"), Column("IPOPT it.", "iterations"),
             Column("shooting ms", "baseline_s", ".3f", scale=1e3),
             Column("nlp / shooting", "ratio", ".0f")),
    notes=_notes,
    save=lambda m: m.rows)}
