r"""The contact NLP of the ideal clasp as a sum of terms (:mod:`claspopt.terms`), D = 1, T_A = 1.

Each term adds only its own constraint rows (hook ``constraints(tubes)``, a list of
:class:`~claspopt.clasp.nlp_layout.Row`), its share of the objective (``objective(tubes)``),
variables fixed to zero (``fixed(tubes)``) and a diagnostic function of x
(``diagnostic(X, g, lo, hi)``); ``tubes`` is the layout's symbolic view
(:class:`~claspopt.clasp.nlp_layout.PlanarTubes` or
:class:`~claspopt.clasp.nlp_layout.SpatialTubes`). An effect the scene does not call for is
absent: no row, no variable.

``String`` (always)
    the inextensible, perfectly flexible tubes under dead end loads: the links between nodes
    and segment directions (and ``|t|² = 1`` in 3D) and the load potential
    ``Π = −T_A d_A·r_A,end − T_B d_B·r_B,end`` the NLP minimises. It declares the variables.
``Gauge`` (always)
    the rigid-body modes the zero net load leaves free (the ``pin`` rows) and, for the planar
    half tubes, the mirror symmetry (apices on the axis, as fixed variables).
``Contact`` (always)
    non-penetration ``distance² ≥ 1`` on the candidate pairs: node-node, node to the line
    of a segment of the other tube, or (planar) node to the other tube's C^1 curve.
``Thickness`` (effect ``thickness``)
    the discrete non-self-intersection condition: the circle through three consecutive nodes
    has radius ``h / (2 sin(α/2)) ≥ D/2``, i.e. the turning angle ``α ≤ 2 arcsin(h/D)``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..terms import TermSet
from .nlp_curve import curve_rows
from .nlp_layout import (
    Layout2D,
    Layout3D,
    Loads,
    Pairs,
    PlanarTubes,
    Row,
    SpatialTubes,
    max_turning,
)

__all__ = ["String", "Gauge", "Contact", "Thickness", "EFFECT_TERMS", "nlp_terms",
           "contact_rows"]

Tubes = PlanarTubes | SpatialTubes


@dataclass(frozen=True)
class String:
    """Inextensible flexible tubes under dead loads: links and the load potential."""

    loads: Loads
    variables: tuple[tuple[str, str], ...]
    name: str = "string"

    def constraints(self, tubes: Tubes) -> list[Row]:
        return tubes.inextensibility()

    def objective(self, tubes: Tubes) -> ca.SX:
        return tubes.load_potential(self.loads)


@dataclass(frozen=True)
class Gauge:
    """The pin of the zero-energy rigid motions and the planar mirror symmetry."""

    name: str = "gauge"
    variables: tuple[tuple[str, str], ...] = ()

    def constraints(self, tubes: Tubes) -> list[Row]:
        return [Row("pin", tubes.pin(), 0.0, 0.0)]

    def fixed(self, tubes: Tubes) -> list[int]:
        return tubes.fixed()


@dataclass(frozen=True)
class Contact:
    """Non-penetration ``distance² ≥ 1`` on the candidate ``pairs``."""

    pairs: Pairs
    name: str = "contact"
    variables: tuple[tuple[str, str], ...] = ()

    def constraints(self, tubes: Tubes) -> list[Row]:
        lay = tubes.layout
        if self.pairs.curve:  # node against the other tube's C^1 curve (planar only)
            nn = Pairs(nn=self.pairs.nn)
            rows = ca.vertcat(contact_rows(tubes.nodes_A, tubes.nodes_B, nn, lay.segA, lay.segB),
                              curve_rows(tubes, self.pairs))
        else:
            rows = contact_rows(tubes.nodes_A, tubes.nodes_B, self.pairs, lay.segA, lay.segB)
        return [Row(self.name, rows, 1.0, np.inf)]

    def diagnostic(self, X: ca.SX, g: ca.SX, lo: np.ndarray, hi: np.ndarray) -> ca.Function:
        """The squared distances of the pairs."""
        return ca.Function("contact", [X], [g])


@dataclass(frozen=True)
class Thickness:
    """Turning angle at every node ≤ 2 arcsin(h/D) (radius of curvature ≥ D/2); on a graded
    planar mesh h is the shorter of the node's two segments."""

    name: str = "thickness"
    variables: tuple[tuple[str, str], ...] = ()

    def constraints(self, tubes: Tubes) -> list[Row]:
        lay = tubes.layout
        if isinstance(tubes, PlanarTubes):
            return [Row(self.name, *tubes.turning())]
        return [Row(self.name, *tubes.turning(max_turning(min(lay.hA, lay.hB))))]

    def diagnostic(self, X: ca.SX, g: ca.SX, lo: np.ndarray, hi: np.ndarray) -> ca.Function:
        """The slack to the nearer bound, ≥ 0 when feasible."""
        slack = g - lo if np.all(np.isinf(hi)) else ca.fmin(g - lo, hi - g)
        return ca.Function("thickness_slack", [X], [slack])


