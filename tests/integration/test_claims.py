"""The paper's claims: the test asserts the verdict we computed and explain in the README."""

from __future__ import annotations

import math

import pytest

from claspopt.reporting import claims as C

EXPECTED = {
    "clasp.contact_length_2362": C.HOLDS,
    "clasp.tension_ratio_1732": C.HOLDS,
    # the printed 1.058 is T_A/T_B, not T_B/T_A, for (46.5, 27.0) deg
    "clasp.tension_ratio_1058": C.FAILS,
    "clasp.diamond_gap": C.HOLDS,
    "clasp.pressure_peaks_corners": C.HOLDS,
    # kappa_A D = 1/sin(13.5 deg) = 4.28 > 2 at the apex of the paper's own example: the
    # paper's stated condition does not hold for its own example
    "clasp.non_self_intersection": C.ASSUMPTION_VIOLATED,
    "clasp.four_fold_equal_angles": C.HOLDS,
    "clasp.two_fold_symmetry": C.HOLDS,
    "capstan.touchdown_pressure_zero": C.HOLDS,
    "capstan.liftoff_delta": C.HOLDS,
    "capstan.limits": C.HOLDS,
    # holds for every alpha < 1, though its premise 1 - kappa D/2 >= 0 fails near the apex
    "capstan.coefficient_sign": C.HOLDS,
    # point or two-point contact at low loads for every rod of Fig. 2
    "rod.circular_arc_contact": C.ASSUMPTION_VIOLATED,
    "rod.boundary_layer_scaling": C.HOLDS,
    "rod.straight_rod_B": C.NOT_CHECKABLE,
}


@pytest.fixture(scope="module")
def claims():
    # the elastic clasp's checks need ~4 min of solves even quick: their verdict rules are
    # tested on synthetic evidence (tests/unit/test_elastic_claims.py), their real run in
    # tests/integration/test_elastic_claims_run.py (slow) and in every `claspopt reproduce`
    return {c.id: c for c in C.run_claims(quick=True, models=("ideal_clasp", "capstan",
                                                               "rod_on_cylinder"))}


@pytest.mark.parametrize("cid", sorted(EXPECTED))
def test_verdict(claims, cid):
    c = claims[cid]
    assert c.verdict == EXPECTED[cid], c.detail


def _sind(x):
    return math.sin(math.radians(x))


def _cosd(x):
    return math.cos(math.radians(x))


def test_clasp_claims_numbers_against_closed_forms(claims):
    """The numbers behind the verdicts, against closed forms written here (not the code's):
    T_B/T_A = cos(theta_A/2)/cos(theta_B/2) (x-force balance) and the apex curvature
    kappa_A = 1/(D sin(theta_B/2)), so min(1 - kappa D/2) = 1 - 1/(2 sin(theta_other/2))."""
    c = claims["clasp.tension_ratio_1732"]
    assert c.computed["shooting"] == pytest.approx(_cosd(30) / _cosd(60), rel=1e-14)
    c = claims["clasp.tension_ratio_1058"]
    ratio = _cosd(23.25) / _cosd(13.5)
    assert c.computed["shooting"] == pytest.approx(ratio, rel=1e-14)
    assert abs(1 / ratio - 1.058) < 5e-4 < abs(ratio - 1.058)  # the printed value inverted
    c = claims["clasp.non_self_intersection"]
    for (a, b), tube, other in (((46.5, 27.0), "A", 27.0), ((46.5, 27.0), "B", 46.5),
                                ((60.0, 120.0), "A", 120.0), ((60.0, 120.0), "B", 60.0)):
        key = f"({a}, {b}) tube {tube}: min(1 - kappa D/2)"
        assert c.computed[key] == pytest.approx(1 - 1 / (2 * _sind(other / 2)), abs=1e-12)
    c = claims["clasp.diamond_gap"]
    assert c.computed["shooting: smallest tip gap / D"] > 0
    c = claims["clasp.four_fold_equal_angles"]
    assert c.computed["shooting: max rel. asymmetry"] <= 1e-10


def test_markdown_and_json(tmp_path, claims):
    C.write_claims(list(claims.values()), tmp_path)
    md = (tmp_path / "claims.md").read_text()
    assert sum(md.count(f"\n| {m}.") for m in ("clasp", "capstan", "rod")) == len(EXPECTED)
    assert "**fails**" in md and (tmp_path / "claims.json").stat().st_size > 0
