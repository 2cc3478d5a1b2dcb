"""Active-set Newton corrector of method ``nlp``'s load continuation (issue 13, speed).

Along a theta(f_z) curve the contact set rarely changes between neighbouring loads. From a
state solved by IPOPT (or by this corrector) on a problem :class:`~.nlp_model.ElasticNLP`,
the *active set* is kept fixed: the equality rows (kinematics, apex and clamp ends) and the
contact rows in contact (force ``-lam_g`` above ``ACTIVE`` times the largest force, gap at
most ``GAP_ON`` times the solver tolerance; with ``compliant_contact`` no row: its
safeguard rows are inactive and the pair energy is part of the objective). At the next load
the square KKT system of that active set ``S``

    grad f(x) + J_S(x)^T lam_S = 0,     g_S(x) = lbg_S

(CasADi's sign: a pressed contact row has ``lam < 0``) is solved by Newton's method with
full steps, the KKT matrix ``[[H, J_S^T], [J_S, 0]]`` (``H`` the Hessian of the Lagrangian,
``J_S`` the rows' Jacobian: the very functions IPOPT is given,
:meth:`~.nlp_model.ElasticNLP.functions`, so that no ``nlpsol`` is built for Newton)
factorised by CasADi's sparse LDL^T, from the secant predictor of the two latest states
(:func:`claspopt.numerics.continuation.secant_primal`, applied to the primal and the
active multipliers).

A corrected state is accepted only when every a-posteriori check passes (else
:func:`correct` returns ``None`` and the reason, and the caller takes IPOPT's step):

* the KKT residual (stationarity and the active rows) is at most ``NEWTON_TOL`` (absolute:
  units D = 1, EA = 1) within ``MAX_STEPS`` steps;
* every active contact force is positive (``lam_S < 0`` on the contact rows): a contact
  about to open refuses;
* every inactive row has a gap ``>= -GAP_TOL``: a contact about to close refuses;
* the primal bounds hold (stretches in [0.2, 5]) and no bound was active at the start;
* the KKT matrix has exactly ``|S|`` negative eigenvalues (its inertia, from the LDL^T
  factors): with ``J_S`` of full rank the Hessian is positive definite on the tangent space
  of the active rows, a strict local minimum, not a saddle of another branch.

The checks of the IPOPT path (pair coverage in :class:`~.nlp_solver.Session`, the force,
complementarity and dense-gap checks of :func:`~.nlp_post.checks`, the monotone and branch
checks of :func:`~.nlp.curve`) run on the corrected state as on any other.
Assumptions: strict complementarity at the solutions the corrector continues (a row with a
vanishing force is either refused or inactive), and ``J_S`` of full rank. The inertia is
checked through the parity of the number of negative eigenvalues (the sign of the
determinant from SuperLU's factors): it catches one eigenvalue crossing zero (a fold or a
simple bifurcation along the path), not two at once.

Which answer is closer. At the default ``tol = 1e-9`` IPOPT's barrier leaves the inactive rows
beside a nearly conformal contact with forces ~mu/gap (1e-3 .. 1e-2 of the contact force at
gaps 1e-5 .. 1e-4 D) that move the positions by up to ~1e-5 D; the corrector's point is the
KKT point of the active set. Configuration 3, extensible + neo-Hookean, mesh 0.05,
f_z = 0.02687: theta_B 101.818409 (IPOPT, tol 1e-9), 101.856267 (this corrector),
101.856227 (IPOPT, tol 1e-12); h 11.68290177 / 11.68291269 / 11.68291268.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np
from scipy import sparse
from scipy.sparse.linalg import splu

__all__ = ["correct", "active_rows", "contact_nodes", "secant_start", "NEWTON_TOL",
           "MAX_STEPS", "GAP_TOL", "ACTIVE", "GAP_ON", "ROUNDS"]

#: KKT residual (infinity norm) of an accepted step
NEWTON_TOL = 1e-10
MAX_STEPS = 10
#: from this step on a step that does not halve the residual refuses (not converging)
SLOW_AFTER = 4
#: halvings of a Newton step that does not reduce the residual (the last one is taken)
BACKTRACK = 3
#: an inactive row may sit this far below zero (the solver tolerance's scale)
GAP_TOL = 1e-9
#: a contact row is active when its force exceeds this fraction of the largest one ...
ACTIVE = 1e-3
#: ... and its gap is below this (D; 100 times the default solver tolerance)
GAP_ON = 1e-7
#: rounds of re-solves with the rows of the same contact nodes swapped
ROUNDS = 3


def active_rows(nlp: Any, state: dict[str, Any]) -> np.ndarray | None:
    """The rows of ``state`` held active: the equalities, then the contact rows whose force
    exceeds ``ACTIVE`` times the largest one at a gap below ``GAP_ON`` (IPOPT's barrier
    leaves an active row at a gap of ~mu/force); ``None`` when a primal bound is active."""
    lam_x = np.asarray(state["lam_x"], dtype=float)
    if lam_x.size and float(np.max(np.abs(lam_x))) > 1e-8:
        return None
    lam = np.asarray(state["lam_g"], dtype=float)
    gap = np.asarray(state["g"], dtype=float)[nlp.i_contact:]
    force = -lam[nlp.i_contact:]
    scale = max(float(np.max(force, initial=0.0)), 1e-300)
    on = nlp.i_contact + np.nonzero((force > ACTIVE * scale) & (gap <= GAP_ON))[0]
    return np.concatenate([np.arange(nlp.i_contact), one_per_node(nlp, on, -force[
        on - nlp.i_contact])])


def _node_of(nlp: Any, rows: np.ndarray) -> list[tuple[str, int]]:
    pairs, n_a = nlp.pairs, len(nlp.pairs.a_nodes)
    return [("A", pairs.a_nodes[k][0]) if k < n_a else ("B", pairs.b_nodes[k - n_a][0])
            for k in (np.asarray(rows) - nlp.i_contact).tolist()]


def one_per_node(nlp: Any, rows: np.ndarray, key: np.ndarray) -> np.ndarray:
    """Of the contact ``rows``, the one of least ``key`` per contact node: the rows of one
    node against neighbouring segments of the other rod's curve coincide where the contact
    point crosses their joint (both active, a singular KKT matrix)."""
    best: dict[tuple[str, int], tuple[float, int]] = {}
    for node, k, v in zip(_node_of(nlp, rows), np.asarray(rows).tolist(),
                          np.asarray(key).tolist(), strict=True):
        if node not in best or v < best[node][0]:
            best[node] = (v, k)
    return np.array(sorted(k for _, k in best.values()), dtype=np.int64)


def contact_nodes(nlp: Any, rows: np.ndarray) -> set[tuple[str, int]]:
    """The nodes in contact of a row set: ``("A", i)`` for a row of A's node ``i`` against a
    segment of B, ``("B", i)`` the other way."""
    return set(_node_of(nlp, rows[rows >= nlp.i_contact]))


def secant_start(older: dict[str, Any] | None, newer: dict[str, Any], ratio: float
                 ) -> tuple[np.ndarray, np.ndarray]:
    """The primal and the multipliers moved along the last step (``newer`` alone when
    ``older`` is on another problem)."""
    x, lam = np.asarray(newer["x"], dtype=float), np.asarray(newer["lam_g"], dtype=float)
    if older is None or older["pairs"] != newer["pairs"] or len(older["x"]) != len(x):
        return x.copy(), lam.copy()
    return (x + ratio * (x - np.asarray(older["x"])),
            lam + ratio * (lam - np.asarray(older["lam_g"])))


def _kkt(hess: Any, jac: Any) -> Any:
    """The sparse KKT matrix ``[[H, J_S^T], [J_S, 0]]`` (SciPy: ``hess`` symmetric, ``jac``
    the rows S of the Jacobian), CSC."""
    return sparse.bmat([[hess, jac.T], [jac, None]], format="csc")


def _negative_parity(lu: Any) -> int:
    """``0`` or ``1``: the parity of the number of negative eigenvalues of the factorised
    symmetric matrix, from the sign of its determinant (``Pr A Pc = L U``, ``L`` with a
    unit diagonal)."""
    sign = np.prod(np.sign(lu.U.diagonal()))
    for perm in (lu.perm_r, lu.perm_c):
        sign *= _permutation_sign(perm)
    return 0 if sign > 0 else 1


def _permutation_sign(perm: np.ndarray) -> int:
    """``+1`` or ``-1``: the sign of a permutation (by its cycles)."""
    seen = np.zeros(len(perm), dtype=bool)
    sign = 1
    for k in range(len(perm)):
        if not seen[k]:
            n, j = 0, k
            while not seen[j]:
                seen[j] = True
                j = perm[j]
                n += 1
            if n % 2 == 0:
                sign = -sign
    return sign


def correct(nlp: Any, state: dict[str, Any], p: list[float], rows: np.ndarray,
            start: tuple[np.ndarray, np.ndarray], rounds: int = ROUNDS
            ) -> tuple[dict[str, Any] | None, str, int]:
    """Newton's method on the KKT system of the active ``rows`` at the parameters ``p``
    from ``start`` (primal, multipliers of all rows); ``(state, why, steps)`` with
    ``state`` ``None`` when a check failed (``why`` names it). Up to ``rounds`` times a
    converged point whose rows of the same contact nodes disagree with their signs (a row
    pulling, a row of another segment overlapping: the contact point slides onto the next
    segment) is solved again with those rows dropped and added; a node that would enter or
    leave the contact refuses."""
    fns = evaluators(nlp)
    bounds = nlp.bounds(None)
    x, lam = start[0].copy(), np.zeros(nlp.n_g)
    lam[rows] = start[1][rows]
    nodes, steps = contact_nodes(nlp, rows), 0
    for _ in range(rounds + 1):
        out = _newton(fns, nlp, p, rows, x, lam, bounds[2])
        steps += out["steps"]
        if out["why"]:
            return None, out["why"], steps
        x, lam, g = out["x"], out["lam"], out["g"]
        contact = rows[rows >= nlp.i_contact]
        pulling = contact[lam[contact] >= 0.0]
        inactive = np.setdiff1d(np.arange(nlp.i_contact, nlp.n_g), contact)
        closing = inactive[g[inactive] < -GAP_TOL]
        if not pulling.size and not closing.size:
            why = _refusal(out["lu"], x, rows, bounds)
            if why:
                return None, why, steps
            return {"x": x, "lam_x": np.zeros(nlp.n_x), "lam_g": lam, "g": g,
                    "pairs": state["pairs"], "smooth": state.get("smooth", True),
                    "sol": nlp.unpack(x), "f": out["f"]}, "", steps
        kept = np.union1d(np.setdiff1d(contact, pulling), closing)
        new = np.concatenate([rows[rows < nlp.i_contact], one_per_node(nlp, kept, g[kept])])
        if contact_nodes(nlp, new) != nodes:
            k = int((pulling if pulling.size else closing)[0])
            return None, (f"the contact set changes (row {k - nlp.i_contact}: force "
                          f"{-lam[k]:.2e}, gap {g[k]:.2e})"), steps
        lam[np.setdiff1d(rows, new)] = 0.0
        rows = new
    return None, f"the active rows did not settle in {rounds} rounds", steps


class _Evaluators:
    """IPOPT's functions of one problem (``grad_f``, ``jac_g``, ``hess_lag`` of
    :meth:`~.nlp_model.ElasticNLP.functions`) wrapped to return the sparse matrices'
    nonzeros as dense vectors, with their patterns kept for SciPy (CasADi's ``DM.sparse()``
    took 40 ms per Jacobian)."""

    def __init__(self, fns: dict[str, Any], n_x: int, n_p: int, n_g: int) -> None:
        x, p = ca.MX.sym("x", n_x), ca.MX.sym("p", n_p)
        lam = ca.MX.sym("lam_g", n_g)
        f, gf = fns["grad_f"](x, p)
        g, jac = fns["jac_g"](x, p)
        hess = fns["hess_lag"](x, p, 1.0, lam)
        self.first = ca.Function("newton_first", [x, p], [f, gf, g, jac.nz[:]])
        self.second = ca.Function("newton_second", [x, p, lam], [hess.nz[:]])
        self.jac_pattern = _pattern(jac.sparsity())
        self.hess_pattern = _pattern(hess.sparsity())

    def residual_parts(self, x: np.ndarray, p: list[float]) -> tuple:
        """``f``, ``grad f``, ``g`` and the Jacobian (SciPy CSR) at ``x``."""
        f, gf, g, jnz = self.first(x, p)
        return (float(f), np.asarray(gf).ravel(), np.asarray(g).ravel(),
                _matrix(self.jac_pattern, jnz).tocsr())

    def hessian_upper(self, x: np.ndarray, p: list[float], lam: np.ndarray) -> Any:
        """The upper triangle of the Hessian of the Lagrangian (SciPy CSC, fixed pattern)."""
        return _matrix(self.hess_pattern, self.second(x, p, lam))

    def hessian(self, x: np.ndarray, p: list[float], lam: np.ndarray) -> Any:
        """The Hessian of the Lagrangian, symmetric (SciPy CSC)."""
        h = self.hessian_upper(x, p, lam)
        return h + sparse.triu(h, 1).T


class _KKT:
    """The KKT matrix :func:`_kkt` of one row set assembled by index from the nonzeros of
    the Hessian's upper triangle and of ``J_S`` (the pattern found once, by SciPy, from
    the entries' positions; SciPy's symmetrisation and ``bmat`` took ~11 ms per step)."""

    def __init__(self, h_upper: Any, jac: Any) -> None:
        nh, nj = h_upper.nnz, jac.nnz
        hc, jc = h_upper.copy(), jac.copy()
        hc.data = np.arange(1.0, nh + 1.0)
        jc.data = np.arange(nh + 1.0, nh + nj + 1.0)
        k = _kkt(hc + sparse.triu(hc, 1).T, jc)
        n_diag = int(np.count_nonzero(hc.diagonal()))
        if k.nnz != 2 * nh - n_diag + 2 * nj:  # an entry of two sources: not a pattern
            raise ValueError("KKT pattern: overlapping entries")
        self.sizes = (nh, nj)
        self.indices, self.indptr, self.shape = k.indices, k.indptr, k.shape
        self.src = k.data.astype(np.int64) - 1

    def fits(self, h_upper: Any, jac: Any) -> bool:
        """Whether the matrices have the pattern's sizes (the same problem and rows)."""
        return self.sizes == (h_upper.nnz, jac.nnz)

    def __call__(self, h_upper: Any, jac: Any) -> Any:
        vals = np.concatenate([h_upper.data, jac.data])
        out = sparse.csc_matrix((vals[self.src], self.indices.copy(), self.indptr.copy()),
                                shape=self.shape)
        # as SciPy's sums did: the pair energy's Hessian is exactly 0 on pairs without
        # overlap, and SuperLU's ordering of the explicit zeros cost 3.6x the factorisation
        out.eliminate_zeros()
        return out


