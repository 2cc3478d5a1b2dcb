"""The models' studies in ``claspopt reproduce``: the hook by which a model adds its own step.

A model names its study modules in its spec, like its claims and benches::

    ModelSpec(..., studies=("claspopt.elastic.study",))

and ``reproduce`` runs each as one step of the timing table (after the built-in steps, before
the page), without any change to the reporting code. A study module exposes

``TITLE``
    optional: the step's name in the timing table (default: the module's name);
``units(quick: bool[, full: bool]) -> list[tuple[str, tuple, float]]``
    the units of work (a study that accepts ``full`` gets ``True`` under ``reproduce
    --full``, for its larger grid): ``(function, args, cost)`` with ``function`` the name of
    a function of the module (or a full ``"module:function"``, e.g. the claims'
    ``grid_point``: a unit identical to another step's, same function and arguments, runs
    once and both steps get its value, see :func:`claspopt.reporting.runner.run_tasks`),
    ``args`` picklable, ``cost`` an estimate in seconds (only to start the longest work
    first). Each ``function(*args)`` runs in a worker process and returns picklable data
    (numbers, lists, dicts, arrays); units are independent of each other;
``finish(out: Path, quick: bool, values: list) -> str``
    runs in the main process once all units are done, with their values in the order of
    ``units``: writes the study's files (PNG, CSV, ...) into ``out`` and returns the one-line
    summary of the timing table;
``CAPTIONS``
    optional ``{png file name: caption}`` for ``index.html`` (a PNG without one is captioned
    by its file name).

Keep the module's top-level imports light (import CasADi and Matplotlib inside the
functions): the main process imports it to plan the run. An exception in a unit or in
``finish`` stops ``reproduce`` with that exception.
"""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import Any

from .runner import Done, Task
from .steps import Run, Step, level_kwargs

__all__ = ["study_modules", "study_steps", "study_captions"]


def study_modules() -> list[tuple[str, str]]:
    """``(model, module)`` of every registered study, in registry order."""
    from ..models import MODELS

    return [(name, module) for name, spec in MODELS.items()
            for module in getattr(spec, "studies", ())]


def _step(model: str, module: str) -> Step:
    mod = importlib.import_module(module)
    name = getattr(mod, "TITLE", None) or f"{model} study ({module.rpartition('.')[2]})"

    def plan(run: Run) -> list[Task]:
        return [Task(fn if ":" in fn else f"{module}:{fn}", tuple(args), float(cost))
                for fn, args, cost in mod.units(run.quick, **level_kwargs(mod.units, run))]

    def finish(run: Run, done: list[Done]) -> str:
        return mod.finish(Path(run.out), run.quick, [d.value for d in done])

    return Step(name, plan, finish)


def study_steps() -> list[Step]:
    """One step per registered study (see the module docstring)."""
    return [_step(model, module) for model, module in study_modules()]


def study_captions() -> dict[str, Any]:
    """The figure captions the studies declare (``CAPTIONS``)."""
    out: dict[str, Any] = {}
    for _, module in study_modules():
        out.update(getattr(importlib.import_module(module), "CAPTIONS", {}))
    return out
