"""The rod's effects as term objects on :mod:`claspopt.terms` (SI Sec. 4.A).

``Bending`` (always on, effect ``bending``)
    the bending energy density ``Bbar kappa^2 / 2`` and the moment balance eq:u2 with
    ``l2 = 0``, ``Bbar kappa' = e n1``; its part of the Hamiltonian (SI eq:hamiltonian) is
    the complementary energy ``Bbar kappa^2 / 2``.
``Extensible`` (effect ``extensible``)
    the axial strain ``eps = n3/EA`` (linear law), the stretch ``e = 1 + eps`` and the strain
    energy density ``eps^2 / 2``; its part of the Hamiltonian is ``n3^2 / 2``. Without it the
    rod is inextensible, ``e = 1``, and nothing of it is built.

Variables (``variables``) are those of the energy formulation (method ``complementarity``):
the curvature ``kappa`` and the strain ``eps`` as controls (values at the collocation points,
no continuity). The arc BVP (methods ``collocation``, ``shooting``) has ``kappa`` as a state
of its ODE and eliminates ``eps = n3`` (``n`` is known on the free part), so it allocates
neither. The hooks work on NumPy arrays and CasADi expressions alike.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ..terms import TermSet
from . import BENDING_MODULUS as BBAR

__all__ = ["Bending", "Extensible", "Terms"]


@dataclass(frozen=True)
class Bending:
    """Bending stiffness ``Bbar = B/(EA D^2)``: energy, moment balance, Hamiltonian part."""

    name: str = "bending"
    variables: tuple[tuple[str, str], ...] = (("kappa", "control"),)
    modulus: float = BBAR

    def energy_density(self, v: Mapping[str, Any]) -> Any:
        """``Bbar kappa^2 / 2`` per reference length."""
        return self.modulus * v["kappa"] ** 2 / 2

    def curvature_rate(self, scale: Any, e: Any, n1: Any) -> Any:
        """``d kappa / d tau = scale e n1 / Bbar`` (SI eq:u2, ``l2 = 0``, ``s = scale tau``)."""
        return scale * e * n1 / self.modulus

    def complementary_energy(self, kappa: Any, n3: Any) -> Any:
        """The bending part ``Bbar kappa^2 / 2`` of SI eq:hamiltonian."""
        return self.modulus * kappa**2 / 2


@dataclass(frozen=True)
class Extensible:
    """Axial strain ``eps = n3/EA``: stretch, strain energy, Hamiltonian part."""

    name: str = "extensible"
    variables: tuple[tuple[str, str], ...] = (("eps", "control"),)

    def strain(self, n3: Any) -> Any:
        """The axial strain of the axial force ``n3`` (linear law, forces in EA)."""
        return n3

    def energy_density(self, v: Mapping[str, Any]) -> Any:
        """``eps^2 / 2`` per reference length."""
        return v["eps"] ** 2 / 2

    def complementary_energy(self, kappa: Any, n3: Any) -> Any:
        """The strain part ``n3^2 / 2`` of SI eq:hamiltonian."""
        return n3**2 / 2


class Terms(TermSet):
    """The rod's :class:`~claspopt.terms.TermSet`: ``Bending`` always, ``Extensible`` when the
    scene asks for it. ``Terms(False)`` / ``Terms(True)`` / :meth:`from_effects` build it."""

    def __init__(self, extensible: bool = False) -> None:
        terms = (Bending(),) + ((Extensible(),) if extensible else ())
        object.__setattr__(self, "terms", terms)
        self.__post_init__()

    def __repr__(self) -> str:
        return f"Terms({', '.join(self.names)})"

    @classmethod
    def from_effects(cls, effects: tuple[str, ...]) -> Terms:
        """The terms of a scene's ``effects``."""
        return cls(extensible="extensible" in effects)

    @property
    def extensible(self) -> bool:
        """Whether the rod stretches (effect ``extensible``)."""
        return self.has("extensible")

    @property
    def bending(self) -> Bending:
        """The bending term (always present)."""
        return self.get("bending")

    def strain(self, n3: Any) -> Any:
        """Axial strain of the axial force ``n3``: ``n3/EA``, or 0 when inextensible."""
        return self.total("strain", n3)

    def stretch(self, strain: Any) -> Any:
        """Stretch ``e = ds_current/ds_reference = 1 + eps``; 1 when inextensible (then
        ``strain`` is not used). In the arc methods ``strain`` is ``n3`` (``eps = n3/EA``), in
        the energy formulation the strain variable."""
        return 1 + self.total("strain", strain)

    def energy_density(self, kappa: Any, eps: Any = None) -> Any:
        """Stored energy per reference length: the sum of the terms' densities."""
        return self.total("energy_density", {"kappa": kappa, "eps": eps})

    def hamiltonian(self, kappa: Any, n3: Any) -> Any:
        """SI eq:hamiltonian in the variables of eq:theta..eq:u2: ``n3`` plus the terms'
        complementary energies, ``Bbar kappa^2/2 + n3 (+ n3^2/2)``."""
        return self.total("complementary_energy", kappa, n3) + n3