_TEMPLATES: dict[tuple[int, bytes], tuple[Any, _KKT]] = {}


def _kkt_template(fns: Any, rows: np.ndarray, h_upper: Any, jac: Any) -> _KKT:
    """The :class:`_KKT` pattern of a problem's evaluators and a row set, found once (the
    patterns of ``H`` and ``J_S`` are fixed by the two: the same template at every load of
    a curve whose active set does not change; it took 19 ms per Newton call; the last 16)."""
    key = (id(fns), np.asarray(rows, dtype=np.int64).tobytes())
    hit = _TEMPLATES.get(key)
    if hit is not None and hit[0] is fns and hit[1].fits(h_upper, jac):
        return hit[1]
    if len(_TEMPLATES) >= 16:
        _TEMPLATES.pop(next(iter(_TEMPLATES)))
    _TEMPLATES[key] = (fns, _KKT(h_upper, jac))
    return _TEMPLATES[key][1]


def _pattern(sp: Any) -> tuple:
    return (np.asarray(sp.row(), dtype=np.int32), np.asarray(sp.colind(), dtype=np.int32),
            (sp.size1(), sp.size2()))


def _matrix(pattern: tuple, nz: Any) -> Any:
    row, colind, shape = pattern
    return sparse.csc_matrix((np.asarray(nz).ravel(), row, colind), shape=shape)


