"""``reproduce`` and ``reproduce --full``: which scenes and which grid points each plans."""

from __future__ import annotations

from pathlib import Path

import pytest

from claspopt.cli import main
from claspopt.elastic import claims as ec
from claspopt.reporting.reproduce import reproduce
from claspopt.reporting.steps import Run, _claims_plan, _plan_scenes, level_kwargs
from claspopt.reporting.studies import study_steps
from claspopt.scene import SceneError, bundled_problems, load_scene, read_scene_file

SCENE = {"model": "ideal_clasp", "params": {"theta_A_deg": 40.0, "theta_B_deg": 30.0}}


def test_tier_is_checked() -> None:
    assert load_scene({**SCENE, "tier": "full"}).method == "shooting"
    with pytest.raises(SceneError, match="tier: got 'fast', expected one of quick, default, full"):
        load_scene({**SCENE, "tier": "fast"})
    with pytest.raises(SceneError, match="tier"):
        load_scene({**SCENE, "tier": 3})


def _scene_names(full: bool, quick: bool = False) -> set[str]:
    run = Run(None, quick, bundled_problems(), full)
    return {Path(t.args[0]).stem for t in _plan_scenes(run)}


def test_each_run_solves_the_scenes_of_its_tier_and_below() -> None:
    files = sorted(bundled_problems().glob("*.toml"))
    tier = {f.stem: read_scene_file(f).get("tier", "quick") for f in files}
    full_tier = {k for k, v in tier.items() if v == "full"}
    default_tier = {k for k, v in tier.items() if v == "default"}
    assert full_tier, "the bundled hard elastic cases are of tier full"
    assert {"elastic_conf3", "rod_hard_two_points"} <= default_tier
    assert _scene_names(True) == set(tier)
    assert _scene_names(False) == set(tier) - full_tier
    assert _scene_names(False, quick=True) == set(tier) - full_tier - default_tier


def test_elastic_grid_by_level() -> None:
    def curves(run: Run) -> list[tuple]:
        return [t.args[2] for t in _claims_plan(run)
                if t.fn.endswith(":grid_point") and t.args[0] == "claspopt.elastic.claims"]

    default, full = curves(Run(None, False, None)), curves(Run(None, False, None, True))
    assert default == ec.reproduce_points(False) and full == ec.reproduce_points(False, True)
    assert len(full) > len(default)
    # the study plans the same points as the claims: each curve is computed once
    study = next(s for s in study_steps() if "elastic clasp" in s.name)
    for run, pts in ((Run(None, False, None), default), (Run(None, False, None, True), full)):
        planned = [t.args[2] for t in study.plan(run) if t.fn.endswith(":grid_point")]
        assert planned == pts


def test_level_kwargs_only_for_functions_that_take_full() -> None:
    run = Run(None, False, None, True)
    assert level_kwargs(ec.reproduce_points, run) == {"full": True}
    assert level_kwargs(lambda quick: None, run) == {}


def test_quick_and_full_exclude_each_other(tmp_path: Path, capsys) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["reproduce", "--quick", "--full", "--out", str(tmp_path / "r")])
    assert exc.value.code == 2
    assert "not allowed with argument" in capsys.readouterr().err
    with pytest.raises(ValueError, match="exclude each other"):
        reproduce(tmp_path / "r", quick=True, full=True)


def test_reproduce_leaves_sections_that_opt_out_to_bench() -> None:
    from claspopt.reporting.bench import collect_benches
    from claspopt.reporting.steps import reproduce_benches

    names = reproduce_benches()
    assert "sliding_clasp_max_tension" in collect_benches()
    assert "sliding_clasp_max_tension" not in names
    assert "clasp_shooting" in names  # a section with accuracy rows stays


def test_reproduce_runs_a_sections_reproduce_sized_measurement(monkeypatch, tmp_path) -> None:
    """``run_section(..., reproduce=True)`` measures with the section's ``reproduce`` where it
    has one (the rows the figures need) and with ``measure(True)`` where it has none; the
    plain ``claspopt bench`` path never calls ``reproduce``."""
    from claspopt.benchcase import BenchSection, Column, Measured
    from claspopt.reporting import bench

    calls: list[str] = []

    def measure(quick: bool) -> Measured:
        calls.append(f"measure({quick})")
        return Measured([{"x": 1}])

    def small() -> Measured:
        calls.append("reproduce")
        return Measured([{"x": 2}])

    cols = (Column("x", "x"),)
    fake = {"sized": ("m", BenchSection("## sized", measure, columns=cols, reproduce=small)),
            "plain": ("m", BenchSection("## plain", measure, columns=cols))}
    monkeypatch.setattr(bench, "collect_benches", lambda: fake)
    assert "| 2 |" in bench.run_section("sized", tmp_path, True, reproduce=True)
    assert "| 1 |" in bench.run_section("plain", tmp_path, False, reproduce=True)
    assert "| 1 |" in bench.run_section("sized", tmp_path, False)
    assert calls == ["reproduce", "measure(True)", "measure(False)"]


def test_reproduce_plans_the_reproduce_sized_benches() -> None:
    from claspopt.reporting.bench import collect_benches
    from claspopt.reporting.steps import _plan_bench
    from claspopt.rod.bench import LEVELS

    tasks = _plan_bench(Run(None, False, bundled_problems(), False))
    assert all(t.args[2:] == (True, True) for t in tasks)
    benches = collect_benches()
    assert benches["rod_on_cylinder"][1].reproduce is not None
    assert benches["elastic_clasp_accuracy"][1].reproduce is not None
    # one setting per method family in reproduce, a strict subset of the quick study's
    small, quick = LEVELS["reproduce"], LEVELS["quick"]
    assert all(len(small[k]) <= 1 for k in small)
    assert all(set(small[k]) <= set(LEVELS["full"][k]) for k in ("colloc", "tols"))
    assert sum(map(len, small.values())) < sum(map(len, quick.values()))
