"""The paper's claims about the frictional sliding clasp (main text Fig. 4d,e), checked with
the two-rod model ``sliding_clasp`` (beyond the paper: its own evidence is experiment and FEM).

Named by the model's spec; :mod:`claspopt.reporting.claims` runs and reports them. The checks
share one grid (:data:`GRIDS`): one K(t0) curve per configuration (bundled scenes
``sliding_clasp_conf1`` ... ``conf4``, method ``max_tension`` continued in t0 on mesh
:data:`MESH`, no two-mesh check: each equilibrium carries the method's own complementarity,
saturation, equilibrium and overlap checks), computed once per ``reproduce``.

Each point also carries the two comparisons of main text Fig. 4d: the classic capstan
``exp(mu phi)`` with ``phi`` the winding angle of rod A's straight strands
(:func:`winding_angle`), and the ``capstan`` model (a flexible tube on the rigid ideal clasp,
alpha = 1/2) at the point's local opening angles.

Tolerances (fixed before any curve was computed): K "increases" when no step down exceeds
:data:`DROP_RTOL` relative (the mesh error is smooth in t0 along a branch, so it cannot make a
drop; 1e-3 is far above the solver's 1e-9); the touch-down pressure is "extremely low" when
it is below :data:`TOUCHDOWN_RATIO` of the peak line pressure along A.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..claim import FAILS, HOLDS, NOT_CHECKABLE, Claim

__all__ = ["CHECKS", "GRIDS", "GRIDDED", "MESH", "T0S", "QUICK_T0S", "CONFIGS", "QUICK_CONFIGS",
           "DEFAULT_GRID",
           "curve_point", "reproduce_points", "winding_angle", "DROP_RTOL", "TOUCHDOWN_RATIO",
           "PAPER_CONF3_OVER_CONF1"]

#: segment length of both rods (D): the mesh of the README's K(t0) table
MESH = 0.2
T0S = (0.01, 0.02, 0.05, 0.1)
CONFIGS = (1, 2, 3, 4)
#: the default ``reproduce`` (``reproduce --full``: every configuration at :data:`T0S`; one
#: curve with its branch check costs 150-740 s of CPU at stop 13): configurations 1 and 4 at
#: two loads (K's trend), configuration 3 at the paper's comparison load only (its t0 = 0.1
#: point took 550 s of CPU in stop 13's default run)
DEFAULT_GRID = ((1, (0.05, 0.1)), (3, (0.05,)), (4, (0.05, 0.1)))
#: ``reproduce --quick``: one load, the three configurations the orderings compare
QUICK_T0S = (0.05,)
QUICK_CONFIGS = (1, 3, 4)
#: the point whose pressure map is drawn (main text Fig. 4e: configuration 3, t0 = 0.05)
MAP_POINT = (3, 0.05)
DROP_RTOL = 1e-3
TOUCHDOWN_RATIO = 0.1
#: main text: configuration 3 above configuration 1 by 21 % at t0 = 0.05
PAPER_CONF3_OVER_CONF1 = 0.21
_VALUES = ("tension_ratio", "theta_A_deg", "theta_B_deg", "pressure_touchdown",
           "pressure_liftoff", "pressure_peak", "s_pressure_peak", "contact_start_A",
           "contact_end_A", "out_of_plane_B", "n_contacts")
_ARRAYS = ("contact_s_A", "contact_s_B", "contact_force", "line_pressure_s", "line_pressure_A")


def reproduce_points(quick: bool, full: bool = False) -> list[tuple]:
    """``(configuration, t0s)`` of the shared grid: one curve per configuration (quick: one
    load each; the default: :data:`DEFAULT_GRID`; ``full``: the paper's four configurations at
    four loads)."""
    if full and not quick:
        return [(k, T0S) for k in CONFIGS]
    if quick:
        return [(k, QUICK_T0S) for k in QUICK_CONFIGS]
    return list(DEFAULT_GRID)


GRIDS = {"curves": ("reproduce_points", "curve_point")}


def winding_angle(r_A: np.ndarray, contact_start: int, contact_end: int) -> float:
    """Winding angle (radians) of rod A between its straight strands: the angle between the
    tangent of the low strand and that of the high strand, each taken on the strand's
    straightest chord (the smallest turning over three consecutive segments between the
    contact and the guide). Vertical parallel strands: pi; the paper's "global opening
    angle" is pi minus this."""
    r = np.asarray(r_A, dtype=float)
    e = np.diff(r, axis=0)
    t = e / np.linalg.norm(e, axis=1)[:, None]
    turn = np.arccos(np.clip(np.einsum("ij,ij->i", t[:-1], t[1:]), -1.0, 1.0))
    bend = turn[:-1] + turn[1:]  # turning over three segments k, k+1, k+2 (index k)

    def straightest(lo: int, hi: int) -> np.ndarray:
        k = lo + int(np.argmin(bend[lo:hi]))
        return t[k + 1]

    n = len(bend)
    low = straightest(0, max(contact_start - 2, 1))
    high = straightest(min(contact_end + 1, n - 1), n)
    return float(np.arccos(np.clip(low @ high, -1.0, 1.0)))


