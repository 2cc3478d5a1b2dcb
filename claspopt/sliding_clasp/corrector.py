r"""The cheap corrector of :func:`claspopt.sliding_clasp.max_tension.curve`: steady sliding
at the next dead load by Newton's method on ``max_tension``'s own rows, warm from the
previous load's answer.

Formulation. Method ``saturated``'s system (friction saturated opposite to A's slip,
``f_i = -s mu p_i``, ``s = +1`` forward, ``-1`` with ``reverse``; the equilibrium of every
free node; the axial forces at the guides), written on the decision vector and constraint
rows of ``max_tension``'s NLP (:class:`claspopt.sliding_clasp.equilibrium.MaxTension`) of a
*candidate* row set (the rows of the last ``max_tension`` solve, grown as the answer asks):

* ``g_eq(x) = 0``: A's length copies, the nodal equilibrium, the two axial rows (and B's
  twist rows with effect ``surface_moment``);
* ``phi(p_i, gap_i) = 0`` on every candidate row, ``phi(a, b) = a + b - sqrt(a^2 + b^2 +
  eps^2)`` (Fischer-Burmeister, smoothed by ``eps`` = :data:`SMOOTHING`: the root has
  ``p, gap > 0`` and ``p gap = eps^2 / 2``), so no active set is guessed;
* ``f_i + s mu p_i = 0`` (with ``mu = 0`` the friction is fixed at 0 by the NLP's bounds).

The unknowns are the NLP's free variables (the held ends and B's reference lengths are fixed
by its bounds); the system is square. Newton's method with a backtracking line search on the
residual's max norm, each step one sparse LU (SciPy) of the Jacobian assembled from
``max_tension``'s term-by-term constraint Jacobian (:mod:`claspopt.sliding_clasp.vector_rows`;
CasADi's ``rootfinder`` would differentiate the whole system symbolically: 2.6 s CPU for the
740 unknowns of method ``saturated``'s system at mesh 0.2, against none here once
``max_tension`` has built the row set). Start: a secant predictor in ``t0`` (two previous
answers on the same rows), else the previous answer.

How it relates to max_tension's answer. At maximal tension the friction saturates on every
row (``max_tension``'s own check) opposite to the slip; then the KKT point of
``max_tension`` solves this system, and a root with ``p >= 0``, ``gap >= 0``, ``p gap = 0``
is a feasible point of ``max_tension`` with saturated friction. The converse fails: the
system has other roots that pass every check below. Measured (configuration 1, mesh 0.2,
one step 0.05 -> 0.0525 from max_tension's answer, 9 Newton iterations, 0.66 s CPU):
K = 2.0988674, against max_tension's 2.0908417 continued from 0.05 and 2.0908416 cold from
the corrector's own state (nodes moved by 0.013 D). So the corrector is a fast follower of a
steady-sliding branch, not a substitute for the maximisation: :func:`curve` uses it only on
request. The same root is feasible for max_tension's NLP with the better objective, and
IPOPT warm from it at ``mu_init = 1e-9`` stays (12 iterations): :mod:`.polish` uses
:meth:`Corrector.follow` to keep such larger maxima. From max_tension's answer *at the same
load* the corrector returns that answer (1-2 Newton steps). Cost measured on the
point-contact branch (t0 = 0.011 ... 0.018): 0.23-0.4 s CPU,
3-4 iterations per load of ``geomspace(0.01, 0.1, 20)``; where the contact spreads (0.021 ...
0.030) 2.6-17 s CPU, 23-122 iterations, up to 9 step halvings; at 0.0546 it had not
finished after 10 min of wall time.

Acceptance (else :meth:`Corrector.correct` returns ``None`` with the reason and the caller
solves ``max_tension``): the residual ``<= NEWTON_TOL``; the checks of
:func:`claspopt.sliding_clasp.outputs.checks` (complementarity, ``p >= 0``, saturation, nodal
equilibrium, dense overlap); every candidate row's gap ``>= -GAP_TOL``; the candidate rows
cover the rows the answer needs (:data:`claspopt.sliding_clasp.start.NEED`; if not, they
grow by :data:`~claspopt.sliding_clasp.start.BUILD` and Newton runs again, at most
:data:`GROW_ROUNDS` times). Not used with ``rigid_B`` (another NLP class).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from ..elastic.nlp3d_model import Pairs3D, point_segment_3d
from ..elastic.nlp3d_solver import select_pairs_3d
from ..result import Status
from .discrete import Geometry, gather_numeric
from .equilibrium import MaxTension
from .outputs import checks, outputs
from .start import BUILD, NEED, TRUST, interior_pairs
from .vector_rows import derivative_functions

__all__ = ["Corrector", "SMOOTHING", "GAP_TOL", "GROW_ROUNDS", "NEWTON_TOL", "HALVINGS"]

#: smoothing of the Fischer-Burmeister function: on the root ``p gap = SMOOTHING^2 / 2``
SMOOTHING = 1e-7
#: the least gap allowed on a candidate row (D) (method ``saturated``'s default ``gap_tol``)
GAP_TOL = 1e-6
#: row-set growths per load before the corrector gives up
GROW_ROUNDS = 2
#: Newton's tolerance on the residual's max norm (forces over t0, gaps in D)
NEWTON_TOL = 1e-10
_NEWTON_ITER = 12
#: load-step halvings in a row before the corrector gives up
HALVINGS = 4


def _next_rows(pairs: Pairs3D) -> tuple[np.ndarray, np.ndarray]:
    """Index pairs ``(r, r')`` of rows of the same node against segments ``j``, ``j + 1``."""
    rows = pairs.a_nodes + pairs.b_nodes
    na = len(pairs.a_nodes)
    index = {(r < na, *row): r for r, row in enumerate(rows)}
    prev, nxt = [], []
    for r, (i, j) in enumerate(rows):
        q = index.get((r < na, i, j + 1))
        if q is not None:
            prev.append(r)
            nxt.append(q)
    return np.asarray(prev, dtype=np.int64), np.asarray(nxt, dtype=np.int64)


class _Rows:
    """The Newton system on one built ``max_tension`` NLP (module docstring)."""

    def __init__(self, nlp: MaxTension, jac_g: Any, reverse: bool) -> None:
        self.nlp, self.jac_g = nlp, jac_g
        m, lay = nlp.rows, nlp.lay
        self.m, self.slip = m, -1.0 if reverse else 1.0
        self.i_p, self.i_f, self.i_gap = lay["p"], lay["f"], lay["gap"]
        self.eq = np.r_[0:lay["gap"], lay["twist"]:nlp.n_g]
        self.next_row = _next_rows(nlp.pairs)

    def duplicates(self, x: np.ndarray) -> np.ndarray:
        """Rows whose gap is the previous row's (module docstring): node against segment
        ``j + 1`` projected on its start while the row against ``j`` projects on its end."""
        u = self.nlp.unpack(x)
        Z = gather_numeric(u["A"], u["B"], self.nlp.pairs)
        _, t = point_segment_3d(Z[0:3], Z[3:6], Z[6:9], lib=np)
        prev, nxt = self.next_row
        out = np.zeros(self.m, dtype=bool)
        out[nxt] = (t[prev] >= 1.0) & (t[nxt] <= 0.0)
        return out

    def residual(self, x: np.ndarray, par: list[float], free_f: bool
                 ) -> tuple[np.ndarray, Any, np.ndarray]:
        """The residual, the constraint Jacobian (SciPy CSR) and the rows' gaps at ``x``."""
        g, J = self.jac_g(x, par)
        g = np.asarray(g, dtype=float).ravel()
        p = x[self.i_p:self.i_p + self.m]
        gap = g[self.i_gap:self.i_gap + self.m]
        phi = np.where(self.duplicates(x), p,
                       p + gap - np.sqrt(p ** 2 + gap ** 2 + SMOOTHING ** 2))
        parts = [g[self.eq], phi]
        if free_f:
            parts.append(x[self.i_f:self.i_f + self.m] + self.slip * par[1] * p)
        return np.concatenate(parts), J.sparse().tocsr(), gap

    def jacobian(self, x: np.ndarray, par: list[float], J: Any, free: np.ndarray,
                 free_f: bool, gap: np.ndarray) -> Any:
        """The system's Jacobian with respect to the free variables (CSC); ``J`` the
        constraint Jacobian and ``gap`` the rows' gaps at ``x`` (from :meth:`residual`)."""
        m, n = self.m, x.size
        p = x[self.i_p:self.i_p + m]
        s = np.sqrt(p ** 2 + gap ** 2 + SMOOTHING ** 2)
        dup = self.duplicates(x)
        d_p, d_gap = np.where(dup, 1.0, 1 - p / s), np.where(dup, 0.0, 1 - gap / s)
        cols_p = np.arange(self.i_p, self.i_p + m)
        E_p = sp.csr_matrix((np.ones(m), (np.arange(m), cols_p)), shape=(m, n))
        blocks = [J[self.eq], sp.diags(d_p) @ E_p
                  + sp.diags(d_gap) @ J[self.i_gap:self.i_gap + m]]
        if free_f:
            cols_f = np.arange(self.i_f, self.i_f + m)
            blocks.append(sp.csr_matrix((np.ones(m), (np.arange(m), cols_f)), shape=(m, n))
                          + self.slip * par[1] * E_p)
        return sp.vstack(blocks, format="csc")[:, free]

    def newton(self, x0: np.ndarray, par: list[float], free: np.ndarray, free_f: bool
               ) -> tuple[np.ndarray, int, float]:
        """Newton with backtracking from ``x0``: the point, the iterations and the
        residual's max norm."""
        x = x0.copy()
        r, J, gap = self.residual(x, par, free_f)
        norm = float(np.max(np.abs(r)))
        for it in range(_NEWTON_ITER):
            if norm <= NEWTON_TOL:
                return x, it, norm
            try:
                dy = splu(self.jacobian(x, par, J, free, free_f, gap)).solve(-r)
            except RuntimeError:  # singular Jacobian
                return x, it, norm
            step = 1.0
            for _ in range(12):
                trial = x.copy()
                trial[free] += step * dy
                r_t, J_t, gap_t = self.residual(trial, par, free_f)
                n_t = float(np.max(np.abs(r_t)))
                if np.isfinite(n_t) and n_t < (1 - 1e-4 * step) * norm:
                    break
                step *= 0.5
            else:
                return x, it, norm
            x, r, J, gap, norm = trial, r_t, J_t, gap_t, n_t
        return x, _NEWTON_ITER, norm


class Corrector:
    """Follows a K(t0) curve by Newton steps (module docstring). ``cache`` is ``run``'s
    cache of built ``max_tension`` NLPs (by row set), shared."""

    def __init__(self, geo: Geometry, mesh: float, o: dict[str, Any], cache: dict,
                 halvings: int = HALVINGS) -> None:
        self.geo, self.mesh, self.o, self.cache = geo, mesh, o, cache
        self.halvings = halvings
        self.jacobians: dict[Pairs3D, _Rows] = {}
        self.history: list[tuple[float, Pairs3D, np.ndarray]] = []

    def rows(self, pairs: Pairs3D) -> _Rows:
        """The Newton system of ``pairs`` (the NLP built if ``max_tension`` has not)."""
        if pairs not in self.jacobians:
            if pairs not in self.cache:
                o = self.o
                self.cache[pairs] = MaxTension(self.geo, pairs, o["tol"], o["max_iter"],
                                               o["rowwise"], o["reverse"])
            nlp = self.cache[pairs]
            d = getattr(nlp, "_derivatives", None) or derivative_functions(
                nlp.nlp["x"], nlp.nlp["p"], nlp.nlp["f"], nlp.nlp["g"], nlp.families,
                nlp._objective, nlp._f_rest)
            self.jacobians[pairs] = _Rows(nlp, d["jac_g"], bool(self.o["reverse"]))
        return self.jacobians[pairs]

    def seed(self, t0: float, sol: dict[str, Any]) -> None:
        """Restart the history from a ``max_tension`` answer at the path parameter ``t0``
        (its NLP joins the cache)."""
        self.cache.setdefault(sol["pairs"], sol["nlp"])
        self.history = [(t0, sol["pairs"], np.asarray(sol["x"], dtype=float).ravel())]

    def _predict(self, t0: float, pairs: Pairs3D) -> np.ndarray:
        t1, pr1, x1 = self.history[-1]
        if pr1 != pairs:
            return self.cache[pairs].carry(self.cache[pr1], x1, x1, np.zeros(
                self.cache[pr1].n_g))[0]
        if len(self.history) > 1 and self.history[-2][1] == pairs and self.history[-2][0] != t1:
            t_prev, _, x_prev = self.history[-2]
            return x1 + (t0 - t1) / (t1 - t_prev) * (x1 - x_prev)
        return x1

    def _step(self, s: float, par: list[float], info: dict[str, Any]
              ) -> tuple[np.ndarray, MaxTension] | None:
        """One Newton solve at the path's parameter ``s`` (NLP parameters ``par``) from the
        prediction, growing the rows as the root asks; the root and its NLP (recorded in the
        history) or ``None`` (``info["reason"]``)."""
        pairs = self.history[-1][1]
        x0 = self._predict(s, pairs)
        for _ in range(GROW_ROUNDS + 1):
            info["rounds"] += 1
            rows = self.rows(pairs)
            nlp = rows.nlp
            lbx, ubx, _, _ = nlp.bounds(x0, TRUST, par[1] == 0.0)
            free = ubx > lbx
            x, iters, norm = rows.newton(np.where(free, x0, lbx), par, free,
                                         rows.m > 0 and bool(free[rows.i_f:rows.i_f
                                                                  + rows.m].all()))
            info["newton_iterations"] += iters
            if not norm <= NEWTON_TOL:
                info["reason"] = f"Newton: residual {norm:.2e} after {iters} iterations"
                return None
            need = interior_pairs(select_pairs_3d(nlp.unpack(x), **NEED), self.geo)
            if pairs.covers(need):
                self.history = (self.history + [(s, pairs, x)])[-2:]
                return x, nlp
            pairs = pairs.union(interior_pairs(select_pairs_3d(nlp.unpack(x), **BUILD),
                                               self.geo))
            x0 = self.rows(pairs).nlp.carry(nlp, x, x, np.zeros(nlp.n_g))[0]
        info["reason"] = "the candidate rows did not cover the rows the answer needs"
        return None

    def _march(self, target: float, par_of: Any, info: dict[str, Any]
               ) -> tuple[np.ndarray, MaxTension] | None:
        """Newton steps along the path from the history's last point to ``target``; a failed
        step halves the step (at most ``halvings`` times in a row, default
        :data:`HALVINGS`)."""
        h, halvings = target - self.history[-1][0], 0
        while True:
            last = self.history[-1][0]
            s = target if abs(target - last) <= abs(h) * (1 + 1e-12) else last + h
            got = self._step(s, par_of(s), info)
            info["substeps"] += 1
            if got is None:
                halvings += 1
                if halvings > self.halvings:
                    return None
                h /= 2
                continue
            halvings = 0
            if s == target:
                return got

    def correct(self, t0: float, mu: float) -> tuple[dict[str, Any] | None, dict[str, Any]]:
        """The answer at ``t0`` in ``max_tension``'s layout (as ``_solve_mu`` returns it) or
        ``None``, and the diagnostics (``reason``, ``newton_iterations``, ``rounds``,
        ``substeps``). A failed Newton solve halves the load step (at most
        :data:`HALVINGS` times in a row); the intermediate roots are not checked."""
        rho = float(self.o["penalty"])
        return self.follow(t0, lambda s: [s, mu, rho], [t0, mu, rho])

    def follow(self, target: float, par_of: Any, par: list[float]
               ) -> tuple[dict[str, Any] | None, dict[str, Any]]:
        """:meth:`correct` along any path: from the history's last point to the path
        parameter ``target``, ``par_of(s)`` the NLP parameters at ``s`` (``par`` at
        ``target``: ``t0, mu, rho``); the checked root or ``None``, and the diagnostics."""
        info: dict[str, Any] = {"newton_iterations": 0, "rounds": 0, "reason": "",
                                "substeps": 0}
        got = self._march(target, par_of, info)
        if got is None:
            return None, info
        x, nlp = got
        u = nlp.unpack(x)
        out = {"state": u, "pairs": nlp.pairs, "K": u["K"], "p": u["p"], "f": u["f"],
               "x": x, "lam_x": None, "lam_g": None, "rows": nlp.parts(x, par), "nlp": nlp,
               "iterations": info["newton_iterations"], "rho": par[2], "corrected": True}
        out["energy"] = float(out["rows"]["energy"][0])
        bad = self.verdict(out, par[0], par[1])
        info["reason"] = "; ".join(m for _, m in bad)
        return (None if bad else out), info

    def verdict(self, sol: dict[str, Any], t0: float, mu: float) -> list[tuple[Status, str]]:
        """max_tension's checks and the candidate rows' gaps (``p >= 0`` among them)."""
        u, rows = sol["state"], sol["rows"]
        s = {"A": self.geo.s_A(u["L"]), "B": self.geo.s_B()}
        values, _ = outputs(u, rows, sol["pairs"], s, t0, mu, sol["energy"])
        bad = checks(u, rows, values, mu, self.mesh)
        gap = float(np.min(rows["gap"], initial=np.inf))
        if gap < -GAP_TOL:
            bad.append((Status.INADMISSIBLE_CONTACT, f"a candidate row penetrates (gap "
                        f"{gap:.2e} D < -{GAP_TOL:g})"))
        return bad