_EVALUATORS: dict[int, tuple[Any, _Evaluators]] = {}


def evaluators(nlp: Any) -> _Evaluators:
    """The :class:`_Evaluators` of a problem (built once per problem; the last 8)."""
    key = id(nlp)
    if key not in _EVALUATORS or _EVALUATORS[key][0] is not nlp:
        if len(_EVALUATORS) >= 8:
            _EVALUATORS.pop(next(iter(_EVALUATORS)))
        _EVALUATORS[key] = (nlp, _Evaluators(nlp.functions(), nlp.n_x,
                                             int(nlp.p_sym.numel()), nlp.n_g))
    return _EVALUATORS[key][1]


def _residual(fns: _Evaluators, p: list[float], rows: np.ndarray, x: np.ndarray,
              lam: np.ndarray, lbg: np.ndarray) -> dict[str, Any]:
    """The KKT residual of ``rows`` at ``(x, lam)``: its parts and infinity norm."""
    f, gf, g, jac = fns.residual_parts(x, p)
    jac = jac[rows]
    stat = gf + jac.T @ lam[rows]
    prim = g[rows] - lbg[rows]
    res = max(float(np.max(np.abs(stat))), float(np.max(np.abs(prim), initial=0.0)))
    return {"f": f, "g": g, "jac": jac, "r": np.concatenate([stat, prim]), "res": res}


