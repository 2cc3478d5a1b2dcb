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

__all__ = ["collect_benches", "run_bench"]

BENCH_MODULES = ("claspopt.clasp.bench", "claspopt.clasp.bench_nlp", "claspopt.capstan.bench",
                 "claspopt.rod.bench")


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


def run_bench(out: Path, quick: bool = False, only: Iterable[str] = ()) -> int:
    """Run the benchmarks (all, or those in ``only``) and write ``out/bench.md``."""
    from .scene import SceneError

    benches = collect_benches()
    only = list(only)
    for name in only:
        if name not in benches:
            raise SceneError(f"--only: got {name!r}, expected one of {', '.join(benches)}")
    selected = {k: v for k, v in benches.items() if not only or k in only}
    out.mkdir(parents=True, exist_ok=True)
    sections = [f"# claspopt bench{' (quick)' if quick else ''}", ""]
    for name, fn in tqdm(selected.items(), desc="bench", unit="bench"):
        t0 = time.perf_counter()
        sections.append(fn(out, quick))
        sections.append(f"\n_{name}: {time.perf_counter() - t0:.1f} s_\n")
    text = "\n".join(sections)
    (out / "bench.md").write_text(text + "\n")
    print(text)
    return 0
