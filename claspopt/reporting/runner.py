"""Running the work units of ``claspopt reproduce`` on the machine's cores.

A step of the report is split into :class:`Task` objects: a function named by a
``"module:function"`` string (so that a worker process imports it by name) and picklable
arguments, returning a picklable value. :func:`run_tasks` runs them

* with ``jobs = 1`` in this process, in the given order (the reference run);
* with ``jobs > 1`` in that many worker processes (``spawn`` context: a clean interpreter per
  worker, no state inherited from the caller). Tasks of one ``group`` run in one worker, in
  order, so that they share its in-process caches (built CasADi problems, solved grids);
  groups are handed out longest first (by the tasks' ``cost`` estimates), which keeps both
  cores busy to the end.

Identical units (same function and arguments, e.g. a claim's grid point that a model's study
draws too) run once; every step that planned one gets its value (the later ones with no time
of their own). Results come back in the tasks' order whatever the order of completion, so
the files a step writes from them are the same with any ``jobs``. A task that raises stops
the run: the remaining tasks are cancelled and the exception is raised in the caller (with
the worker's traceback attached by :mod:`concurrent.futures`).

Every task is timed where it runs: wall time (``time.perf_counter``) and CPU time of its
process (``time.process_time``, all threads), so that a timing table can say how much work a
step was, independently of how many other processes shared the cores.
"""

from __future__ import annotations

import importlib
import multiprocessing
import os
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass
from typing import Any

__all__ = ["Task", "Done", "call", "run_tasks", "default_jobs"]


@dataclass(frozen=True)
class Task:
    """One unit of work: ``fn`` (``"module:function"``) called with ``args``.

    ``cost`` is an estimate in seconds, used only to schedule the longest work first;
    ``group``: tasks with the same non-empty group run in one process, in order.
    ``key`` names the task's result for the step that planned it.
    """

    fn: str
    args: tuple[Any, ...] = ()
    cost: float = 1.0
    group: str = ""
    key: Any = None


@dataclass
class Done:
    """A finished task: its value, wall and CPU seconds where it ran."""

    task: Task
    value: Any = None
    wall_s: float = 0.0
    cpu_s: float = 0.0


def call(fn: str, args: Sequence[Any] = ()) -> Any:
    """Import ``module`` of ``"module:function"`` and call the function with ``args``."""
    module, _, name = fn.partition(":")
    return getattr(importlib.import_module(module), name)(*args)


def _run_group(items: list[tuple[str, tuple[Any, ...]]]) -> list[tuple[Any, float, float]]:
    """Run ``(fn, args)`` items in order in this process; ``(value, wall, cpu)`` each."""
    out = []
    for fn, args in items:
        t0, c0 = time.perf_counter(), time.process_time()
        value = call(fn, args)
        out.append((value, time.perf_counter() - t0, time.process_time() - c0))
    return out


def default_jobs() -> int:
    """Worker processes by default: the cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def _groups(tasks: Sequence[Task]) -> list[list[int]]:
    """Task indices grouped (a task without a group is its own), longest group first."""
    by: dict[str, list[int]] = {}
    for i, t in enumerate(tasks):
        by.setdefault(t.group or f"\0{i}", []).append(i)
    return sorted(by.values(), key=lambda g: -sum(tasks[i].cost for i in g))


def run_tasks(tasks: Sequence[Task], jobs: int = 1,
              on_done: Callable[[list[tuple[int, Done]]], None] | None = None,
              pool: ProcessPoolExecutor | None = None) -> list[Done]:
    """Run ``tasks``; return one :class:`Done` per task, in the order of ``tasks``.

    ``on_done([(index, done), ...])`` is called in this process after each group finishes
    (e.g. to write a step's files as soon as its tasks are done). With ``jobs > 1`` a
    ``pool`` may be given (it is not shut down here); otherwise one is created for the call.
    """
    twins = _twins(tasks)
    repeated = {i for later in twins.values() for i in later}
    if repeated:
        unique = [i for i in range(len(tasks)) if i not in repeated]
        inner = run_tasks([tasks[i] for i in unique], jobs, pool=pool, on_done=None if not
                          on_done else lambda items: on_done(_with_twins(items, unique, tasks,
                                                                         twins)))
        out: list[Done | None] = [None] * len(tasks)
        for k, i in enumerate(unique):
            out[i] = inner[k]
            for t in twins.get(i, []):
                out[t] = Done(tasks[t], inner[k].value, 0.0, 0.0)
        return out  # type: ignore[return-value]
    done: list[Done | None] = [None] * len(tasks)

    def record(group: list[int], results: list[tuple[Any, float, float]]) -> None:
        for i, (value, wall, cpu) in zip(group, results, strict=True):
            done[i] = Done(tasks[i], value, wall, cpu)
        if on_done:
            on_done([(i, done[i]) for i in group])  # type: ignore[misc]

    if jobs <= 1 and pool is None:
        for i, t in enumerate(tasks):  # in order: the reference, one process
            record([i], _run_group([(t.fn, t.args)]))
        return done  # type: ignore[return-value]
    own = pool is None
    pool = pool or make_pool(jobs)
    futures: dict[Future, list[int]] = {}
    try:
        for group in _groups(tasks):
            futures[pool.submit(_run_group, [(tasks[i].fn, tasks[i].args) for i in group])] \
                = group
        pending = set(futures)
        while pending:
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in sorted(finished, key=lambda f: futures[f][0]):
                record(futures[fut], fut.result())  # re-raises a task's exception here
    except BaseException:
        for fut in futures:
            fut.cancel()
        raise
    finally:
        if own:
            pool.shutdown(wait=True, cancel_futures=True)
    return done  # type: ignore[return-value]


def _twins(tasks: Sequence[Task]) -> dict[int, list[int]]:
    """Index of a unit -> the later units identical to it (same function and arguments)."""
    first: dict[tuple[str, tuple[Any, ...]], int] = {}
    twins: dict[int, list[int]] = {}
    for i, t in enumerate(tasks):
        try:
            j = first.setdefault((t.fn, t.args), i)
        except TypeError:  # unhashable arguments: never shared
            continue
        if j != i:
            twins.setdefault(j, []).append(i)
    return twins


def _with_twins(items: list[tuple[int, Done]], unique: list[int], tasks: Sequence[Task],
                twins: dict[int, list[int]]) -> list[tuple[int, Done]]:
    """Finished units of the de-duplicated run, indexed in ``tasks``, with their identical
    later units (same value, no time of their own)."""
    out = []
    for k, d in items:
        i = unique[k]
        out.append((i, Done(tasks[i], d.value, d.wall_s, d.cpu_s)))
        out.extend((t, Done(tasks[t], d.value, 0.0, 0.0)) for t in twins.get(i, []))
    return out


def make_pool(jobs: int) -> ProcessPoolExecutor:
    """``jobs`` spawned worker processes that end with this process (as a sweep's)."""
    from ..sweep.run import _die_with_parent

    return ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"),
                               initializer=_die_with_parent, initargs=(os.getpid(),))
