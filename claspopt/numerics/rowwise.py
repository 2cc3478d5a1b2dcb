"""Derivatives of NLPs with many identical constraint rows, assembled row by row.

Contact problems have thousands of rows of one shape: ``row(x[idx_k], p)`` for a small
index tuple ``idx_k`` (a node and the two ends of a segment, say). CasADi's automatic Hessian
of the Lagrangian differentiates the whole SX graph and colours its sparsity; for the elastic
clasp's 1,700 node-to-segment rows that took 6-12 s per built problem, more than the solves
it served (profile in the README, issue 12). Here each row family's gradient and Hessian are
derived once, symbolically, for one row; the family's rows are then ``map`` calls of those
small functions, and the contributions are scattered into the global sparse matrices by a
constant 0/1 matrix (duplicates summed). The NLP is otherwise unchanged: the same ``f`` and
``g``, with ``jac_g`` and ``hess_lag`` passed to ``nlpsol`` as its options of those names.

A :class:`RowFamily` is ``fun(a[k], p) -> scalar`` with ``idx`` an ``(n, k)`` integer array of
decision-vector positions: row ``m`` is ``fun(x[idx[m]], p)``. The NLP's constraints must be
``vertcat(g_plain, family_0 rows, family_1 rows, ...)`` in that order (what :func:`rows`
returns). Exactness is tested against CasADi's own derivatives (tests/unit/test_rowwise.py).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np

__all__ = ["RowFamily", "rows", "derivative_functions"]


@dataclass(frozen=True)
class RowFamily:
    """Rows ``fun(x[idx[m]], p)``, ``m = 0 .. n - 1`` (``fun``: SX function of ``(a, p)``
    with ``a`` of length ``idx.shape[1]`` and a scalar output)."""

    fun: ca.Function
    idx: np.ndarray

    def __post_init__(self) -> None:
        idx = np.asarray(self.idx, dtype=np.int64)
        if idx.ndim != 2 or idx.shape[1] != self.fun.size1_in(0):
            raise ValueError(f"idx: expected shape (n, {self.fun.size1_in(0)}), got "
                             f"{idx.shape}")
        object.__setattr__(self, "idx", idx)

    @property
    def n(self) -> int:
        """Number of rows."""
        return int(self.idx.shape[0])

    def arguments(self, x: ca.SX) -> ca.SX:
        """The ``k x n`` matrix of the rows' arguments."""
        k = self.idx.shape[1]
        return ca.reshape(x[self.idx.ravel().tolist()], k, self.n)


def rows(x: ca.SX, p: ca.SX, families: Sequence[RowFamily]) -> list[ca.SX]:
    """The rows of each family as column vectors (the ``map`` of its function)."""
    out = []
    for fam in families:
        if fam.n:
            out.append(ca.transpose(fam.fun.map(fam.n)(fam.arguments(x), p)))
    return out


def _scatter(values: ca.SX, r: np.ndarray, c: np.ndarray, shape: tuple[int, int],
             weight: np.ndarray | None = None) -> ca.SX:
    """The sparse matrix with ``weight[i] * values[i]`` added at ``(r[i], c[i])``
    (duplicates summed; weight 1 by default)."""
    key = c.astype(np.int64) * shape[0] + r.astype(np.int64)  # column-major = CCS order
    uniq, slot = np.unique(key, return_inverse=True)
    sp = ca.Sparsity.triplet(shape[0], shape[1], (uniq % shape[0]).tolist(),
                             (uniq // shape[0]).tolist())
    w = np.ones(len(slot)) if weight is None else np.asarray(weight, dtype=float)
    add = ca.DM(ca.Sparsity.triplet(len(uniq), len(slot), slot.tolist(),
                                    list(range(len(slot)))), w)
    return ca.SX(sp, ca.mtimes(add, values))


def _one_row(fam: RowFamily) -> tuple[ca.Function, ca.Function, np.ndarray, np.ndarray]:
    """Gradient and upper-triangle Hessian functions of one row (weighted by its multiplier
    for the Hessian), and the triangle's index pairs."""
    k = fam.idx.shape[1]
    a = ca.SX.sym("a", k)
    p = ca.SX.sym("p", fam.fun.sparsity_in(1))
    lam = ca.SX.sym("lam")
    val = fam.fun(a, p)
    grad = ca.gradient(val, a)
    hess = ca.hessian(val, a)[0]
    ti, tj = np.triu_indices(k)
    tri = ca.vertcat(*[hess[i, j] for i, j in zip(ti, tj, strict=True)])
    return (ca.Function("row_grad", [a, p], [grad]),
            ca.Function("row_hess", [a, p, lam], [lam * tri]), ti, tj)


def derivative_functions(x: ca.SX, p: ca.SX, f: ca.SX, g_plain: ca.SX,
                         families: Sequence[RowFamily]) -> dict[str, ca.Function]:
    """``{"jac_g": ..., "hess_lag": ...}`` for ``nlpsol`` of ``f`` subject to
    ``g = vertcat(g_plain, rows(x, p, families))``, in CasADi's signatures
    (``(x, p) -> (g, jac_g_x)`` and ``(x, p, lam_f, lam_g) -> triu_hess_gamma_x_x``)."""
    nx, n_plain = int(x.numel()), int(g_plain.numel())
    fams = [fam for fam in families if fam.n]
    n_g = n_plain + sum(fam.n for fam in fams)
    lam_f, lam_g = ca.SX.sym("lam_f"), ca.SX.sym("lam_g", n_g)
    hess = ca.triu(ca.hessian(lam_f * f + ca.dot(lam_g[:n_plain], g_plain), x)[0])
    jac_blocks = [ca.jacobian(g_plain, x)]
    start = n_plain
    for fam in fams:
        grad, tri, ti, tj = _one_row(fam)
        args = fam.arguments(x)
        lam = ca.transpose(lam_g[start:start + fam.n])
        vals = ca.vec(tri.map(fam.n)(args, p, lam))  # row m's triangle at m*len(ti) ...
        r, c = fam.idx[:, ti], fam.idx[:, tj]
        # a local off-diagonal pair on one variable (a repeated index) is both (i, j) and
        # (j, i) of the local Hessian on the global diagonal: it counts twice there
        twice = np.where((r == c) & (ti != tj)[None, :], 2.0, 1.0)
        hess = hess + _scatter(vals, np.minimum(r, c).ravel(), np.maximum(r, c).ravel(),
                               (nx, nx), twice.ravel())
        k = fam.idx.shape[1]
        gvals = ca.vec(grad.map(fam.n)(args, p))
        rows_of = np.repeat(np.arange(fam.n), k)
        jac_blocks.append(_scatter(gvals, rows_of, fam.idx.ravel(), (fam.n, nx)))
        start += fam.n
    g = ca.vertcat(g_plain, *rows(x, p, fams))
    return {"jac_g": ca.Function("jac_g", [x, p], [g, ca.vertcat(*jac_blocks)],
                                 ["x", "p"], ["g", "jac_g_x"]),
            "hess_lag": ca.Function("hess_lag", [x, p, lam_f, lam_g], [hess],
                                    ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])}
