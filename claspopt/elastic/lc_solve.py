"""Solve the line-contact problem (:mod:`claspopt.elastic.lc_model`) and read it out.

:func:`solve_line` collocates the problem on ``K`` contact elements (``2K`` on each free
part, graded toward the contact), solves the square system with IPOPT from a first iterate
(:mod:`claspopt.elastic.lc_guess`) and samples the solution's polynomials densely.
:func:`read_out` gives the output contract's geometric values through the shared
:mod:`claspopt.elastic.geometry` (the thinned diameters ``lam^-1/2`` along both rods) and the
mechanics (largest strain, the pressure per length of each rod, the elastic energy of the
whole clasp); :func:`checks` the a-posteriori checks: IPOPT's own convergence, ``rho >= 0``,
``0 <= beta <= a + b`` (the curve runs monotonically in both arc lengths), the surface gap of
both rods against the whole other rod on the dense samples.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..scene import Scene
from . import lc_law as law
from .geometry import Halves, assemble
from .lc_colloc import Grid, dense, dense_z
from .lc_guess import set_guess
from .lc_model import LineModel, LineProblem, pressure
from .spec import clamp_angles

__all__ = ["line_problem", "LineSolution", "solve_line", "read_out", "checks"]

#: samples per collocation element in the dense read-out
DENSE = 12


def line_problem(scene: Scene) -> LineProblem:
    """The half-rod problem of an ``elastic_clasp`` scene (``f_z`` or ``h`` prescribed)."""
    p = scene.params
    cA, cB = (math.radians(v) for v in clamp_angles(p))
    k, bb = float(p["stiffness_ratio_B"]), float(p["bending_ratio"])
    return LineProblem(p["l_A"] / 2, p["l_B"] / 2, p["w_A"], p["w_B"], cA, cB, 1.0, bb,
                       k, k * bb, None if p["f_z"] is None else float(p["f_z"]),
                       None if p["h"] is None else float(p["h"]),
                       "neo_hookean" in scene.effects)


@dataclass
class LineSolution:
    """Dense samples of a solved line-contact problem and its solver record."""

    prob: LineProblem
    K: int
    status: str
    iterations: int
    a: float
    b: float
    h: float
    f_z: float
    rod_A: dict = field(default_factory=dict)   # s, u, z, lam, p (pressure per length)
    rod_B: dict = field(default_factory=dict)
    curve: dict = field(default_factory=dict)   # t, s_A, s_B, rho, beta at colloc points
    parts: dict = field(default_factory=dict)   # dense (t, y[, z]) of C, FA, FB: warm starts


def _grids(K: int) -> tuple[Grid, Grid, Grid]:
    x = np.linspace(0.0, 1.0, 2 * K + 1)
    return Grid(np.linspace(0.0, 1.0, K + 1)), Grid(x ** 2), Grid(x ** 1.5)


def _free(part, sol, split: float, half: float, EA: float, EI: float, neo: bool) -> dict:
    t, y = dense(part, sol, DENSE)
    lam = np.asarray(law.free_stretch(y[4] * np.cos(y[2]) + y[5] * np.sin(y[2]), y[3],
                                      EA, EI, neo), float)
    return {"s": split + (half - split) * t, "u": y[0], "z": y[1], "lam": lam, "m": y[3],
            "p": np.zeros_like(t)}


def _join(first: dict, second: dict) -> dict:
    """Concatenate samples in increasing ``s``, dropping repeated arc lengths."""
    out = {k: np.concatenate([first[k], second[k]]) for k in first}
    keep = np.concatenate([[True], np.diff(out["s"]) > 1e-10])
    return {k: v[keep] for k, v in out.items()}


def _curve(model: LineModel, sol) -> dict:
    P = model.prob
    t, y, z = model.C.values(sol)
    ok = ~np.isnan(z[0])
    t, y, z = t[ok], y[:, ok], z[:, ok]
    rho = np.array([float(pressure(y[6:12, i], y[14, i], z[1, i], P.EA_B, P.EI_B,
                                   P.neo_hookean))
                    for i in range(t.size)])
    c = float(sol.value(model.a) + sol.value(model.b))
    return {"t": t, "s_A": y[12], "s_B": y[13], "rho": rho, "beta": z[1],
            "alpha": c - z[1], "lam_A": np.exp(z[0]), "lam_B": y[14]}


def _contact_rods(model: LineModel, sol, cur: dict) -> tuple[dict, dict]:
    P = model.prob
    t, y = dense(model.C, sol, DENSE)
    z = dense_z(model.C, sol, DENSE)
    lamA, beta, lamB = np.exp(z[0]), z[1], y[14]
    N = y[10] * np.cos(y[8]) + y[11] * np.sin(y[8])
    bracket = law.axial_force(lamB, P.EA_B, P.neo_hookean) - y[9] ** 2 * lamB / P.EI_B - N
    rho = -2.0 * beta * bracket / law.diameter_rate(lamB)
    c = float(sol.value(model.a) + sol.value(model.b))
    # the pressure per length of each rod (rho per unit t over the rod's own rate)
    pA = rho / np.maximum(c - beta, 1e-12)
    pB = rho / np.maximum(beta, 1e-12)
    A = {"s": y[12] - y[12][0], "u": y[0], "z": y[1], "lam": lamA, "m": y[3], "p": pA}
    sB = y[13] - y[13][-1]  # s_B(1) = 0 holds to the solver's tolerance; read exactly
    o = np.argsort(sB, kind="stable")
    B = {"s": sB[o], "u": y[6][o], "z": y[7][o], "lam": lamB[o], "m": y[9][o], "p": pB[o]}
    return A, B


def solve_line(prob: LineProblem, arrays: dict, a: float, b: float, h: float, K: int = 16,
               options: dict | None = None, f_z: float | None = None,
               start: LineSolution | None = None, thinned: bool = False) -> LineSolution:
    """Collocate on ``K`` contact elements, solve from the sampled centrelines ``arrays``
    with the contact ends ``a``, ``b``, the wall distance ``h`` (and ``f_z``, for a
    prescribed ``h``) as the first iterate (``thinned``: :func:`~claspopt.elastic.lc_guess.
    set_guess`), or from the polynomials of ``start``."""
    model = LineModel(prob, _grids(K))
    set_guess(model, arrays, a, b, h, f_z, thinned)
    if start is not None:
        _warm(model, start)
    sol = model.solve(options)
    st = sol.stats()
    cur = _curve(model, sol)
    cA, cB = _contact_rods(model, sol, cur)
    a_, b_ = float(sol.value(model.a)), float(sol.value(model.b))
    fA = _free(model.FA, sol, a_, prob.half_A, prob.EA_A, prob.EI_A, prob.neo_hookean)
    fB = _free(model.FB, sol, b_, prob.half_B, prob.EA_B, prob.EI_B, prob.neo_hookean)
    parts = {"C": (*dense(model.C, sol, DENSE), dense_z(model.C, sol, DENSE)),
             "FA": dense(model.FA, sol, DENSE), "FB": dense(model.FB, sol, DENSE)}
    return LineSolution(prob, K, str(st["return_status"]), int(st["iter_count"]), a_, b_,
                        float(sol.value(model.h)), float(sol.value(model.f_z)),
                        _join(cA, fA), _join(cB, fB), cur, parts)


def _interp(t: np.ndarray, ts: np.ndarray, rows: np.ndarray) -> np.ndarray:
    return np.vstack([np.interp(t, ts, r) for r in rows])


def _warm(model: LineModel, start: LineSolution) -> None:
    """Initial values from another solution's dense samples (another grid)."""
    tC, yC, zC = start.parts["C"]
    model.C.set_initial(lambda t: _interp(t, tC, yC), lambda t: _interp(t, tC, zC))
    for part, key in ((model.FA, "FA"), (model.FB, "FB")):
        ts, ys = start.parts[key]
        part.set_initial(lambda t, ts=ts, ys=ys: _interp(t, ts, ys))
    for var, val in ((model.a, start.a), (model.b, start.b), (model.h, start.h)):
        model.opti.set_initial(var, val)
    if start.prob.f_z is None:
        model.opti.set_initial(model.f_z, start.f_z)


