"""``claspopt reproduce`` in worker processes (issue 12, item 4): the units' results come back
in the planned order with any number of processes, a unit's exception stops the run, groups
share a process, a model's study plugs in through its spec, the timing table is written, and
the claims' shared grid gives the same claims whether its points are evaluated by the checks
or handed to them. No wall-clock time is asserted."""

from __future__ import annotations

import dataclasses
import textwrap

import pytest

from claspopt.claim import HOLDS, NOT_CHECKABLE
from claspopt.models import MODELS
from claspopt.reporting import reproduce as R
from claspopt.reporting.runner import Task, call, run_tasks
from claspopt.reporting.steps import Run, Step


def test_call_by_name():
    assert call("math:factorial", (5,)) == 120


@pytest.mark.parametrize("jobs", [1, 2])
def test_results_in_planned_order(jobs):
    # costs chosen so that the scheduler starts the last task first
    tasks = [Task("math:factorial", (n,), cost=float(n)) for n in range(8)]
    done = run_tasks(tasks, jobs)
    assert [d.value for d in done] == [1, 1, 2, 6, 24, 120, 720, 5040]
    assert all(d.task is t and d.wall_s >= 0 and d.cpu_s >= 0
               for d, t in zip(done, tasks, strict=True))


def test_a_failing_unit_stops_the_run():
    tasks = [Task("math:sqrt", (4.0,)), Task("math:sqrt", (-1.0,))]
    with pytest.raises(ValueError, match="math domain error"):
        run_tasks(tasks, 2)


def test_a_group_runs_in_one_process():
    tasks = [Task("os:getpid", group="g") for _ in range(4)]
    done = run_tasks(tasks, 2)
    assert len({d.value for d in done}) == 1


STUDY = '''
"""A toy study: squares of 0..n-1, one unit each."""
from pathlib import Path

TITLE = "toy study"
CAPTIONS = {"toy.png": "the toy study's figure"}


def square(k):
    return k * k


def units(quick):
    return [("square", (k,), 0.1) for k in range(3 if quick else 5)]


def finish(out, quick, values):
    (Path(out) / "toy.txt").write_text(" ".join(map(str, values)))
    (Path(out) / "toy.png").write_bytes(b"")
    return f"{len(values)} squares"
'''


@pytest.fixture
def toy_study(tmp_path, monkeypatch):
    """A model whose spec names the toy study module (an importable file)."""
    (tmp_path / "toy_study_mod.py").write_text(textwrap.dedent(STUDY))
    monkeypatch.syspath_prepend(str(tmp_path))
    for name, spec in list(MODELS.items()):  # the toy study alone (no real model's study)
        monkeypatch.setitem(MODELS, name, dataclasses.replace(
            spec, studies=("toy_study_mod",) if name == "capstan" else ()))
    return tmp_path


def _tiny_steps():
    def plan(run):
        return [Task("math:factorial", (3,))]

    def finish(run, done):
        (run.out / "tiny.txt").write_text(str(done[0].value))
        return "tiny"
    return [Step("tiny", plan, finish)]


def test_a_study_plugs_in_through_the_spec(toy_study, tmp_path, monkeypatch):
    monkeypatch.setattr(R, "BUILTIN_STEPS", _tiny_steps())
    names = [s.name for s in R.steps()]
    assert names == ["tiny", "toy study", "html report"]
    out = tmp_path / "out"
    assert R.reproduce(out, quick=True, jobs=1) == 0
    assert (out / "toy.txt").read_text() == "0 1 4"
    assert (out / "tiny.txt").read_text() == "6"
    timings = (out / "timings.md").read_text()
    assert "| toy study | 3 squares | 3 |" in timings and "| tiny | tiny | 1 |" in timings
    assert "**total**" in timings
    assert "## The units of most CPU time" in timings and "`square(2)`" in timings
    import json

    units = json.loads((out / "timings.json").read_text())  # every unit, for profiles
    assert sorted(u["unit"] for u in units if u["step"] == "toy study") == [
        "square(0)", "square(1)", "square(2)"]
    assert all(u["cpu_s"] >= 0 and u["wall_s"] >= 0 for u in units)
    page = (out / "index.html").read_text()
    assert "the toy study&#x27;s figure" in page or "the toy study's figure" in page
    assert 'id="timings"' in page


