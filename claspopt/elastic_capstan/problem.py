"""The elastic capstan's data and closed-form pieces shared by both methods.

Geometry (planar): the cylinder's axis is the origin, the rod's centreline keeps a distance
``>= R`` (``contact_radius``, 1 = rod and cylinder of diameter D) from it. The rod runs from the
low-tension end (dead load ``T0`` pulling backwards along ``e0 = (1, 0)``) counter-clockwise
around the cylinder to the high-tension end (dead load ``T1`` pulling along
``e1 = (cos W, sin W)``); ``W`` (``wrap_deg``) is the angle the load directions turn through
(180: both strands parallel, leaving on the same side). The internal force ``n(s)`` is the
force of the part beyond ``s`` on the part before it, so ``n = T0 e0`` at the low end and
``n = T1 e1`` at the high end; ``m = B kappa`` with ``kappa = d theta/ds`` (reference arc
length), ``n' + f = 0``, ``m' + e t x n = 0``, stretch ``e = 1 + n.t`` with ``extensible``.

Semi-infinite strands (the default, ``length`` not given): beyond a finite window the strands
carry no contact force, so each is a *homoclinic elastica* tail with the constant force of its
dead load. Its Hamiltonian ``B kappa^2/2 + N (+ N^2/2)`` equals the value at infinity
(``kappa = 0``, ``N = T``), which with ``N = T cos phi`` (``phi`` the tangent's angle from the
load direction) gives :func:`tail_moment`, the sign picking the branch that decays away from
the cylinder. These are exact boundary conditions at the window's ends, so the window only has
to hold the contact.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..rod.terms import Bending, Extensible
from ..rod.terms import Terms as RodTerms

__all__ = ["Problem", "CapstanRodTerms", "tail_moment", "guess_path"]


class CapstanRodTerms(RodTerms):
    """The rod model's terms (:mod:`claspopt.rod.terms`: ``Bending``, ``Extensible``) with
    the bending modulus of the scene instead of the fixed 1/16."""

    def __init__(self, bending_ratio: float, extensible: bool = False) -> None:
        terms = (Bending(modulus=bending_ratio),) + ((Extensible(),) if extensible else ())
        object.__setattr__(self, "terms", terms)
        self.__post_init__()


@dataclass(frozen=True)
class Problem:
    """The numbers of one scene (units D and EA)."""

    t0: float
    wrap: float  # radians
    mu: float
    bending: float
    radius: float
    extensible: bool
    length: float | None = None  # None: semi-infinite strands
    t1: float | None = None  # prescribed T1 (finite rod), None: maximal

    @classmethod
    def from_params(cls, params: Mapping[str, Any], effects: tuple[str, ...]) -> Problem:
        """The problem of a scene's params and effects."""
        return cls(t0=float(params["t0"]), wrap=math.radians(params["wrap_deg"]),
                   mu=float(params["mu"]), bending=float(params["bending_ratio"]),
                   radius=float(params["contact_radius"]),
                   extensible="extensible" in effects, length=params.get("length"),
                   t1=params.get("t1"))

    @property
    def terms(self) -> CapstanRodTerms:
        """The rod's terms (bending, and extensible when asked)."""
        return CapstanRodTerms(self.bending, self.extensible)

    @property
    def capstan_ratio(self) -> float:
        """The classic capstan ratio ``exp(mu W)`` of the load directions' wrap ``W``."""
        return math.exp(self.mu * self.wrap)


def tail_moment(phi: Any, tension: Any, bending: float, extensible: bool, sign: float,
                np_or_ca: Any = np) -> Any:
    """The bending moment ``m = B kappa`` at a point of a homoclinic tail whose tangent makes
    the angle ``phi`` with the tail's load direction, carrying the tension ``tension``.

    From the conserved Hamiltonian: ``B kappa^2 / 2 = 2 T sin^2(phi/2) (1 + T cos^2(phi/2))``
    (the bracket only with ``extensible``), so
    ``m = sign 2 sqrt(B T) sin(phi/2) sqrt(1 + T cos^2(phi/2))``; ``sign = +1`` for the
    incoming tail (the tangent turns away from its asymptote), ``-1`` for the outgoing one.
    Works on NumPy values and CasADi expressions (``np_or_ca`` = ``numpy`` or ``casadi``).
    """
    lib = np_or_ca
    half = phi / 2
    out = sign * 2 * lib.sqrt(bending * tension) * lib.sin(half)
    if extensible:
        out = out * lib.sqrt(1 + tension * lib.cos(half) ** 2)
    return out


def guess_path(prob: Problem, s: np.ndarray) -> dict[str, np.ndarray]:
    """The flexible-string capstan as a first iterate: a straight incoming strand tangent to
    the cylinder at polar angle -90 deg, the arc of the wrap, a straight outgoing strand;
    ``s = 0`` at the touch-down. Tension ``T0 exp(mu psi)`` on the arc, ``m = B/R`` on it."""
    R, W = prob.radius, prob.wrap
    turn = np.clip(s / R, 0.0, W)  # tangent angle
    on = (s >= 0) & (s <= R * W)
    x = np.where(s < 0, s, np.where(on, R * np.sin(turn), R * np.sin(W)
                                    + (s - R * W) * np.cos(W)))
    y = np.where(s < 0, -R, np.where(on, -R * np.cos(turn), -R * np.cos(W)
                                     + (s - R * W) * np.sin(W)))
    tension = prob.t0 * np.exp(prob.mu * turn)
    return {"x": x, "y": y, "theta": turn, "m": np.where(on, prob.bending / R, 0.0),
            "nx": tension * np.cos(turn), "ny": tension * np.sin(turn), "tension": tension,
            "on": on}
