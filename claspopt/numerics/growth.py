"""Cost growth: how a method's time grows with its size (issue 12, item 5). Model-free.

A :class:`GrowthCase` names a method, what its size ``n`` counts (mesh intervals, Chebyshev
degree, grid points), the sizes, and ``make(n)``, which builds what is fixed at that size and
returns the call to time. :func:`measure_growth` times every size with the one timer
(:func:`claspopt.numerics.timing.median_time`: median of ``repeat`` samples after an untimed
warm-up call, which pays one-off costs such as building and caching a problem; the sizes are
timed round-robin, one sample each per round) and fits the
exponent ``p`` of ``time ~ n^p``: the least-squares slope of ``log t`` against ``log n``
(:func:`fit_exponent`), over all sizes of the case. ``p`` describes the measured range only:
fixed per-call overheads pull it below the asymptotic order at small sizes.

A case may instead supply measured ``(sizes, times)`` itself (``measured``), for a method
whose sizes are the levels of one run (the clasp NLP's mesh sequence).
"""

from __future__ import annotations

import statistics
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .timing import median_time

__all__ = ["GrowthCase", "fit_exponent", "measure_growth"]


@dataclass(frozen=True)
class GrowthCase:
    """One method's cost against its size.

    Attributes
    ----------
    model, method:
        What is timed (a label for the table; ``method`` may name a part, e.g. "shooting:
        one quadrature step").
    size:
        What ``n`` counts, e.g. ``"collocation intervals"``.
    sizes:
        The sizes, ascending (at least two).
    make:
        ``make(n) -> call``: the call to time at size ``n`` (built outside the timing).
    repeat, min_time:
        Rounds over the sizes (the time is the median over the rounds) and the least
        duration of one sample (:func:`~claspopt.numerics.timing.median_time`).
    measured:
        Instead of ``make``: ``measured() -> (sizes, times in seconds)`` from one run.
    note:
        What the time covers (shown in the table).
    """

    model: str
    method: str
    size: str
    sizes: Sequence[int] = ()
    make: Callable[[int], Callable[[], Any]] | None = None
    repeat: int = 3
    min_time: float = 0.0
    measured: Callable[[], tuple[Sequence[float], Sequence[float]]] | None = None
    note: str = ""


def fit_exponent(sizes: Sequence[float], times: Sequence[float]) -> float:
    """The slope p of the least-squares line of ``log(times)`` against ``log(sizes)``
    (``time ~ size^p``); needs at least two distinct sizes and positive times."""
    n, t = np.asarray(sizes, dtype=float), np.asarray(times, dtype=float)
    if n.size < 2 or np.unique(n).size < 2:
        raise ValueError(f"fit_exponent: got sizes {list(n)}, expected two distinct or more")
    if np.any(n <= 0) or np.any(t <= 0):
        raise ValueError("fit_exponent: sizes and times must be positive")
    return float(np.polyfit(np.log(n), np.log(t), 1)[0])


def _times(case: GrowthCase) -> tuple[list[float], list[float]]:
    if case.measured is not None:
        sizes, times = case.measured()
        return [float(n) for n in sizes], [float(t) for t in times]
    if case.make is None:
        raise ValueError(f"GrowthCase {case.method!r}: give make or measured")
    calls = [case.make(n) for n in case.sizes]
    samples: list[list[float]] = [[] for _ in calls]
    # round-robin over the sizes, so that a slow spell of a shared machine hits every size
    # alike instead of bending the fit; the warm-up call only in the first round (except with
    # min_time, where the timer needs it to estimate the repetitions)
    for r in range(case.repeat):
        for i, call in enumerate(calls):
            t = median_time(call, 1, min_time=case.min_time,
                            warmup=r == 0 or case.min_time > 0)
            samples[i].append(t.seconds)
    return [float(n) for n in case.sizes], [statistics.median(s) for s in samples]


def measure_growth(cases: Sequence[GrowthCase]) -> list[dict[str, Any]]:
    """One row per case: model, method, size, note, ``sizes`` and ``times_s`` (lists),
    ``exponent`` (:func:`fit_exponent`) and the readable ``sizes_text``, ``times_text``
    (milliseconds)."""
    rows = []
    for case in cases:
        sizes, times = _times(case)
        rows.append({"model": case.model, "method": case.method, "size": case.size,
                     "note": case.note, "sizes": sizes, "times_s": times,
                     "exponent": fit_exponent(sizes, times),
                     "sizes_text": ", ".join(f"{n:g}" for n in sizes),
                     "times_text": ", ".join(f"{1e3 * t:.3g}" for t in times)})
    return rows
