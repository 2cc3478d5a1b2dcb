"""Graded segment meshes of the half-rods of method ``nlp``.

A half-rod of reference length ``half`` is cut into segments of length ``fine`` from the
apex over the contact window, then into segments growing geometrically by ``growth`` up to
``max_ratio * fine`` toward the clamp (the clamp's bending layer at high load is
``sqrt(Bbar/f_z) ~ 0.5 D`` wide, so the coarse part stays a few ``fine`` long), scaled so that
the lengths add up to ``half`` exactly. The apex is a mesh node (the symmetry point).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Mesh", "graded_mesh"]


@dataclass(frozen=True)
class Mesh:
    """Segment lengths ``h`` of one half-rod; ``n_window`` segments lie in the contact
    window (the first ones, all of length ``fine``)."""

    h: tuple[float, ...]
    n_window: int
    fine: float

    @property
    def n(self) -> int:
        """Number of segments."""
        return len(self.h)

    @property
    def nodes(self) -> np.ndarray:
        """Reference arc length of the nodes from the apex."""
        return np.concatenate([[0.0], np.cumsum(self.h)])

    @property
    def window_length(self) -> float:
        """Reference arc length of the contact window."""
        return float(sum(self.h[:self.n_window]))


def graded_mesh(half: float, fine: float, window: float, growth: float = 1.15,
                max_ratio: float = 4.0) -> Mesh:
    """The graded mesh of a half-rod of length ``half`` (module docstring)."""
    n_fine = max(1, min(int(math.ceil(window / fine - 1e-9)), int(math.floor(half / fine))))
    rest = half - n_fine * fine
    coarse: list[float] = []
    if rest > 1e-12 * half:
        length = fine
        while sum(coarse) < rest:
            length = min(length * growth, max_ratio * fine)
            coarse.append(length)
        if len(coarse) > 1 and sum(coarse[:-1]) > rest - 0.5 * coarse[-1]:
            coarse.pop()
        coarse = list(np.asarray(coarse) * rest / sum(coarse))
    else:
        n_fine = max(1, int(round(half / fine)))
        fine = half / n_fine
    h = tuple([fine] * n_fine + coarse)
    return Mesh(h=h, n_window=min(n_fine, len(h)), fine=fine)
