"""What a model's benchmark module declares for ``claspopt bench`` (a leaf: the model packages
import it, the harness in :mod:`claspopt.reporting.bench` runs what they declare).

A bench module exposes ``BENCHES: dict[str, BenchSection]`` and is named in its model's
``ModelSpec.benches``. A section is data plus small functions: ``measure(quick)`` solves and
times (with :func:`claspopt.numerics.timing.median_time`, the one timer) and returns a
:class:`Measured` (rows of plain values and section-wide ``info``); the harness writes the
tables (``columns``), the notes, the figures and the recorded accuracy-versus-time rows from
it. Nothing here reads a clock, writes a file or imports matplotlib.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

__all__ = ["Row", "Measured", "Column", "Series", "Panel", "Figure", "BenchSection", "fastest"]

#: one measured row: plain values keyed by name (``None``: not measured, shown as missing)
Row = dict[str, Any]


@dataclass(frozen=True)
class Measured:
    """What a section's ``measure(quick)`` returns: table rows and section-wide values
    (references, repetition counts, fitted exponents...) that the templates and notes use."""

    rows: list[Row]
    info: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Column:
    """One column of a section's table: ``format(row[key] * scale, fmt)``; ``missing`` for a
    value that is ``None`` or not finite."""

    header: str
    key: str
    fmt: str = ""
    scale: float = 1.0
    missing: str = "—"


@dataclass(frozen=True)
class Series:
    """One curve of a panel: ``(x, y)`` points in drawing order, a Matplotlib format string
    (``"o-"``: markers and line, ``"o"``: markers only) and optional per-point labels."""

    label: str
    points: Sequence[tuple[float, float]]
    style: str = "o-"
    annotations: Sequence[str] = ()


@dataclass(frozen=True)
class Panel:
    """One log-log panel (error versus time). ``y`` below ``floor`` is drawn at ``floor``
    (a log axis cannot show an error of 0); ``hlines``/``vlines`` mark targets."""

    title: str
    xlabel: str
    ylabel: str
    series: Sequence[Series]
    floor: float = 0.0
    hlines: Sequence[float] = ()
    vlines: Sequence[float] = ()
    legend: bool = True


@dataclass(frozen=True)
class Figure:
    """A PNG of the section, linked from its Markdown as ``![caption](file)``.

    Either ``panels`` (error-versus-time panels from the measured data, drawn by the harness)
    or, for a figure that is not of that kind, ``draw(measured, fig)``: draws on a Matplotlib
    figure it is handed, from data only. ``size`` is that of one panel (of the whole figure
    for ``draw``); ``title`` is a :meth:`str.format` template filled from ``Measured.info``.
    """

    file: str
    caption: str
    panels: Callable[[Measured], Sequence[Panel]] | None = None
    draw: Callable[[Measured, Any], None] | None = None
    title: str = ""
    size: tuple[float, float] = (5.0, 4.0)
    sharey: bool = False


@dataclass(frozen=True)
class BenchSection:
    """One benchmark of ``claspopt bench`` (``--only NAME`` selects it by its key in
    ``BENCHES``).

    Attributes
    ----------
    title
        The Markdown heading, with its level (``"## ..."`` or ``"### ..."``).
    measure
        ``measure(quick) -> Measured``: solves, times with the one timer, returns the data.
    intro
        Paragraph under the title: a :meth:`str.format` template filled from ``info``.
    columns
        The table (none: no table).
    group_by, group_title
        One table per value of ``row[group_by]``, each under ``group_title`` (a template
        filled from ``info`` and the group's first row).
    notes
        ``notes(rows, info) -> lines`` after each table (headlines, ratios against the
        baseline); computed from the measured rows, never timed.
    figures
        The section's figures.
    accuracy
        ``accuracy(measured) -> rows`` with ``case``, ``method``, ``setting``, ``error``,
        ``time_s``: the points of this section in the accuracy-versus-time figure.
    save
        ``save(measured) -> JSON-able data`` written to ``<name>.json``.
    in_reproduce
        ``False``: ``claspopt reproduce`` leaves the section to ``claspopt bench`` even if it
        has figures or accuracy rows (a section of minutes per solve).
    reproduce
        ``reproduce() -> Measured``: the reproduce-sized measurement, the rows the report's
        figures need (typically one setting per method and a cheaper reference, the same row
        keys as ``measure``); ``None``: ``reproduce`` runs ``measure(True)``. The full study
        stays in ``claspopt bench``.
    """

    title: str
    measure: Callable[[bool], Measured]
    intro: str = ""
    columns: tuple[Column, ...] = ()
    group_by: str | None = None
    group_title: str = ""
    notes: Callable[[list[Row], dict[str, Any]], list[str]] | None = None
    figures: tuple[Figure, ...] = ()
    accuracy: Callable[[Measured], Iterable[Row]] | None = None
    save: Callable[[Measured], Any] | None = None
    in_reproduce: bool = True
    reproduce: Callable[[], Measured] | None = None


def fastest(rows: Iterable[Row], target: float, error: str = "error", time: str = "time_s",
            where: Callable[[Row], bool] | None = None) -> Row | None:
    """The row with the least ``row[time]`` among those with ``row[error] <= target`` (and
    ``where(row)``); ``None`` if no row reaches the target. Missing values never qualify."""
    ok = [r for r in rows if r.get(error) is not None and r.get(time) is not None
          and r[error] <= target and (where is None or where(r))]
    return min(ok, key=lambda r: r[time], default=None)
