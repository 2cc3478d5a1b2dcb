r"""The capstan model as a sum of effect terms (SI Sec. 4.E), in the parameter tau of
:mod:`claspopt.capstan.geometry`.

Each effect is one small object that adds only its own terms; an absent effect adds no
variable and no constraint:

``Tension`` (always)
    the state T with T(0) = T0 (touch-down) and dT/dtau = sum of the terms' tension rates
    (it adds none itself).
``Friction``
    the shear S = f cos(beta/2) and the slip rate sigma, the friction cone |S| <= mu P
    [eq:friction_inequality] and the friction law as the complementarity
    sigma >= 0 _|_ mu P - S >= 0 (``direction`` = -1 when sliding towards s = 0);
    tension rate ``G s_tau S`` [eq:tangential_force_balance], with G = 1 without ``groove``.
``Groove``
    the factor G = sec(beta/2) of the friction term (no variables).
``FiniteRadius``
    S becomes a state with alpha D S_tau = psi_tau T - s_tau P [eq:normal_force_balance]
    (multiplied through, no division by alpha); the pressure P >= 0 is a control; a Dirac
    weight w_k >= 0 at every mesh node makes alpha D S jump down by w_k; tension rate
    ``-alpha D psi_tau S``. Without it the alpha -> 0 model: P = kappa T is eliminated
    [eq:friction_inequality_zero] and S is algebraic.

The terms work on NumPy arrays (shooting) and CasADi expressions (ocp) alike;
:class:`CapstanTerms` combines their hooks through :class:`claspopt.terms.TermSet`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from ..terms import TermSet

__all__ = ["Tension", "Friction", "Groove", "FiniteRadius", "CapstanTerms", "build_terms"]


@dataclass(frozen=True)
class Tension:
    """The tension state T (always present)."""

    name: str = "tension"
    variables: tuple[tuple[str, str], ...] = (("T", "state"),)


@dataclass(frozen=True)
class Groove:
    """The groove factor sec(beta/2) of the friction term [eq:tangential_force_balance]."""

    name: str = "groove"
    variables: tuple[tuple[str, str], ...] = ()

    def factor(self, c: Mapping[str, Any]) -> Any:
        return c["sec_half_beta"]


@dataclass(frozen=True)
class Friction:
    """Shear S, slip rate sigma, friction cone and friction-law complementarity."""

    shear_kind: str = "algebraic"
    name: str = "friction"
    variables: tuple[tuple[str, str], ...] = field(default=())

    def __post_init__(self) -> None:
        object.__setattr__(self, "variables", (("S", self.shear_kind), ("sigma", "algebraic")))

    def tension_rate(self, c, v, prm, model) -> Any:
        return model.groove_factor(c) * c["s_tau"] * v["S"]

    def path(self, c, v, prm, model, direction: int) -> list[tuple[str, Any, str]]:
        """Constraints ``(name, expression, 'ge0' | 'le_eps')`` at one collocation point."""
        mp = prm["mu"] * model.pressure(c, v, prm)
        reserve = mp - direction * v["S"]  # friction reserve in the sliding direction
        return [
            ("cone_forward", mp - v["S"], "ge0"),
            ("cone_backward", mp + v["S"], "ge0"),
            ("complementarity", v["sigma"] * reserve, "le_eps"),
        ]


@dataclass(frozen=True)
class FiniteRadius:
    """Shear state S, pressure P >= 0, nodal Dirac weights and the -alpha kappa D term."""

    name: str = "finite_radius"
    variables: tuple[tuple[str, str], ...] = (("P", "algebraic"), ("w", "node"))

    def tension_rate(self, c, v, prm, model) -> Any:
        return -prm["alpha"] * prm["D"] * c["psi_tau"] * v["S"]

    def shear_residual(self, c, v, dS_dtau, prm) -> Any:
        """alpha D S_tau - (psi_tau T - s_tau P) [eq:normal_force_balance] times ds/dtau."""
        return prm["alpha"] * prm["D"] * dS_dtau - (c["psi_tau"] * v["T"] - c["s_tau"] * v["P"])


@dataclass(frozen=True)
class CapstanTerms(TermSet):
    """The capstan model: its terms (a :class:`claspopt.terms.TermSet`) with the couplings the
    terms ask for.

    Hooks of the capstan's terms, each called with the model as the coupling argument:
    ``tension_rate(c, v, prm, model)`` (summed) and ``path(c, v, prm, model, direction)``
    (concatenated). Variable kinds: ``"state"`` (mesh and collocation values),
    ``"algebraic"`` (collocation points only), ``"node"`` (one per mesh node).
    """

    def groove_factor(self, c: Mapping[str, Any]) -> Any:
        """G = sec(beta/2) with ``groove``, else 1 [eq:tangential_force_balance]."""
        return self.get("groove").factor(c) if self.has("groove") else 1.0

    def pressure(self, c: Mapping[str, Any], v: Mapping[str, Any], prm: Mapping[str, Any]) -> Any:
        """P (a control) with ``finite_radius``; else kappa T [eq:friction_inequality_zero]."""
        if self.has("finite_radius"):
            return v["P"]
        return c["psi_tau"] / c["s_tau"] * v["T"] / prm["D"]

    def tension_rate(self, c: Mapping[str, Any], v: Mapping[str, Any],
                     prm: Mapping[str, Any]) -> Any:
        """dT/dtau: the sum of the terms' contributions [eq:tangential_force_balance]."""
        return self.total("tension_rate", c, v, prm, self)

    def path(self, c: Mapping[str, Any], v: Mapping[str, Any], prm: Mapping[str, Any],
             direction: int) -> list[tuple[str, Any, str]]:
        """The path constraints ``(name, expression, 'ge0' | 'le_eps')`` at one collocation
        point, term by term."""
        return self.collect("path", c, v, prm, self, direction)


def build_terms(effects: Sequence[str]) -> CapstanTerms:
    """The terms of an effect set (validated by the scene)."""
    eff = set(effects)
    terms: list[Any] = [Tension()]
    if "friction" in eff:
        terms.append(Friction("state" if "finite_radius" in eff else "algebraic"))
    if "groove" in eff:
        terms.append(Groove())
    if "finite_radius" in eff:
        terms.append(FiniteRadius())
    return CapstanTerms(tuple(terms))
