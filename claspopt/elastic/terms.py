"""The elastic rods' effects as term objects on :mod:`claspopt.terms` (reusable by every
elastic model: the elastic clasp now, the elastic capstan and the sliding clasp later).

A rod is discretised by segments of reference lengths ``h_k`` (a :class:`RodView`): one
section angle ``phi_k`` per segment (effect ``bending``, always on), and, per effect, a
stretch ``lambda_k`` (``extensible``) and a shear strain ``gamma_k`` (``shearable``). The
centreline increment of segment ``k`` is (Reissner, planar, in the rod's plane)::

    dr_k = h_k (lambda_k d3 + gamma_k d1),  d3 = (cos phi, sin phi), d1 = (-sin phi, cos phi)

Terms and what they add (hooks):

``Bending``
    ``rod_energy``: ``sum_nodes Bbar f(lambda_n) (phi_k - phi_{k-1})^2 / (2 l_n)`` with the
    node length ``l_n`` (mean of the adjacent segments), the mirror segment ``-phi_0`` at
    the apex (half of the apex term belongs to the half-rod) and the clamp angle after the
    last segment (node length ``h/2``); ``f = 1`` or, with ``thinning``, ``lambda^-2``.
``Extensible`` / ``NeoHookean``
    ``rod_energy``: ``sum_k EA W(lambda_k) h_k`` with the linear or the neo-Hookean law
    (:mod:`claspopt.elastic.constitutive`; ``neo_hookean`` selects the law and adds nothing).
``Shearable``
    ``rod_energy``: ``sum_k (GA_s/EA) EA g(lambda_k) gamma_k^2 h_k / 2``, ``g = 1`` or
    ``1/lambda`` with thinning.
``Thinning``
    factors ``bending_factor``, ``shear_factor`` and the local diameter ``diameter``; the
    contact distance of a pair is the mean of the two local diameters.
``NonPenetration`` (base, absent with ``compliant_contact``)
    ``contact_constraints``: ``d - dc >= 0`` for node-to-segment pairs in both directions.
``CompliantContact``
    ``contact_energy``: the pair energy of :func:`claspopt.elastic.contact_law.pair_energy`
    summed over node pairs with the product of the trapezoid weights (current lengths).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from ..terms import TermSet
from . import constitutive as law
from .contact_law import pair_energy

__all__ = ["RodView", "Bending", "Extensible", "NeoHookean", "Thinning", "Shearable",
           "NonPenetration", "CompliantContact", "ElasticTerms", "point_segment"]


@dataclass
class RodView:
    """One discretised (half-)rod as the terms see it (CasADi or NumPy entries).

    ``h`` reference segment lengths (NumPy, n); ``phi`` section angles (n); ``stretch`` and
    ``shear`` per segment or ``None``; ``clamp_angle`` the tangent angle after the last
    segment; ``stiffness`` EA of this rod over EA of rod A; ``bending`` Bbar = EI/(EA D^2);
    ``apex_mirror``: the first node is a symmetry point (the mirror segment has ``-phi_0``).
    """

    h: np.ndarray
    phi: Any
    stretch: Any = None
    shear: Any = None
    clamp_angle: Any = None
    stiffness: Any = 1.0
    bending: Any = 1.0 / 16.0
    apex_mirror: bool = True

    @property
    def lengths(self) -> Any:
        """``h`` in the type of ``phi`` (a CasADi ``DM`` next to symbols)."""
        return self.h if isinstance(self.phi, np.ndarray) else ca.DM(self.h)

    def node_stretch(self) -> Any:
        """Stretch at the nodes (apex: the first segment's, clamp: the last one's); ``None``
        for an inextensible rod."""
        lam = self.stretch
        if lam is None:
            return None
        n = len(self.h)
        mid = (lam[:n - 1] + lam[1:]) / 2
        return _cat([lam[:1], mid, lam[n - 1:]])


@dataclass(frozen=True)
class Bending:
    """Kirchhoff bending by the turning of the segment angles at the nodes."""

    name: str = "bending"
    variables: tuple[tuple[str, str], ...] = (("phi", "segment"),)

    def rod_energy(self, rod: RodView, terms: ElasticTerms) -> Any:
        """The discrete bending energy of the half-rod (module docstring)."""
        h, phi, n = rod.lengths, rod.phi, len(rod.h)
        # turning at the nodes over twice the node length: apex (mirror segment -phi_0,
        # half of the term to this half-rod), interior nodes, clamp (node length h/2)
        turn = _cat([phi[:1] * (2.0 if rod.apex_mirror else 0.0), phi[1:] - phi[:n - 1],
                     rod.clamp_angle - phi[n - 1:]])
        twice = _cat([4 * h[:1], h[:n - 1] + h[1:], h[n - 1:]])
        lam = rod.node_stretch()
        fac = 1.0 if lam is None else terms.factor("bending_factor", lam)
        return rod.stiffness * rod.bending * _sum(fac * turn ** 2 / twice)


@dataclass(frozen=True)
class Extensible:
    """Axial stretch per segment with the linear law (or the neo-Hookean one)."""

    name: str = "extensible"
    variables: tuple[tuple[str, str], ...] = (("stretch", "segment"),)
    neo_hookean: bool = False

    def energy_density(self, stretch: Any) -> Any:
        """``W(lambda)`` of the active law."""
        if self.neo_hookean:
            return law.neo_hookean_energy(stretch)
        return law.linear_energy(stretch)

    def axial_force(self, stretch: Any) -> Any:
        """``N/EA`` of the active law."""
        if self.neo_hookean:
            return law.neo_hookean_force(stretch)
        return law.linear_force(stretch)

    def rod_energy(self, rod: RodView, terms: ElasticTerms) -> Any:
        """``sum_k EA W(lambda_k) h_k``."""
        return rod.stiffness * _sum(self.energy_density(rod.stretch) * rod.lengths)


@dataclass(frozen=True)
class NeoHookean:
    """Selects the neo-Hookean law of :class:`Extensible`; adds no variable and no term."""

    name: str = "neo_hookean"
    variables: tuple[tuple[str, str], ...] = ()


@dataclass(frozen=True)
class Thinning:
    """Incompressible section: diameter, bending and shear stiffness follow the stretch."""

    name: str = "thinning"
    variables: tuple[tuple[str, str], ...] = ()

    def bending_factor(self, stretch: Any) -> Any:
        """``EI(lambda)/EI``."""
        return law.thinned_bending(stretch)

    def shear_factor(self, stretch: Any) -> Any:
        """``GA(lambda)/GA``."""
        return law.thinned_shear(stretch)

    def diameter(self, stretch: Any) -> Any:
        """``D(lambda)/D``."""
        return law.thinned_diameter(stretch)


@dataclass(frozen=True)
class Shearable:
    """Reissner/Timoshenko shear strain per segment (Cowper's correction, nu = 1/2)."""

    name: str = "shearable"
    variables: tuple[tuple[str, str], ...] = (("shear", "segment"),)
    modulus: float = law.SHEAR_MODULUS

    def rod_energy(self, rod: RodView, terms: ElasticTerms) -> Any:
        """``sum_k (GA_s/EA) g(lambda_k) EA gamma_k^2 h_k / 2``."""
        g = 1.0 if rod.stretch is None else terms.factor("shear_factor", rod.stretch)
        return rod.stiffness * self.modulus * _sum(g * rod.shear ** 2 * rod.lengths) / 2


def point_segment(pu: Any, pz: Any, qu0: Any, qz0: Any, qu1: Any, qz1: Any,
                  lib: Any = np) -> tuple[Any, Any]:
    """Squared 2D distance of the point ``(pu, pz)`` to the segment ``q0 q1`` and the
    clamped projection parameter ``t`` in [0, 1] (C^1 in the point and the segment)."""
    eu, ez = qu1 - qu0, qz1 - qz0
    t = ((pu - qu0) * eu + (pz - qz0) * ez) / (eu ** 2 + ez ** 2)
    t = lib.fmin(lib.fmax(t, 0.0), 1.0) if lib is not np else np.clip(t, 0.0, 1.0)
    du, dz = pu - qu0 - t * eu, pz - qz0 - t * ez
    return du ** 2 + dz ** 2, t


@dataclass(frozen=True)
class NonPenetration:
    """Hard frictionless contact: ``d >= dc`` node-to-segment in both directions."""

    name: str = "non_penetration"
    variables: tuple[tuple[str, str], ...] = ()

    def contact_constraints(self, d: Any, dc: Any) -> list[Any]:
        """``d - dc`` of the node-to-segment pairs (vectors; rows ``>= 0``)."""
        return [d - dc]


@dataclass(frozen=True)
class CompliantContact:
    """Cross-section flattening: the Hertz-calibrated pair energy replaces the constraint."""

    name: str = "compliant_contact"
    variables: tuple[tuple[str, str], ...] = ()

    def contact_energy(self, d: Any, dc: Any, weight: Any, lib: Any, k: Any) -> Any:
        """``sum w k dc (1 - d/dc)_+^(3/2) / (d/dc)`` over node pairs (vectors; ``k`` the
        prefactor of :func:`claspopt.elastic.contact_law.pair_prefactor`)."""
        if lib is np:
            return _sum(weight * pair_energy(d, dc, lib, k))
        # the same law with a guarded argument: (1 - d/dc)_+^(3/2) has an infinite second
        # derivative at the contact edge, and 0 * inf would be a NaN in the Hessian
        rel = d / dc
        on = rel < 1.0
        x = ca.if_else(on, 1.0 - rel, 1.0)
        return _sum(weight * ca.if_else(on, k * dc * x ** 1.5 / rel, 0.0))


class ElasticTerms(TermSet):
    """The :class:`~claspopt.terms.TermSet` of an elastic-rod scene."""

    def __init__(self, effects: Sequence[str]) -> None:
        fx = set(effects)
        terms: list[Any] = [Bending()]
        if "extensible" in fx:
            terms.append(Extensible(neo_hookean="neo_hookean" in fx))
        if "neo_hookean" in fx:
            terms.append(NeoHookean())
        if "thinning" in fx:
            terms.append(Thinning())
        if "shearable" in fx:
            terms.append(Shearable())
        terms.append(CompliantContact() if "compliant_contact" in fx else NonPenetration())
        object.__setattr__(self, "terms", tuple(terms))
        self.__post_init__()

    def __repr__(self) -> str:
        return f"ElasticTerms({', '.join(self.names)})"

    @property
    def segment_variables(self) -> tuple[str, ...]:
        """Names of the per-segment variables, in order (``phi`` first)."""
        return tuple(n for n, kind in self.variables.items() if kind == "segment")

    def factor(self, hook: str, stretch: Any) -> Any:
        """The product of the terms' ``hook(stretch)`` factors (1 if none defines it)."""
        out: Any = 1.0
        for t in self.terms:
            fn = getattr(t, hook, None)
            if fn is not None:
                out = out * fn(stretch)
        return out

    def diameter(self, stretch: Any) -> Any:
        """The local diameter of a section of stretch ``stretch`` (1 without thinning)."""
        return self.factor("diameter", stretch) if self.has("thinning") else 1.0

    def rod_energy(self, rod: RodView) -> Any:
        """Stored energy of one discretised rod: the sum of the terms' ``rod_energy``."""
        return self.total("rod_energy", rod, self)

    def axial_force(self, stretch: Any) -> Any:
        """``N/EA`` (0 for an inextensible rod)."""
        return self.get("extensible").axial_force(stretch) if self.has("extensible") else 0.0

    @staticmethod
    def increment(rod: RodView, lib: Any = np) -> tuple[Any, Any]:
        """The centreline increments ``(du, dz)`` of the segments (module docstring)."""
        lam = 1.0 if rod.stretch is None else rod.stretch
        c, s, h = lib.cos(rod.phi), lib.sin(rod.phi), rod.lengths
        if rod.shear is None:
            return h * lam * c, h * lam * s
        g = rod.shear
        return h * (lam * c - g * s), h * (lam * s + g * c)


def _cat(parts: list) -> Any:
    """Concatenate vectors (NumPy or CasADi)."""
    if all(isinstance(p, np.ndarray) for p in parts):
        return np.concatenate(parts)
    return ca.vertcat(*parts)


def _sum(v: Any) -> Any:
    """Sum of a vector (NumPy or CasADi)."""
    return np.sum(v) if isinstance(v, np.ndarray) else ca.sum1(v)
