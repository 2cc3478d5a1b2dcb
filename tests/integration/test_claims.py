"""The paper's claims: the test asserts the verdict we computed and explain in the README."""

from __future__ import annotations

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
    "rod.circular_arc_contact": C.FAILS,
    "rod.boundary_layer_scaling": C.HOLDS,
    "rod.straight_rod_B": C.NOT_CHECKABLE,
}


@pytest.fixture(scope="module")
def claims():
    return {c.id: c for c in C.run_claims(quick=True)}


@pytest.mark.parametrize("cid", sorted(EXPECTED))
def test_verdict(claims, cid):
    c = claims[cid]
    assert c.verdict == EXPECTED[cid], c.detail


def test_failures_say_where_and_by_how_much(claims):
    c = claims["rod.circular_arc_contact"]
    assert "at f_z = 0.005: complementarity finds 'point'" in c.detail
    c = claims["clasp.non_self_intersection"]
    assert "-1.142" in c.detail and "|s_A| < 0.017" in c.detail
    c = claims["clasp.tension_ratio_1058"]
    assert "0.9449" in c.detail and "1.0583" in c.detail


def test_markdown_and_json(tmp_path, claims):
    C.write_claims(list(claims.values()), tmp_path)
    md = (tmp_path / "claims.md").read_text()
    assert sum(md.count(f"\n| {m}.") for m in ("clasp", "capstan", "rod")) == len(EXPECTED)
    assert "**fails**" in md and (tmp_path / "claims.json").stat().st_size > 0
