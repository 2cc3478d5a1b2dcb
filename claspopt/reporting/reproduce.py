"""``claspopt reproduce``: the main job.

On the bundled scenes it writes into the output directory: ``summary.md``/``summary.json`` (every
bundled scene solved), the figures of the paper's 1D theory (PNG), ``claims.md`` and
``claims.json`` (the paper's claims as executable checks), ``bench.md`` (accuracy versus wall
time: the quick study of the sections whose rows the figures draw; the full study is
``claspopt bench``), the files of every model's registered studies, ``timings.md`` and
``index.html``, and prints the timing table. ``--quick`` draws coarser figures and runs the
claims' quick checks.

Each step (:mod:`claspopt.reporting.steps`, then one per study a model's spec names in
``studies``, see :mod:`claspopt.reporting.studies`) is split into units of work that run in
``jobs`` worker processes (:mod:`claspopt.reporting.runner`; default: one per core); a step's
files are written in this process as soon as its units are done, from their results in the
planned order, so the report is the same for any ``jobs`` (``jobs = 1``: everything in this
process, in order). The timing table gives, per step, the wall and CPU seconds of its units
(summed over the processes that ran them) and, in its last row, the run's own wall time and
the CPU time of all its processes.
"""

from __future__ import annotations

import json
import resource
import time
from pathlib import Path

from tqdm import tqdm

from ..scene import bundled_problems
from .runner import Done, default_jobs, run_tasks
from .steps import BUILTIN_STEPS, SUMMARY_KEYS, Run, Step

__all__ = ["reproduce", "STEPS", "SUMMARY_KEYS", "steps"]

def _html(run: Run, _done: list[Done]) -> str:
    from .html import write_html
    from .studies import study_captions

    return write_html(run.out, captions=study_captions()).name


HTML_STEP = Step("html report", lambda run: [], _html)

#: the built-in steps in order, the page last; :func:`steps` inserts the models' studies
#: before the page
STEPS: list[Step] = [*BUILTIN_STEPS, HTML_STEP]


def steps() -> list[Step]:
    """The steps of a run: the built-in ones, one per registered study, the page."""
    from .studies import study_steps

    return [*BUILTIN_STEPS, *study_steps(), HTML_STEP]


def _cpu_all() -> float:
    """CPU seconds of this process and of its finished child processes."""
    me = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


class _Table:
    """Per step: its summary, units, wall and CPU seconds (units plus its finish here)."""

    def __init__(self, names: list[str]) -> None:
        self.rows = {n: {"text": "", "units": 0, "wall": 0.0, "cpu": 0.0} for n in names}
        self.units: list[tuple[str, str, float, float]] = []  # (step, unit, wall, cpu)

    def add(self, name: str, wall: float, cpu: float, units: int = 0) -> None:
        row = self.rows[name]
        row["wall"] += wall
        row["cpu"] += cpu
        row["units"] += units

    def markdown(self, wall: float, cpu: float, jobs: int, run: Run) -> str:
        lines = ["| step | result | units | wall of its units (s) | CPU of its units (s) |",
                 "|---|---|---|---|---|"]
        lines += [f"| {n} | {r['text']} | {r['units']} | {r['wall']:.1f} | {r['cpu']:.1f} |"
                  for n, r in self.rows.items()]
        mode = "--quick" if run.quick else "--full" if run.full else "default"
        lines.append(f"| **total** | {mode} run, {jobs} worker process"
                     f"{'es' if jobs > 1 else ''} | {sum(r['units'] for r in self.rows.values())}"
                     f" | **{wall:.1f}** (the run) | **{cpu:.1f}** (all processes) |")
        return "\n".join(lines)

    def longest(self, n: int = 12) -> str:
        """The ``n`` units of most CPU time (where the run's time goes)."""
        lines = ["| step | unit | wall (s) | CPU (s) |", "|---|---|---|---|"]
        lines += [f"| {s} | `{u}` | {w:.1f} | {c:.1f} |"
                  for s, u, w, c in sorted(self.units, key=lambda x: -x[3])[:n]]
        return "\n".join(lines)


