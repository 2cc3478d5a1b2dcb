"""Derivatives of NLP rows that are sums of *vector-valued* local terms, assembled term by
term (the vector form of :mod:`claspopt.numerics.rowwise`).

A :class:`VectorFamily` is ``fun(a, p) -> v`` (``k_out`` outputs) with ``idx`` an
``(n, k)`` array of decision-vector positions and ``rows`` an ``(n, k_out)`` array: output
``o`` of evaluation ``e`` adds to row ``rows[e, o]`` of ``g`` (``-1``: to no row). The rows
taken by families are the sums of their terms and have no other part. Per family, one
evaluation's Jacobian ``dv/da`` and the Hessian of ``w . v`` (``w``: the multipliers of its
rows) are derived once symbolically; the family's evaluations are ``map`` calls of these
small functions, scattered into the global sparse matrices by constant matrices
(:func:`claspopt.numerics.rowwise.scatter_mx`). With the scalar families of ``rowwise`` a
term with nine outputs (a vertex's bending force on its three nodes) needs nine Hessians of
nine functions that share most of their work: 14 million instructions per Hessian
evaluation for the sliding clasp at mesh 0.1 (here: one Hessian per term).

The other rows and ``f`` are differentiated by CasADi (SX).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..numerics.rowwise import scatter_hessian, scatter_mx

__all__ = ["VectorFamily", "summed_rows", "derivative_functions"]


@dataclass(frozen=True)
class VectorFamily:
    """Terms ``g[rows[e, o]] += fun(x[idx[e]], p)[o]`` (module docstring)."""

    fun: ca.Function
    idx: np.ndarray
    rows: np.ndarray

    def __post_init__(self) -> None:
        idx = np.asarray(self.idx, dtype=np.int64).reshape(-1, self.fun.size1_in(0))
        rows = np.asarray(self.rows, dtype=np.int64).reshape(-1, self.fun.size1_out(0))
        if idx.shape[0] != rows.shape[0]:
            raise ValueError(f"idx, rows: {idx.shape[0]} evaluations against {rows.shape[0]}")
        object.__setattr__(self, "idx", idx)
        object.__setattr__(self, "rows", rows)

    @property
    def n(self) -> int:
        """Number of evaluations."""
        return int(self.idx.shape[0])

    def values(self, x: ca.SX | ca.MX, p: ca.SX | ca.MX) -> ca.SX | ca.MX:
        """The ``k_out x n`` matrix of the terms."""
        k = self.idx.shape[1]
        return self.fun.map(self.n)(ca.reshape(x[self.idx.ravel().tolist()], k, self.n), p)


def summed_rows(x: ca.SX, p: ca.SX, families: Sequence[VectorFamily], first: int,
                n_rows: int) -> ca.SX:
    """Rows ``first .. first + n_rows - 1`` as the sums of the families' terms."""
    total = ca.SX(n_rows, 1)
    for fam in families:
        if not fam.n:
            continue
        vals = ca.vec(fam.values(x, p))
        r = fam.rows.ravel()  # vec of the k_out x n values: e * k_out + o
        keep = np.nonzero((r >= first) & (r < first + n_rows))[0]
        S = ca.DM(ca.Sparsity.triplet(n_rows, int(vals.numel()), (r[keep] - first).tolist(),
                                      keep.tolist()), 1.0)
        total = total + ca.mtimes(S, vals)
    return total


def _one(fam: VectorFamily) -> tuple[ca.Function, ca.Function, np.ndarray, np.ndarray]:
    k, k_out = fam.idx.shape[1], fam.rows.shape[1]
    a = ca.SX.sym("a", k)
    p = ca.SX.sym("p", fam.fun.sparsity_in(1))
    w = ca.SX.sym("w", k_out)
    v = fam.fun(a, p)
    jac = ca.vec(ca.jacobian(v, a))  # column-major: c * k_out + o
    hess = ca.hessian(ca.dot(w, v), a)[0]
    ti, tj = np.triu_indices(k)
    tri = ca.vertcat(*[hess[i, j] for i, j in zip(ti, tj, strict=True)])
    return (ca.Function("vec_jac", [a, p], [jac]), ca.Function("vec_hess", [a, p, w], [tri]),
            ti, tj)


