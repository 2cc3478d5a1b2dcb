"""The one figure writer of ``claspopt bench``: log-log error-versus-time panels from the
measured rows (each section's figures and the accuracy-versus-time figure of all models),
and the file handling of a figure that a bench module draws itself from data."""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

from ..benchcase import Figure, Measured, Panel, Series

__all__ = ["save_figure", "draw_panels", "section_figure", "accuracy_figure"]

DPI = 120


def save_figure(path: Path, draw: Callable[[Any], None], size: tuple[float, float],
                title: str = "") -> Path:
    """Create a Matplotlib figure of ``size`` inches, ``draw(fig)`` on it, add ``title``,
    save it as ``path`` (PNG) and close it."""
    import matplotlib

    matplotlib.use("Agg")  # files only, also without a display
    import matplotlib.pyplot as plt

    path.parent.mkdir(parents=True, exist_ok=True)
    fig = plt.figure(figsize=size)
    try:
        draw(fig)
        if title:
            fig.suptitle(title, fontsize=10)
        fig.tight_layout()
        fig.savefig(path, dpi=DPI)
    finally:
        plt.close(fig)
    return path


def _label_log_axis(axis: Any) -> None:
    """Plain tick labels; on an axis spanning less than ~1.5 decades also at 2 and 5, so that
    every panel has labelled ticks (but never the crowded default of every minor tick)."""
    from matplotlib import ticker

    lo, hi = sorted(axis.get_view_interval())
    if lo <= 0 or hi / lo >= 30:
        axis.set_minor_formatter(ticker.NullFormatter())
        return

    def minor(v: float, _pos: object) -> str:
        lead = round(v / 10 ** math.floor(math.log10(v) + 1e-9))
        return f"{v:g}" if lead in (2, 5) else ""

    axis.set_major_formatter(ticker.FuncFormatter(lambda v, _pos: f"{v:g}"))
    axis.set_minor_formatter(ticker.FuncFormatter(minor))


def draw_panels(fig: Any, panels: Sequence[Panel], sharey: bool = False) -> None:
    """Draw ``panels`` side by side on ``fig``: log-log curves, target lines, legends."""
    from matplotlib import colormaps

    axes = fig.subplots(1, len(panels), sharey=sharey, squeeze=False)[0]
    most = max((len(p.series) for p in panels), default=0)
    colors = colormaps["tab20" if most > 10 else "tab10"].colors  # one colour per curve
    for ax, panel in zip(axes, panels, strict=True):
        ax.set_prop_cycle(color=colors)
        for s in panel.series:
            _draw_series(ax, s, panel.floor)
        for y in panel.hlines:
            ax.axhline(y, color="0.3", ls=":", lw=0.9)
        for x in panel.vlines:
            ax.axvline(x, color="0.3", ls=":", lw=0.9)
        ax.set(title=panel.title, xlabel=panel.xlabel, ylabel=panel.ylabel)
        ax.title.set_fontsize(9)
        ax.grid(alpha=0.3, which="both")
        _label_log_axis(ax.xaxis)
        _label_log_axis(ax.yaxis)
        if panel.legend and panel.series:
            ax.legend(fontsize=6 if most > 6 else 8, loc="best", framealpha=0.6)


def _draw_series(ax: Any, s: Series, floor: float) -> None:
    pts = [(x, max(y, floor)) for x, y in s.points]
    if not pts:
        return
    xs, ys = zip(*pts, strict=True)
    ax.loglog(xs, ys, s.style, label=s.label, ms=5)
    for (x, y), text in zip(pts, s.annotations, strict=False):
        ax.annotate(text, (x, y), fontsize=6)


def section_figure(out: Path, figure: Figure, measured: Measured) -> Path:
    """Write one figure of a section: its panels, or its own ``draw`` on a fresh figure."""
    title = figure.title.format(**measured.info)
    if figure.draw is not None:
        draw = figure.draw
        return save_figure(out / figure.file, lambda fig: draw(measured, fig), figure.size,
                           title)
    if figure.panels is None:
        raise ValueError(f"figure {figure.file}: needs panels or draw")
    panels = list(figure.panels(measured))
    w, h = figure.size
    return save_figure(out / figure.file, lambda fig: draw_panels(fig, panels, figure.sharey),
                       (w * len(panels), h), title)


def _series_label(row: dict) -> str:
    # one curve per method and variant: the first item of a setting is the refinement
    # parameter (mesh, tolerance), the rest names the variant (degree, blocks, ...)
    rest = ", ".join(row["setting"].split(", ")[1:])
    return f"{row['method']} {rest}".strip()


def accuracy_figure(out: Path, names: Iterable[str] | None = None) -> Path | None:
    """Accuracy versus wall time, one panel per model, from the ``bench_rows_<name>.json`` in
    ``out`` (of ``names`` only, if given: a file of an older bench is then ignored), one
    representative case per model: the first one recorded."""
    files = sorted(out.glob("bench_rows_*.json"))
    if names is not None:
        files = [f for f in files if f.stem.removeprefix("bench_rows_") in set(names)]
    rows = [r for f in files for r in json.loads(f.read_text())]
    if not rows:
        return None
    panels = []
    for model in dict.fromkeys(r["model"] for r in rows):
        sub = [r for r in rows if r["model"] == model]
        sub = [r for r in sub if r["case"] == sub[0]["case"]]
        series = [Series(label, [(r["time_s"] * 1e3, r["error"]) for r in sub
                                 if _series_label(r) == label])  # in refinement order
                  for label in dict.fromkeys(_series_label(r) for r in sub)]
        panels.append(Panel(f"{model}: {sub[0]['case']}", "median wall time per solve (ms)",
                            "error", series, floor=1e-16))
    return save_figure(out / "fig_accuracy_vs_time.png", lambda fig: draw_panels(fig, panels),
                       (5.6 * len(panels), 4.8),
                       "Accuracy versus wall time (claspopt bench); errors of 0 drawn at 1e-16")
