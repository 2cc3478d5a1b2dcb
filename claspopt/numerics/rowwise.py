"""Derivatives of NLPs with many identical constraint rows, assembled row by row.

Contact problems have thousands of rows of one shape: ``row(x[idx_k], p)`` for a small
index tuple ``idx_k`` (a node and the two ends of a segment, say). CasADi's automatic Hessian
of the Lagrangian differentiates the whole SX graph and colours its sparsity; for the elastic
clasp's 1,700 node-to-segment rows that took 6-12 s per built problem, more than the solves
it served (profile in the README, issue 12), and the coloured Hessian of the rows left to it
cost 3.8 million instructions per evaluation where the rows' own Hessians, assembled, cost
1.7 million (issue 13). Here each row family's gradient and Hessian are
derived once, symbolically, for one row; the family's rows are then ``map`` calls of those
small functions, and the contributions are scattered into the global sparse matrices by a
constant 0/1 matrix (duplicates summed). The NLP is otherwise unchanged: the same ``f`` and
``g``, with ``jac_g`` and ``hess_lag`` passed to ``nlpsol`` as its options of those names.

A :class:`RowFamily` is ``fun(a[k], p) -> scalar`` with ``idx`` an ``(n, k)`` integer array of
decision-vector positions and ``positions`` the rows of ``g`` it adds to: row ``positions[m]``
of ``g`` gets ``fun(x[idx[of[m]]], p)`` (``of`` the identity by default). ``of`` lets many rows
share one evaluation (a term of a segment that every row against that segment contains: its
Hessian is evaluated once, weighted by the sum of those rows' multipliers), and several
families may add to one row (a row is the sum of its families' terms and has no other part).
:func:`rows` gives those expressions, so that ``g`` is built from the very functions that are
differentiated. The other rows of ``g`` are differentiated by CasADi. Exactness is tested
against CasADi's own derivatives (tests/unit/test_rowwise.py).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np

__all__ = ["RowFamily", "rows", "derivative_functions", "objective_gradient", "scatter_mx",
           "scatter_hessian"]


@dataclass(frozen=True)
class RowFamily:
    """Terms ``g[positions[m]] += fun(x[idx[of[m]]], p)``, ``m = 0 .. len(positions) - 1``
    (``fun``: SX function of ``(a, p)`` with ``a`` of length ``idx.shape[1]`` and a scalar
    output; ``of``: which of the ``idx.shape[0]`` evaluations a row takes, default
    ``m``)."""

    fun: ca.Function
    idx: np.ndarray
    positions: np.ndarray
    of: np.ndarray | None = None

    def __post_init__(self) -> None:
        idx = np.asarray(self.idx, dtype=np.int64)
        pos = np.asarray(self.positions, dtype=np.int64).ravel()
        if idx.ndim != 2 or idx.shape[1] != self.fun.size1_in(0):
            raise ValueError(f"idx: expected shape (n, {self.fun.size1_in(0)}), got "
                             f"{idx.shape}")
        of = np.arange(idx.shape[0]) if self.of is None else np.asarray(self.of,
                                                                          dtype=np.int64)
        if of.shape != pos.shape or (of.size and (of.min() < 0 or of.max() >= idx.shape[0])):
            raise ValueError(f"positions/of: expected {pos.size} rows taking evaluations in "
                             f"[0, {idx.shape[0]}), got of of shape {of.shape}")
        if self.of is None and pos.shape != (idx.shape[0],):
            raise ValueError(f"positions: expected {idx.shape[0]} rows, got {pos.shape}")
        object.__setattr__(self, "idx", idx)
        object.__setattr__(self, "positions", pos)
        object.__setattr__(self, "of", of)

    @property
    def n(self) -> int:
        """Number of evaluations."""
        return int(self.idx.shape[0])

    @property
    def shared(self) -> bool:
        """Whether rows share evaluations (``of`` is not the identity)."""
        return not np.array_equal(self.of, np.arange(self.n))

    def arguments(self, x: ca.SX) -> ca.SX:
        """The ``k x n`` matrix of the evaluations' arguments."""
        k = self.idx.shape[1]
        return ca.reshape(x[self.idx.ravel().tolist()], k, self.n)