def _capstan_K(theta_A: float, theta_B: float, mu: float) -> float:
    """The ``capstan`` model's tension ratio at these local opening angles (alpha = 1/2)."""
    from ..api import solve

    if not (0.0 < theta_A < 180.0 and 0.0 < theta_B < 180.0):
        return math.nan
    res = solve({"model": "capstan", "method": "shooting", "effects": ["friction",
                 "finite_radius"], "params": {"theta_A_deg": theta_A, "theta_B_deg": theta_B,
                                              "alpha": 0.5, "mu": mu}}, throw=False)
    return float(res.values["tension_liftoff"]) if res.success else math.nan


def _row(config: int, res: Any, mu: float) -> dict[str, Any]:
    v, a = res.values, res.arrays
    row: dict[str, Any] = {"config": config, "t0": float(res.params["t0"]),
                           "success": res.success, "status": str(res.status), "mu": mu}
    if not v:  # the solve failed before it had an equilibrium
        return {**row, "message": res.message}
    row.update({k: float(v[k]) for k in _VALUES})
    s = np.asarray(a["s_A"], dtype=float)
    ks, ke = (int(np.searchsorted(s, v[k])) for k in ("contact_start_A", "contact_end_A"))
    phi = winding_angle(a["r_A"], ks, ke)
    row["winding_deg"] = math.degrees(phi)
    row["capstan_exp"] = math.exp(mu * phi)
    row["capstan_model"] = _capstan_K(row["theta_A_deg"], row["theta_B_deg"], mu)
    for k in ("tension_ratio_continued", "tension_ratio_cold"):
        row[k] = float(v.get(k, math.nan))
    row["branch_switched"] = bool(v.get("branch_switched", False))
    if (config, row["t0"]) == MAP_POINT:
        row["arrays"] = {k: np.asarray(a[k], dtype=float) for k in _ARRAYS}
    return row


def curve_point(point: tuple) -> list[dict[str, Any]]:
    """One configuration's K(t0) rows (``point = (configuration, t0s)``): max_tension
    continued in t0 on :data:`MESH`; a failed solve is a row with ``success = False``."""
    from ..scene import bundled_scenes, load_scene
    from .max_tension import curve

    config, t0s = point
    scene = load_scene(bundled_scenes()[f"sliding_clasp_conf{config}"])
    d = scene.to_dict(defaults=False)
    d.setdefault("options", {})["max_tension"] = {"mesh": MESH, "mesh_check": False}
    scene = load_scene(d)
    mu = float(scene.params["mu"]) if "friction" in scene.effects else 0.0
    try:
        results = curve(scene, t0s)
    except Exception as exc:  # the whole curve failed: report it per load
        return [{"config": config, "t0": float(t), "success": False,
                 "status": f"{type(exc).__name__}: {exc}"} for t in t0s]
    return [_row(config, r, mu) for r in results]


