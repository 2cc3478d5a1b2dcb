"""Opening angle versus load by continuation (issue item 3; SI Sec. 4.C, main-text Fig. 2).

Both NLPs are built once (loads are NLP parameters) and every load step is warm-started from
the previous one, from high load down (NUMERICS.md). Along the curve the arc BVP
(``collocation``) gives ``phi`` where its solution is admissible; the ``complementarity``
method gives the contact type at every load and ``phi`` where the arc is inadmissible.
"""

from __future__ import annotations

import csv
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..numerics.continuation import follow, secant_primal
from ..scene import load_scene
from . import collocation as colloc
from . import complementarity as comp
from .model import Geometry, Terms
from .results import arc_result

__all__ = ["RodCase", "FIG2_RODS", "opening_angle_curve", "write_csv", "contact_ranges",
           "arc_transitions", "layer_points", "DEFAULT_LOADS"]

#: 50 loads from 0.2 down to 0.002 (the range of the paper's Fig. 2)
DEFAULT_LOADS = np.geomspace(0.2, 0.002, 50)


@dataclass(frozen=True)
class RodCase:
    """One rod of Fig. 2: name, length, width, clamp angle (deg), extensible."""

    name: str
    length: float
    width: float
    clamp_angle_deg: float = 90.0
    extensible: bool = False

    def scene(self, f_z: float, method: str = "collocation", **options):
        effects = ["bending"] + (["extensible"] if self.extensible else [])
        return load_scene({"model": "rod_on_cylinder", "method": method, "effects": effects,
                           "params": {"length": self.length, "width": self.width,
                                      "f_z": f_z, "clamp_angle_deg": self.clamp_angle_deg},
                           "options": {method: options} if options else {}})


#: the rods of Fig. 2 (configurations 1-4); rod B of configurations 1 and 4 (l = w = 7.5) is
#: straight at zero load, so its clamps are along the chord and it needs ``extensible``
FIG2_RODS = (
    RodCase("A (conf. 1-3) = B (conf. 2)", 20.0, 2.0),
    RodCase("A (conf. 4)", 20.0, 14.0),
    RodCase("B (conf. 1, 4)", 7.5, 7.5, 0.0, True),
    RodCase("B (conf. 3)", 7.5, 2.0),
)


def opening_angle_curve(case: RodCase, loads: np.ndarray = DEFAULT_LOADS,
                        n_intervals: int = 40, degree: int = 4,
                        comp_intervals: int = 400, with_complementarity: bool = True,
                        ) -> tuple[list[dict], dict]:
    """``phi(f_z)`` and the contact type along decreasing loads.

    Returns rows (one per load) with the arc-BVP result (``phi_arc_deg``, ``arc_status``),
    the complementarity result (``phi_comp_deg``, ``contact``) and the adopted ``phi_deg``,
    and timing stats.
    """
    terms = Terms(case.extensible)
    geom = Geometry(case.length, case.width, math.radians(case.clamp_angle_deg))
    col = colloc.built(n_intervals, degree, "legendre", terms.extensible, 1e-12, 500)
    t0 = time.perf_counter()
    # the arc branch, secant predictor in log-load, until it is lost
    arc = follow(col.solve_at(geom), loads, predict=secant_primal, stop_on_error=True)
    rows: list[dict] = [{"rod": case.name, "f_z": float(q)} for q in loads]
    for row, state in zip(rows, arc.states, strict=False):
        sol = col.arc_solution(geom, state)
        res = arc_result(case.scene(row["f_z"]), sol, 101)
        row.update(phi_arc_deg=res.phi_deg, arc_status=res.status, alpha_arc=sol.alpha,
                   tension_arc=sol.tension_arc(), point_force_arc=sol.point_force(),
                   _state=state, arc_message=res.message if not res.success else "",
                   c_z_arc=res.c_z)
    for i, row in enumerate(rows[arc.n_solves:]):
        row.update(arc_status="no_arc_solution",
                   arc_message=str(arc.error) if i == 0 else "arc branch lost")
    t_arc = time.perf_counter() - t0
    t1 = time.perf_counter()
    if with_complementarity:
        nlp = comp.built(comp_intervals, 2, terms.extensible, 1e-10, 500)
        cont = follow(nlp.solve_at(geom), [row["f_z"] for row in rows])
        for row, cstate, st in zip(rows, cont.states, cont.stats, strict=True):
            cres = comp.contact_result(case.scene(row["f_z"], "complementarity"), nlp, cstate,
                                       st)
            row.update(phi_comp_deg=cres.phi_deg, contact=cres.contact, c_z_comp=cres.c_z,
                       comp_status=str(cres.status))
    t_comp = time.perf_counter() - t1
    for row in rows:
        if row["arc_status"] == "success":
            row["phi_deg"], row["phi_source"] = row["phi_arc_deg"], "collocation"
        elif row.get("comp_status") == "success":  # a refused minimum is no angle
            row["phi_deg"], row["phi_source"] = row["phi_comp_deg"], "complementarity"
        else:
            row["phi_deg"], row["phi_source"] = float("nan"), "none"
    return rows, {"arc_time_s": t_arc, "complementarity_time_s": t_comp}


