"""The one benchmark timer: the median of ``repeat`` timed runs after one warm-up run.

Every time that ``claspopt bench`` prints, ratios included, comes from :func:`median_time`;
the bench modules pass it the call to time and never read a clock themselves. Tests never
assert wall-clock times (they test this function with a fake clock).
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

__all__ = ["Timing", "median_time"]


@dataclass(frozen=True)
class Timing:
    """What :func:`median_time` measured.

    ``seconds`` is the median wall time of one call, ``samples`` the time of one call in each
    sample, ``value`` what the last timed call returned (so that the caller need not call
    again to get the result whose error it reports).
    """

    seconds: float
    samples: tuple[float, ...]
    value: Any


def median_time(fn: Callable[[], Any], repeat: int = 5, *, setup: Callable[[], Any] | None = None,
                min_time: float = 0.0,
                clock: Callable[[], float] = time.perf_counter,
                warmup: bool = True) -> Timing:
    """Median wall time of one call of ``fn``, over ``repeat`` samples after a warm-up call.

    The warm-up call (untimed) pays the one-off costs (imports, plugin loading, caches) that a
    repeated solve does not. ``setup``, if given, runs untimed before the warm-up and before
    every sample: it puts back the state that ``fn`` starts from (e.g. the warm-start point of
    a re-solve), so that every sample measures the same thing. With ``min_time > 0`` each
    sample runs ``fn`` often enough to last about ``min_time`` seconds (estimated from the
    warm-up call), so that timer resolution does not matter for sub-millisecond calls; that
    needs ``fn`` to be repeatable without ``setup``.

    Parameters
    ----------
    fn
        The call to time.
    repeat
        Number of timed samples (>= 1).
    setup
        Untimed call before the warm-up and before each sample.
    min_time
        Least duration of one sample in seconds (0: one call per sample).
    clock
        Monotonic clock in seconds (tests pass a fake one).
    warmup
        ``False``: no warm-up call, every sample is a first call (for calls of minutes that
        build their own problems, where a warm-up would only double the cost).

    Returns
    -------
    Timing
        The median time of one call, the per-call time of each sample and the last value.
    """
    if repeat < 1:
        raise ValueError(f"repeat: got {repeat}, expected >= 1")
    if setup is not None and min_time > 0:
        raise ValueError("min_time > 0 calls fn several times per sample: no setup allowed")
    if setup is not None:
        setup()
    if not warmup and min_time > 0:
        raise ValueError("min_time > 0 estimates the repetitions from the warm-up call")
    number = 1
    if warmup:
        t0 = clock()
        value = fn()
        once = max(clock() - t0, 1e-9)
        number = max(1, int(min_time / once)) if min_time > 0 else 1
    samples = []
    for _ in range(repeat):
        if setup is not None:
            setup()
        t0 = clock()
        for _ in range(number):
            value = fn()
        samples.append((clock() - t0) / number)
    return Timing(statistics.median(samples), tuple(samples), value)
