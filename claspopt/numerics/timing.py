"""Wall-clock timing for benchmarks (never used by tests)."""

from __future__ import annotations

import statistics
import time
import timeit
from collections.abc import Callable

__all__ = ["median_time"]


def median_time(fn: Callable[[], object], repeat: int = 7, min_time: float = 0.05) -> float:
    """Median wall time of one call of ``fn`` in seconds.

    Each of ``repeat`` samples runs ``fn`` often enough to last about ``min_time`` seconds
    (estimated from one warm-up call), so that timer resolution does not matter.
    """
    t0 = time.perf_counter()
    fn()
    once = max(time.perf_counter() - t0, 1e-7)
    number = max(1, int(min_time / once))
    samples = timeit.Timer(fn).repeat(repeat=repeat, number=number)
    return statistics.median(s / number for s in samples)
