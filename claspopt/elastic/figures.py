"""Plot helpers of the elastic clasp for ``claspopt reproduce`` (matplotlib, any backend; the
reproduce step uses Agg). They take plain data, the outputs of the output contract
(:mod:`claspopt.elastic.spec`), so they can be drawn from stored results or synthetic data:

* :func:`plot_contact_over_diamond`: one result's contact pairs, mirrored to the four
  quadrants of the (s_A, s_B) plane, over the ideal clasp's diamond at the same opening angles
  (main text Fig. 3);
* :func:`plot_angles_vs_load`: theta_A and theta_B against f_z, one colour per effect set, a
  rod-on-cylinder curve beside them (main text Fig. 2e, f);
* :func:`plot_force_displacement`: the wall distance h against f_z per curve.

A "result" is a :class:`claspopt.result.Result`, a dict ``{"values": ..., "arrays": ...}`` (as
``Result.to_dict(arrays=True)``), or one flat dict of values and arrays.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from .geometry import Halves
from .ideal_reference import diamond

__all__ = ["plot_contact_over_diamond", "plot_angles_vs_load", "plot_force_displacement"]

_QUADRANTS = ((1, 1), (-1, 1), (-1, -1), (1, -1))


def _get(result: Any, key: str, default: Any = None) -> Any:
    """A value or array of a result in any of the accepted forms."""
    for table in ("values", "arrays"):
        # a dict's .values is its method: look a Mapping's tables up by key
        t = result.get(table) if isinstance(result, Mapping) else getattr(result, table, None)
        if isinstance(t, Mapping) and key in t:
            return t[key]
    if isinstance(result, Mapping) and key in result:
        return result[key]
    return default


def plot_contact_over_diamond(ax, result: Any, levels: tuple[float, ...] | None = (0.01, 0.05),
                              title: str | None = None):
    """The elastic contact pairs (filled, size by ``contact_force`` if given) mirrored to the
    four quadrants; contours of the *pair* surface gap ``|r_A(s_A) - r_B(s_B)| - D`` over the
    (s_A, s_B) plane at ``levels`` (and its overlap region < 0 shaded, for compliant contact),
    from the result's centrelines if it has them: the 1D model's analogue of a contact patch
    seen at a resolution eps (main text Fig. 3); the ideal clasp's diamond at the result's
    ``theta_A_deg``, ``theta_B_deg`` (black line)."""
    thA, thB = float(_get(result, "theta_A_deg")), float(_get(result, "theta_B_deg"))
    sA, sB = diamond(thA, thB)
    loop_A = np.concatenate([sA, sA[::-1], -sA, -sA[::-1]])
    loop_B = np.concatenate([sB, -sB[::-1], -sB, sB[::-1]])
    ax.plot(loop_A, loop_B, "k-", lw=1.2, label="ideal clasp diamond")
    if levels and _get(result, "x_A") is not None:
        ext = 1.4 * max(float(sA[-1]), float(sB[0]), 0.5)
        a, b, gap = _pair_gap_field(result, ext)
        if np.min(gap) < 0.0:
            ax.contourf(a, b, gap, levels=[np.min(gap), 0.0], colors=["tab:orange"],
                        alpha=0.35)
        styles = ["-", "--", ":", "-."] * len(levels)
        lv = sorted(levels)
        ax.contour(a, b, gap, levels=lv, colors="tab:blue", linewidths=0.8,
                   linestyles=styles[:len(lv)])
        for v, ls in zip(lv, styles, strict=False):
            ax.plot([], [], color="tab:blue", lw=0.8, ls=ls, label=f"pair surface gap {v:g} D")
    cA = np.asarray(_get(result, "contact_s_A", []), dtype=float).ravel()
    cB = np.asarray(_get(result, "contact_s_B", []), dtype=float).ravel()
    force = _get(result, "contact_force")
    size = 18.0
    if force is not None and np.size(force) == cA.size and cA.size and np.max(force) > 0:
        f = np.abs(np.asarray(force, dtype=float).ravel())
        size = np.tile(8.0 + 60.0 * f / f.max(), 4)
    if cA.size:
        ax.scatter(*_mirror(cA, cB), s=size, color="tab:red", zorder=3,
                   label="elastic contact pairs")
    ax.set_xlabel(r"$s_A / D$")
    ax.set_ylabel(r"$s_B / D$")
    ax.set_aspect("equal", adjustable="datalim")
    ax.axhline(0, color="0.8", lw=0.5, zorder=0)
    ax.axvline(0, color="0.8", lw=0.5, zorder=0)
    ax.set_title(title or rf"$\theta_A = {thA:.1f}^\circ$, $\theta_B = {thB:.1f}^\circ$")
    ax.legend(loc="upper right", fontsize="x-small", framealpha=0.8)
    return ax


def _mirror(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return (np.concatenate([i * a for i, _ in _QUADRANTS]),
            np.concatenate([j * b for _, j in _QUADRANTS]))


def _pair_gap_field(result: Any, extent: float, n: int = 241
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The pair surface gap on an n x n grid of [-extent, extent]^2 in (s_A, s_B), from the
    centrelines' splines (:class:`claspopt.elastic.geometry.Halves`), by the mirror symmetry
    of both rods; outside a half-rod's samples the gap is left undefined (NaN)."""
    h = Halves(*(_get(result, k) for k in ("s_A", "x_A", "z_A", "s_B", "y_B", "z_B")),
               _get(result, "diam_A"), _get(result, "diam_B"))
    g = np.linspace(-extent, extent, n)
    pa, pb = h.curve("A").spline(g), h.curve("B").spline(g)  # the mirrored splines
    dA = np.interp(np.abs(g), h.s_A, h.diam_A)
    dB = np.interp(np.abs(g), h.s_B, h.diam_B)
    diff = pa[None, :, :] - pb[:, None, :]  # rows: s_B, columns: s_A
    gap = np.linalg.norm(diff, axis=2) - 0.5 * (dA[None, :] + dB[:, None])
    gap[:, np.abs(g) > h.s_A[-1]] = np.nan
    gap[np.abs(g) > h.s_B[-1], :] = np.nan
    A, B = np.meshgrid(g, g)
    return A, B, gap


