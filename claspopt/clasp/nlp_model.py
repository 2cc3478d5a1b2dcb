r"""Symbolic contact NLP of the ideal clasp (CasADi SX, exact derivatives).

Lengths are in units of D and forces in units of T_A inside this module.

Each tube is an inextensible polygon of segment length h with *lifted* variables: node positions
and segment directions, linked by equality constraints (sparse Jacobian and Hessian). The
end loads are dead loads, so the potential energy is linear in the end positions,

.. math:: \Pi = -T_A\,\mathbf d_A^\pm\cdot\mathbf r_A^{\rm end,\pm} - T_B\,\mathbf d_B^\pm\cdot
          \mathbf r_B^{\rm end,\pm},

with the strand directions fixed by the opening angles, ``d_A = (-cos θA/2, ±sin θA/2, 0)``,
``d_B = (cos θB/2, 0, ±sin θB/2)`` and ``T_B = T_A cos(θA/2)/cos(θB/2)`` (zero net load, so the
translation pin carries no force at equilibrium). Non-penetration is imposed on a list of
candidate pairs (``distance ** 2 >= 1``), one of

``node_node``
    |r_A,i − r_B,j| ≥ D between nodes (under-constrains: the polygons may overlap between nodes);
``node_segment``
    distance from every node to the segments of the other tube ≥ D (over-constrains: the chords
    of a polygon lie on the concave side of the curve, where the contact is);
``node_curve`` (planar only)
    distance from a node to sample points of the other tube's C^1 (Hermite) curve ≥ D, on the
    better-conditioned side of each chord (:mod:`claspopt.clasp.nlp_curve`).

Two variants:

``planar`` (``Layout2D``)
    the semi-inverse problem of SI Sec. 4.D: one half of each tube in its own plane (A in x-y, B
    in x-z), the other half its mirror image. Variables per tube: x, y (or z) at the nodes and
    the tangent angle φ of each segment; the mirror chords give identical distances, so one
    constraint per pair covers all four copies.
``3d`` (``Layout3D``)
    both tubes in full, nodes in R³ and unit segment tangents (``|t|² = 1``), no planarity or
    symmetry imposed. Gauge: B's middle node at the origin (translation) and A's middle node on
    the x axis (the two zero-energy modes of a tube sliding along itself).

The ``thickness`` effect adds the discrete non-self-intersection condition: the circle through
three consecutive nodes has radius ``h / (2 sin(α/2)) ≥ D/2``, i.e. the turning angle α at a node
obeys ``α ≤ 2 arcsin(h/D)`` (linear in φ for ``planar``, ``t_k·t_{k+1} ≥ cos α`` for ``3d``).

The problem is the sum of the terms of :mod:`claspopt.clasp.nlp_terms` (string, gauge, contact
and one per effect); the variables and their symbolic views are in
:mod:`claspopt.clasp.nlp_layout`. :func:`build` stacks the terms' rows in the order of the
:class:`~claspopt.terms.TermSet` and compiles the IPOPT solver.
"""


from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..numerics.ipopt import ipopt_options
from ..terms import TermSet
from .nlp_layout import Layout2D, Layout3D, Loads, Pairs, Row, max_turning
from .nlp_terms import nlp_terms

__all__ = ["Loads", "Layout2D", "Layout3D", "Pairs", "Built", "build", "max_turning",
           "nlp_terms"]


@dataclass
class Built:
    """A compiled NLP with its bounds and row bookkeeping.

    ``diagnostics`` maps a term's name to its function of x on its own rows (``contact``: the
    squared pair distances; ``thickness``: the slack to the nearer bound).
    """

    solver: ca.Function
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    rows: dict[str, slice]
    grad_lag: ca.Function
    diagnostics: dict[str, ca.Function]
    build_time_s: float = 0.0

    @property
    def contact(self) -> ca.Function:
        """Squared distances of the contact pairs as a function of x."""
        return self.diagnostics["contact"]

    @property
    def thickness(self) -> ca.Function | None:
        """Slack of the thickness rows (``None`` without the effect)."""
        return self.diagnostics.get("thickness")


