"""Longer studies of the clasp NLP (``pytest -m slow``)."""

from pathlib import Path

import pytest

import claspopt
from claspopt.clasp.bench_nlp import BENCHES
from claspopt.reporting.bench import run_section

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("case", [(46.5, 27.0), (90.0, 90.0)])
def test_node_segment_crosscheck(case):
    base = {"model": "ideal_clasp", "params": {"theta_A_deg": case[0], "theta_B_deg": case[1]}}
    ref = claspopt.solve(base).values
    for h in (0.025, 0.0125):
        v = claspopt.solve({**base, "method": "nlp", "options": {"nlp": {
            "mesh_size": h, "distance": "node_segment"}}}).values
        for key in ("contact_halflength_A", "contact_halflength_B"):
            assert abs(v[key] - ref[key]) <= h**2, key
        assert abs(v["tip_gap"] - ref["tip_gap"]) <= 1.5 * h**2
        assert v["kkt_residual"] < 1e-7 and v["x_force_error"] < 1e-7


def test_3d_tight_case_recovers_symmetry():
    r = claspopt.solve({"model": "ideal_clasp", "method": "nlp",
                        "params": {"theta_A_deg": 20.0, "theta_B_deg": 20.0},
                        "options": {"nlp": {"variant": "3d", "mesh_size": 0.05,
                                            "perturbation": 0.1, "seed": 7}}})
    assert r.values["distance_from_planar"] < 1e-6
    assert r.values["distance_from_symmetric"] < 1e-6


@pytest.mark.parametrize("name", sorted(BENCHES))
def test_bench_quick(name, tmp_path: Path):
    text = run_section(name, tmp_path, True)
    assert text.startswith("### ")
    if name == "clasp_nlp_profiles":
        assert (tmp_path / "clasp_nlp_profiles.png").stat().st_size > 10_000
    else:
        assert "|" in text
