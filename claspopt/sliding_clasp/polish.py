r"""The polish of method ``max_tension``'s answer: another saturated state on the same rows,
kept only where it is a better *checked* maximum of ``max_tension``'s own NLP.

Why. ``max_tension``'s NLP (:mod:`claspopt.sliding_clasp.equilibrium`) has several local
maxima; IPOPT, started cold from the previous load's state (:func:`max_tension._next_load`),
can end on a lower one. Measured (configuration 1, mesh 0.2, 0.05 -> 0.0525): max_tension
gives K = 2.0908417 with 6 contact rows; the Newton corrector
(:mod:`claspopt.sliding_clasp.corrector`) followed from the 0.05 answer gives 2.0988674 with
9, a feasible point of max_tension's NLP (constraint violation 2.6e-13, ``p gap`` 5e-15)
with the better objective, and IPOPT warm from it with ``mu_init = 1e-9`` stays there (12
iterations, Solve_Succeeded): a second KKT point, the larger one. The corrector *at the same
load* from max_tension's answer returns that answer (1-2 Newton steps, K to 1e-10); a
smoothing homotopy (Fischer-Burmeister ``eps`` from 1e-2 down to 1e-7) from it gives
2.08335 or the answer again; forcing the near rows (gap < 1e-3 D) into contact and releasing
them reached 2.0988674 once in four row choices at 10-30 s CPU. So the polish follows a
*path*: the corrector from the answer of the previous path point (the previous load in
``t0``; for the first load, ``max_tension``'s last ``mu`` step before the scene's ``mu``) to
this point.

Procedure (:func:`polish`): the corrector's root at ``(t0, mu)`` from the seed (at most
:data:`HALVINGS` step halvings, its own acceptance: residual, max_tension's checks, the gaps,
the rows covering what the root needs); then IPOPT on max_tension's NLP warm from that root
with the barrier :data:`MU_INIT` (bound pushes 1e-9; no multipliers are known: zero), so
that the answer is a KKT point of max_tension's NLP, not only a feasible point. The polished
answer replaces max_tension's only when IPOPT converged, its K is larger than
max_tension's by more than :data:`GAIN_RTOL` (relative), it is feasible in max_tension's
NLP to :data:`FEASIBILITY_TOL` (every constraint row and bound; the trust box taken about
the polished point itself), its rows cover what it needs and no node is on the trust box,
and it passes max_tension's a-posteriori checks (:func:`claspopt.sliding_clasp.outputs.checks`:
complementarity, force signs, saturation, nodal equilibrium, dense overlap; and the
candidate rows' gaps). The mesh check of :func:`max_tension.solve` compares the polished K's
of both meshes. The diagnostics (``polished``, ``polish_gain``, ``tension_ratio_unpolished``,
``polish_reason``) go into the result's values.

Measured (mesh 0.2, 2 shared cores, CPU time). Configuration 1 continued 0.05, 0.0525, 0.055,
0.0575, 0.06, 0.065, 0.07: kept at 0.0525 (2.0908417 -> 2.0988674, +0.38 %) and at 0.0575
(1.9829616 -> 2.1241368, +7.1 %, 12 rows against max_tension's drop); at 0.06-0.07 the
corrector's root equals max_tension's K to 2e-7 (not kept); at 0.055 Newton did not
converge. IPOPT from the root stayed both times (K -3e-8 and -4e-8 relative). 0.6-3.1 s
CPU per load, 15 % of that run's 76 s. On the K table's loads (0.01, 0.02, 0.05, 0.1: steps
of 2-2.5x) the corrector's single step rarely converges and nothing was kept
(:func:`claspopt.sliding_clasp.bench.k_table_rows`); nor from the last ``mu`` step (0.24 ->
0.32) of a first load.
"""

from __future__ import annotations

import time
from typing import Any

import casadi as ca
import numpy as np

from ..elastic.nlp3d_solver import select_pairs_3d
from ..numerics.ipopt import ipopt_options, nlpsol_without_lam_p, solve_checked, warm_start_options
from ..scene import Scene
from .corrector import Corrector
from .discrete import Geometry
from .equilibrium import MaxTension
from .rigid_b import RigidGeometry
from .start import NEED, TRUST, interior_pairs