def rows(x: ca.SX, p: ca.SX, families: Sequence[RowFamily]) -> list[ca.SX]:
    """The terms of each family, one per row of its ``positions``, as column vectors (the
    ``map`` of its function)."""
    out = []
    for fam in families:
        if fam.n:
            vals = ca.transpose(fam.fun.map(fam.n)(fam.arguments(x), p))
            out.append(ca.vec(vals[fam.of.tolist()]) if fam.shared else vals)
    return out


#: :func:`_one_row`'s functions by the identity of the row function they differentiate
#: (the row function is kept in the value, so that its ``id`` is not reused while cached)
_ONE_ROW: dict[int, tuple[ca.Function, tuple]] = {}
_ONE_ROW_MAX = 256


def _one_row(fam: RowFamily) -> tuple[ca.Function, ca.Function, np.ndarray, np.ndarray]:
    """Gradient and upper-triangle Hessian functions of one row (weighted by its multiplier
    for the Hessian), and the triangle's index pairs. Cached on the row function's identity:
    a family's derivatives depend on its ``fun`` alone (not on ``idx`` or ``positions``), and
    the callers build their row functions once per process, so every problem after the
    first reuses them (the elastic clasp's curve derived the same few rows again for each
    of its problems: 75 derivations, 0.9 s CPU)."""
    hit = _ONE_ROW.get(id(fam.fun))
    if hit is not None and hit[0] is fam.fun:
        return hit[1]
    if len(_ONE_ROW) >= _ONE_ROW_MAX:
        _ONE_ROW.pop(next(iter(_ONE_ROW)))
    out = _derive_one_row(fam.fun)
    _ONE_ROW[id(fam.fun)] = (fam.fun, out)
    return out


def _derive_one_row(fun: ca.Function) -> tuple[ca.Function, ca.Function, np.ndarray,
                                               np.ndarray]:
    """:func:`_one_row` without the cache."""
    k = fun.size1_in(0)
    a = ca.SX.sym("a", k)
    p = ca.SX.sym("p", fun.sparsity_in(1))
    lam = ca.SX.sym("lam")
    val = fun(a, p)
    grad = ca.gradient(val, a)
    hess = ca.hessian(val, a)[0]
    ti, tj = np.triu_indices(k)
    ti.flags.writeable = tj.flags.writeable = False  # shared by every caller of the cache
    tri = ca.vertcat(*[hess[i, j] for i, j in zip(ti, tj, strict=True)])
    return (ca.Function("row_grad", [a, p], [grad]),
            ca.Function("row_hess", [a, p, lam], [lam * tri]), ti, tj)


