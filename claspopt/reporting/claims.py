"""The paper's claims as executable checks.

Each check solves what it needs and returns a :class:`Claim`: an id, the paper's statement
(paraphrased, with its section), the value the paper prints (if any), the values computed by
each method, the tolerance, a verdict (``holds``, ``fails`` or ``not checkable``) and a detail
saying where and by how much a claim fails. A claim that fails is a result, reported as such.

Each model's checks live in its own package (``claspopt/<model>/claims.py``, a list
``CHECKS``), named by the model's spec (:mod:`claspopt.models`); :func:`run_claims` runs
them all.
"""

from __future__ import annotations

import importlib
import json
from collections.abc import Callable, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

from ..claim import ASSUMPTION_VIOLATED, FAILS, HOLDS, NOT_CHECKABLE, VERDICTS, Claim
from ..models import MODELS

__all__ = ["Claim", "checks", "run_claims", "run_check", "claims_markdown", "write_claims",
           "HOLDS", "FAILS", "ASSUMPTION_VIOLATED", "NOT_CHECKABLE", "VERDICTS",
           "claim_modules", "grid_point"]


def checks() -> dict[str, list[Callable[[bool], Claim]]]:
    """The registered checks, per model: the module each model's spec names in ``claims``
    (a list ``CHECKS`` of ``check(quick) -> Claim``), imported on first use."""
    return {name: importlib.import_module(spec.claims).CHECKS
            for name, spec in MODELS.items() if spec.claims}


def claim_modules() -> dict[str, str]:
    """The claims module of each model that has one (model name -> module string)."""
    return {name: spec.claims for name, spec in MODELS.items() if spec.claims}


def _not_checkable(model: str, check: Callable, exc: Exception) -> Claim:
    return Claim(f"{model}.{check.__name__}", "?", check.__doc__ or "", verdict=NOT_CHECKABLE,
                 detail=f"check raised {type(exc).__name__}: {exc}")


def run_check(model: str, name: str, quick: bool, evidence: Any = None) -> Claim:
    """Run the check ``name`` of ``model``'s claims module; a check that raises becomes
    ``not checkable``. ``evidence``: the per-point results of the check's grid (a module's
    ``GRIDDED`` checks, see :func:`grid_point`), computed by the caller; ``None``: the check
    computes them itself."""
    module = importlib.import_module(claim_modules()[model])
    check = getattr(module, name)
    try:
        if evidence is not None:
            return check(quick, evidence)
        return check(quick)
    except Exception as exc:  # report, do not hide
        return _not_checkable(model, check, exc)


def grid_point(module: str, evaluate: str, point: Any) -> Any:
    """One point of a claims module's grid (``GRIDS``: the per-point work that several of its
    checks share). An exception is returned as ``{"params": point, "error": ...}``, so that the
    checks that use it report it (``not checkable``) as when they run in one process."""
    try:
        return getattr(importlib.import_module(module), evaluate)(point)
    except Exception as exc:
        return {"params": point, "error": f"{type(exc).__name__}: {exc}"}


def run_claims(quick: bool = False, progress: Callable[[str], None] | None = None,
               models: Sequence[str] | None = None) -> list[Claim]:
    """Run every registered check (of ``models``, default all) in this process; a check that
    raises becomes ``not checkable``."""
    out = []
    for model, model_checks in checks().items():
        if models is not None and model not in models:
            continue
        for check in model_checks:
            if progress:
                progress(check.__name__)
            try:
                out.append(check(quick))
            except Exception as exc:  # report, do not hide
                out.append(_not_checkable(model, check, exc))
    return out


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    return "" if v is None else str(v)


def claims_markdown(claims: list[Claim]) -> str:
    """The claims table (Markdown)."""
    lines = ["| id | section | claim | paper | computed | tolerance | verdict | detail | "
             "checked independently | by construction |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for c in claims:
        comp = "; ".join(f"{k}: {_fmt(v)}" for k, v in c.computed.items())
        lines.append(f"| {c.id} | {c.section} | {c.statement} | {_fmt(c.paper_value)} | "
                     f"{comp} | {_fmt(c.tolerance)} | **{c.verdict}** | {c.detail} | "
                     f"{c.checked} | {c.by_construction} |")
    return "\n".join(lines)


def write_claims(claims: list[Claim], out: Path) -> None:
    """Write ``claims.md`` and ``claims.json`` into ``out``."""
    (out / "claims.md").write_text("# The paper's claims, checked\n\n"
                                   + claims_markdown(claims) + "\n")
    (out / "claims.json").write_text(json.dumps([asdict(c) for c in claims], indent=1,
                                                default=float))
