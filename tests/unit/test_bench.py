"""The bench harness without solving anything: the one timer (with a fake clock: tests never
assert wall-clock times), the Markdown writer, the figure writer and the registry."""

import importlib
import subprocess
import sys
from pathlib import Path

import pytest

from claspopt.benchcase import BenchSection, Column, Figure, Measured, Panel, Series, fastest
from claspopt.models import MODELS
from claspopt.numerics.timing import median_time
from claspopt.reporting.bench import collect_benches
from claspopt.reporting.bench_figures import section_figure
from claspopt.reporting.bench_tables import markdown_table, section_markdown

BENCH_MODULES = [m for spec in MODELS.values() for m in spec.benches]


class FakeClock:
    """A clock that only the timed functions advance."""

    def __init__(self):
        self.now = 0.0
        self.log = []

    def __call__(self):
        return self.now

    def spend(self, what, seconds):
        self.log.append(what)
        self.now += seconds


def test_timer_is_the_median_of_the_samples_after_a_warm_up_call():
    clock = FakeClock()
    durations = iter([100.0, 3.0, 1.0, 2.0])  # the slow warm-up is not a sample

    def fn():
        clock.spend("fn", next(durations))
        return len(clock.log)

    t = median_time(fn, repeat=3, clock=clock)
    assert clock.log == ["fn"] * 4
    assert t.samples == (3.0, 1.0, 2.0)
    assert t.seconds == 2.0
    assert t.value == 4  # what the last timed call returned


def test_timer_without_warm_up_times_every_call():
    clock = FakeClock()
    durations = iter([100.0, 3.0])
    t = median_time(lambda: clock.spend("fn", next(durations)), repeat=2, clock=clock,
                    warmup=False)
    assert clock.log == ["fn"] * 2
    assert t.samples == (100.0, 3.0)
    with pytest.raises(ValueError, match="warm-up"):
        median_time(lambda: None, min_time=0.1, warmup=False)


def test_timer_runs_setup_untimed_before_the_warm_up_and_every_sample():
    clock = FakeClock()
    t = median_time(lambda: clock.spend("fn", 1.0), repeat=2,
                    setup=lambda: clock.spend("setup", 50.0), clock=clock)
    assert clock.log == ["setup", "fn"] * 3
    assert t.samples == (1.0, 1.0)


def test_timer_batches_short_calls_to_min_time():
    clock = FakeClock()
    t = median_time(lambda: clock.spend("fn", 0.25), repeat=2, min_time=1.0, clock=clock)
    assert len(clock.log) == 1 + 2 * 4  # warm-up, then 2 samples of 1.0 / 0.25 calls
    assert t.seconds == 0.25 and t.samples == (0.25, 0.25)


def test_timer_rejects_bad_arguments():
    with pytest.raises(ValueError, match="repeat"):
        median_time(lambda: None, repeat=0)
    with pytest.raises(ValueError, match="setup"):
        median_time(lambda: None, setup=lambda: None, min_time=0.1)


COLUMNS = (Column("method", "method"), Column("rtol", "rtol", ".0e"),
           Column("time (ms)", "t", ".3f", scale=1e3), Column("order", "order", ".2f", missing="-"))
ROWS = [{"case": "x", "method": "a", "rtol": 1e-4, "t": 0.0015, "order": None, "error": 1e-3},
        {"case": "x", "method": "b", "rtol": 1e-10, "t": float("inf"), "order": 2.0,
         "error": 1e-9},
        {"case": "y", "method": "a", "rtol": 1e-6, "t": 0.25, "error": 1e-9}]


def test_markdown_table_formats_scales_and_marks_missing_values():
    assert markdown_table(COLUMNS, ROWS) == [
        "| method | rtol | time (ms) | order |",
        "|---|---|---|---|",
        "| a | 1e-04 | 1.500 | - |",
        "| b | 1e-10 | — | 2.00 |",
        "| a | 1e-06 | 250.000 | - |",  # a key absent from the row is missing too
    ]


