"""The steps of ``claspopt reproduce``, each split into units of work (:class:`Task`).

A step is ``plan(run) -> [Task]`` (what to compute; the units run in worker processes, see
:mod:`claspopt.reporting.runner`) and ``finish(run, values) -> str`` (in the main process:
write the step's files from the units' values, given in the planned order, and return the
one-line summary of the timing table). Nothing a step writes depends on which process ran
which unit or in what order they finished.

The unit functions here take and return plain data (paths as strings, dicts, lists).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, NamedTuple

from ..scene import SceneError
from .runner import Done, Task

__all__ = ["Run", "Step", "level_kwargs", "BUILTIN_STEPS", "REPRODUCE_BENCHES", "SUMMARY_KEYS"]

_HERE = "claspopt.reporting.steps"

#: the columns of the printed table, per model
SUMMARY_KEYS = {
    "ideal_clasp": ("contact_halflength_A", "contact_halflength_B", "tension_B", "tip_gap",
                    "curvature_A_apex", "max_line_pressure_A"),
    "capstan": ("tension_liftoff", "liftoff_delta_weight", "pressure_touchdown",
                "tension_ratio_alpha0", "tension_ratio_classic"),
    "rod_on_cylinder": ("phi_deg", "c_z", "f_z", "s_touchdown", "contact"),
}


class Run(NamedTuple):
    """What a step needs to know about the run: output directory, ``--quick``, the directory
    of scenes and ``--full`` (the scenes of tier ``full`` and the models' full grids, see
    :func:`level_kwargs`)."""

    out: Path
    quick: bool
    problems: Path
    full: bool = False


def level_kwargs(fn: Any, run: Run) -> dict[str, Any]:
    """``{"full": run.full}`` if ``fn`` (a claims module's grid-points function or a study's
    ``units``) takes a ``full`` argument, else ``{}``: a model opts into a larger grid for
    ``reproduce --full`` by accepting it; everything else sees only ``quick``."""
    import inspect

    return {"full": run.full} if "full" in inspect.signature(fn).parameters else {}


class Step(NamedTuple):
    """One row of the timing table: ``plan(run)`` the units, ``finish(run, values)`` the
    files and the summary."""

    name: str
    plan: Any
    finish: Any


# ----------------------------------------------------------------------- bundled scenes
#: rough seconds per scene by method (only to start the longest work first)
_SCENE_COST = {"shooting": 0.05, "collocation": 3.0, "ocp": 5.0, "nlp": 8.0,
               "complementarity": 12.0}


def solve_scene(path: str) -> dict[str, Any]:
    """One bundled scene solved (``throw=False``): its summary row."""
    from ..api import solve
    from ..scene import load_scene

    res = solve(load_scene(Path(path)), throw=False)
    return {"scene": Path(path).stem, **res.to_dict()}


def run_tier(run: Run) -> str:
    """The tier of this run (:data:`claspopt.spec.TIERS`)."""
    return "quick" if run.quick else "full" if run.full else "default"


def _tier_scenes(run: Run) -> tuple[list[Path], list[Path]]:
    """The scene files this run solves, and those of a higher tier it leaves out."""
    from ..scene import TIERS, read_scene_file, scene_tier

    files = sorted(run.problems.glob("*.toml"))
    if not files:
        raise SceneError(f"no scenes (*.toml) found in {str(run.problems)!r}")
    top = TIERS.index(run_tier(run))
    left = [f for f in files if TIERS.index(scene_tier(read_scene_file(f))) > top]
    return [f for f in files if f not in left], left


def _plan_scenes(run: Run) -> list[Task]:
    from ..scene import read_scene_file

    tasks = []
    for f in _tier_scenes(run)[0]:
        method = str(read_scene_file(f).get("method", "shooting"))
        tasks.append(Task(f"{_HERE}:solve_scene", (str(f),), _SCENE_COST.get(method, 1.0)))
    return tasks


def _finish_scenes(run: Run, done: list[Done]) -> str:
    rows = [d.value for d in done]

    (run.out / "summary.json").write_text(json.dumps(rows, indent=1))
    lines = ["| scene | model | method | status | time (ms) | outputs |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        keys = SUMMARY_KEYS.get(r["model"], ())
        vals = ", ".join(f"{k}={r[k]:.6g}" if isinstance(r.get(k), float) else f"{k}={r[k]}"
                         for k in keys if k in r)
        lines.append(f"| {r['scene']} | {r['model']} | {r['method']} | {r['status']} | "
                     f"{r['wall_time_s'] * 1e3:.2f} | {vals} |")
    (run.out / "summary.md").write_text("\n".join(lines) + "\n")
    failed = [r["scene"] for r in rows if not r["success"]]
    left = _tier_scenes(run)[1]
    return (f"{len(rows)} bundled scenes solved, {len(failed)} failed"
            + (f": {', '.join(failed)}" if failed else "")
            + (f"; {len(left)} of a higher tier than {run_tier(run)} left out" if left else ""))


# ----------------------------------------------------------------------- figures
def figure(name: str, out: str) -> str:
    """Draw the figure ``figures.<name>`` into ``out`` (a PNG path); returns its file name."""
    from . import figures

    getattr(figures, name)(Path(out))
    return Path(out).name


def _plan_figures(*names: tuple[str, str, float]):
    def plan(run: Run) -> list[Task]:
        return [Task(f"{_HERE}:figure", (fn, str(run.out / png)), cost)
                for fn, png, cost in names]
    return plan


def _finish_names(run: Run, done: list[Done]) -> str:
    return ", ".join(d.value for d in done)


# ----------------------------------------------------------------------- atlas
def _atlas_n(run: Run) -> int:
    return 12 if run.quick else 35


def atlas_part(part: str, out: str, n: int) -> str:
    """One sweep of the atlas into ``out``: ``clasp`` (batch) or ``capstan`` (in this
    process: the other cores run other units)."""
    from .figures_atlas import atlas_capstan, atlas_clasp

    if part == "clasp":
        return atlas_clasp(Path(out), n, progress=False).name
    return atlas_capstan(Path(out), n, progress=False, inline=True).name


def _plan_atlas(run: Run) -> list[Task]:
    out = str(run.out / "atlas")
    return [Task(f"{_HERE}:atlas_part", ("clasp", out, 171), 6.0),
            Task(f"{_HERE}:atlas_part", ("capstan", out, _atlas_n(run)),
                 0.02 * _atlas_n(run) ** 2)]


def _finish_atlas(run: Run, _done: list[Done]) -> str:
    from .figures_atlas import draw_atlas

    n = _atlas_n(run)
    png = draw_atlas(run.out / "atlas", n, 171)
    (run.out / "fig_atlas.png").write_bytes(png.read_bytes())
    return f"fig_atlas.png ({n} x {n} sweeps in atlas/)"


# ----------------------------------------------------------------------- rod figures
def rod_case(index: int, quick: bool) -> dict[str, Any]:
    """The curve of one rod of Fig. 2 (:func:`figures_rod.rod_case`); ``quick``: 16 loads."""
    import numpy as np

    from .figures_rod import rod_case as case

    return case(index, np.geomspace(0.2, 0.002, 16) if quick else None)


def _plan_rods(run: Run) -> list[Task]:
    from ..rod.curves import FIG2_RODS

    return [Task(f"{_HERE}:rod_case", (i, run.quick), 25.0) for i in range(len(FIG2_RODS))]


def _finish_rods(run: Run, done: list[Done]) -> str:
    from .figures_rod import draw_rods

    text = draw_rods(run.out, [d.value for d in done])
    (run.out / "rod_contact_ranges.txt").write_text(text + "\n")
    return ("rod_opening_angle_curves.png/.csv, rod_boundary_layers.png, "
            "rod_contact_ranges.txt")


# ----------------------------------------------------------------------- claims
#: rough seconds per claim check (otherwise 1) and per point of a check's grid
_CHECK_COST = {"claim_pressure_peaks_at_corners": 20.0, "claim_two_fold_symmetry": 8.0,
               "claim_rod_boundary_layer": 10.0}
_GRID_COST = {"ocp_grid": 6.0, "arc_grid": 10.0}


def _claims_plan(run: Run) -> list[Task]:
    from .claims import checks, claim_modules

    modules = claim_modules()
    tasks = []
    for model, model_checks in checks().items():
        mod = __import__(modules[model], fromlist=["_"])
        gridded = getattr(mod, "GRIDDED", {})
        for grid, (points, evaluate, *group) in getattr(mod, "GRIDS", {}).items():
            points_fn = getattr(mod, points)
            for j, point in enumerate(points_fn(run.quick, **level_kwargs(points_fn, run))):
                key = getattr(mod, group[0])(point) if group else j
                tasks.append(Task("claspopt.reporting.claims:grid_point",
                                  (modules[model], evaluate, point), _GRID_COST.get(grid, 5.0),
                                  group=f"{model}:{grid}:{key}", key=(model, grid, j)))
        for check in model_checks:
            if check.__name__ not in gridded:
                tasks.append(Task("claspopt.reporting.claims:run_check",
                                  (model, check.__name__, run.quick),
                                  _CHECK_COST.get(check.__name__, 1.0),
                                  key=(model, check.__name__)))
    return tasks


def _finish_claims(run: Run, done: list[Done]) -> str:
    """The claims in registry order: a check's own unit's claim, or a gridded check run here
    on its grid's evidence (in point order)."""
    from ..claim import VERDICTS
    from .claims import checks, claim_modules, run_check, write_claims

    by_key = {d.task.key: d.value for d in done}
    claims = []
    for model, model_checks in checks().items():
        gridded = getattr(__import__(claim_modules()[model], fromlist=["_"]), "GRIDDED", {})
        for check in model_checks:
            name = check.__name__
            if name in gridded:
                evidence = [v for k, v in by_key.items() if k[:2] == (model, gridded[name])]
                claims.append(run_check(model, name, run.quick, evidence))
            else:
                claims.append(by_key[(model, name)])
    write_claims(claims, run.out)
    counts = {v: sum(c.verdict == v for c in claims) for v in VERDICTS}
    return ", ".join(f"{n} {v}" for v, n in counts.items())