_COMPUTED: dict[bool, list[Any]] = {}


def _rows(quick: bool, evidence: Any) -> list[dict[str, Any]]:
    if evidence is None:
        if quick not in _COMPUTED:  # run_claims: the default grid (reproduce passes its own)
            _COMPUTED[quick] = [curve_point(p) for p in reproduce_points(quick)]
        evidence = _COMPUTED[quick]
    return [r for value in evidence if isinstance(value, list) for r in value]


def _K(rows: list[dict[str, Any]]) -> dict[int, dict[float, float]]:
    out: dict[int, dict[float, float]] = {}
    for r in rows:
        if r["success"]:
            out.setdefault(r["config"], {})[r["t0"]] = r["tension_ratio"]
    return out


_BY = ("max_tension maximises K over the discrete equilibria with friction in the cone; "
       "nothing about K's dependence on t0 or on the configuration is imposed")


def claim_K_increases(quick: bool = False, evidence: Any = None) -> Claim:
    c = Claim("sliding_clasp.K_increases_with_t0", "main text Fig. 4d",
              "All K(t0) increase monotonically with t0 (experiments and FEM, "
              "configurations 1-4).",
              tolerance=f"no step down larger than {DROP_RTOL:g} relative between successive "
                        "converged loads",
              checked="K of independent maximal-tension equilibria along each configuration's "
                      "t0 continuation (mesh 0.2, each with its own checks)",
              by_construction=_BY)
    drops, n = [], 0
    for config, ks in sorted(_K(_rows(quick, evidence)).items()):
        t = sorted(ks)
        if len(t) < 2:
            c.computed[f"conf. {config}"] = "fewer than two converged loads"
            continue
        n += 1
        c.computed[f"conf. {config}"] = ", ".join(f"K({q:g}) = {ks[q]:.4f}" for q in t)
        for a, b in zip(t[:-1], t[1:], strict=True):
            if ks[b] < ks[a] * (1.0 - DROP_RTOL):
                drops.append(f"conf. {config}: K falls {100 * (1 - ks[b] / ks[a]):.2f} % from "
                             f"t0 = {a:g} to {b:g}")
    c.verdict = NOT_CHECKABLE if n == 0 else (FAILS if drops else HOLDS)
    c.detail = ("; ".join(drops) + " (the model's K has a minimum where rod A's contact "
                "switches from a point to an arc, README)") if drops else \
        f"{n} curves increase"
    return c


def claim_conf4_below_conf1(quick: bool = False, evidence: Any = None) -> Claim:
    c = Claim("sliding_clasp.conf4_below_conf1", "main text Fig. 4d",
              "K(t0) is lower when the pulleys are far apart (configuration 4) than when they "
              "are close to each other (configuration 1).",
              tolerance="K(conf. 4) < K(conf. 1) at every load where both converged",
              checked="K of the two configurations' equilibria at the same t0",
              by_construction=_BY)
    ks = _K(_rows(quick, evidence))
    common = sorted(set(ks.get(1, {})) & set(ks.get(4, {})))
    for q in common:
        c.computed[f"t0 = {q:g}"] = f"K4 = {ks[4][q]:.4f}, K1 = {ks[1][q]:.4f}"
    bad = [q for q in common if not ks[4][q] < ks[1][q]]
    c.verdict = NOT_CHECKABLE if not common else (FAILS if bad else HOLDS)
    c.detail = (f"K4 >= K1 at t0 = {', '.join(f'{q:g}' for q in bad)}" if bad else
                f"K4/K1 = {', '.join(f'{ks[4][q] / ks[1][q]:.3f}' for q in common)} at t0 = "
                f"{', '.join(f'{q:g}' for q in common)}") if common else "no common load"
    return c


