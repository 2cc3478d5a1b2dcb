"""Sweep grids: parsing, validation before anything runs, and lazy points."""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from ..scene import Scene, SceneError
from ..spec import show

__all__ = ["Grid", "parse_grid", "check_grids", "iter_points", "sweep_points", "n_points",
           "MAX_POINTS"]

#: the largest grid a sweep runs without ``force`` (a typo such as N = 10000000000 must not
#: start a job of years, nor allocate the points)
MAX_POINTS = 1_000_000


@dataclass(frozen=True)
class Grid:
    """``num`` values of param ``key`` from ``start`` to ``stop`` (inclusive, linear)."""

    key: str
    start: float
    stop: float
    num: int

    def values(self) -> np.ndarray:
        """The grid's values (``num`` of them, both ends included)."""
        return np.linspace(self.start, self.stop, self.num)


def parse_grid(text: str) -> Grid:
    """Parse ``KEY=START:STOP:N`` (the CLI's ``--grid``); :class:`SceneError` if malformed,
    non-finite or empty."""
    if not isinstance(text, str):
        raise SceneError(f"--grid: got {show(text)}, expected a string KEY=START:STOP:N")
    try:
        key, rng = text.split("=", 1)
        start, stop, num = rng.split(":")
        grid = Grid(key.strip(), float(start), float(stop), int(num))
    except ValueError:
        raise SceneError(f"--grid: got {show(text)}, expected KEY=START:STOP:N, "
                         "e.g. theta_A_deg=5:175:35") from None
    if not (math.isfinite(grid.start) and math.isfinite(grid.stop)):
        raise SceneError(f"--grid: {show(text)} has a non-finite bound; expected finite "
                         "START and STOP")
    if grid.num < 1:
        raise SceneError(f"--grid: N = {grid.num} in {show(text)} must be >= 1")
    return grid


def n_points(grids: Sequence[Grid]) -> int:
    """The number of points of the Cartesian product."""
    return math.prod(g.num for g in grids)


def check_grids(scene: Scene, grids: Sequence[Grid], force: bool = False) -> None:
    """Validate the grids against the scene's model before anything runs: known keys, no key
    twice, both bounds of each grid allowed for its param (a linear grid then stays inside an
    interval bound) and the scene valid at both ends of every grid, and at most
    :data:`MAX_POINTS` points unless ``force``."""
    if not grids or not all(isinstance(g, Grid) for g in grids):
        raise SceneError(f"--grid: got {show(grids)}, expected one or more grids "
                         "(parse_grid('KEY=START:STOP:N'))")
    keys = [g.key for g in grids]
    if len(set(keys)) != len(keys):
        raise SceneError(f"--grid: a key appears twice in {keys}")
    for g in grids:
        param = scene.spec.param(g.key)  # SceneError naming the key, with a close match
        for end in (g.start, g.stop):
            param.validate(end, f"--grid {g.key}")
            scene.with_params(**{g.key: end})  # the model's own checks, at the grid's ends
    total = n_points(grids)
    if total > MAX_POINTS and not force:
        raise SceneError(f"--grid: {total} points exceed the limit of {MAX_POINTS}; pass "
                         "--force (Python: force=True) to run a grid that large")


def iter_points(grids: Sequence[Grid]) -> Iterator[dict[str, float]]:
    """The points of the Cartesian product in a fixed order (the last grid varies fastest),
    generated lazily: a large grid is never held in memory."""
    keys = [g.key for g in grids]
    values = [g.values() if g.num <= MAX_POINTS else _LazyValues(g) for g in grids]
    for idx in itertools.product(*(range(g.num) for g in grids)):
        yield {k: float(v[i]) for k, v, i in zip(keys, values, idx, strict=True)}


class _LazyValues:
    """The values of a grid too large to hold, computed per index (as ``numpy.linspace``)."""

    def __init__(self, g: Grid):
        self.g, self.step = g, (g.stop - g.start) / (g.num - 1)

    def __getitem__(self, i: int) -> float:
        return self.g.stop if i == self.g.num - 1 else self.g.start + i * self.step


def sweep_points(grids: Sequence[Grid]) -> list[dict[str, float]]:
    """All points of the grids as a list (see :func:`iter_points`)."""
    keys = [g.key for g in grids]
    if len(set(keys)) != len(keys):
        raise SceneError(f"--grid: a key appears twice in {keys}")
    return list(iter_points(grids))
