"""One scene geometry under method ``nlp``: cached problems, the active-set loop over the
contact pairs, and the solve at one load that :mod:`claspopt.numerics.continuation` follows.

A :class:`Session` holds the meshes and terms of a scene; its problems are cached by their
pair sets (:class:`~claspopt.elastic.nlp_pairs.Pairs`), built with wide bands so that a
continuation re-builds rarely. After every solve the pairs the solution needs (narrow
bands) are read again; if one is missing from the problem, the union is built and the load
re-solved from the solution (multipliers carried over pair by pair). A state is a dict with
the primal-dual iterate (``x``, ``lam_x``, ``lam_g``), the ``pairs`` of its problem and the
unpacked coordinates ``sol``. :meth:`Session.correct_at` is the active-set Newton corrector
(:mod:`claspopt.elastic.nlp_newton`) on the same problems, with the same pair check: where
its point needs a pair outside the problem, the union problem is built (as IPOPT's rounds
do) and the corrector runs again on it from that point (the new rows inactive), instead of
IPOPT's two solves (configuration 3, all effects, 40 loads: 4 such loads, now Newton's).
Newton needs no ``nlpsol``: it evaluates the problem's derivative functions
(:meth:`~claspopt.elastic.nlp_model.ElasticNLP.functions`) that the solvers are given.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..numerics.ipopt import solve_checked
from ..result import SolverError, Status
from .nlp_guess import initial_state
from .nlp_mesh import Mesh, graded_mesh
from .nlp_model import ElasticNLP
from .nlp_newton import active_rows, correct, secant_start
from .nlp_pairs import Pairs, select_pairs
from .terms import ElasticTerms

__all__ = ["Session", "WINDOW", "CLAMP_WINDOW"]

#: reference arc length of the contact window from each apex (D): the contact of the
#: frictionless clasp ends within a quarter turn of the partner (<= pi/2 D) plus a margin
WINDOW = 3.0
#: reference arc length at each clamp cut into fine segments too (D): the clamp's bending
#: layer, ``sqrt(Bbar/N)`` = 0.66 D at configuration 4's f_z = 0.1, on the graded mesh's
#: coarse segments (4 ``mesh``) carried most of the wall distance's error there (h 4.5e-3 off
#: ``rod_on_cylinder`` at mesh 0.05, 3.8e-4 with this window; :mod:`.nlp_mesh`)
CLAMP_WINDOW = 1.5
#: pairs kept in a problem (wide) and pairs a solution needs (narrow)
_BUILD = {"cutoff": 0.6, "band": 10}
_NEED = {"cutoff": 0.3, "band": 4}
_MAX_ROUNDS = 6


@dataclass
class Session:
    """Meshes, terms and cached problems of one scene geometry (lengths, effects, mesh)."""

    params: dict[str, Any]
    effects: tuple[str, ...]
    clamps_deg: tuple[float, float]
    mesh: float
    tol: float = 1e-9
    max_iter: int = 3000
    cache: dict[tuple[Pairs, bool], ElasticNLP] = field(default_factory=dict)
    #: the contact rows' derivatives row by row (False: CasADi's own, the bench baseline)
    rowwise: bool = True
    #: running totals: IPOPT solves, their iterations and seconds; problems and IPOPT
    #: solvers built, and the seconds spent building them (model, derivatives, nlpsol)
    counters: dict[str, float] = field(default_factory=lambda: dict.fromkeys(
        ("solves", "iterations", "solve_s", "problems", "solvers", "build_s",
         "newton_tries", "newton_points", "newton_steps", "newton_s"), 0))
    #: the hard-contact twin of a ``compliant_contact`` session, made once
    #: (:func:`claspopt.elastic.nlp_start.hard_twin`): its problems are cached with it
    twin: Any = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        p = self.params
        self.terms = ElasticTerms(self.effects)
        self.mesh_A: Mesh = graded_mesh(p["l_A"] / 2, self.mesh, WINDOW,
                                        clamp_window=CLAMP_WINDOW)
        self.mesh_B: Mesh = graded_mesh(p["l_B"] / 2, self.mesh, WINDOW,
                                        clamp_window=CLAMP_WINDOW)
        self.compliant = self.terms.has("compliant_contact")

    @property
    def windows(self) -> tuple[int, int]:
        """Segments of A and B in the contact windows."""
        return self.mesh_A.n_window, self.mesh_B.n_window

    def problem(self, pairs: Pairs, smooth: bool = True) -> ElasticNLP:
        """The cached problem of a pair set (``smooth``: the apex rows on the C^1 curve;
        ``False``: all rows on the polyline, the cold start)."""
        key = (pairs, smooth)
        if key not in self.cache:
            t0 = time.perf_counter()
            if len(self.cache) > 6:
                self.cache.pop(next(iter(self.cache)))
            self.cache[key] = ElasticNLP(self.terms, self.mesh_A, self.mesh_B, pairs,
                                         self.tol, self.max_iter, smooth, self.rowwise)
            self.counters["problems"] += 1
            self.counters["build_s"] += time.perf_counter() - t0
        return self.cache[key]

    def parameters(self, f_z: float) -> list[float]:
        """The NLP parameters at the load ``f_z``."""
        p = self.params
        return [p["w_A"], p["w_B"], math.radians(self.clamps_deg[0]),
                math.radians(self.clamps_deg[1]), f_z, p["bending_ratio"],
                p["stiffness_ratio_B"]]

    def diameters(self, sol: dict[str, Any]) -> tuple[Any, Any]:
        """Local diameters at the nodes (``None`` without thinning)."""
        if not self.terms.has("thinning"):
            return None, None
        out = []
        for name in ("A", "B"):
            lam = np.asarray(sol[name].get("stretch", np.ones(len(sol[name]["u"]) - 1)))
            node = np.concatenate([lam[:1], (lam[:-1] + lam[1:]) / 2, lam[-1:]])
            out.append(np.asarray(self.terms.diameter(node)))
        return out[0], out[1]

    def pairs_for(self, sol: dict[str, Any], how: dict[str, float]) -> Pairs:
        """The pairs a solution needs (``how``: cutoff and band)."""
        return select_pairs(sol, self.windows, self.compliant, self.diameters(sol), **how)

    def cold_state(self) -> dict[str, Any]:
        """The positioned guess of :mod:`claspopt.elastic.nlp_guess` as a start."""
        sol = initial_state(self.mesh_A, self.mesh_B, self.params, self.clamps_deg)
        return {"sol": sol, "x": None, "pairs": self.pairs_for(sol, _BUILD)}

    def solve_at(self, f_z: float | None, start: dict[str, Any] | None,
                 h: float | None = None) -> tuple[dict[str, Any], dict[str, Any]]:
        """Minimise at the load ``f_z`` (or with the wall distance ``h`` fixed) from
        ``start`` (``None``: the cold guess); raises :class:`SolverError` on failure."""
        state, new, stats = start, None, {}
        if start is None:
            new, stats = self._cold(f_z, h)
        iters, t = stats.get("iterations", 0), stats.get("solve_time_s", 0.0)
        pairs = (new or state)["pairs"]
        for _ in range(_MAX_ROUNDS):
            if new is None:
                new, stats = self._solve_retry({**state, "pairs_now": pairs}, f_z, h)
                iters += stats["iterations"]
                t += stats["solve_time_s"]
            need = self.pairs_for(new["sol"], _NEED)
            if pairs.covers(need):
                stats.update(iterations=iters, solve_time_s=t)
                return new, stats
            pairs = pairs.union(self.pairs_for(new["sol"], _BUILD))
            state, new = new, None
        where = f"f_z = {f_z:g}" if h is None else f"h = {h:g}"
        raise SolverError(f"elastic_clasp/nlp at {where}: the contact pairs did not settle in "
                          f"{_MAX_ROUNDS} rounds", Status.ACTIVE_SET_NOT_CONVERGED)

    def correct_at(self, f_z: float, state: dict[str, Any], older: dict[str, Any] | None
                   = None, ratio: float = 0.0) -> tuple[dict[str, Any] | None, dict[str, Any]]:
        """The active-set Newton corrector (:mod:`claspopt.elastic.nlp_newton`) at the load
        ``f_z`` from the solved ``state`` (secant predictor through ``older`` with the step
        ratio ``ratio``); ``(None, stats)`` when it refuses (``stats["newton_why"]``), then
        the caller takes :meth:`solve_at`'s IPOPT step. An accepted state also needs no
        pair outside its problem (the check of :meth:`solve_at`)."""
        t0, c = time.perf_counter(), self.counters
        c["newton_tries"] += 1
        new, why, steps = None, "a polyline-row or unsolved state", 0
        if state.get("smooth", True) and state.get("lam_g") is not None:
            nlp = self.problem(state["pairs"])
            rows = active_rows(nlp, state)
            why = "a primal bound is active"
            if rows is not None:
                self._built(nlp.functions)
                new, why, steps = correct(nlp, state, self.parameters(f_z), rows,
                                          secant_start(older, state, ratio))
        for _ in range(_MAX_ROUNDS):
            if new is None or new["pairs"].covers(self.pairs_for(new["sol"], _NEED)):
                break
            new, why, more = self._onto(new["pairs"].union(self.pairs_for(new["sol"], _BUILD)),
                                        new, f_z)
            steps += more
        else:
            new, why = None, "the solution needs a contact pair outside the problem"
        c["newton_steps"] += steps
        c["newton_points"] += new is not None
        c["newton_s"] += time.perf_counter() - t0
        return new, {"newton": new is not None, "newton_why": why, "newton_steps": steps}

    def _onto(self, pairs: Pairs, state: dict[str, Any], f_z: float
              ) -> tuple[dict[str, Any] | None, str, int]:
        """Newton's corrector again on the problem of ``pairs`` (a superset of the
        ``state``'s, which its solution needs), from that solution with its multipliers
        carried over (the new rows start inactive at 0): where the new rows are not
        violated it is the same KKT point and converges at once; a new row in contact
        refuses (the contact set changes), and the caller takes IPOPT's step as before."""
        old, nlp = self.problem(state["pairs"]), self.problem(pairs)
        fns = self._built(nlp.functions)
        x, p = np.asarray(state["x"], dtype=float), self.parameters(f_z)
        lam = _carry(old, state["lam_g"], nlp)
        mapped = {**state, "pairs": pairs, "lam_g": lam,
                  "g": np.asarray(fns["jac_g"](x, p)[0]).ravel()}
        rows = active_rows(nlp, mapped)
        if rows is None:
            return None, "a primal bound is active", 0
        return correct(nlp, mapped, p, rows, (x, lam))

    def _built(self, make: Any, *args: Any) -> Any:
        """``make(*args)`` of a problem (its solver or its derivative functions), the IPOPT
        solvers it builds and its seconds counted as builds."""
        nlp = make.__self__
        t0, built = time.perf_counter(), nlp.n_solvers
        out = make(*args)
        self.counters["solvers"] += nlp.n_solvers - built
        self.counters["build_s"] += time.perf_counter() - t0
        return out

    def _solve_retry(self, state: dict[str, Any], f_z: float | None, h: float | None
                     ) -> tuple[dict, dict]:
        """:meth:`_solve_once`, and if IPOPT fails, the same problem's polyline-row twin from
        the same start and then the curve rows from its minimum (seen: a round with more
        pairs from a curve-row solution, rod A on a rigid B at mesh 0.1, failed in the
        restoration; from the same point with the cold options it found a wrong branch)."""
        try:
            return self._solve_once(state, f_z, h)
        except SolverError:
            poly, st0 = self._solve_once(state, f_z, h, smooth=False)
        new, st = self._solve_once(poly, f_z, h)
        st.update(iterations=st["iterations"] + st0["iterations"],
                  solve_time_s=st["solve_time_s"] + st0["solve_time_s"])
        return new, st

    def _cold(self, f_z: float | None, h: float | None) -> tuple[dict, dict]:
        """The solve from the guess, with the polyline fallback of :meth:`_solve_retry`
        (always starting on the polyline rows sent configuration 4's Kirchhoff rods to a
        looped branch)."""
        return self._solve_retry(self.cold_state(), f_z, h)

    def _solve_once(self, state: dict[str, Any], f_z: float | None, h: float | None,
                    smooth: bool = True) -> tuple[dict[str, Any], dict[str, Any]]:
        """One IPOPT solve of the problem of ``state["pairs_now"]`` (default: the state's
        pairs) from ``state``."""
        pairs = state.get("pairs_now", state["pairs"])
        nlp = self.problem(pairs, smooth)
        args = self._args(nlp, state, f_z, h)
        what = (f"elastic_clasp/nlp at f_z = {f_z:g}" if h is None
                else f"elastic_clasp/nlp at h = {h:g}")
        solver = self._built(nlp.solver, "lam_g0" in args)
        c = self.counters
        c["solves"] += 1
        t0 = time.perf_counter()
        try:
            sol, stats = solve_checked(solver, args, what)
        finally:
            c["iterations"] += int(solver.stats().get("iter_count", 0))
            c["solve_s"] += time.perf_counter() - t0
        return {"x": sol["x"], "lam_x": sol["lam_x"], "lam_g": sol["lam_g"], "g": sol["g"],
                "pairs": pairs, "smooth": smooth, "sol": nlp.unpack(sol["x"]),
                "f": float(sol["f"][0])}, stats

    def _args(self, nlp: ElasticNLP, state: dict[str, Any], f_z: float | None,
              h: float | None) -> dict[str, Any]:
        lbx, ubx, lbg, ubg = nlp.bounds(h)
        x0 = state["x"] if state.get("x") is not None and len(state["x"]) == nlp.n_x \
            else nlp.pack(state["sol"])
        args = {"x0": x0, "p": self.parameters(0.0 if f_z is None else f_z),
                "lbx": lbx, "ubx": ubx, "lbg": lbg, "ubg": ubg}
        if state.get("lam_g") is not None:
            old = self.problem(state["pairs"], state.get("smooth", True))
            args["lam_x0"] = state["lam_x"]
            args["lam_g0"] = _carry(old, state["lam_g"], nlp)
        return args


def _carry(old: ElasticNLP, lam: np.ndarray, new: ElasticNLP) -> np.ndarray:
    """Multipliers of ``old``'s rows mapped onto ``new``'s (a new pair starts at 0)."""
    if old is new:
        return lam
    out = np.zeros(new.n_g)
    out[:new.i_contact] = lam[:old.i_contact]
    for rows_old, rows_new, base_old, base_new in (
            (old.pairs.a_nodes, new.pairs.a_nodes, old.i_contact, new.i_contact),
            (old.pairs.b_nodes, new.pairs.b_nodes, old.i_contact + len(old.pairs.a_nodes),
             new.i_contact + len(new.pairs.a_nodes))):
        index = {pr: k for k, pr in enumerate(rows_old)}
        for k, pr in enumerate(rows_new):
            if pr in index:
                out[base_new + k] = lam[base_old + index[pr]]
    return out
