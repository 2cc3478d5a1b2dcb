"""The leaf of the package: parameter and model specifications and :class:`SceneError`.

Every model's ``spec.py`` imports only this module, so that the registry
(:mod:`claspopt.models`), the scene loader (:mod:`claspopt.scene`) and the model packages form
no import circle.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # annotations only: a Scene is what ``ModelSpec.check`` receives
    from .scene import Scene

__all__ = ["Param", "ModelSpec", "SceneError", "REQUIRED", "close_match"]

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
        """Return ``value`` coerced to this parameter's type, or raise :class:`SceneError`."""
        bad = f"{where}: {self.name} = {value!r} is not allowed; expected {self.allowed()}"
        if self.kind is float:
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise SceneError(bad)
            value = float(value)
            if not math.isfinite(value):
                raise SceneError(bad)
        elif self.kind is int:
            if isinstance(value, bool):
                raise SceneError(bad)
            if isinstance(value, float) and value.is_integer():
                value = int(value)
            if not isinstance(value, int):
                raise SceneError(bad)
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


@dataclass(frozen=True)
class ModelSpec:
    """What a model accepts: parameters, effects, methods and their options.

    ``methods`` maps a method name to ``"module:function"``, imported only when solving, so
    that validating a scene never imports CasADi. ``check`` validates combinations of values
    (called with the filled scene) and raises :class:`SceneError`. ``claims`` and ``benches``
    name (as lazily imported module strings) the model's claim checks and benchmark cases:
    the spec is the one registry of everything a model contributes.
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

    def param(self, name: str) -> Param:
        for p in self.params:
            if p.name == name:
                return p
        raise SceneError(
            f"params: unknown key {name!r} for model {self.name!r}; allowed: "
            + ", ".join(p.name for p in self.params)
            + close_match(name, (p.name for p in self.params))
        )
