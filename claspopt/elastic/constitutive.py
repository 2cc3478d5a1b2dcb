"""Constitutive laws of the elastic rods (units D = 1, EA of rod A = 1).

Axial laws, stored energy per reference length ``W(lambda)`` of the stretch ``lambda``:

* linear (effect ``extensible``): ``N/EA = lambda - 1``, ``W = (lambda - 1)^2 / 2``;
* incompressible neo-Hookean (effect ``neo_hookean``, the paper's fit of its elastomer,
  SI Sec. 1): ``N/EA = (lambda - lambda^-2) / 3``, ``W = (lambda^2/2 + 1/lambda)/3 - 1/2``
  (``W(1) = W'(1) = 0`` and ``W''(1) = 1``: the two laws agree to first order).

Shear (effect ``shearable``): Reissner/Timoshenko planar shear ``gamma`` with the energy
``(GA_s/EA) gamma^2 / 2`` per reference length, ``GA_s/EA = kappa_s / (2 (1 + nu))`` with the
shear correction factor of a solid circular section of Cowper (1966, J. Appl. Mech. 33, 335),
``kappa_s = 6 (1 + nu) / (7 + 6 nu)``, which is 0.9 at ``nu = 1/2``: ``GA_s/EA = 0.3``.

Thinning (effect ``thinning``): an incompressible section of a rod stretched by ``lambda`` has
the area ``A/lambda``, hence the diameter ``D/sqrt(lambda)``, the second moment
``I/lambda^2`` (``EI -> EI/lambda^2``) and ``GA -> GA/lambda``.
"""

from __future__ import annotations

from typing import Any

from .contact_law import POISSON

__all__ = ["linear_energy", "linear_force", "neo_hookean_energy", "neo_hookean_force",
           "shear_correction", "SHEAR_MODULUS", "thinned_diameter", "thinned_bending",
           "thinned_shear"]


def linear_energy(stretch: Any) -> Any:
    """``W = (lambda - 1)^2 / 2`` (linear law, per reference length, in EA)."""
    return (stretch - 1.0) ** 2 / 2.0


def linear_force(stretch: Any) -> Any:
    """``N/EA = lambda - 1``."""
    return stretch - 1.0


def neo_hookean_energy(stretch: Any) -> Any:
    """``W = (lambda^2/2 + 1/lambda)/3 - 1/2`` (incompressible neo-Hookean, uniaxial)."""
    return (stretch ** 2 / 2.0 + 1.0 / stretch) / 3.0 - 0.5


def neo_hookean_force(stretch: Any) -> Any:
    """``N/EA = (lambda - lambda^-2)/3`` (nominal force over the small-strain EA)."""
    return (stretch - stretch ** -2) / 3.0


def shear_correction(nu: float = POISSON) -> float:
    """Cowper's (1966) shear correction factor of a solid circular section,
    ``6 (1 + nu) / (7 + 6 nu)``."""
    return 6.0 * (1.0 + nu) / (7.0 + 6.0 * nu)


#: GA_s/EA = kappa_s / (2 (1 + nu)) at nu = 1/2 (0.3)
SHEAR_MODULUS = shear_correction() / (2.0 * (1.0 + POISSON))


def thinned_diameter(stretch: Any) -> Any:
    """``D(lambda) = D / sqrt(lambda)`` of an incompressible section."""
    return stretch ** -0.5


def thinned_bending(stretch: Any) -> Any:
    """``EI(lambda)/EI = lambda^-2``."""
    return stretch ** -2


def thinned_shear(stretch: Any) -> Any:
    """``GA(lambda)/GA = lambda^-1``."""
    return 1.0 / stretch
