"""Graded segment meshes of the half-rods of method ``nlp``.

A half-rod of reference length ``half`` is cut into segments of length ``fine`` from the
apex over the contact window, then into segments growing geometrically by ``growth`` up to
``max_ratio * fine`` toward the clamp (the clamp's bending layer at high load is
``sqrt(Bbar/f_z) ~ 0.5 D`` wide, so the coarse part stays a few ``fine`` long), scaled so that
the lengths add up to ``half`` exactly. The apex is a mesh node (the symmetry point).

With ``clamp_window`` > 0 the last ``clamp_window`` of the half-rod is cut into segments of
length ``fine`` too and the coarse part grows from both ends (issue 13): the clamp's bending
layer on segments of 4 ``fine`` carried most of the wall distance's error (configuration 4,
Kirchhoff, f_z = 0.1: h 4.5e-3 off ``rod_on_cylinder``'s c_z at mesh 0.05 one-sided, 3.8e-4
with 1.5 D of fine segments at the clamp).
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


def _ramp(fine: float, growth: float, max_ratio: float) -> list[float]:
    """Segment lengths growing geometrically from ``fine`` up to ``max_ratio * fine``."""
    out, length = [], fine
    while length < max_ratio * fine - 1e-12 * fine:
        length = min(length * growth, max_ratio * fine)
        out.append(length)
    return out


def _coarse(rest: float, fine: float, growth: float, max_ratio: float, both: bool
            ) -> list[float]:
    """Segments filling ``rest``: growing from ``fine`` (and, if ``both``, shrinking back to
    ``fine`` at the far end), scaled to add up to ``rest``."""
    ramp = _ramp(fine, growth, max_ratio)
    top = max_ratio * fine
    while ramp and (2 if both else 1) * sum(ramp) > rest:
        ramp.pop()
        top = ramp[-1] if ramp else fine
    used = (2 if both else 1) * sum(ramp)
    n_top = max(0, int(round((rest - used) / top)))
    coarse = ramp + [top] * n_top + (ramp[::-1] if both else [])
    if not coarse:
        coarse = [rest]
    return list(np.asarray(coarse) * rest / sum(coarse))


def _one_sided(rest: float, fine: float, growth: float, max_ratio: float, half: float
               ) -> list[float]:
    """Segments filling ``rest`` growing from ``fine`` toward the clamp."""
    coarse: list[float] = []
    length = fine
    while sum(coarse) < rest:
        length = min(length * growth, max_ratio * fine)
        coarse.append(length)
    if len(coarse) > 1 and sum(coarse[:-1]) > rest - 0.5 * coarse[-1]:
        coarse.pop()
    return list(np.asarray(coarse) * rest / sum(coarse))


def graded_mesh(half: float, fine: float, window: float, growth: float = 1.15,
                max_ratio: float = 4.0, clamp_window: float = 0.0) -> Mesh:
    """The graded mesh of a half-rod of length ``half`` (module docstring); with
    ``clamp_window`` > 0 the last ``clamp_window`` of the rod is cut into segments of
    length ``fine`` too, the coarse part growing from both ends."""
    n_fine = max(1, min(int(math.ceil(window / fine - 1e-9)), int(math.floor(half / fine))))
    rest = half - n_fine * fine
    n_clamp = int(math.ceil(clamp_window / fine - 1e-9)) if clamp_window > 0 else 0
    uniform = n_clamp > 0 and rest - n_clamp * fine < 2.0 * fine
    if uniform:
        # the windows overlap: the rest of the rod in segments of about ``fine``
        n_clamp = 0
    rest -= n_clamp * fine
    if rest > 1e-12 * half and uniform:
        n_rest = max(1, int(round(rest / fine)))
        coarse = [rest / n_rest] * n_rest
    elif rest > 1e-12 * half and n_clamp:
        coarse = _coarse(rest, fine, growth, max_ratio, True)
    elif rest > 1e-12 * half:
        coarse = _one_sided(rest, fine, growth, max_ratio, half)
    else:
        n_fine = max(1, int(round(half / fine)))
        fine = half / n_fine
        coarse = []
    h = tuple([fine] * n_fine + coarse + [fine] * n_clamp)
    return Mesh(h=h, n_window=min(n_fine, len(h)), fine=fine)