__all__ = ["polish", "kept", "options", "feasibility", "GAIN_RTOL", "FEASIBILITY_TOL",
           "MU_INIT", "HALVINGS"]

#: the polished K must exceed max_tension's by more than this (relative)
GAIN_RTOL = 1e-6
#: the largest violation of max_tension's constraints and bounds at the polished point
FEASIBILITY_TOL = 1e-9
#: IPOPT's initial barrier parameter warm from the corrector's root
MU_INIT = 1e-9
#: the corrector's load-step halvings in a row during a polish
HALVINGS = 0


def _tools(nlp: MaxTension, cache: dict) -> dict[str, Any]:
    """The constraint function and the small-barrier IPOPT of ``nlp``'s rows, built once per
    row set in ``cache`` (``run``'s cache of NLPs, key ``("polish", pairs)``)."""
    key = ("polish", nlp.pairs)
    if key not in cache:
        opts = ipopt_options(tol=nlp.tol, max_iter=nlp.max_iter,
                             **warm_start_options(MU_INIT))
        nlp.solver(True)  # builds the term-by-term derivatives once (option rowwise)
        if nlp.rowwise and nlp._derivatives is not None:
            opts.update(nlp._derivatives)
        cache[key] = {"g": ca.Function("g", [nlp.nlp["x"], nlp.nlp["p"]], [nlp.nlp["g"]]),
                      "solver": nlpsol_without_lam_p("sliding_clasp_polish", nlp.nlp, opts)}
    return cache[key]


def feasibility(nlp: MaxTension, x: np.ndarray, par: list[float], cache: dict) -> float:
    """The largest violation of ``nlp``'s constraint rows and bounds at ``x`` (the trust
    box taken about ``x``: only the held ends, the fixed lengths and the signs bind)."""
    x = np.asarray(x, dtype=float).ravel()
    g = np.asarray(_tools(nlp, cache)["g"](x, par), dtype=float).ravel()
    lbx, ubx, lbg, ubg = nlp.bounds(x, TRUST, par[1] == 0.0)
    viol = [np.maximum(lbg - g, 0.0), np.maximum(g - ubg, 0.0), np.maximum(lbx - x, 0.0),
            np.maximum(x - ubx, 0.0)]
    return float(max(np.max(v, initial=0.0) for v in viol))


def _ipopt(nlp: MaxTension, x0: np.ndarray, par: list[float], cache: dict
           ) -> dict[str, Any] | str:
    """max_tension's NLP warm from ``x0`` with the small barrier: the solution dict in
    ``_solve_mu``'s layout, or why not."""
    lbx, ubx, lbg, ubg = nlp.bounds(x0, TRUST, par[1] == 0.0)
    args = {"x0": np.clip(x0, lbx, ubx), "p": par, "lbx": lbx, "ubx": ubx, "lbg": lbg,
            "ubg": ubg}
    sol, st = solve_checked(_tools(nlp, cache)["solver"], args, "polish", throw=False)
    if not st["success"]:
        return f"IPOPT from the corrector's root: {st['return_status']}"
    x = sol["x"]
    k = nlp.n_pos
    free = (ubx > lbx)[:k]
    if np.any(free & ((x[:k] - lbx[:k] < 1e-6 * TRUST) | (ubx[:k] - x[:k] < 1e-6 * TRUST))):
        return "IPOPT from the corrector's root: a node on the trust box"
    u = nlp.unpack(x)
    rows = nlp.parts(x, par)
    return {"state": u, "pairs": nlp.pairs, "K": u["K"], "p": u["p"], "f": u["f"], "x": x,
            "lam_x": sol["lam_x"], "lam_g": sol["lam_g"], "rows": rows, "nlp": nlp,
            "iterations": st["iterations"], "rho": par[2],
            "energy": float(rows["energy"][0])}


