"""The leaf of the package: parameter and model specifications and :class:`SceneError`.

Every model's ``spec.py`` imports only this module, so that the registry
(:mod:`claspopt.models`), the scene loader (:mod:`claspopt.scene`) and the model packages form
no import circle.
"""

from __future__ import annotations

import difflib
import math
import numbers
import sys
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # annotations only: a Scene is what ``ModelSpec.check`` receives
    from .scene import Scene

__all__ = ["Param", "ModelSpec", "SceneError", "REQUIRED", "close_match", "show", "SCALE_MIN",
           "SCALE_MAX", "MIN_ANGLE_DEG", "check_opening_angles", "TIERS", "scene_tier"]

#: bounds on a dimensional scale (a diameter, a tension): the models are scale-free, but the
#: outputs multiply and divide the scales (pressures ~ T/D, curvatures ~ 1/D, squares in the
#: invariants), which must stay finite in double precision
SCALE_MIN, SCALE_MAX = 1e-100, 1e100

REQUIRED = object()  # sentinel: parameter has no default


class SceneError(ValueError):
    """A scene (file, dict or override) is invalid.

    The message names the key, the bad value, what is allowed and a close match.
    """


def close_match(name: str, allowed: Iterable[str]) -> str:
    """A hint naming the closest allowed name ('; did you mean ...?'), or an empty string."""
    match = difflib.get_close_matches(name, list(allowed), n=1, cutoff=0.6)
    return f"; did you mean {match[0]!r}?" if match else ""


@dataclass(frozen=True)
class Param:
    """Specification of one scalar scene parameter (or method option).

    ``low``/``high`` bound the value; ``low_open``/``high_open`` make the bound strict.
    """

    name: str
    kind: type
    default: Any = REQUIRED
    doc: str = ""
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple[Any, ...] | None = None

    def allowed(self) -> str:
        """Human-readable description of the allowed values."""
        if self.choices is not None:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        kind = {float: "a number", int: "an integer", bool: "true or false", str: "a string"}[
            self.kind
        ]
        if self.low is None and self.high is None:
            return kind
        lo = "" if self.low is None else f"{self.low} {'<' if self.low_open else '<='} "
        hi = "" if self.high is None else f" {'<' if self.high_open else '<='} {self.high}"
        return f"{kind} with {lo}{self.name}{hi}"

    def validate(self, value: Any, where: str) -> Any:
        """Return ``value`` coerced to this parameter's type, or raise :class:`SceneError`.

        Numbers may be Python or NumPy scalars (``np.float32(30)``, ``np.int64(3)``); booleans
        are not numbers; a float must be finite after conversion (an integer too large for a
        float is refused, not overflowed); an integer must fit in 64 bits.
        """
        bad = f"{where}: {self.name} = {show(value)} is not allowed; expected {self.allowed()}"
        if self.kind is float:
            value = _as_float(value, bad)
        elif self.kind is int:
            value = _as_int(value, bad)
        elif not isinstance(value, self.kind):
            raise SceneError(bad)
        if self.choices is not None and value not in self.choices:
            raise SceneError(bad + close_match(str(value), map(str, self.choices)))
        if self.low is not None and (value < self.low or (self.low_open and value == self.low)):
            raise SceneError(bad)
        if self.high is not None and (
            value > self.high or (self.high_open and value == self.high)
        ):
            raise SceneError(bad)
        return value


#: the smallest opening angle (degrees) the EQT models accept: below it the angle's radians
#: lose all precision (5e-324 degrees is 0 radians), and the limit itself is degenerate
MIN_ANGLE_DEG = 1e-10


def check_opening_angles(params: Mapping[str, Any], names: Iterable[str]) -> None:
    """Refuse opening angles below :data:`MIN_ANGLE_DEG` (the open bound 0 of the params
    would let 5e-324 through, which is 0 rad: the degenerate case)."""
    for name in names:
        if params[name] < MIN_ANGLE_DEG:
            raise SceneError(
                f"params: {name} = {params[name]!r} is not allowed; the usable range is "
                f"{MIN_ANGLE_DEG:g} <= {name} < 180.0 (smaller angles are the degenerate "
                "limit theta -> 0 to floating-point precision)")


