"""A claim of the paper and what claspopt computed for it (a leaf: the model packages' checks
return :class:`Claim` objects, the report in :mod:`claspopt.reporting.claims` runs them).

Verdicts: ``holds``, ``fails`` or ``not checkable``; a claim that fails is a result, reported
as such, with a detail saying where and by how much.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

__all__ = ["Claim", "HOLDS", "FAILS", "NOT_CHECKABLE", "VERDICTS"]

HOLDS, FAILS, NOT_CHECKABLE = "holds", "fails", "not checkable"
VERDICTS = (HOLDS, FAILS, NOT_CHECKABLE)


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
