"""Effect ``thinning`` of the sliding clasp (requires ``extensible``): the contact distance
of a row and the rows' forces from it (issue 14, section 2; the law is the ``elastic_clasp``'s,
:mod:`claspopt.elastic.constitutive`).

An incompressible section stretched by ``lambda`` has the diameter ``D(lambda) = D /
sqrt(lambda)`` and the bending stiffness ``EI / lambda^2``
(:func:`~claspopt.elastic.constitutive.thinned_diameter`,
:func:`~claspopt.elastic.constitutive.thinned_bending`). As in the ``elastic_clasp``
(:mod:`claspopt.elastic.nlp_rows`), the contact distance of a row is the mean of the two local
diameters: the node's at the mean of its two adjacent segments' stretches, the segment's at
its own stretch::

    dc = (D((|N1 - N0| / l0 + |N2 - N1| / l1) / 2) + D(|Q1 - Q0| / lq)) / 2,

``N1`` the row's node, ``N0``, ``N2`` its neighbours on the same rod, ``l0``, ``l1`` the
reference lengths of the segments between them, ``Q0 Q1`` the other rod's segment of reference
length ``lq``. The gap is ``|N1 - q(t)| - dc``; the row's normal force is ``p`` times the gap's
gradient with respect to the positions, so besides the force along the normal (on the node and
the segment) it carries ``-p grad dc`` on the five nodes whose stretches set ``dc`` (the
constraint force of ``d >= dc(lambda)``, the same as the ``elastic_clasp``'s Lagrange
multiplier; a rod that thins under the pressure does work against it). The reference lengths
enter ``dc`` but carry no equilibrium row (A's material length is fixed by the guides' axial
forces). Rows are interior nodes only, so ``N0`` and ``N2`` exist.

The coupling is first order: ``dD/dlambda = -D/2`` at ``lambda = 1``, so in a contact zone the
constraint force adds about ``p D/4`` (``p`` the line pressure) to the axial force whatever
the strain (the lateral pressure on an incompressible section), and K changes at small loads
too (configuration 1, mesh 0.2: +5.7 % at t0 = 0.01, +7.9 % at 0.05). Without friction it does
no net work on a sliding rod: mu = 0 still gives K = 1 (measured 1 - 3.8e-12 at t0 = 0.05).

Local argument layout (one row, 18 entries): ``(N1, Q0, Q1)`` (the 9 of
:func:`claspopt.sliding_clasp.discrete.gather`), then :func:`stretch_args`'s 9:
``(N0, N2, l0, l1, lq)``.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from ..elastic.constitutive import thinned_diameter
from ..elastic.nlp3d_model import Pairs3D

__all__ = ["local_distance", "distance_function", "distance_gradient", "stretch_args",
           "contact_distance", "thinning_forces", "neighbour_nodes", "segment_diameters",
           "N_STRETCH"]

N_STRETCH = 9  # the arguments of stretch_args per row
_CACHE: dict[str, ca.Function] = {}


def _norm(v: Any) -> Any:
    return ca.sqrt(ca.sum1(v ** 2))


def local_distance(a: Any) -> Any:
    """``dc`` of one row from its 18 local arguments (module docstring)."""
    n1, q0, q1 = a[0:3], a[3:6], a[6:9]
    n0, n2, l0, l1, lq = a[9:12], a[12:15], a[15], a[16], a[17]
    lam_node = (_norm(n1 - n0) / l0 + _norm(n2 - n1) / l1) / 2
    lam_seg = _norm(q1 - q0) / lq
    return (thinned_diameter(lam_node) + thinned_diameter(lam_seg)) / 2


def distance_function() -> ca.Function:
    """``a (18) -> dc`` (cached)."""
    if "dc" not in _CACHE:
        a = ca.SX.sym("a", 18)
        _CACHE["dc"] = ca.Function("contact_distance", [a], [local_distance(a)])
    return _CACHE["dc"]


def distance_gradient() -> ca.Function:
    """``a (18) -> d dc / d (N1, Q0, Q1, N0, N2)`` (15 entries, cached)."""
    if "grad" not in _CACHE:
        a = ca.SX.sym("a", 18)
        _CACHE["grad"] = ca.Function("contact_distance_grad", [a],
                                     [ca.gradient(local_distance(a), a)[:15]])
    return _CACHE["grad"]


def neighbour_nodes(pairs: Pairs3D) -> tuple[list[int], list[int]]:
    """The node-side rod's neighbour nodes ``N0``, ``N2`` of every row (A's rows first;
    indices on the node's own rod)."""
    rows = pairs.a_nodes + pairs.b_nodes
    return [i - 1 for i, _ in rows], [i + 1 for i, _ in rows]


def stretch_args(A: Any, B: Any, ell_A: Any, h_B: Any, pairs: Pairs3D) -> Any:
    """The 9 x rows arguments ``(N0, N2, l0, l1, lq)`` (module docstring) of the rows; ``A``,
    ``B`` nodes 3 x n (CasADi), ``ell_A`` A's reference lengths (column or row), ``h_B``
    B's (NumPy or CasADi)."""
    ell, hB = ca.vec(ell_A), ca.vec(ca.DM(h_B) if isinstance(h_B, np.ndarray) else h_B)
    cols = []
    for P, lp, lq, rows in ((A, ell, hB, pairs.a_nodes), (B, hB, ell, pairs.b_nodes)):
        if rows:
            i, j = (list(v) for v in zip(*rows, strict=True))
            cols.append(ca.vertcat(P[:, [k - 1 for k in i]], P[:, [k + 1 for k in i]],
                                   lp[[k - 1 for k in i]].T, lp[i].T, lq[j].T))
    return ca.horzcat(*cols)


def contact_distance(Z: Any, S: Any) -> Any:
    """``dc`` of the rows (1 x rows) from :func:`gather`'s ``Z`` and :func:`stretch_args`'s
    ``S``."""
    m = int(Z.shape[1])
    return distance_function().map(m)(ca.vertcat(Z, S))


def thinning_forces(Z: Any, S: Any, p: Any) -> Any:
    """``-p grad dc`` of the rows on ``(N1, Q0, Q1, N0, N2)`` (15 x rows; ``p`` a column)."""
    m = int(Z.shape[1])
    grad = distance_gradient().map(m)(ca.vertcat(Z, S))
    return -ca.repmat(p.T, 15, 1) * grad


def segment_diameters(P: np.ndarray, h: np.ndarray) -> np.ndarray:
    """``D(lambda)`` of every segment of the polyline ``P`` (nodes x 3) of reference lengths
    ``h``."""
    lam = np.linalg.norm(np.diff(P, axis=0), axis=1) / np.asarray(h, dtype=float)
    return np.asarray(thinned_diameter(lam), dtype=float)
