"""Every example runs in its quick mode from a directory that is not the checkout (issue 15):
the examples find their scenes by bundled name, never by a path relative to the repository."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
#: the files each example writes into its output argument
OUTPUTS = {
    "atlas.py": ["fig_atlas.png"],
    "capstan_example.py": [],  # its argument is the PNG itself
    "clasp_figures.py": ["fig_clasp_3d.png"],
    "rod_opening_angle_curves.py": ["rod_opening_angle_curves.png",
                                    "rod_opening_angle_curves.csv", "rod_boundary_layers.png"],
}
#: rod_curves solves every Fig. 2 rod by two methods whatever the loads (25 s on a quiet
#: machine, as much as the other three together twice over)
SLOW = {"rod_opening_angle_curves.py"}


def test_every_example_is_listed():
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == sorted(OUTPUTS)


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n in SLOW else n
                                  for n in sorted(OUTPUTS)])
def test_example_runs_quick_from_elsewhere(name, tmp_path):
    out = tmp_path / ("out.png" if name == "capstan_example.py" else "out")
    env = {**os.environ, "MPLBACKEND": "Agg"}
    env.pop("PYTHONPATH", None)  # the installed package, not the checkout on the path
    proc = subprocess.run([sys.executable, str(EXAMPLES / name), str(out), "--quick"],
                          cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    expected = [out / f for f in OUTPUTS[name]] or [out]
    for path in expected:
        assert path.is_file() and path.stat().st_size > 0, path
