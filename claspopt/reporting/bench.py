"""``claspopt bench``: accuracy versus wall time of every model and method against baselines.

Each model package exposes ``BENCHES: dict[name, (out_dir, quick) -> markdown]``; this module
runs them in one process (ratios are against baselines run in the same process) and writes
``bench.md`` and the PNGs into the output directory.
"""

from __future__ import annotations

import importlib
import time
from collections.abc import Callable, Iterable
from pathlib import Path

from tqdm import tqdm

__all__ = ["collect_benches", "bench_report", "run_bench", "record_rows", "accuracy_figure"]

BENCH_MODULES = ("claspopt.clasp.bench", "claspopt.clasp.bench_nlp", "claspopt.capstan.bench",
                 "claspopt.rod.bench")


def record_rows(out: Path, name: str, model: str, rows: Iterable[dict]) -> None:
    """Save a benchmark's measurements for :func:`accuracy_figure`.

    Each row: ``case`` (str), ``method`` (str), ``setting`` (str), ``error`` (float),
    ``time_s`` (float, median wall time per solve).
    """
    import json

    data = [{"model": model, **r} for r in rows]
    (out / f"bench_rows_{name}.json").write_text(json.dumps(data, indent=1))


def accuracy_figure(out: Path) -> Path | None:
    """Accuracy versus wall time, one panel per model, from every ``bench_rows_*.json``."""
    import json

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    rows = [r for f in sorted(out.glob("bench_rows_*.json")) for r in json.loads(f.read_text())]
    if not rows:
        return None
    models = list(dict.fromkeys(r["model"] for r in rows))
    fig, axes = plt.subplots(1, len(models), figsize=(5.6 * len(models), 4.8), squeeze=False)
    for ax, model in zip(axes[0], models, strict=True):
        sub = [r for r in rows if r["model"] == model]
        case = sub[0]["case"]  # one representative case per model
        # one curve per method and variant: the first item of a setting is the refinement
        # parameter (mesh, tolerance), the rest names the variant (degree, blocks, ...)
        def series(r: dict) -> str:
            rest = ", ".join(r["setting"].split(", ")[1:])
            return f"{r['method']} {rest}".strip()

        ax.set_prop_cycle(color=plt.cm.tab20.colors)  # more curves than the default 10
        for label in dict.fromkeys(series(r) for r in sub if r["case"] == case):
            pts = [(r["time_s"] * 1e3, max(r["error"], 1e-16)) for r in sub
                   if r["case"] == case and series(r) == label]  # in refinement order
            ax.loglog(*zip(*pts, strict=True), "o-", label=label, ms=4)
        ax.set(title=f"{model}: {case}", xlabel="median wall time per solve (ms)",
               ylabel="error")
        ax.title.set_fontsize(9)
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=6, loc="best", framealpha=0.6)
    fig.suptitle("Accuracy versus wall time (claspopt bench); errors of 0 drawn at 1e-16",
                 fontsize=10)
    fig.tight_layout()
    path = out / "fig_accuracy_vs_time.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def collect_benches() -> dict[str, Callable[[Path, bool], str]]:
    """All registered benchmarks, in a fixed order."""
    out: dict[str, Callable[[Path, bool], str]] = {}
    for name in BENCH_MODULES:
        try:
            mod = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name is None or not name.startswith(exc.name):
                raise
            continue
        out.update(mod.BENCHES)
    return out


def bench_report(out: Path, quick: bool = False, only: Iterable[str] = (),
                 progress: bool = True) -> str:
    """Run the benchmarks (all, or those in ``only``), write ``out/bench.md`` and the figures,
    and return the Markdown."""
    from ..scene import SceneError

    benches = collect_benches()
    only = list(only)
    for name in only:
        if name not in benches:
            raise SceneError(f"--only: got {name!r}, expected one of {', '.join(benches)}")
    selected = {k: v for k, v in benches.items() if not only or k in only}
    out.mkdir(parents=True, exist_ok=True)
    sections = [f"# claspopt bench{' (quick)' if quick else ''}", ""]
    for name, fn in tqdm(selected.items(), desc="bench", unit="bench", disable=not progress):
        t0 = time.perf_counter()
        sections.append(fn(out, quick))
        sections.append(f"\n_{name}: {time.perf_counter() - t0:.1f} s_\n")
    if accuracy_figure(out) is not None:
        sections.append("![accuracy versus time](fig_accuracy_vs_time.png)")
    text = "\n".join(sections)
    (out / "bench.md").write_text(text + "\n")
    return text


def run_bench(out: Path, quick: bool = False, only: Iterable[str] = ()) -> int:
    """``claspopt bench``: run, write ``out/bench.md``, print it."""
    print(bench_report(out, quick, only))
    return 0