def scatter_mx(values: ca.MX, r: np.ndarray, c: np.ndarray, shape: tuple[int, int],
               weight: np.ndarray | None = None, src: np.ndarray | None = None) -> ca.MX:
    """The sparse matrix with ``weight[i] * values[src[i]]`` added at ``(r[i], c[i])``
    (duplicates summed; weight 1 and ``src[i] = i`` by default): one constant sparse
    product."""
    key = c.astype(np.int64) * shape[0] + r.astype(np.int64)  # column-major = CCS order
    uniq, slot = np.unique(key, return_inverse=True)
    sp = ca.Sparsity.triplet(shape[0], shape[1], (uniq % shape[0]).tolist(),
                             (uniq // shape[0]).tolist())
    w = np.ones(len(slot)) if weight is None else np.asarray(weight, dtype=float)
    src = np.arange(len(slot)) if src is None else np.asarray(src, dtype=np.int64)
    n_val = int(values.numel())
    # (slot, src) pairs may repeat: sum their weights first (entries in column-major order,
    # the order of the DM's nonzeros)
    pair, at = np.unique(src * len(uniq) + slot.astype(np.int64), return_inverse=True)
    wsum = np.zeros(len(pair))
    np.add.at(wsum, at, w)
    add = ca.DM(ca.Sparsity.triplet(len(uniq), n_val, (pair % len(uniq)).tolist(),
                                    (pair // len(uniq)).tolist()), wsum)
    return ca.MX(sp, ca.mtimes(add, values))


def scatter_hessian(idx: np.ndarray, n: int, tri: ca.Function, ti: np.ndarray,
                    tj: np.ndarray, X: ca.MX, Pm: ca.MX, weights: ca.MX, nx: int) -> ca.MX:
    """The local Hessians ``tri(args_e, p, weight_e)`` (upper-triangle entries ``(ti, tj)``
    of the variables ``idx[e]``, ``n`` evaluations) summed into the upper triangle of the
    ``nx x nx`` matrix."""
    k = idx.shape[1]
    args = ca.reshape(X[idx.ravel().tolist()], k, n)
    vals = ca.vec(tri.map(n)(args, Pm, weights))
    r, c = idx[:, ti], idx[:, tj]
    # a local off-diagonal pair on one variable (a repeated index) is both (i, j) and (j, i)
    # of the local Hessian on the global diagonal: it counts twice there
    twice = np.where((r == c) & (ti != tj)[None, :], 2.0, 1.0)
    return scatter_mx(vals, np.minimum(r, c).ravel(), np.maximum(r, c).ravel(), (nx, nx),
                      twice.ravel())


def _family_hessian(fam: RowFamily, tri: ca.Function, ti: np.ndarray, tj: np.ndarray,
                    X: ca.MX, Pm: ca.MX, weights: ca.MX, nx: int) -> ca.MX:
    """The family's Hessians (one per evaluation, times its weight) summed into the upper
    triangle of the ``nx x nx`` matrix."""
    return scatter_hessian(fam.idx, fam.n, tri, ti, tj, X, Pm, weights, nx)


def derivative_functions(x: ca.SX, p: ca.SX, f: ca.SX, g: ca.SX,
                         families: Sequence[RowFamily], objective: Sequence[RowFamily] = (),
                         f_rest: ca.SX | None = None) -> dict[str, ca.Function]:
    """``{"jac_g": ..., "hess_lag": ...}`` for ``nlpsol`` of ``f`` subject to ``g`` whose rows
    ``family.positions`` are the sums of the families' terms (:func:`rows`), in CasADi's
    signatures
    (``(x, p) -> (g, jac_g_x)`` and ``(x, p, lam_f, lam_g) -> triu_hess_gamma_x_x``).

    The other rows and ``f`` are differentiated by CasADi (SX); each family enters as a
    ``map`` node of its one-row derivative functions in an MX graph, so that nothing of size
    (rows x one row's derivative) is ever expanded symbolically. ``objective``: families of
    terms of ``f`` (their ``positions`` unused), ``f = f_rest + sum of their terms``; their
    Hessians are weighted by ``lam_f``."""
    if objective and f_rest is None:
        raise ValueError("f_rest: required with objective families (f without their terms)")
    nx, n_g = int(x.numel()), int(g.numel())
    fams = [fam for fam in families if fam.n]
    taken = np.zeros(n_g, dtype=bool)
    for fam in fams:
        taken[fam.positions] = True
    plain = np.nonzero(~taken)[0]
    g_plain = g[plain.tolist()] if plain.size else ca.SX(0, 1)
    lam_f_s, lam_plain = ca.SX.sym("lam_f"), ca.SX.sym("lam_plain", plain.size)
    plain_hess = ca.Function(
        "plain_hess", [x, p, lam_f_s, lam_plain],
        [ca.triu(ca.hessian(lam_f_s * (f if f_rest is None else f_rest)
                            + ca.dot(lam_plain, g_plain), x)[0])])
    plain_jac = ca.Function("plain_jac", [x, p], [ca.jacobian(g_plain, x), g])
    X, Pm = ca.MX.sym("x", nx), ca.MX.sym("p", p.sparsity())
    LF, LG = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", n_g)
    hess = plain_hess(X, Pm, LF, LG[plain.tolist()] if plain.size else ca.MX(0, 1))
    jac_plain, g_all = plain_jac(X, Pm)
    blocks, order = [jac_plain], [plain]
    for fam in (ob for ob in objective if ob.n):
        _, tri, ti, tj = _one_row(fam)
        hess = hess + _family_hessian(fam, tri, ti, tj, X, Pm, ca.repmat(LF, 1, fam.n), nx)
    for fam in fams:
        grad, tri, ti, tj = _one_row(fam)
        k, n_rows = fam.idx.shape[1], len(fam.positions)
        args = ca.reshape(X[fam.idx.ravel().tolist()], k, fam.n)
        lam = LG[fam.positions.tolist()]
        if fam.shared:  # an evaluation's weight: the sum of its rows' multipliers
            lam = ca.mtimes(ca.DM(ca.Sparsity.triplet(fam.n, n_rows, fam.of.tolist(),
                                                      list(range(n_rows))), 1.0), lam)
        hess = hess + _family_hessian(fam, tri, ti, tj, X, Pm, ca.transpose(lam), nx)
        gvals = ca.vec(grad.map(fam.n)(args, Pm))
        src = (fam.of[:, None] * k + np.arange(k)[None, :]).ravel()
        blocks.append(scatter_mx(gvals, np.repeat(np.arange(n_rows), k),
                                  fam.idx[fam.of].ravel(), (n_rows, nx), src=src))
        order.append(fam.positions)
    # rows of the stacked blocks back to their places in g, summed where families share a
    # row (a constant 0/1 matrix)
    stacked = np.concatenate(order)
    put = ca.DM(ca.Sparsity.triplet(n_g, len(stacked), stacked.tolist(),
                                    list(range(len(stacked)))), 1.0)
    jac = ca.mtimes(put, ca.vertcat(*blocks))
    return {"jac_g": ca.Function("jac_g", [X, Pm], [g_all, jac], ["x", "p"],
                                 ["g", "jac_g_x"]),
            "hess_lag": ca.Function("hess_lag", [X, Pm, LF, LG], [hess],
                                    ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])}


def objective_gradient(x: ca.SX, p: ca.SX, f_rest: ca.SX, objective: Sequence[RowFamily]
                       ) -> ca.Function:
    """``grad_f`` for ``nlpsol`` (``(x, p) -> (f, grad_f_x)``) of ``f = f_rest + the terms of
    the objective families`` (as in :func:`derivative_functions`): CasADi's SX gradient of
    ``f_rest`` and each family's one-row gradient mapped and scattered by a constant matrix,
    instead of the SX gradient of the whole ``f`` (where the families' terms are inlined:
    0.23 of 0.31 s per built problem at the elastic clasp's 1,934 compliant pair terms)."""
    nx = int(x.numel())
    rest = ca.Function("f_rest_grad", [x, p], [f_rest, ca.gradient(f_rest, x)])
    X, Pm = ca.MX.sym("x", nx), ca.MX.sym("p", p.sparsity())
    f, grad = rest(X, Pm)
    for fam in (ob for ob in objective if ob.n):
        g1, _, _, _ = _one_row(fam)
        k = fam.idx.shape[1]
        args = ca.reshape(X[fam.idx.ravel().tolist()], k, fam.n)
        f = f + ca.sum2(fam.fun.map(fam.n)(args, Pm))
        vals = ca.vec(g1.map(fam.n)(args, Pm))
        grad = grad + scatter_mx(vals, fam.idx.ravel(), np.zeros(vals.numel(), dtype=np.int64),
                                 (nx, 1))
    return ca.Function("grad_f", [X, Pm], [f, grad], ["x", "p"], ["f", "grad_f_x"])
