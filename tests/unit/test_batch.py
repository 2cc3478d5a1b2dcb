"""solve_batch: the table equals single solves point by point, failures are rows."""

from __future__ import annotations

import numpy as np
import pytest

from claspopt import SceneError, load_scene, solve, solve_batch
from tests.conftest import PROBLEMS, clasp

# the corners and the degenerate ends of the atlas, and a random sample of it
RNG = np.random.default_rng(12)
ANGLES = np.array([(46.5, 27.0), (60.0, 120.0), (5.0, 170.0), (1.0, 179.0), (179.0, 1.0),
                   (180 - 1e-13, 27.0), (1e-6, 30.0), (90.0, 90.0), (178.0, 0.01),
                   *RNG.uniform(0.5, 179.5, size=(25, 2))])


def _single(scene, **point):
    return solve(scene, throw=False, **{k: float(v) for k, v in point.items()})


def _assert_rows_equal(table, scene, names, rel=1e-14):
    for i in range(table[names[0]].size):
        r = _single(scene, **{n: table[n][i] for n in names})
        assert table["status"][i] == str(r.status)
        assert bool(table["success"][i]) == r.success
        for key, value in r.values.items():
            if not r.success:
                assert np.isnan(table[key][i])
            elif isinstance(value, float):
                assert table[key][i] == pytest.approx(value, rel=rel, abs=1e-300), key


@pytest.mark.parametrize("extra", [{}, {"diameter": 1.7, "tension_A": 2.3}])
def test_ideal_clasp_batch_equals_single_solves(extra):
    scene = load_scene(clasp(46.5, 27.0, options={"shooting": {"arrays": False}}, **extra))
    table = solve_batch(scene, theta_A_deg=ANGLES[:, 0], theta_B_deg=ANGLES[:, 1])
    assert table["success"].all()
    _assert_rows_equal(table, scene, ["theta_A_deg", "theta_B_deg"])
    # the scalar outputs of the default (arrays) solve are the same numbers
    r = solve(clasp(60.0, 120.0, **extra))
    assert table["contact_halflength_B"][1] == pytest.approx(r.contact_halflength_B, rel=1e-14)


def test_ideal_clasp_batch_broadcasts_a_grid():
    scene = load_scene(clasp(46.5, 27.0))
    a, b = np.meshgrid([10.0, 50.0, 170.0], [20.0, 100.0])
    table = solve_batch(scene, theta_A_deg=a, theta_B_deg=b)
    assert table["theta_A_deg"].shape == (6,) and table["success"].all()
    t1 = solve_batch(scene, theta_A_deg=[10.0, 50.0], theta_B_deg=100.0)
    assert t1["contact_halflength_A"][1] == table["contact_halflength_A"][4]


def test_failed_points_are_rows_with_their_status(monkeypatch):
    """A point the quadrature cannot resolve is a row with status and NaN outputs, exactly
    as the single solve fails it (degree capped at 16 to make some points fail)."""
    from claspopt.clasp import kinematics

    monkeypatch.setattr(kinematics, "_MAX_DEGREE", 16)
    scene = load_scene(clasp(46.5, 27.0, options={"shooting": {"arrays": False}}))
    table = solve_batch(scene, theta_A_deg=ANGLES[:12, 0], theta_B_deg=ANGLES[:12, 1])
    assert 0 < table["success"].sum() < 12
    assert set(table["status"][~table["success"]]) == {"quadrature_not_converged"}
    assert np.isnan(table["contact_halflength_A"][~table["success"]]).all()
    _assert_rows_equal(table, scene, ["theta_A_deg", "theta_B_deg"])


def test_capstan_batch_equals_single_solves():
    scene = load_scene(PROBLEMS / "capstan_example.toml")
    table = solve_batch(scene, theta_B_deg=[27.0, 60.0, 120.0], mu=[0.32, 0.1, 0.5])
    assert table["success"].all()
    _assert_rows_equal(table, scene, ["theta_B_deg", "mu"], rel=0)


def test_bad_batch_input_is_a_scene_error():
    scene = load_scene(clasp(46.5, 27.0))
    with pytest.raises(SceneError, match="theta_A_deg"):
        solve_batch(scene, theta_A_deg=[10.0, 180.0])
    with pytest.raises(SceneError, match="not a parameter"):
        solve_batch(scene, theta_C_deg=[10.0])
    with pytest.raises(SceneError, match="at least one"):
        solve_batch(scene)