def read_out(ls: LineSolution) -> tuple[dict, dict]:
    """Output values and arrays (the shared geometry plus the mechanics)."""
    A, B = ls.rod_A, ls.rod_B
    halves = Halves(A["s"], A["u"], A["z"], B["s"], B["u"], B["z"],
                    law.diameter(A["lam"]), law.diameter(B["lam"]))
    cur = ls.curve
    w = np.gradient(cur["t"])  # quadrature-like weights: forces per pair, for read-out
    # the curve's two ends (zero pressure there) are its extreme contact points
    values, arrays = assemble(halves, np.r_[0.0, cur["s_A"], ls.a],
                              np.r_[ls.b, cur["s_B"], 0.0], np.r_[0.0, cur["rho"] * w, 0.0])
    values["contact_halflength_A"], values["contact_halflength_B"] = ls.a, ls.b
    values["h"], values["f_z"] = ls.h, ls.f_z
    values["max_strain"] = float(max(np.max(np.abs(A["lam"] - 1)),
                                     np.max(np.abs(B["lam"] - 1))))
    values["max_line_pressure_A"] = float(np.max(A["p"]))
    values["max_line_pressure_B"] = float(np.max(B["p"]))
    values["contact_force_total"] = float(np.trapezoid(cur["rho"], cur["t"]))
    values["contact_type"] = "line"
    arrays.update({"stretch_A": A["lam"], "stretch_B": B["lam"],
                   "line_pressure_A": A["p"], "line_pressure_B": B["p"],
                   "curve_t": cur["t"], "curve_rho": cur["rho"]})
    return values, arrays


def checks(ls: LineSolution, values: dict, arrays: dict, gap_tol: float = 1e-5) -> list[str]:
    """The failed a-posteriori checks (empty if all pass)."""
    bad = []
    if ls.status != "Solve_Succeeded":
        bad.append(f"IPOPT: {ls.status}")
    cur, c = ls.curve, ls.a + ls.b
    if np.min(cur["rho"]) < -1e-8:
        i = int(np.argmin(cur["rho"]))
        bad.append(f"pressure rho = {cur['rho'][i]:.3g} < 0 at s_A = {cur['s_A'][i]:.4f}")
    if np.min(cur["beta"]) < 0 or np.max(cur["beta"]) > c:
        bad.append("the contact curve turns back (beta outside [0, a + b])")
    gmin = float(min(np.min(arrays["gap_A"]), np.min(arrays["gap_B"])))
    values["min_gap"] = gmin
    if gmin < -gap_tol:
        bad.append(f"the thinned rods overlap by {-gmin:.3g} D (limit {gap_tol:g})")
    return bad

