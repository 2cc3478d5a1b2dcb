"""A claim of the paper and what claspopt computed for it (a leaf: the model packages' checks
return :class:`Claim` objects, the report in :mod:`claspopt.reporting.claims` runs them).

Verdicts: ``holds``, ``fails``, ``assumption violated`` (the paper states a condition that its
own example does not satisfy) or ``not checkable``; a claim that fails is a result, reported as
such, with a detail saying where and by how much. Each claim says which part of it is checked
independently (``checked``) and which part holds by construction of the method that computes
it (``by_construction``), so a reader can tell a test from a tautology.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

__all__ = ["Claim", "HOLDS", "FAILS", "ASSUMPTION_VIOLATED", "NOT_CHECKABLE", "VERDICTS"]

HOLDS, FAILS, NOT_CHECKABLE = "holds", "fails", "not checkable"
ASSUMPTION_VIOLATED = "assumption violated"
VERDICTS = (HOLDS, FAILS, ASSUMPTION_VIOLATED, NOT_CHECKABLE)


@dataclass
class Claim:
    """One claim of the paper and what we computed for it."""

    id: str
    section: str
    statement: str
    paper_value: Any = None
    computed: dict[str, Any] = field(default_factory=dict)
    tolerance: Any = None
    verdict: str = NOT_CHECKABLE
    detail: str = ""
    #: what the check tests independently (the part that could fail)
    checked: str = ""
    #: what holds by construction of the method (not a test of the claim)
    by_construction: str = ""

    def __post_init__(self) -> None:
        if self.verdict not in VERDICTS:
            raise ValueError(f"Claim {self.id}: verdict {self.verdict!r} not in {VERDICTS}")