def test_section_markdown_groups_tables_with_notes_and_links_figures():
    section = BenchSection(
        title="## T", measure=lambda quick: Measured(ROWS, {"n": 3}), intro="{n} rows.",
        columns=COLUMNS[:2], group_by="case", group_title="### case {case} of {n}",
        notes=lambda rows, info: [f"{len(rows)} in this group."],
        figures=(Figure("f.png", "the figure"),))
    text = section_markdown(section, section.measure(True))
    assert text == "\n".join([
        "## T", "", "3 rows.", "",
        "### case x of 3", "", "| method | rtol |", "|---|---|", "| a | 1e-04 |",
        "| b | 1e-10 |", "", "2 in this group.", "",
        "### case y of 3", "", "| method | rtol |", "|---|---|", "| a | 1e-06 |", "",
        "1 in this group.", "",
        "![the figure](f.png)"]) + "\n"


def test_fastest_takes_the_least_time_among_rows_at_the_target():
    assert fastest(ROWS, 1e-8, time="t") is ROWS[2]  # ROWS[1] is faster, but inf
    assert fastest(ROWS, 1e-8, time="t", where=lambda r: r["case"] == "x") is ROWS[1]
    assert fastest(ROWS, 1e-12, time="t") is None
    assert fastest(ROWS, 1e-2, time="order") is ROWS[1]  # None never qualifies


def test_figure_writer_draws_panels_and_floors_zero_errors(tmp_path: Path):
    def panels(m):
        points = [(r["t"], r["error"]) for r in m.rows]
        return [Panel("p", "time (s)", "error", [Series("s", points, annotations=("a", "b"))],
                      floor=1e-16, hlines=(1e-8,), vlines=(0.2,))]

    rows = [{"t": 0.1, "error": 0.0}, {"t": 0.3, "error": 1e-9}]
    fig = Figure("p.png", "p", panels=panels, title="{what}")
    path = section_figure(tmp_path, fig, Measured(rows, {"what": "t"}))
    assert path == tmp_path / "p.png" and path.stat().st_size > 5_000


def test_registry_lists_every_bench_of_every_model_spec():
    names = {"clasp_shooting", "clasp_shooting_speed", "clasp_nlp_profiles",
             "clasp_nlp_convergence", "clasp_nlp_scaling", "clasp_nlp_corners", "clasp_nlp_speed",
             "capstan_shooting", "capstan_shooting_batch", "capstan_ocp", "rod_on_cylinder",
             "elastic_clasp_accuracy", "elastic_clasp_curve", "elastic_capstan_max_tension",
             "cost_growth", "sliding_clasp_max_tension"}
    benches = collect_benches()
    assert set(benches) == names
    assert {model for model, _ in benches.values()} == set(MODELS)
    assert all(isinstance(s, BenchSection) for _, s in benches.values())


def test_bench_modules_import_no_reporting_and_read_no_clock():
    code = ("import sys, importlib\n"
            f"for m in {BENCH_MODULES!r}: importlib.import_module(m)\n"
            "print([m for m in sys.modules if m.startswith(('claspopt.reporting', "
            "'claspopt.cli'))])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"
    for module in BENCH_MODULES:  # every time comes from the one timer
        source = Path(importlib.import_module(module).__file__).read_text()
        for clock in ("perf_counter", "timeit", "time.time", "monotonic"):
            assert clock not in source, (module, clock)


def test_accuracy_figure_ignores_rows_of_unknown_benches(tmp_path: Path):
    from claspopt.reporting.bench import accuracy_figure, record_rows

    record_rows(tmp_path, "old_name", "m", [{"case": "c", "method": "x", "setting": "h=1",
                                             "error": 1e-3, "time_s": 0.1}])
    assert accuracy_figure(tmp_path, ["new_name"]) is None
    assert accuracy_figure(tmp_path) == tmp_path / "fig_accuracy_vs_time.png"
