"""``claspopt reproduce``: the main job.

On the bundled scenes it writes into the output directory: ``summary.md``/``summary.json`` (every
bundled scene solved), the figures of the paper's 1D theory (PNG), ``claims.md`` and
``claims.json`` (the paper's claims as executable checks) and ``bench.md`` (accuracy versus
wall time; always the quick study here, the full one is ``claspopt bench``) and ``index.html``,
and prints a compact table with the time of every step. ``--quick`` draws coarser figures and
runs the claims' quick checks.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path

from tqdm import tqdm

from ..api import solve
from ..scene import SceneError, bundled_problems, load_scene

__all__ = ["reproduce", "STEPS", "SUMMARY_KEYS"]

#: the columns of the printed table, per model
SUMMARY_KEYS = {
    "ideal_clasp": ("contact_halflength_A", "contact_halflength_B", "tension_B", "tip_gap",
                    "curvature_A_apex", "max_line_pressure_A"),
    "capstan": ("tension_liftoff", "liftoff_delta_weight", "pressure_touchdown",
                "tension_ratio_alpha0", "tension_ratio_classic"),
    "rod_on_cylinder": ("phi_deg", "c_z", "f_z", "s_touchdown", "contact"),
}


def _summary(out: Path, quick: bool, problems: Path) -> str:
    files = sorted(problems.glob("*.toml"))
    if not files:
        raise SceneError(f"no scenes (*.toml) found in {str(problems)!r}")
    rows = []
    for f in files:
        res = solve(load_scene(f), throw=False)
        rows.append({"scene": f.stem, **res.to_dict()})
    (out / "summary.json").write_text(json.dumps(rows, indent=1))
    lines = ["| scene | model | method | status | time (ms) | outputs |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        keys = SUMMARY_KEYS.get(r["model"], ())
        vals = ", ".join(f"{k}={r[k]:.6g}" if isinstance(r.get(k), float) else f"{k}={r[k]}"
                         for k in keys if k in r)
        lines.append(f"| {r['scene']} | {r['model']} | {r['method']} | {r['status']} | "
                     f"{r['wall_time_s'] * 1e3:.2f} | {vals} |")
    table = "\n".join(lines)
    (out / "summary.md").write_text(table + "\n")
    failed = [r["scene"] for r in rows if not r["success"]]
    return (f"{len(rows)} bundled scenes solved, {len(failed)} failed"
            + (f": {', '.join(failed)}" if failed else ""))


def _figures_clasp(out: Path, quick: bool, problems: Path) -> str:
    from . import figures

    figures.clasp_3d(out / "fig_clasp_3d.png")
    figures.contact_diamonds(out / "fig_contact_diamonds.png")
    return "fig_clasp_3d.png, fig_contact_diamonds.png"


def _figures_capstan(out: Path, quick: bool, problems: Path) -> str:
    from . import figures

    figures.capstan_example(out / "fig_capstan_example.png")
    return "fig_capstan_example.png"


def _atlas(out: Path, quick: bool, problems: Path) -> str:
    from . import figures

    n = 12 if quick else 35
    figures.atlas(out / "atlas", n=n, progress=False)
    (out / "fig_atlas.png").write_bytes((out / "atlas" / "fig_atlas.png").read_bytes())
    return f"fig_atlas.png ({n} x {n} sweeps in atlas/)"


def _figures_rod(out: Path, quick: bool, problems: Path) -> str:
    import numpy as np

    from . import figures

    loads = np.geomspace(0.2, 0.002, 16) if quick else None  # continuation from high load
    text = figures.rod_curves(out, loads=loads, verbose=False)
    (out / "rod_contact_ranges.txt").write_text(text + "\n")
    return ("rod_opening_angle_curves.png/.csv, rod_boundary_layers.png, "
            "rod_contact_ranges.txt")


def _claims(out: Path, quick: bool, problems: Path) -> str:
    from .claims import run_claims, write_claims

    claims = run_claims(quick=quick)
    write_claims(claims, out)
    from ..claim import VERDICTS

    counts = {v: sum(c.verdict == v for c in claims) for v in VERDICTS}
    return ", ".join(f"{n} {v}" for v, n in counts.items())


def _bench(out: Path, quick: bool, problems: Path) -> str:
    from .bench import bench_report

    # the quick study: the rows the accuracy figure and the report need; the full study (more
    # repetitions and meshes) is `claspopt bench`
    bench_report(out, quick=True, progress=False)
    return "bench.md, fig_accuracy_vs_time.png"


def _html(out: Path, quick: bool, problems: Path) -> str:
    from .html import write_html

    return write_html(out).name


#: (name, step) in order; each step writes into the output directory and returns a summary
STEPS: list[tuple[str, Callable[[Path, bool, Path], str]]] = [
    ("bundled scenes", _summary),
    ("clasp figures", _figures_clasp),
    ("capstan figure", _figures_capstan),
    ("atlas", _atlas),
    ("rod figures", _figures_rod),
    ("claims", _claims),
    ("bench", _bench),
    ("html report", _html),  # last: it shows what the steps above wrote
]


def reproduce(out: Path, quick: bool = False, problems: Path | None = None) -> int:
    """Run every step into ``out``; print a compact table. Returns the exit status."""
    problems = problems or bundled_problems()
    out.mkdir(parents=True, exist_ok=True)
    report = []
    for name, step in tqdm(STEPS, desc="reproduce", unit="step"):
        t0 = time.perf_counter()
        report.append((name, step(out, quick, problems), time.perf_counter() - t0))
    print("| step | result | time (s) |\n|---|---|---|")
    for name, text, dt in report:
        print(f"| {name} | {text} | {dt:.1f} |")
    print(f"\nreport written to {out}/ (summary.md, claims.md, bench.md, *.png)")
    return 0