def _short(arg: object, width: int = 40) -> str:
    text = Path(arg).name if isinstance(arg, Path) else repr(arg)
    return text if len(text) <= width else text[:width - 3] + "..."


def _finisher(run: Run, plan: list[tuple[Step, list]], table: _Table):
    """``(on_done, finish)``: ``on_done`` for :func:`run_tasks` records each unit and finishes
    a step (in this process) once all its units are done; ``finish(k)`` finishes step k."""
    owner = [(k, j) for k, (_, tasks) in enumerate(plan) for j in range(len(tasks))]
    left = [len(tasks) for _, tasks in plan]
    done: list[list] = [[None] * len(tasks) for _, tasks in plan]

    def finish(k: int) -> None:
        step = plan[k][0]
        t0, c0 = time.perf_counter(), time.process_time()
        table.rows[step.name]["text"] = step.finish(run, done[k])
        table.add(step.name, time.perf_counter() - t0, time.process_time() - c0)

    def on_done(items: list[tuple[int, Done]]) -> None:
        for i, d in items:
            k, j = owner[i]
            done[k][j] = d
            table.add(plan[k][0].name, d.wall_s, d.cpu_s, 1)
            args = ", ".join(_short(a) for a in d.task.args)
            table.units.append((plan[k][0].name, f"{d.task.fn.rpartition(':')[2]}({args})",
                                d.wall_s, d.cpu_s))
            left[k] -= 1
            if left[k] == 0:
                finish(k)

    return on_done, finish


def reproduce(out: Path, quick: bool = False, problems: Path | None = None,
              jobs: int | None = None, full: bool = False) -> int:
    """Run every step into ``out`` in ``jobs`` worker processes (default: one per core;
    1: all in this process); print the timing table. Returns the exit status.

    ``full``: also the scenes of tier ``full`` and the models' full grids (the elastic clasp's
    five effect sets instead of two); ``quick``: coarser figures and the claims' quick
    checks. At most one of them."""
    if quick and full:
        raise ValueError("reproduce: quick and full exclude each other")
    t0, c0 = time.perf_counter(), _cpu_all()
    jobs = default_jobs() if jobs is None else jobs
    out.mkdir(parents=True, exist_ok=True)
    run = Run(out, quick, problems or bundled_problems(), full)
    all_steps = steps()
    table = _Table([s.name for s in all_steps])
    plan = [(s, s.plan(run)) for s in all_steps[:-1]]  # every plan first: errors before work
    tasks = [t for _, ts in plan for t in ts]
    on_done, finish = _finisher(run, plan, table)
    with tqdm(total=len(tasks), desc="reproduce", unit="unit") as bar:
        def progress(items: list[tuple[int, Done]]) -> None:
            bar.update(len(items))
            on_done(items)

        run_tasks(tasks, jobs, on_done=progress)
    for k, (_, ts) in enumerate(plan):
        if not ts:
            finish(k)
    table.rows[HTML_STEP.name]["text"] = "index.html"
    text = table.markdown(time.perf_counter() - t0, _cpu_all() - c0, jobs, run)
    (out / "timings.md").write_text("# Timings of this run\n\n" + text + "\n\n"
                                    "## The units of most CPU time\n\n" + table.longest()
                                    + "\n\nEvery unit: `timings.json`.\n")
    (out / "timings.json").write_text(json.dumps(
        [{"step": st, "unit": u, "wall_s": w, "cpu_s": c} for st, u, w, c in table.units],
        indent=1))
    HTML_STEP.finish(run, [])
    print(text)
    print(f"\nreport written to {out}/ (index.html, summary.md, claims.md, bench.md, "
          "timings.md/.json, *.png)")
    return 0