# ----------------------------------------------------------------------- bench
#: the bench sections ``reproduce`` runs (quick): those whose rows the report's figures draw
#: (the accuracy-versus-time figure and the sections' own figures); the others (speed
#: tables, batch and scaling studies) are in ``claspopt bench``
REPRODUCE_BENCHES: tuple[str, ...] | None = None


def reproduce_benches() -> list[str]:
    """The sections of :data:`REPRODUCE_BENCHES` (default: every section with a figure or
    accuracy rows that does not opt out with ``in_reproduce = False``), in registry order."""
    from .bench import collect_benches

    if REPRODUCE_BENCHES is not None:
        return list(REPRODUCE_BENCHES)
    return [k for k, (_, s) in collect_benches().items()
            if s.in_reproduce and (s.figures or s.accuracy)]


def _plan_bench(run: Run) -> list[Task]:
    # each unit measures a section and writes its files (figures, rows) where it ran: a
    # section's measured data may hold solver results that do not pickle
    return [Task("claspopt.reporting.bench:run_section", (name, run.out, True, True), 10.0,
                 key=name)
            for name in reproduce_benches()]


def _finish_bench(run: Run, done: list[Done]) -> str:
    from .bench import write_report

    sections = [(d.task.key, d.value, d.wall_s) for d in done]
    write_report(run.out, sections, True, title=" (the sections the report's figures draw; "
                 "all of them: claspopt bench)")
    return f"bench.md, fig_accuracy_vs_time.png ({len(sections)} sections)"


BUILTIN_STEPS: list[Step] = [
    Step("bundled scenes", _plan_scenes, _finish_scenes),
    Step("clasp figures", _plan_figures(("clasp_3d", "fig_clasp_3d.png", 3.0),
                                        ("contact_diamonds", "fig_contact_diamonds.png", 2.0)),
         _finish_names),
    Step("capstan figure", _plan_figures(("capstan_example", "fig_capstan_example.png", 3.0)),
         _finish_names),
    Step("atlas", _plan_atlas, _finish_atlas),
    Step("rod figures", _plan_rods, _finish_rods),
    Step("claims", _claims_plan, _finish_claims),
    Step("bench", _plan_bench, _finish_bench),
]