def _family_hessian(fam: VectorFamily, X: ca.MX, Pm: ca.MX, W: ca.MX, nx: int) -> ca.MX:
    """The Hessians of ``w_e . v_e`` (``W``: k_out x n weights) summed into the upper
    triangle of the ``nx x nx`` matrix."""
    _, fh, ti, tj = _one(fam)
    return scatter_hessian(fam.idx, fam.n, fh, ti, tj, X, Pm, W, nx)


def derivative_functions(x: ca.SX, p: ca.SX, f: ca.SX, g: ca.SX,
                         families: Sequence[VectorFamily],
                         objective: Sequence[VectorFamily] = (), f_rest: ca.SX | None = None
                         ) -> dict[str, ca.Function]:
    """``{"jac_g": ..., "hess_lag": ...}`` for ``nlpsol`` (CasADi's signatures
    ``(x, p) -> (g, jac_g_x)`` and ``(x, p, lam_f, lam_g) -> triu_hess_gamma_x_x``).
    ``objective``: scalar families whose terms sum with ``f_rest`` to ``f`` (their ``rows``
    unused; Hessians weighted by ``lam_f``)."""
    if objective and f_rest is None:
        raise ValueError("f_rest: required with objective families (f without their terms)")
    nx, n_g = int(x.numel()), int(g.numel())
    fams = [fam for fam in families if fam.n]
    taken = np.zeros(n_g, dtype=bool)
    for fam in fams:
        taken[fam.rows[fam.rows >= 0]] = True
    plain = np.nonzero(~taken)[0]
    g_plain = g[plain.tolist()]
    lam_f_s, lam_plain = ca.SX.sym("lam_f"), ca.SX.sym("lam_plain", plain.size)
    plain_hess = ca.Function("plain_hess", [x, p, lam_f_s, lam_plain],
                             [ca.triu(ca.hessian(lam_f_s * (f if f_rest is None else f_rest)
                                                 + ca.dot(lam_plain, g_plain), x)[0])])
    plain_jac = ca.Function("plain_jac", [x, p], [ca.jacobian(g_plain, x), g])
    X, Pm = ca.MX.sym("x", nx), ca.MX.sym("p", p.sparsity())
    LF, LG = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", n_g)
    hess = plain_hess(X, Pm, LF, LG[plain.tolist()])
    jac_plain, g_all = plain_jac(X, Pm)
    put = ca.DM(ca.Sparsity.triplet(n_g, plain.size, plain.tolist(), list(range(plain.size))),
                1.0)
    jac = ca.mtimes(put, jac_plain)
    LGz = ca.vertcat(LG, 0.0)  # row -1: weight 0
    for fam in (ob for ob in objective if ob.n):
        hess = hess + _family_hessian(fam, X, Pm, ca.repmat(LF, 1, fam.n), nx)
    for fam in fams:
        fj = _one(fam)[0]
        k, k_out = fam.idx.shape[1], fam.rows.shape[1]
        args = ca.reshape(X[fam.idx.ravel().tolist()], k, fam.n)
        rows = np.where(fam.rows >= 0, fam.rows, n_g)
        W = ca.reshape(LGz[rows.ravel().tolist()], k_out, fam.n)
        hess = hess + _family_hessian(fam, X, Pm, W, nx)
        jv = ca.vec(fj.map(fam.n)(args, Pm))
        e, cc, o = np.meshgrid(np.arange(fam.n), np.arange(k), np.arange(k_out), indexing="ij")
        src = (e * k * k_out + cc * k_out + o).ravel()
        row = fam.rows[e.ravel(), o.ravel()]
        keep = row >= 0
        jac = jac + scatter_mx(jv, row[keep], fam.idx[e.ravel(), cc.ravel()][keep],
                                (n_g, nx), src=src[keep])
    return {"jac_g": ca.Function("jac_g", [X, Pm], [g_all, jac], ["x", "p"],
                                 ["g", "jac_g_x"]),
            "hess_lag": ca.Function("hess_lag", [X, Pm, LF, LG], [hess],
                                    ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])}