def _newton(fns: _Evaluators, nlp: Any, p: list[float], rows: np.ndarray, x: np.ndarray,
            lam: np.ndarray, lbg: np.ndarray) -> dict[str, Any]:
    """Newton steps on the KKT system of ``rows`` from ``(x, lam)`` (copied), each full
    or halved (up to ``BACKTRACK`` times) until the residual falls by ``1 - alpha / 10``."""
    x, lam = x.copy(), lam.copy()
    out: dict[str, Any] = {"why": "", "history": []}
    now, last, lu, kkt = _residual(fns, p, rows, x, lam, lbg), np.inf, None, None
    for step in range(MAX_STEPS + 1):
        res = now["res"]
        out.update(steps=step, residual=res)
        out["history"].append(res)
        if not np.isfinite(res):
            return {**out, "why": "a non-finite KKT residual"}
        if res <= NEWTON_TOL and lu is not None:
            # the factors of the last step's matrix stand for the converged one's inertia
            return {**out, "x": x, "lam": lam, "g": now["g"], "f": now["f"], "lu": lu}
        h = fns.hessian_upper(x, p, lam)
        if kkt is None or not kkt.fits(h, now["jac"]):
            kkt = _kkt_template(fns, rows, h, now["jac"])
        try:
            lu = splu(kkt(h, now["jac"]))
        except RuntimeError as exc:  # SuperLU: an exactly singular KKT matrix
            return {**out, "why": f"a singular KKT matrix ({exc})"}
        if res <= NEWTON_TOL:
            return {**out, "x": x, "lam": lam, "g": now["g"], "f": now["f"], "lu": lu}
        if step == MAX_STEPS or (step >= SLOW_AFTER and res > 0.5 * last):
            break
        last = res
        d = lu.solve(-now["r"])
        for alpha in 0.5 ** np.arange(BACKTRACK + 1):
            xt, lt = x + alpha * d[:nlp.n_x], lam.copy()
            lt[rows] += alpha * d[nlp.n_x:]
            trial = _residual(fns, p, rows, xt, lt, lbg)
            if trial["res"] <= (1.0 - 0.1 * alpha) * res:
                break
        x, lam, now = xt, lt, trial
    return {**out, "why": f"KKT residual {out['residual']:.2e} after {out['steps']} Newton "
                          "steps (not converging)"}


def _refusal(lu: Any, x: np.ndarray, rows: np.ndarray, bounds: tuple) -> str:
    """The failed bound or second-order check of a converged Newton state ('' if none)."""
    if np.any(x < bounds[0]) or np.any(x > bounds[1]):
        return "a primal bound is violated"
    if _negative_parity(lu) != rows.size % 2:
        return ("the KKT matrix's determinant has the wrong sign for a strict minimum on "
                f"the active set ({rows.size} rows): an eigenvalue crossed zero")
    return ""
