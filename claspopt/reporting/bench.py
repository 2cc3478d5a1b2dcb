"""``claspopt bench``: accuracy versus wall time of every model and method against baselines.

The protocol between this harness and the model packages:

* each model's :class:`~claspopt.spec.ModelSpec` names its bench modules (``benches``); each
  exposes ``BENCHES: dict[name, BenchSection]`` (:mod:`claspopt.benchcase`, a leaf) and
  imports nothing from :mod:`claspopt.reporting`;
* a section's ``measure(quick)`` solves and times, and returns a
  :class:`~claspopt.benchcase.Measured` (rows and section-wide info). Every time is taken by
  the one timer, :func:`claspopt.numerics.timing.median_time`: the median of ``repeat`` runs
  after a warm-up run. A section runs in one process (``claspopt bench``: all in this one;
  ``claspopt reproduce``: each section in one of its worker processes), so every ratio
  against a baseline compares timings taken in the same process;
* from the measured data this harness writes the tables (:mod:`.bench_tables`, the one
  Markdown writer), the figures (:mod:`.bench_figures`, the one figure writer), the section's
  ``<name>.json`` if it has ``save``, and ``bench_rows_<name>.json`` (case, method, setting,
  error, time) from which ``fig_accuracy_vs_time.png`` draws one panel per model.

``bench.md`` is the sections in registry order, each followed by how long it ran.
"""

from __future__ import annotations

import importlib
import json
import time
from collections.abc import Iterable
from pathlib import Path

from tqdm import tqdm

from ..benchcase import BenchSection, Measured
from .bench_figures import accuracy_figure, section_figure
from .bench_tables import section_markdown

__all__ = ["collect_benches", "run_section", "bench_report", "run_bench", "record_rows",
           "accuracy_figure", "write_section", "write_report", "select"]


def record_rows(out: Path, name: str, model: str, rows: Iterable[dict]) -> None:
    """Save a benchmark's accuracy-versus-time points for :func:`accuracy_figure`.

    Each row: ``case`` (str), ``method`` (str), ``setting`` (str), ``error`` (float),
    ``time_s`` (float, median wall time per solve).
    """
    data = [{"model": model, **r} for r in rows]
    (out / f"bench_rows_{name}.json").write_text(json.dumps(data, indent=1))


def collect_benches() -> dict[str, tuple[str, BenchSection]]:
    """Every registered benchmark: name -> (model name, section), in the order of
    :data:`claspopt.models.MODELS` and of each spec's ``benches``."""
    from ..models import MODELS

    out: dict[str, tuple[str, BenchSection]] = {}
    for spec in MODELS.values():
        for module in spec.benches:
            try:
                mod = importlib.import_module(module)
            except ModuleNotFoundError as exc:
                # a bench module that is not installed is skipped; a missing import inside
                # one is an error
                if exc.name is None or not module.startswith(exc.name):
                    raise
                continue
            out.update({name: (spec.name, section) for name, section in mod.BENCHES.items()})
    return out


def write_section(name: str, measured: Measured, out: Path) -> str:
    """Write the files of the benchmark ``name`` from its measured data into ``out`` and
    return its Markdown."""
    model, section = collect_benches()[name]
    out.mkdir(parents=True, exist_ok=True)
    if section.save is not None:
        (out / f"{name}.json").write_text(json.dumps(section.save(measured), indent=1))
    if section.accuracy is not None:
        record_rows(out, name, model, section.accuracy(measured))
    for figure in section.figures:
        section_figure(out, figure, measured)
    return section_markdown(section, measured)


def run_section(name: str, out: Path, quick: bool = False, reproduce: bool = False) -> str:
    """Run the benchmark ``name`` alone, write its files into ``out``, return its Markdown.

    ``reproduce``: the section's reproduce-sized measurement
    (:attr:`~claspopt.benchcase.BenchSection.reproduce`) where it has one, else the quick one.
    """
    _, section = collect_benches()[name]
    if reproduce and section.reproduce is not None:
        measured = section.reproduce()
    else:
        measured = section.measure(quick or reproduce)
    return write_section(name, measured, out)


def select(only: Iterable[str] = ()) -> list[str]:
    """The benchmark names to run: all, or those in ``only`` (checked)."""
    from ..spec import SceneError

    benches = collect_benches()
    only = list(only)
    for name in only:
        if name not in benches:
            raise SceneError(f"--only: got {name!r}, expected one of {', '.join(benches)}")
    return [k for k in benches if not only or k in only]


def write_report(out: Path, sections: list[tuple[str, str, float]], quick: bool,
                 title: str = "") -> str:
    """``out/bench.md`` from ``(name, markdown, seconds)`` of sections already written, and
    the accuracy-versus-time figure; returns the Markdown."""
    lines = [f"# claspopt bench{' (quick)' if quick else ''}{title}", ""]
    for name, markdown, seconds in sections:
        # how long the section ran, for the reader; not a measurement (those use the timer)
        lines += [markdown, f"_{name}: {seconds:.1f} s_\n"]
    # rows of benches run earlier into the same directory stay in the figure
    if accuracy_figure(out, collect_benches()) is not None:
        lines.append("![accuracy versus time](fig_accuracy_vs_time.png)")
    text = "\n".join(lines)
    (out / "bench.md").write_text(text + "\n")
    return text


def bench_report(out: Path, quick: bool = False, only: Iterable[str] = (),
                 progress: bool = True) -> str:
    """Run the benchmarks (all, or those in ``only``), write ``out/bench.md`` and the figures,
    and return the Markdown."""
    names = select(only)
    out.mkdir(parents=True, exist_ok=True)
    sections = []
    for name in tqdm(names, desc="bench", unit="bench", disable=not progress):
        t0 = time.perf_counter()
        markdown = run_section(name, out, quick)
        sections.append((name, markdown, time.perf_counter() - t0))
    return write_report(out, sections, quick)


def run_bench(out: Path, quick: bool = False, only: Iterable[str] = ()) -> int:
    """``claspopt bench``: run, write ``out/bench.md``, print it."""
    print(bench_report(out, quick, only))
    return 0