def plot_angles_vs_load(ax, curves: Mapping[str, Any], rods: tuple[str, ...] = ("A", "B"),
                        cylinder: Mapping[str, Any] | None = None,
                        key: str = "theta_{rod}_deg", logx: bool = True,
                        title: str | None = None):
    """Opening angles against the load: ``curves`` maps a label (the effect set) to a mapping
    with ``f_z`` and ``theta_A_deg``/``theta_B_deg`` arrays (or another angle definition via
    ``key``, e.g. ``"theta_{rod}_eps01_deg"``); one colour per curve, solid for rod A and dashed
    for rod B. ``cylinder``: the rod-on-cylinder curve (``f_z`` and ``theta_deg``, or
    ``theta_A_deg``/``theta_B_deg``), drawn black dotted beside them."""
    styles = {"A": "-", "B": "--"}
    for i, (label, c) in enumerate(curves.items()):
        f = np.asarray(_get(c, "f_z"), dtype=float)
        for rod in rods:
            y = _get(c, key.format(rod=rod))
            if y is None:
                continue
            ax.plot(f, np.asarray(y, dtype=float), styles.get(rod, "-"), color=f"C{i}",
                    marker=".", ms=3, label=f"{label} ({rod})")
    if cylinder is not None:
        f = np.asarray(_get(cylinder, "f_z"), dtype=float)
        per_rod = [(rod, _get(cylinder, f"theta_{rod}_deg")) for rod in rods]
        per_rod = [(r, y) for r, y in per_rod if y is not None] or [
            ("", _get(cylinder, "theta_deg"))]
        for rod, y in per_rod:
            ax.plot(f, np.asarray(y, dtype=float), ":", color="k", lw=1.5,
                    label=f"rod on cylinder {rod}".rstrip())
    if logx:
        ax.set_xscale("log")
    ax.set_xlabel(r"$f_z = F_z / EA$")
    ax.set_ylabel(r"opening angle $\theta$ (deg)")
    if title:
        ax.set_title(title)
    ax.legend(fontsize="x-small", ncol=2)
    return ax


def plot_force_displacement(ax, curves: Mapping[str, Any], title: str | None = None):
    """Wall distance ``h`` against the load ``f_z``, one line per curve (``curves`` maps a
    label to a mapping with ``f_z`` and ``h`` arrays)."""
    for i, (label, c) in enumerate(curves.items()):
        f = np.asarray(_get(c, "f_z"), dtype=float)
        h = np.asarray(_get(c, "h"), dtype=float)
        order = np.argsort(f)
        ax.plot(f[order], h[order], "-", color=f"C{i}", marker=".", ms=3, label=label)
    ax.set_xlabel(r"$f_z = F_z / EA$")
    ax.set_ylabel(r"wall distance $h = H / D$")
    if title:
        ax.set_title(title)
    ax.legend(fontsize="small")
    return ax