def _root(geo: Geometry, mesh: float, o: dict[str, Any], cache: dict,
          seed: tuple[float, dict[str, Any], str], t0: float, mu: float
          ) -> tuple[dict[str, Any] | None, str]:
    """The corrector's checked root at ``(t0, mu)`` followed from ``seed`` = ``(path
    parameter, answer there, "t0" or "mu")``."""
    s_par, s_sol, kind = seed
    cor = Corrector(geo, mesh, o, cache, halvings=HALVINGS)
    cor.seed(s_par, s_sol)
    rho = float(o["penalty"])
    target, par_of = ((t0, lambda s: [s, mu, rho]) if kind == "t0"
                      else (mu, lambda s: [t0, s, rho]))
    root, info = cor.follow(target, par_of, [t0, mu, rho])
    return root, info["reason"]


def polish(geo: Geometry, mesh: float, o: dict[str, Any], cache: dict, sol: dict[str, Any],
           seed: tuple[float, dict[str, Any], str] | None, t0: float, mu: float
           ) -> tuple[dict[str, Any], dict[str, Any]]:
    """The kept answer at ``(t0, mu)`` (``sol``, max_tension's, or the polished one: module
    docstring) and the diagnostics ``polished``, ``polish_gain`` (relative K gain, 0 if
    not kept), ``tension_ratio_unpolished``, ``polish_reason`` ('' if kept),
    ``polish_cpu_s`` and, where the corrector found a root, its K ``polish_corrector_K``."""
    c0 = time.process_time()
    info: dict[str, Any] = {"polished": False, "polish_gain": 0.0,
                            "tension_ratio_unpolished": float(sol["K"]), "polish_reason": ""}

    def done(why: str, kept: dict[str, Any] = sol) -> tuple[dict[str, Any], dict[str, Any]]:
        info["polish_reason"] = why
        info["polish_cpu_s"] = time.process_time() - c0
        return kept, info

    if seed is None or seed[1].get("x") is None:  # no primal point to start Newton from
        return done("no path seed")
    if mu == 0.0:
        return done("frictionless: nothing to polish")
    root, why = _root(geo, mesh, o, cache, seed, t0, mu)
    if root is None:
        return done(f"corrector: {why}")
    info["polish_corrector_K"] = float(root["K"])
    if not root["K"] > sol["K"] * (1.0 + GAIN_RTOL):
        return done(f"corrector's K = {root['K']:.8g} not above {sol['K']:.8g}")
    par = [t0, mu, float(o["penalty"])]
    out = _ipopt(root["nlp"], np.asarray(root["x"], dtype=float).ravel(), par, cache)
    if isinstance(out, str):
        return done(out)
    if not out["K"] > sol["K"] * (1.0 + GAIN_RTOL):
        return done(f"IPOPT from the corrector's root: K = {out['K']:.8g} not above "
                    f"{sol['K']:.8g}")
    viol = feasibility(out["nlp"], out["x"], par, cache)
    if not viol <= FEASIBILITY_TOL:
        return done(f"infeasible in max_tension's NLP (violation {viol:.2e})")
    need = interior_pairs(select_pairs_3d(out["state"], **NEED), geo)
    if not out["pairs"].covers(need):
        return done("the polished answer needs rows its NLP lacks")
    bad = Corrector(geo, mesh, o, cache).verdict(out, t0, mu)
    if bad:
        return done("checks: " + "; ".join(m for _, m in bad))
    info.update(polished=True, polish_gain=out["K"] / sol["K"] - 1.0)
    out["iterations"] += int(sol["iterations"])
    return done("", out)


def kept(geo: Geometry, o: dict[str, Any], cache: dict, cur: dict[str, Any],
         seed: tuple | None, t0: float, mu: float, mesh: float) -> dict[str, Any]:
    """:func:`polish` where ``o["polish"]`` is on (not with a rigid B): the kept answer, the
    diagnostics under its key ``"polish"``."""
    if not o["polish"] or isinstance(geo, RigidGeometry):
        return cur
    out, info = polish(geo, mesh, o, cache, cur, seed, t0, mu)
    return {**out, "polish": info}


def options(scene: Scene, polish: bool | None) -> dict[str, Any]:
    """max_tension's options, ``reverse`` and ``polish`` (the argument, else the option,
    default on)."""
    o = {**scene.method_options("max_tension"), "reverse": bool(scene.params["reverse"])}
    o["polish"] = bool(o.get("polish", True) if polish is None else polish)
    return o