def claim_conf3_above_conf1(quick: bool = False, evidence: Any = None) -> Claim:
    c = Claim("sliding_clasp.conf3_above_conf1", "main text Fig. 4d",
              "The tension ratio of configuration 3 (rod B short, ends close) is larger than "
              "that of configuration 1, by 21 % at t0 = 0.05.",
              paper_value=f"+{100 * PAPER_CONF3_OVER_CONF1:.0f} % (experiment, mu = 0.32 "
                          "+- 0.03)",
              tolerance="K3 > K1 at t0 = 0.05 (the ordering is the verdict; the size is "
                        "reported against the paper's 21 %)",
              checked="K of the two configurations' equilibria at t0 = 0.05",
              by_construction=_BY)
    ks = _K(_rows(quick, evidence))
    k1, k3 = ks.get(1, {}).get(0.05), ks.get(3, {}).get(0.05)
    if k1 is None or k3 is None:
        c.detail = "configuration 1 or 3 did not converge at t0 = 0.05"
        return c
    c.computed = {"K1": k1, "K3": k3, "K3/K1 - 1": k3 / k1 - 1.0}
    c.verdict = HOLDS if k3 > k1 else FAILS
    c.detail = (f"K3 = {k3:.4f}, K1 = {k1:.4f}: {100 * (k3 / k1 - 1):+.1f} % (paper "
                f"{100 * PAPER_CONF3_OVER_CONF1:+.0f} %)")
    return c


def claim_touchdown_pressure_low(quick: bool = False, evidence: Any = None) -> Claim:
    c = Claim("sliding_clasp.touchdown_pressure_low", "main text Fig. 4e (FEM, "
              "configuration 3, t0 = 0.05)",
              "The symmetry along rod A is broken: the pressure at the touch-down end of the "
              "contact is extremely low, the largest at the lift-off end.",
              tolerance=f"at configuration 3, t0 = 0.05: line pressure at touch-down < "
                        f"{TOUCHDOWN_RATIO:g} x the peak line pressure along A, and the peak "
                        "on the lift-off half of A's contact (the other grid points are "
                        "reported, not judged)",
              checked="the contact forces of the maximal-tension equilibrium binned on A's "
                      "segments (per reference length; a hard polyline contact concentrates "
                      "them on a few nodes, so the ratio is one of nodal forces)",
              by_construction="nothing: the contact forces are unknowns of the NLP")
    verdict = None
    for r in _rows(quick, evidence):
        if not r["success"]:
            continue
        ratio = r["pressure_touchdown"] / r["pressure_peak"]
        mid = 0.5 * (r["contact_start_A"] + r["contact_end_A"])
        ok = ratio < TOUCHDOWN_RATIO and r["s_pressure_peak"] >= mid
        c.computed[f"conf. {r['config']}, t0 = {r['t0']:g}"] = (
            f"touch-down/peak = {ratio:.3f}, peak at s = {r['s_pressure_peak']:.2f} "
            f"(contact {r['contact_start_A']:.2f} .. {r['contact_end_A']:.2f})")
        if (r["config"], r["t0"]) == MAP_POINT:
            verdict = ok
            half = "lift-off" if r["s_pressure_peak"] >= mid else "touch-down"
            c.detail = (f"configuration 3, t0 = 0.05: touch-down/peak = {ratio:.3f}, peak "
                        f"on the {half} half")
    c.verdict = NOT_CHECKABLE if verdict is None else (HOLDS if verdict else FAILS)
    if verdict is None:
        c.detail = "configuration 3 at t0 = 0.05 did not converge or is not in the grid"
    return c


CHECKS = [claim_K_increases, claim_conf4_below_conf1, claim_conf3_above_conf1,
          claim_touchdown_pressure_low]
GRIDDED = {f.__name__: "curves" for f in CHECKS}
