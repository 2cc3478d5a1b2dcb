"""Constitutive and contact terms of the line-contact method (``thinning``), in strong form.

A planar unshearable half-rod with reference arc length ``s``, stretch ``lam``, tangent angle
``theta``, ``kappa = theta'`` (per reference length) and the thinned stored energy of method
``nlp`` (:mod:`claspopt.elastic.terms`, :mod:`claspopt.elastic.constitutive`)::

    psi(lam, kappa) = W(lam) + EI kappa^2 / (2 lam^2),

with the axial law of method ``nlp`` (:mod:`claspopt.elastic.constitutive`): linear
(``extensible``) ``W = EA (lam - 1)^2 / 2``, ``W' = EA (lam - 1)``, or the incompressible
neo-Hookean (``neo_hookean``) ``W = EA ((lam^2/2 + 1/lam)/3 - 1/2)``,
``W' = EA (lam - lam^-2)/3`` (the functions take ``neo``, default the linear law). The rod
touches the other rod where the centreline distance equals the mean of the two local
diameters, ``d = (D(lam_A) + D(lam_B))/2``, ``D(lam) = lam^-1/2``. Write ``p >= 0`` for the
contact multiplier per reference length of the rod (the line pressure). Stationarity of
``int psi ds + int n . (r' - lam d3) ds - int p G ds`` (``G = d - dc``, ``n`` the internal
force, ``N = n . d3``) with respect to ``lam`` gives the axial relation

    N = dpsi/dlam - p dG/dlam = dpsi/dlam + p D'(lam)/2
      = W'(lam) - EI kappa^2 / lam^3 + p D'(lam) / 2
      = W'(lam) - m^2 lam / EI - p lam^(-3/2) / 4,

with the bending moment ``m = dpsi/dkappa = EI kappa / lam^2`` (so ``kappa = m lam^2/EI``).
The contact adds ``-p D/4`` (at ``lam = 1``) to the axial force of a given stretch: a
pressed rod stretches more, because stretching thins it and releases the contact (the same
``p D / 4`` as the sliding clasp's thinning, :mod:`claspopt.sliding_clasp.thinning`).
Balance laws (``n`` exerted by the part beyond ``s``): ``n' = -p grad(d)``,
``m' = -lam n1`` (``n1 = n . d1``), ``r' = lam d3``, ``theta' = m lam^2 / EI``.

Off the contact (``p = 0``) the axial relation ``W'(lam) - m^2 lam / EI = N`` is explicit in
``lam`` for the linear law. For the neo-Hookean law :func:`free_stretch` takes
:data:`NEWTON_STEPS` Newton steps from the linear law's value (in CasADi, so the collocation
sees a smooth explicit function): the residual is increasing (``W'' - m^2/EI > 0``) and
concave (``W''' = -2 EA lam^-4 < 0``) in ``lam``, so from the first step on the iterates
increase monotonically to the root; the unit test measures the residual left.

A point force ``F`` at ``s*`` would add ``F D'(lam(s*)) / 2`` times a Dirac to the axial
relation: no bounded stretch satisfies it (a stretch spike of width ``w`` costs O(w) energy
and lowers the contact distance by O(1)), so a thinned rod carries no point contact forces
in this continuum model; the line contact's pressure is a bounded density.

Functions take NumPy arrays or CasADi symbols.
"""

from __future__ import annotations

from typing import Any

__all__ = ["diameter", "diameter_rate", "axial_residual", "free_stretch", "contact_axial",
           "energy_density", "curvature", "axial_force", "axial_stiffness", "stored_energy",
           "NEWTON_STEPS"]

#: Newton steps of the neo-Hookean free stretch from the linear law's value
NEWTON_STEPS = 6


def diameter(lam: Any) -> Any:
    """``D(lam)/D = lam^-1/2`` (incompressible section)."""
    return lam ** -0.5


def diameter_rate(lam: Any) -> Any:
    """``dD/dlam = -lam^-3/2 / 2``."""
    return -0.5 * lam ** -1.5


def axial_force(lam: Any, EA: float, neo: bool = False) -> Any:
    """``W'(lam)``: ``EA (lam - 1)`` (linear) or ``EA (lam - lam^-2)/3`` (neo-Hookean)."""
    return EA * (lam - lam ** -2) / 3.0 if neo else EA * (lam - 1.0)


def axial_stiffness(lam: Any, EA: float, neo: bool = False) -> Any:
    """``W''(lam)``: ``EA`` (linear) or ``EA (1 + 2 lam^-3)/3`` (neo-Hookean)."""
    return EA * (1.0 + 2.0 * lam ** -3) / 3.0 if neo else EA + 0.0 * lam


def stored_energy(lam: Any, EA: float, neo: bool = False) -> Any:
    """``W(lam)``: ``EA (lam - 1)^2/2`` or ``EA ((lam^2/2 + 1/lam)/3 - 1/2)``."""
    if neo:
        return EA * ((lam ** 2 / 2.0 + 1.0 / lam) / 3.0 - 0.5)
    return EA * (lam - 1.0) ** 2 / 2.0


def contact_axial(p: Any, lam: Any) -> Any:
    """The contact's term of the axial relation, ``p D'(lam)/2 = -p lam^-3/2 / 4``: the
    derivative of ``-p (d - dc)`` with respect to this rod's stretch (module docstring)."""
    return 0.5 * p * diameter_rate(lam)


def axial_residual(lam: Any, N: Any, m: Any, p: Any, EA: float, EI: float,
                   neo: bool = False) -> Any:
    """``W'(lam) - m^2 lam / EI + p D'(lam)/2 - N`` (zero at equilibrium)."""
    return axial_force(lam, EA, neo) - m ** 2 * lam / EI + contact_axial(p, lam) - N


def free_stretch(N: Any, m: Any, EA: float, EI: float, neo: bool = False,
                 steps: int = NEWTON_STEPS) -> Any:
    """The stretch off the contact (``p = 0``): ``lam = (EA + N) / (EA - m^2/EI)`` for the
    linear law; for the neo-Hookean one ``steps`` Newton steps on :func:`axial_residual`
    (``p = 0``) from that value (module docstring)."""
    lam = (EA + N) / (EA - m ** 2 / EI)
    if neo:
        for _ in range(steps):
            r = axial_force(lam, EA, True) - m ** 2 * lam / EI - N
            lam = lam - r / (axial_stiffness(lam, EA, True) - m ** 2 / EI)
    return lam


def curvature(m: Any, lam: Any, EI: float) -> Any:
    """``kappa = m lam^2 / EI`` (per reference length)."""
    return m * lam ** 2 / EI


def energy_density(lam: Any, kappa: Any, EA: float, EI: float, neo: bool = False) -> Any:
    """``psi = W(lam) + EI kappa^2 / (2 lam^2)`` per reference length."""
    return stored_energy(lam, EA, neo) + EI * kappa ** 2 / (2.0 * lam ** 2)