def show(value: Any, width: int = 60) -> str:
    """``repr(value)`` for messages, shortened to ``width`` characters (a 5000-digit integer
    has no repr in Python >= 3.11: its length is said instead)."""
    try:
        text = repr(value)
    except ValueError:
        return f"<an integer of more than {sys.get_int_max_str_digits()} digits>"
    return text if len(text) <= width else text[:width - 12] + "..." + text[-9:]


def _is_bool(value: Any) -> bool:
    return isinstance(value, bool | np.bool_)


def _as_float(value: Any, bad: str) -> float:
    if _is_bool(value) or not isinstance(value, numbers.Real):
        raise SceneError(bad)
    try:
        out = float(value)
    except (OverflowError, ValueError):
        raise SceneError(bad + " (too large for a floating-point number)") from None
    if not math.isfinite(out):
        raise SceneError(bad)
    return out


def _as_int(value: Any, bad: str) -> int:
    if _is_bool(value):
        raise SceneError(bad)
    if isinstance(value, numbers.Real) and not isinstance(value, numbers.Integral):
        if not (math.isfinite(float(value)) and float(value).is_integer()):
            raise SceneError(bad)
        value = int(value)
    if not isinstance(value, numbers.Integral):
        raise SceneError(bad)
    value = int(value)
    if not -(2**63) <= value < 2**63:
        raise SceneError(bad + " (outside the 64-bit integer range)")
    return value


@dataclass(frozen=True)
class ModelSpec:
    """What a model accepts: parameters, effects, methods and their options.

    ``methods`` maps a method name to ``"module:function"``, imported only when solving, so
    that validating a scene never imports CasADi. ``check`` validates combinations of values
    (called with the filled scene) and raises :class:`SceneError`. ``claims``, ``benches`` and
    ``studies`` name (as lazily imported module strings) the model's claim checks, benchmark
    cases and report studies: the spec is the one registry of everything a model contributes.
    """

    name: str
    doc: str
    params: tuple[Param, ...]
    effects: tuple[str, ...]
    methods: Mapping[str, str]
    default_method: str
    required_effects: tuple[str, ...] = ()
    options: Mapping[str, tuple[Param, ...]] = field(default_factory=dict)
    check: Callable[[Scene], None] | None = None
    #: module holding the model's claim checks (a list ``CHECKS``), run by the report
    claims: str | None = None
    #: modules holding the model's benchmark cases (each a dict ``BENCHES``)
    benches: tuple[str, ...] = ()
    #: modules holding the model's studies for ``claspopt reproduce`` (each one step of the
    #: report: ``units``, ``finish``, optional ``TITLE`` and ``CAPTIONS``; see
    #: :mod:`claspopt.reporting.studies`)
    studies: tuple[str, ...] = ()

    def param(self, name: str) -> Param:
        for p in self.params:
            if p.name == name:
                return p
        raise SceneError(
            f"params: unknown key {name!r} for model {self.name!r}; allowed: "
            + ", ".join(p.name for p in self.params)
            + close_match(name, (p.name for p in self.params))
        )


#: the values of a scene file's ``tier``: ``"default"`` (solved by every ``claspopt
#: reproduce``) or ``"full"`` (a scene of a minute or more, a hard case beyond the paper: solved
#: by ``claspopt reproduce --full`` only; ``claspopt solve`` solves any scene)
#: the runs of ``claspopt reproduce``, cheapest first; a scene's ``tier`` is the cheapest run
#: that solves it: ``quick`` (the default: every run), ``default`` (``reproduce`` and
#: ``--full``, left out of ``--quick``), ``full`` (only ``--full``)
TIERS = ("quick", "default", "full")


def scene_tier(data: Mapping[str, Any]) -> str:
    """The ``tier`` of a scene file's data (:data:`TIERS`; default ``"quick"``), checked."""
    tier = data.get("tier", "quick")
    if tier not in TIERS:
        raise SceneError(f"tier: got {show(tier)}, expected one of {', '.join(TIERS)}")
    return str(tier)
