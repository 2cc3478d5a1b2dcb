"""``claspopt reproduce``: solve every bundled scene and write a summary report.

Later stages add the paper's figures and claims; today it solves and summarises the scenes.
"""

from __future__ import annotations

import json
from pathlib import Path

from tqdm import tqdm

from .api import solve
from .scene import SceneError, load_scene

__all__ = ["reproduce", "SUMMARY_KEYS"]

#: the columns of the printed table, per model
SUMMARY_KEYS = {
    "ideal_clasp": ("contact_halflength_A", "contact_halflength_B", "tension_B", "tip_gap",
                    "curvature_A_apex", "max_line_pressure_A"),
}


def reproduce(out: Path, quick: bool = False, problems: Path | None = None) -> int:
    """Solve every scene in ``problems`` (default: the bundled ones), write ``summary.json``
    and ``summary.md`` into ``out`` and print the table. Returns the exit status."""
    from .cli import bundled_problems

    problems = problems or bundled_problems()
    files = sorted(problems.glob("*.toml"))
    if not files:
        raise SceneError(f"no scenes (*.toml) found in {str(problems)!r}")
    out.mkdir(parents=True, exist_ok=True)
    rows, failed = [], 0
    for f in tqdm(files, desc="scenes", unit="scene"):
        scene = load_scene(f)
        res = solve(scene, throw=False)
        failed += not res.success
        rows.append({"scene": f.stem, **res.to_dict()})
    (out / "summary.json").write_text(json.dumps(rows, indent=1))
    lines = ["| scene | model | method | status | time (ms) | outputs |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        keys = SUMMARY_KEYS.get(r["model"], ())
        vals = ", ".join(f"{k}={r[k]:.6g}" for k in keys if isinstance(r.get(k), float))
        lines.append(f"| {r['scene']} | {r['model']} | {r['method']} | {r['status']} | "
                     f"{r['wall_time_s'] * 1e3:.2f} | {vals} |")
    table = "\n".join(lines)
    (out / "summary.md").write_text(table + "\n")
    print(table)
    print(f"\n{len(rows)} scenes, {failed} failed; report in {out}/")
    return 1 if failed else 0
