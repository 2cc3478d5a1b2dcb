"""Wall-clock timing for benchmarks (never used by tests)."""

from __future__ import annotations

import statistics
import timeit
from collections.abc import Callable

__all__ = ["median_time"]


def median_time(fn: Callable[[], object], repeat: int = 7, min_time: float = 0.05) -> float:
    """Median wall time of one call of ``fn`` in seconds.

    Each of ``repeat`` samples runs ``fn`` enough times (found by ``timeit.Timer.autorange``,
    at least ``min_time`` seconds per sample) to make timer resolution irrelevant.
    """
    timer = timeit.Timer(fn)
    number, elapsed = timer.autorange()
    while elapsed < min_time:
        number *= 2
        elapsed = timer.timeit(number)
    samples = [t / number for t in timer.repeat(repeat=repeat, number=number)]
    return statistics.median(samples)