def _stack(blocks: Sequence[Row]) -> tuple[ca.SX, np.ndarray, np.ndarray, dict[str, slice]]:
    """The rows of all blocks in order, their bounds and each block's slice."""
    g, lb, ub, rows = [], [], [], {}
    start = 0
    for name, expr, lo, hi in blocks:
        n = int(expr.numel())
        g.append(expr)
        lb.append(np.broadcast_to(lo, n))
        ub.append(np.broadcast_to(hi, n))
        rows[name] = slice(start, start + n)
        start += n
    return ca.vertcat(*g), np.concatenate(lb), np.concatenate(ub), rows


def _variable_bounds(layout: Layout2D | Layout3D, coords: Sequence[slice], fixed: Sequence[int],
                     centre: np.ndarray | None, trust: float) -> tuple[np.ndarray, np.ndarray]:
    """Bounds on x: the ``fixed`` variables at 0, node coordinates within ``centre ± trust``."""
    lbx, ubx = np.full(layout.nx, -np.inf), np.full(layout.nx, np.inf)
    lbx[fixed] = ubx[fixed] = 0.0
    if centre is not None and np.isfinite(trust):
        for sl in coords:
            lo, hi = centre[sl] - trust, centre[sl] + trust
            is_fixed = lbx[sl] == ubx[sl]
            lbx[sl] = np.where(is_fixed, lbx[sl], lo)
            ubx[sl] = np.where(is_fixed, ubx[sl], hi)
    return lbx, ubx


def build(layout: Layout2D | Layout3D, terms: TermSet, *, centre: np.ndarray | None = None,
          trust: float = np.inf, ipopt: dict | None = None) -> Built:
    """Build the NLP of ``terms`` on ``layout`` (CasADi SX, IPOPT).

    Parameters
    ----------
    layout:
        Variable layout (:class:`Layout2D` or :class:`Layout3D`).
    terms:
        The model's terms (:func:`~claspopt.clasp.nlp_terms.nlp_terms`): their ``constraints``
        rows are stacked in the term order, their ``objective`` contributions summed, their
        ``fixed`` variables bounded to zero.
    centre, trust:
        Bound every node coordinate to ``centre ± trust`` (trust region of one round).
    ipopt:
        Extra IPOPT options for :func:`~claspopt.numerics.ipopt.ipopt_options`.

    Returns
    -------
    Built
        Solver, bounds and the row slices ``links``, (``unit``), ``pin``, ``contact``,
        (``thickness``).
    """
    t0 = time.perf_counter()
    if tuple(terms.variables) != tuple(layout.sl):
        raise ValueError(f"clasp nlp: the terms declare the variables {list(terms.variables)}, "
                         f"the layout holds {list(layout.sl)}")
    X = ca.SX.sym("x", layout.nx)
    tubes = layout.symbolic(X)
    G, lbg, ubg, rows = _stack(terms.collect("constraints", tubes))
    f = terms.total("objective", tubes)
    lbx, ubx = _variable_bounds(layout, tubes.coords, terms.collect("fixed", tubes), centre,
                                trust)
    solver = ca.nlpsol("clasp_nlp", "ipopt", {"x": X, "f": f, "g": G},
                       ipopt_options(**(ipopt or {})))
    lam = ca.SX.sym("lam", G.numel())
    grad_lag = ca.Function("grad_lag", [X, lam], [ca.gradient(f + ca.dot(lam, G), X)])
    diagnostics = {t.name: t.diagnostic(X, G[rows[t.name]], lbg[rows[t.name]],
                                        ubg[rows[t.name]])
                   for t in terms if hasattr(t, "diagnostic")}
    return Built(solver, lbx, ubx, lbg, ubg, rows, grad_lag, diagnostics,
                 time.perf_counter() - t0)
