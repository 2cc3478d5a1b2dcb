"""The one Markdown writer of ``claspopt bench``: tables from rows and columns, and a
section's text (title, intro, one table per group with its notes, figure links)."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

from ..benchcase import BenchSection, Column, Measured, Row

__all__ = ["cell", "markdown_table", "section_markdown"]


def cell(value: Any, column: Column) -> str:
    """``value`` as the text of a table cell of ``column``.

    ``None`` and non-finite numbers are ``column.missing`` (not measured); strings are shown
    as they are; numbers are scaled by ``column.scale`` and formatted with ``column.fmt``.
    """
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return column.missing
    if isinstance(value, str):
        return value
    if column.scale != 1.0:
        value = value * column.scale
    return format(value, column.fmt)


def markdown_table(columns: Sequence[Column], rows: Iterable[Row]) -> list[str]:
    """A Markdown table, one line per row (a key absent from a row is missing)."""
    lines = ["| " + " | ".join(c.header for c in columns) + " |",
             "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(cell(r.get(c.key), c) for c in columns) + " |" for r in rows]
    return lines


def _groups(section: BenchSection, measured: Measured) -> list[tuple[str, list[Row]]]:
    """(heading, rows) of each table: one group of all rows unless ``group_by``."""
    if section.group_by is None:
        return [("", measured.rows)]
    keys = dict.fromkeys(r[section.group_by] for r in measured.rows)
    groups = []
    for key in keys:
        rows = [r for r in measured.rows if r[section.group_by] == key]
        groups.append((section.group_title.format(**{**measured.info, **rows[0]}), rows))
    return groups


def section_markdown(section: BenchSection, measured: Measured) -> str:
    """The Markdown of one section: title, intro, tables with their notes, figure links."""
    lines = [section.title, ""]
    if section.intro:
        lines += [section.intro.format(**measured.info), ""]
    for heading, rows in _groups(section, measured):
        if heading:
            lines += [heading, ""]
        if section.columns:
            lines += [*markdown_table(section.columns, rows), ""]
        notes = section.notes(rows, measured.info) if section.notes else []
        if notes:
            lines += [*notes, ""]
    lines += [f"![{f.caption}]({f.file})" for f in section.figures]
    return "\n".join(lines).rstrip("\n") + "\n"
