"""Distribution checks (issue 15): the wheel (build it, install it into a fresh virtual
environment with dependencies from the configured package index, run the main job in a
directory that holds no checkout) and the API reference (pdoc, the ``docs`` extra)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import venv
from pathlib import Path

import pytest

from claspopt import docs

ROOT = Path(__file__).resolve().parents[2]


def _run(cmd: list[str], cwd: Path, timeout: float = 1800) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["MPLBACKEND"] = "Agg"
    proc = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=timeout)
    assert proc.returncode == 0, f"{cmd}: {proc.stdout[-1500:]}\n{proc.stderr[-3000:]}"
    return proc


@pytest.mark.slow
def test_wheel_installs_and_reproduces(tmp_path):
    wheels = tmp_path / "wheels"
    _run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", str(ROOT), "-w",
          str(wheels)], cwd=tmp_path)
    (wheel,) = wheels.glob("claspopt-*.whl")
    env_dir = tmp_path / "venv"
    venv.create(env_dir, with_pip=True)
    bin_dir = env_dir / "bin"
    _run([str(bin_dir / "python"), "-m", "pip", "install", "-q", str(wheel)], cwd=tmp_path)
    work = tmp_path / "elsewhere"
    work.mkdir()
    python = str(bin_dir / "python")
    where = _run([python, "-c", "import claspopt; print(claspopt.__file__)"], cwd=work)
    assert str(env_dir) in where.stdout and str(ROOT) not in where.stdout
    claspopt = str(bin_dir / "claspopt")
    listed = {ln.split()[0] for ln in _run([claspopt, "list"], cwd=work).stdout.splitlines()}
    assert "clasp_friction_example" in listed
    solved = json.loads(_run([claspopt, "solve", "clasp_friction_example", "--json"],
                             cwd=work).stdout)
    assert solved["success"] and solved["model"] == "ideal_clasp"
    _run([claspopt, "reproduce", "--quick", "--out", "rep"], cwd=work, timeout=3600)
    rep = work / "rep"
    for name in ("summary.md", "claims.json", "bench.md", "index.html"):
        assert (rep / name).is_file(), name
    rows = json.loads((rep / "summary.json").read_text())
    assert {r["scene"] for r in rows} == listed  # every bundled scene was solved


def test_docs_without_pdoc_is_one_line_exit_2(monkeypatch, tmp_path, capsys):
    monkeypatch.setitem(sys.modules, "pdoc", None)  # import pdoc raises ModuleNotFoundError
    assert docs.main([str(tmp_path / "api")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "claspopt[docs]" in err


@pytest.mark.slow
def test_api_docs_build_without_warnings(tmp_path):
    pytest.importorskip("pdoc", reason="the docs extra: pip install 'claspopt[docs]'")
    warned = docs.build_docs(tmp_path)
    assert warned == []
    for module in docs.api_modules():  # every module has its page
        assert (tmp_path / (module.replace(".", "/") + ".html")).is_file(), module
