"""Property-based hostile input (issue 11): generated scene dicts, ``--set`` strings and mutated
TOML files through the command line, in process.

For every case: exit 0 with one finite, strict JSON object (``success: true``), or exit 1 with
one strict JSON object carrying a failure status, or exit 2 with a one-line message naming
what is wrong on stderr — never a traceback (an exception escaping ``main`` fails the test).
The default run draws a few hundred cases; ``pytest -m slow`` draws thousands.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from claspopt import SceneError, load_scene, solve
from claspopt.cli import main
from claspopt.result import Status

PROBLEMS = Path(__file__).resolve().parents[2] / "problems"
SEEDS = [PROBLEMS / n for n in ("clasp_friction_example.toml", "clasp_schematic.toml",
                                "capstan_example.toml")]
KEYS = ["theta_A_deg", "theta_B_deg", "diameter", "tension_A", "radius_ratio_A",
        "strand_length", "mu", "alpha", "tension_touchdown", "theta_A_dg", "shooting.rtol",
        "shooting.n_points", "shooting.arrays", "shooting.parametrisation", "shooting.bogus",
        "nlp.mesh_size", "", " ", "x.y.z"]

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-200, max_value=200),
    st.integers(min_value=-10**500, max_value=10**500),
    st.sampled_from([0, 1, 2, 5e-324, 1e-10, 90.0, 179.9999999999999, 180, 1e308, -0.0]),
)
values = st.one_of(numbers, st.booleans(), st.text(max_size=8), st.none(),
                   st.lists(numbers, max_size=2), st.dictionaries(st.text(max_size=3), numbers,
                                                                  max_size=2))
params = st.dictionaries(st.sampled_from(KEYS[:10]), values, max_size=6)
scene_dicts = st.fixed_dictionaries(
    {"model": st.sampled_from(["ideal_clasp", "capstan", "idealclasp", 3])},
    optional={"method": st.sampled_from(["shooting", "shoting", None]),
              "effects": st.one_of(st.lists(st.sampled_from(["friction", "groove",
                                                             "finite_radius", "thickness",
                                                             "frcition"]), max_size=3),
                                   values),
              "params": st.one_of(params, values),
              "options": st.one_of(st.fixed_dictionaries(
                  {}, optional={"shooting": st.dictionaries(
                      st.sampled_from(["rtol", "n_points", "arrays", "parametrisation", "x"]),
                      values, max_size=3)}), values),
              "description": values})
_set_values = st.one_of(
    numbers.map(repr), st.text(max_size=12),
    st.sampled_from(["'angle'", "'arclength'", "true", "[1, 2]", "{a = 1}", "nan", "inf",
                     "1e999", "30\ntheta_B_deg=1e9", '"x', "[" * 300]))
set_strings = st.one_of(
    st.builds(lambda k, v: f"{k}={v}", st.sampled_from(KEYS), _set_values),
    st.text(max_size=20))


def _run(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse usage errors
            code = exc.code if isinstance(exc.code, int) else 2
    return code, out.getvalue(), err.getvalue()


def _check(code: int, out: str, err: str) -> None:
    assert "Traceback" not in err
    if code == 2:
        assert out == "" and err.startswith(("claspopt: ", "usage: ")), err
        assert err.startswith("usage: ") or err.count("\n") == 1, err
        return
    assert code in (0, 1), (code, err)
    doc = json.loads(out, parse_constant=lambda c: pytest.fail(f"non-strict JSON token {c}"))
    assert isinstance(doc, dict) and doc["success"] is (code == 0)
    status = Status(doc["status"])
    assert status.converged is (code == 0)
    if code == 0:
        for k, v in doc.items():
            assert not (isinstance(v, float) and not math.isfinite(v)), k
            assert v is not None or k in ("message",), f"{k} is null in a success"


def _solve_dict(data: object) -> tuple[int, str, str]:
    """The Python API on a generated mapping, mapped to the CLI's contract: a SceneError is
    exit 2 with one line, a Result is exit 0/1 with its strict JSON."""
    try:
        sc = load_scene(data if isinstance(data, dict) else {"model": data})
    except SceneError as exc:
        return 2, "", f"claspopt: scene error: {exc}\n"
    res = solve(sc, throw=False)
    return (0 if res.success else 1), json.dumps(res.to_dict(), allow_nan=False) + "\n", ""


def _scene_case(data: dict) -> None:
    _check(*_solve_dict(data))


def _set_case(sets: list[str]) -> None:
    argv = ["solve", str(SEEDS[0]), "--json"]
    for s in sets:
        argv += ["--set", s]
    _check(*_run(argv))


def _toml_case(seed: int, cuts: list[tuple[int, int, bytes]]) -> None:
    data = bytearray(SEEDS[seed % len(SEEDS)].read_bytes())
    for pos, length, insert in cuts:
        pos %= max(len(data), 1)
        data[pos:pos + length] = insert
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "m.toml"
        path.write_bytes(bytes(data))
        _check(*_run(["solve", str(path), "--json"]))


mutations = st.lists(st.tuples(st.integers(0, 10**6), st.integers(0, 6),
                               st.binary(max_size=6) | st.sampled_from(
                                   [b"=", b"[", b"]", b"\n", b'"', b"1e999", b"nan",
                                    b"[params]", b"\xff", b"model = 1\n"])),
                     min_size=1, max_size=4)

CASES = [(_scene_case, scene_dicts), (_set_case, st.lists(set_strings, min_size=1,
                                                          max_size=3)),
         (_toml_case, st.tuples(st.integers(0, 2), mutations))]


def _property(fn, strategy, n: int):
    def run(case):
        fn(*case) if isinstance(case, tuple) else fn(case)

    return settings(max_examples=n, deadline=None, derandomize=True,
                    suppress_health_check=list(HealthCheck))(given(strategy)(run))


@pytest.mark.parametrize("fn, strategy", CASES, ids=["scene_dicts", "set_strings", "toml"])
def test_hostile_input_default(fn, strategy):
    _property(fn, strategy, 120)()


@pytest.mark.slow
@pytest.mark.parametrize("fn, strategy", CASES, ids=["scene_dicts", "set_strings", "toml"])
def test_hostile_input_thousands(fn, strategy):
    _property(fn, strategy, 2000)()