#: effect name -> term class (the effects of ``ideal_clasp`` that method ``nlp`` implements)
EFFECT_TERMS = {"thickness": Thickness}


def nlp_terms(layout: Layout2D | Layout3D, loads: Loads, pairs: Pairs,
              effects: Sequence[str] = ()) -> TermSet:
    """The terms of one round: string, gauge, contact on ``pairs``, and one per effect.

    Parameters
    ----------
    layout:
        Variable layout; the string term declares its variable blocks.
    loads:
        Strand directions and tension ratio.
    pairs:
        Candidate contact pairs.
    effects:
        The scene's effects (names in :data:`EFFECT_TERMS`).

    Returns
    -------
    TermSet
        In the order of the constraint rows: ``links`` (``unit``), ``pin``, ``contact``, then
        the effects' rows.
    """
    unknown = [e for e in effects if e not in EFFECT_TERMS]
    if unknown:
        raise ValueError(f"clasp nlp: effects {unknown} have no term; known: "
                         f"{sorted(EFFECT_TERMS)}")
    return TermSet((String(loads, layout.variables), Gauge(), Contact(pairs),
                    *(EFFECT_TERMS[e]() for e in effects)))


def _dot(u, v):
    return sum(a * b for a, b in zip(u, v, strict=True))


def _d2_node_segment(p, a, b, h2):
    """Squared distance from points p to the lines through segments [a, b] (vectorised).

    ``|w|² − (w·e)²/h²`` with ``w = p − a``, ``e = b − a`` and ``|e| = h``: a polynomial, so the
    NLP stays smooth. It equals the distance to the segment while the projection is interior;
    :func:`~claspopt.clasp.nlp_solver.find_pairs` keeps only such pairs and the active-set loop
    drops any active pair whose projection has left the segment.
    """
    w = [pi - ai for pi, ai in zip(p, a, strict=True)]
    e = [bi - ai for bi, ai in zip(b, a, strict=True)]
    return _dot(w, w) - _dot(w, e) ** 2 / h2


def contact_rows(pA, pB, pairs: Pairs, hA, hB) -> ca.SX:
    """Contact expressions (squared distances) for the candidate pairs.

    ``pA``/``pB`` are tuples of three SX column vectors (node coordinates). Segment k joins
    nodes k and k+1; ``hA``, ``hB`` are the segment lengths (scalars or one per segment).
    """
    segA = np.broadcast_to(np.asarray(hA, float), (max(pA[0].numel() - 1, 1),))
    segB = np.broadcast_to(np.asarray(hB, float), (max(pB[0].numel() - 1, 1),))
    rows = []
    if len(pairs.nn):  # node-node rows (also used by node_segment at the vertices)
        i, j = pairs.nn[:, 0].tolist(), pairs.nn[:, 1].tolist()
        rows.append(sum((pA[k][i] - pB[k][j]) ** 2 for k in range(3)))
    if len(pairs.a_on_b):
        i, j = pairs.a_on_b[:, 0].tolist(), pairs.a_on_b[:, 1].tolist()
        j1 = (pairs.a_on_b[:, 1] + 1).tolist()
        rows.append(_d2_node_segment([c[i] for c in pA], [c[j] for c in pB],
                                     [c[j1] for c in pB], ca.DM(segB[j] ** 2)))
    if len(pairs.b_on_a):
        j, i = pairs.b_on_a[:, 0].tolist(), pairs.b_on_a[:, 1].tolist()
        i1 = (pairs.b_on_a[:, 1] + 1).tolist()
        rows.append(_d2_node_segment([c[j] for c in pB], [c[i] for c in pA],
                                     [c[i1] for c in pA], ca.DM(segA[i] ** 2)))
    return ca.vertcat(*rows) if rows else ca.SX(0, 1)