def arc_transitions(case: RodCase, rows: list[dict], n_intervals: int = 40,
                    degree: int = 4) -> dict[str, float]:
    """Loads where the arc solution stops being admissible, refined by root finding on the
    arc branch: ``f_alpha`` (``alpha = 0``, onset of point contact) and ``f_tension``
    (arc tension ``T = 0``, onset of two-point contact); missing keys: no sign change."""
    from scipy.optimize import brentq

    terms = Terms(case.extensible)
    geom = Geometry(case.length, case.width, math.radians(case.clamp_angle_deg))
    col = colloc.built(n_intervals, degree, "legendre", terms.extensible, 1e-12, 500)
    out: dict[str, float] = {}
    ok = [r for r in rows if "_state" in r]
    for key, name in (("alpha_arc", "f_alpha"), ("tension_arc", "f_tension")):
        for a, b in zip(ok[:-1], ok[1:], strict=True):
            if a[key] >= 0 > b[key]:
                st = a["_state"]

                def fun(q: float, key: str = key, st: dict = st) -> float:
                    sol, _ = col.solve(geom, q, "f_z", st["x"], st["lam_x"], st["lam_g"])
                    arc = col.arc_solution(geom, sol)
                    return arc.alpha if key == "alpha_arc" else arc.tension_arc()

                out[name] = float(brentq(fun, b["f_z"], a["f_z"], xtol=1e-12))
                break
    return out


def layer_points(case: RodCase, rows: list[dict], n_intervals: int = 40,
                 degree: int = 4) -> list[tuple[float, float]]:
    """``(|n|, lambda1)`` on the admissible arc points of a curve: the internal force norm of
    the free part and the touch-down boundary-layer length (SI eq:boundary_layer_thickness_FEM,
    5 % criterion), from the arc states kept in ``rows`` (mesh as in
    :func:`opening_angle_curve`). Points whose layer is not resolved on the free part are
    left out."""
    from .results import boundary_layer_length

    geom = Geometry(case.length, case.width, math.radians(case.clamp_angle_deg))
    col = colloc.built(n_intervals, degree, "legendre", Terms(case.extensible).extensible,
                       1e-12, 500)
    out = []
    for r in rows:
        if "_state" in r and r["arc_status"] == "success":
            arc = col.arc_solution(geom, r["_state"])
            try:
                out.append((math.hypot(arc.n_y, arc.f_z), boundary_layer_length(arc)))
            except ValueError:
                pass
    return out


def contact_ranges(rows: list[dict]) -> list[tuple[str, float, float]]:
    """Maximal load intervals ``(contact, f_min, f_max)`` of one contact type along a curve."""
    out: list[tuple[str, float, float]] = []
    for r in sorted(rows, key=lambda r: r["f_z"]):
        c = r.get("contact", "arc" if r["arc_status"] == "success" else "?")
        if out and out[-1][0] == c:
            out[-1] = (c, out[-1][1], r["f_z"])
        else:
            out.append((c, r["f_z"], r["f_z"]))
    return out


def write_csv(rows: list[dict], path: Path) -> None:
    """Write curve rows to CSV (one line per rod and load)."""
    keys = ["rod", "f_z", "phi_deg", "phi_source", "contact", "phi_arc_deg", "arc_status",
            "phi_comp_deg", "c_z_arc", "c_z_comp"]
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in keys})
