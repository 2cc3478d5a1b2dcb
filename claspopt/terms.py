"""Effects as term objects: the one interface every model plugs its physics into.

A model is the sum of its terms (like diffrax's ``MultiTerm``): one term per effect the scene
switches on, plus the model's always-present base terms. Each term is a small frozen object
with

* ``name``: the effect it implements (or the base term's name);
* ``variables``: the decision variables it adds, as ``(name, kind)`` pairs (kinds are the
  model's own, e.g. ``"state"``, ``"algebraic"``, ``"node"``, ``"control"``); an absent effect
  adds none, which the variable/constraint-count tests check;
* any of the model's *hooks*: methods that return what the term adds to a residual, a
  constraint list, an energy density or an objective (e.g. the capstan's ``tension_rate`` and
  ``path``, the rod's ``energy_density`` and ``stretch``). A term that does not contribute
  to a hook simply does not define it.

:class:`TermSet` holds a model's terms and combines the hooks: :meth:`TermSet.total` sums the
contributions to a residual, energy or objective, :meth:`TermSet.collect` concatenates
constraint lists. Terms work on NumPy arrays and CasADi expressions alike, so that a shooting
method and an IPOPT transcription share one statement of the physics.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

__all__ = ["Term", "TermSet"]


@runtime_checkable
class Term(Protocol):
    """What every effect term provides (hooks are model-specific methods)."""

    name: str
    variables: tuple[tuple[str, str], ...]


@dataclass(frozen=True)
class TermSet:
    """The terms of one model and scene, in a fixed order."""

    terms: tuple[Any, ...]

    def __post_init__(self) -> None:
        names = [t.name for t in self.terms]
        if len(set(names)) != len(names):
            raise ValueError(f"TermSet: a term appears twice in {names}")

    def __iter__(self) -> Iterator[Any]:
        return iter(self.terms)

    @property
    def names(self) -> tuple[str, ...]:
        """The names of the terms."""
        return tuple(t.name for t in self.terms)

    def has(self, name: str) -> bool:
        """Whether the term ``name`` is present."""
        return name in self.names

    def get(self, name: str) -> Any:
        """The term ``name``; ``KeyError`` if it is absent."""
        for t in self.terms:
            if t.name == name:
                return t
        raise KeyError(name)

    @property
    def variables(self) -> dict[str, str]:
        """Variable name -> kind, over all terms (what the transcription must allocate)."""
        out: dict[str, str] = {}
        for t in self.terms:
            out.update(dict(t.variables))
        return out

    def total(self, hook: str, *args: Any, **kwargs: Any) -> Any:
        """The sum of ``term.hook(*args, **kwargs)`` over the terms that define ``hook``
        (exact zeros are skipped, so an expression holds only the terms that contribute)."""
        acc: Any = 0.0
        for t in self.terms:
            fn = getattr(t, hook, None)
            if fn is None:
                continue
            r = fn(*args, **kwargs)
            if isinstance(r, int | float) and r == 0.0:
                continue
            acc = r if isinstance(acc, float) and acc == 0.0 else acc + r
        return acc

    def collect(self, hook: str, *args: Any, **kwargs: Any) -> list[Any]:
        """The concatenated lists ``term.hook(*args, **kwargs)`` of the terms that define it
        (constraints, extra residuals)."""
        out: list[Any] = []
        for t in self.terms:
            fn = getattr(t, hook, None)
            if fn is not None:
                out += fn(*args, **kwargs)
        return out