def test_reproduce_is_the_same_with_two_processes(toy_study, tmp_path, monkeypatch):
    monkeypatch.setattr(R, "BUILTIN_STEPS", _tiny_steps())
    R.reproduce(tmp_path / "one", jobs=1)
    R.reproduce(tmp_path / "two", jobs=2)
    for name in ("toy.txt", "tiny.txt"):
        assert (tmp_path / "one" / name).read_text() == (tmp_path / "two" / name).read_text()
    assert (tmp_path / "two" / "toy.txt").read_text() == "0 1 4 9 16"


def _point(prm, p0=1e-4, p1=1e-5, rel=1e-7):
    return {"params": prm, "resolved": True, "intervals": 40, "p0": p0, "p1": p1,
            "weight_ocp": 1.0 + rel, "weight_shooting": 1.0, "impulse": 1e-10}


def test_capstan_claims_from_handed_evidence():
    from claspopt.capstan import claims as cc
    from claspopt.reporting.claims import run_check

    grid = cc._grid(True)
    ev = [_point(p) for p in grid]
    td = cc.claim_capstan_touchdown_pressure(True, ev)
    assert td.verdict == HOLDS and td.computed["points failing"] == 0
    lo = cc.claim_capstan_liftoff_delta(True, ev)
    assert lo.verdict == HOLDS
    # one point off by more than the tolerance: the claim fails there, nowhere else
    bad = ev[:-1] + [_point(grid[-1], rel=1e-3)]
    assert cc.claim_capstan_liftoff_delta(True, bad).computed["points failing"] == 1
    # an unresolved point is left out and listed
    unres = ev[:-1] + [{"params": grid[-1], "resolved": False, "status": "mesh_not_converged"}]
    c = cc.claim_capstan_touchdown_pressure(True, unres)
    assert c.verdict == HOLDS and "not resolved" in c.detail
    # a point whose evaluation raised in a worker makes the claim not checkable
    err = ev[:-1] + [{"params": grid[-1], "error": "RuntimeError: boom"}]
    c = run_check("capstan", "claim_capstan_liftoff_delta", True, err)
    assert c.verdict == NOT_CHECKABLE and "boom" in c.detail


def test_claims_plan_spreads_the_shared_grids():
    from claspopt.capstan import claims as cc
    from claspopt.reporting.steps import _claims_plan
    from claspopt.rod import claims as rc

    tasks = _claims_plan(Run(None, True, None))
    grid = [t for t in tasks if t.fn.endswith(":grid_point")]
    ocp = [t for t in grid if t.args[0] == "claspopt.capstan.claims"]
    assert [t.args[2] for t in ocp] == cc._grid(True)
    # points sharing a built OCP (geometry, layer) run in one process
    assert len({t.group for t in ocp}) == len({cc.grid_group(p) for p in cc._grid(True)})
    arc = [t for t in grid if t.args[0] == "claspopt.rod.claims"]
    assert [t.args[2] for t in arc] == rc._arc_points(True)
    checks = [t.args[1] for t in tasks if t.fn.endswith(":run_check")]
    assert "claim_capstan_touchdown_pressure" not in checks
    assert "claim_rod_circular_arc" not in checks
    assert "claim_capstan_limits" in checks and "claim_contact_length" in checks


def test_jobs_must_be_positive(tmp_path, capsys):
    from claspopt.cli import main

    assert main(["reproduce", "--out", str(tmp_path / "o"), "--jobs", "0"]) == 2
    assert "--jobs: got 0" in capsys.readouterr().err


def test_identical_units_run_once_and_every_planner_gets_the_value() -> None:
    # math:factorial stands for a claim's grid point that a study asks for too
    tasks = [Task("math:factorial", (5,), key="claims"), Task("math:factorial", (4,)),
             Task("math:factorial", (5,), key="study")]
    seen: list[int] = []
    done = run_tasks(tasks, 1, on_done=lambda items: seen.extend(i for i, _ in items))
    assert [d.value for d in done] == [120, 24, 120]
    assert [d.task.key for d in done] == ["claims", None, "study"]
    assert sorted(seen) == [0, 1, 2]  # every planner is told its unit is done
    assert done[2].cpu_s == 0.0  # the twin did no work of its own
