"""The sliding clasp's claims and reproduce study on synthetic evidence (no solves): the
verdict rules can fail, the winding angle has its closed form, and the study writes its files
from any evidence."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from claspopt.claim import FAILS, HOLDS, NOT_CHECKABLE
from claspopt.sliding_clasp import claims, study


def _u_shape(gamma: float, n: int = 400) -> tuple[np.ndarray, int, int]:
    """Rod A as a U: a straight strand coming down at gamma from the vertical (leaning out),
    a unit-radius arc turning by pi - 2 gamma, and a straight strand going up, mirrored."""
    a = np.linspace(-(np.pi / 2 - gamma), np.pi / 2 - gamma, n)
    arc = np.stack([np.sin(a), np.zeros(n), -np.cos(a)], 1)
    t_low = np.array([np.cos(a[0]), 0.0, np.sin(a[0])])  # tangent at the arc's start
    t_high = np.array([np.cos(a[-1]), 0.0, np.sin(a[-1])])
    steps = np.linspace(1.0, 0.0, 60, endpoint=False)[:, None] * 8.0
    low = arc[0] - steps * t_low
    high = arc[-1] + steps[::-1] * t_high
    return np.concatenate([low, arc, high]), len(low), len(low) + n - 1


@pytest.mark.parametrize("gamma_deg", [0.0, 10.0, 35.0])
def test_winding_angle_of_straight_strands(gamma_deg):
    g = np.radians(gamma_deg)
    r, start, end = _u_shape(g)
    assert claims.winding_angle(r, start, end) == pytest.approx(np.pi - 2 * g, abs=1e-9)


def _curve(config: int, ks: list[float], t0s=(0.02, 0.05, 0.1), td: float = 0.01,
           ok: bool = True) -> list[dict]:
    return [{"config": config, "t0": t, "success": ok, "status": "success" if ok else "x",
             "tension_ratio": k, "pressure_touchdown": td, "pressure_peak": 1.0,
             "s_pressure_peak": 1.0, "contact_start_A": -0.5, "contact_end_A": 1.0,
             "capstan_exp": 2.6, "capstan_model": 1.3, "theta_A_deg": 100.0,
             "theta_B_deg": 150.0} for t, k in zip(t0s, ks, strict=True)]


def _evidence(k3: float = 2.5, drop: bool = False, k4: float = 1.6, td: float = 0.01) -> list:
    return [_curve(1, [1.9, 2.0, 2.3]),
            _curve(2, [1.9, 2.4, 2.9] if not drop else [1.9, 1.8, 2.9]),
            _curve(3, [2.1, k3, 2.9], td=td), _curve(4, [1.6, k4, 1.7])]


def test_K_increases_verdict_follows_the_numbers():
    assert claims.claim_K_increases(True, _evidence()).verdict == HOLDS
    c = claims.claim_K_increases(True, _evidence(drop=True))
    assert c.verdict == FAILS and "conf. 2: K falls 5.26 % from t0 = 0.02 to 0.05" in c.detail


def test_configuration_orderings():
    assert claims.claim_conf4_below_conf1(True, _evidence()).verdict == HOLDS
    assert claims.claim_conf4_below_conf1(True, _evidence(k4=2.05)).verdict == FAILS
    c = claims.claim_conf3_above_conf1(True, _evidence(k3=2.42))
    assert c.verdict == HOLDS and c.computed["K3/K1 - 1"] == pytest.approx(0.21)
    assert claims.claim_conf3_above_conf1(True, _evidence(k3=1.9)).verdict == FAILS
    failed = [_curve(1, [1.9, 2.0, 2.3], ok=False), _curve(3, [2.1, 2.5, 2.9])]
    assert claims.claim_conf3_above_conf1(True, failed).verdict == NOT_CHECKABLE


def test_touchdown_verdict_is_at_the_papers_point():
    assert claims.claim_touchdown_pressure_low(True, _evidence()).verdict == HOLDS
    c = claims.claim_touchdown_pressure_low(True, _evidence(td=0.2))
    assert c.verdict == FAILS and "0.200" in c.detail


def test_grid_covers_the_configurations_and_loads():
    assert claims.reproduce_points(False, full=True) == [(k, claims.T0S) for k in (1, 2, 3, 4)]
    for quick in (True, False):
        pts = claims.reproduce_points(quick)
        assert {k for k, _ in pts} >= {1, 3, 4}  # the orderings' configurations
        assert all(0.05 in t for _, t in pts)  # the paper's comparison load
    assert sum(len(t) >= 2 for _, t in claims.reproduce_points(False)) >= 2  # K's trend
    for full in (False, True):  # the study asks for the same points as the claims
        assert [u[1][2] for u in study.units(False, full)] == claims.reproduce_points(False, full)


def test_study_writes_the_table_and_both_figures(tmp_path: Path):
    ev = _evidence()
    row = next(r for r in ev[2] if r["t0"] == 0.05)
    s = np.linspace(-1.0, 2.0, 16)
    row["arrays"] = {"contact_s_A": np.array([-0.4, 0.2, 0.9]),
                     "contact_s_B": np.array([3.0, 3.5, 3.2]),
                     "contact_force": np.array([0.001, 0.01, 0.03]),
                     "line_pressure_s": 0.5 * (s[1:] + s[:-1]),
                     "line_pressure_A": np.where(np.abs(s[1:]) < 1.0, 0.1, 0.0)}
    text = study.finish(tmp_path, False, ev)
    assert "12 sliding clasp equilibria on 4 K(t0) curves, 12 converged" in text
    for name in ("sliding_K_t0.png", "sliding_pressure_conf3.png"):
        assert (tmp_path / name).stat().st_size > 10_000
    lines = (tmp_path / "sliding_clasp_curves.csv").read_text().splitlines()
    assert len(lines) == 13 and lines[0].startswith("config,t0,success")


def _fake_max_tension(monkeypatch, fake_mu):
    """``max_tension`` with its starts, geometry and outputs stubbed and ``_solve_mu``
    replaced by ``fake_mu``: the continuation logic of ``run``/``curve`` alone. Returns the
    bundled configuration-1 scene."""
    from claspopt.scene import bundled_scenes, load_scene
    from claspopt.sliding_clasp import max_tension as mt

    monkeypatch.setattr(mt, "planar_start", lambda scene, mesh: {"L": 20.0})
    monkeypatch.setattr(mt, "geometry", lambda scene, mesh, L: "geo")
    monkeypatch.setattr(mt, "resample", lambda planar, geo, L: "state")
    monkeypatch.setattr(mt, "frictionless", lambda geo, state, t0, tol, it, cache:
                        (state, "pairs", np.ones(1) * t0))
    monkeypatch.setattr(mt, "_solve_mu", fake_mu)
    monkeypatch.setattr(mt, "_result", lambda sc, geo, sol, mesh: (
        {"tension_ratio": sol["K"], "t0": sc.params["t0"]}, {}, []))
    return load_scene(bundled_scenes()["sliding_clasp_conf1"])


def test_a_failed_load_does_not_end_the_curve(monkeypatch):
    """``max_tension.curve``: a load whose solve raises is a failed result with its status,
    and the continuation goes on from the last solved load (stop 13: configuration 2 lost
    its three good loads when the last one raised)."""
    from claspopt.result import SolverError, Status
    from claspopt.sliding_clasp import max_tension as mt

    seen = []

    def fake_mu(geo, start, o, t0, mu, cache):
        seen.append((t0, start.get("K")))
        if t0 == 0.02:
            raise SolverError("no convergence", Status.MAX_ITERATIONS)
        return {**start, "K": 10 * t0, "p": np.ones(1), "f": np.zeros(1)}

    scene = _fake_max_tension(monkeypatch, fake_mu)
    with pytest.raises(SolverError):
        mt.run(scene, 0.2, [0.01, 0.02, 0.05])
    seen.clear()
    res = mt.curve(scene, [0.01, 0.02, 0.05], branch_check=False)
    assert [r.success for r in res] == [True, False, True]
    assert res[1].status == Status.MAX_ITERATIONS and "no convergence" in res[1].message
    assert res[2].values["tension_ratio"] == pytest.approx(0.5)
    assert seen[-1] == (0.05, pytest.approx(0.1))  # continued from t0 = 0.01's state


def test_the_branch_check_keeps_the_larger_maximum(monkeypatch):
    """``curve``'s cold solve at each later load replaces a continued maximum that is lower
    (stop 13: configuration 4 continued to t0 = 0.05 ended at K = 1.15 against 1.64 cold)."""
    from claspopt.sliding_clasp import max_tension as mt

    def fake_mu(geo, start, o, t0, mu, cache):
        # a start solved at another load is a continuation: the lower branch
        continued = start.get("solved_at", t0) != t0 or start.get("continued", False)
        return {**start, "K": 1.5 if continued else 2.0, "solved_at": t0,
                "continued": continued, "p": np.ones(1), "f": np.zeros(1)}

    scene = _fake_max_tension(monkeypatch, fake_mu)
    res = mt.curve(scene, [0.01, 0.05])
    assert [r.values["tension_ratio"] for r in res] == [2.0, 2.0]
    assert "branch_switched" not in res[0].values  # the first load is a cold solve already
    v = res[1].values
    assert v["branch_switched"] and v["tension_ratio_continued"] == 1.5
    assert v["tension_ratio_cold"] == 2.0
    off = mt.curve(scene, [0.01, 0.05], branch_check=False)
    assert off[1].values["tension_ratio"] == 1.5
