"""The elastic clasp's claims and reproduce study on synthetic evidence (no solves): the
verdict rules can fail, and the study writes its files from any evidence."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from claspopt.claim import FAILS, HOLDS
from claspopt.elastic import claims, study
from claspopt.elastic.curves import CONFIGS, EFFECT_SETS

LOADS = [0.01, 0.05, 0.2]


def _curve(config: int, k: int, theta_A: list[float], status: str = "success") -> list[dict]:
    return [{"config": config, "effects": EFFECT_SETS[k][0], "f_z": q,
             "success": status == "success", "status": status, "theta_A_deg": a,
             "theta_B_deg": a - 10.0, "theta_A_eps01_deg": a - 20.0,
             "theta_B_eps01_deg": a - 30.0, "h": 10.0 + q}
            for q, a in zip(LOADS, theta_A, strict=True)]


def _evidence(shift3: float = 0.0, rise: bool = False, phi: float = 0.0) -> list:
    out: list = []
    for config in CONFIGS:
        for k in range(2):
            th = [170.0, 120.0 + (shift3 if config == 3 else 0.0), 70.0]
            if rise and config == 2:
                th = [170.0, 120.0, 125.0]
            out.append(_curve(config, k, th, "invariant_violated" if rise and config == 2
                              else "success"))
    for w in (2.0, 14.0):
        out.append({"w_A": w, "f_z": LOADS, "theta_deg": [150.0 + phi, 100.0 + phi, 50.0]})
    return out


def test_theta_A_spread_verdict_follows_the_numbers() -> None:
    assert claims.claim_theta_A_independent_of_B(True, _evidence()).verdict == HOLDS
    c = claims.claim_theta_A_independent_of_B(True, _evidence(shift3=claims.SAME_DEG + 1))
    assert c.verdict == FAILS
    assert any("6.00 deg" in str(v) for v in c.computed.values())


def test_a_rising_angle_flagged_by_the_curve_is_evidence_not_dropped() -> None:
    assert claims.claim_angles_decrease(True, _evidence()).verdict == HOLDS
    c = claims.claim_angles_decrease(True, _evidence(rise=True))
    assert c.verdict == FAILS and "+5.00 deg" in c.detail


def test_rod_on_cylinder_verdict_compares_the_image_angle_with_phi() -> None:
    # theta_A(0.01 D) = theta_A - 20 = phi at every load: the rigid cylinder predicts the
    # two-rod angle, the claim fails; phi raised by 20 deg: inadequate, the claim holds
    assert claims.claim_rod_on_cylinder(True, _evidence(phi=0.0)).verdict == FAILS
    assert claims.claim_rod_on_cylinder(True, _evidence(phi=20.0)).verdict == HOLDS


def test_grid_points_cover_every_configuration_and_the_cylinders() -> None:
    pts = claims.reproduce_points(False, full=True)
    assert len(pts) == len(CONFIGS) * len(EFFECT_SETS) + 2
    assert {p[1] for p in pts if p[0] == "cylinder"} == {2.0, 14.0}
    default = claims.reproduce_points(False)
    assert len(default) == len(CONFIGS) * claims.DEFAULT_SETS + 2
    assert {p[1] for p in default if p[0] != "cylinder"} == set(range(claims.DEFAULT_SETS))
    # the study plans exactly the claims' points (one computation per curve in reproduce)
    for full in (False, True):
        planned = [u[1][2] for u in study.units(False, full) if u[0].endswith(":grid_point")]
        assert planned == claims.reproduce_points(False, full)


def test_study_finish_writes_its_files(tmp_path: Path) -> None:
    cs = {"success": True, "status": "success",
          "values": {"theta_A_deg": 100.0, "theta_B_deg": 80.0},
          "arrays": {"contact_s_A": np.array([0.0, 0.6]), "contact_s_B": np.array([0.8, 0.0]),
                     "contact_force": np.array([0.05, 0.02])}}
    text = study.finish(tmp_path, True, _evidence() + [cs])
    assert "24 elastic clasp equilibria" in text
    for name in ("elastic_curves.csv", "elastic_angles.png", "elastic_angles_eps01.png",
                 "elastic_force_displacement.png", "elastic_contact_conf3.png"):
        assert (tmp_path / name).stat().st_size > 0
