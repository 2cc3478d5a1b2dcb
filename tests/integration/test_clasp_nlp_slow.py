"""Longer studies of the clasp NLP (``pytest -m slow``)."""

import json
from pathlib import Path

import pytest

import claspopt
from claspopt.clasp.bench_nlp import BENCHES, CORNERS
from claspopt.clasp.nlp_recovery import MIN_ORDER
from claspopt.reporting.bench import run_section

pytestmark = pytest.mark.slow

#: these tests check integral outputs; the corner values have their own tests
#: (test_clasp_nlp_corners.py), so the two-mesh corner check is off here
NOCHECK = {"mesh_check": False}


@pytest.mark.parametrize("case", [(46.5, 27.0), (90.0, 90.0)])
def test_node_segment_crosscheck(case):
    base = {"model": "ideal_clasp", "params": {"theta_A_deg": case[0], "theta_B_deg": case[1]}}
    ref = claspopt.solve(base).values
    for h in (0.025, 0.0125):
        v = claspopt.solve({**base, "method": "nlp", "options": {"nlp": {
            "mesh_size": h, "distance": "node_segment", **NOCHECK}}}).values
        for key in ("contact_halflength_A", "contact_halflength_B"):
            assert abs(v[key] - ref[key]) <= h**2, key
        assert abs(v["tip_gap"] - ref["tip_gap"]) <= 1.5 * h**2
        assert v["kkt_residual"] < 1e-7 and v["x_force_error"] < 1e-7


def test_3d_tight_case_recovers_symmetry():
    r = claspopt.solve({"model": "ideal_clasp", "method": "nlp",
                        "params": {"theta_A_deg": 20.0, "theta_B_deg": 20.0},
                        "options": {"nlp": {"variant": "3d", "mesh_size": 0.05,
                                            "perturbation": 0.1, "seed": 7, **NOCHECK}}})
    assert r.values["distance_from_planar"] < 1e-6
    assert r.values["distance_from_symmetric"] < 1e-6


@pytest.mark.parametrize("name", sorted(BENCHES))
def test_bench_quick(name, tmp_path: Path):
    """Each section runs, and its saved numbers hold what the section claims."""
    text = run_section(name, tmp_path, True)
    assert text.startswith("### ")
    if name == "clasp_nlp_profiles":
        assert (tmp_path / "clasp_nlp_profiles.png").stat().st_size > 10_000
        return
    data = json.loads((tmp_path / f"{name}.json").read_text())
    if name == "clasp_nlp_convergence":
        # O(h^2) half-lengths (K = 1, as in test_clasp_nlp_crosscheck.py), every mesh
        for r in data:
            assert abs(r["err_L_A"]) <= r["mesh_size"] ** 2, r
    elif name == "clasp_nlp_scaling":
        # candidate pairs grow like N (a window per node), not N^2
        assert 0.8 <= data["fit"]["pairs"] <= 1.3, data["fit"]
        assert all(r["rounds"] >= 1 and r["iterations"] > 0 for r in data["levels"])


def test_corner_table_is_honest():
    """Every row of the corner-accuracy table that reports success is within 1 % of the closed
    forms; the (60°, 120°) worst error decreases from h = 0.0125 to 0.00625."""
    rows = CORNERS.measure(True).rows
    assert len(rows) == 4
    for r in rows:
        if r["success"]:
            assert r["error"] <= 0.01, r
        else:
            assert r["status"] == "mesh_not_converged", r
            assert r["indicator"] / (2**MIN_ORDER - 1) > 0.01, r
    pair = [r for r in rows if r["pair"] == "(60, 120)"]
    assert pair[1]["error"] < pair[0]["error"]
