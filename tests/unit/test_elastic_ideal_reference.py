"""The two-sided distance of a contact set from the ideal clasp's diamond
(:func:`claspopt.elastic.ideal_reference.diamond_coverage`), checked on contact sets whose
answer is known: the ideal clasp's own (shooting) contact set, the diamond sampled every h,
half of it, and the point contact of a stiff clasp (apices and corners only); and the
opening angle of the symmetric string clasp (:func:`string_limit_angle`) against the ideal
clasp's centreline continued by its strand (:func:`ideal_halves`)."""

from __future__ import annotations

import numpy as np
import pytest

from claspopt import solve
from claspopt.elastic.centreline import GeometryError
from claspopt.elastic.ideal_reference import (
    diamond,
    diamond_coverage,
    diamond_distances,
    ideal_halves,
    string_limit_angle,
)
from tests.conftest import clasp


def _arc_samples(sA: np.ndarray, sB: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """The first-quadrant diamond curve resampled every h of its own arc length."""
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(sA), np.diff(sB)))])
    t = np.arange(0.0, arc[-1] + 1e-12, h)
    return np.interp(t, arc, sA), np.interp(t, arc, sB)


def test_the_shooting_contact_set_is_the_diamond():
    r = solve(clasp(60.0, 120.0))
    cs = r.contact_set  # closed loop over the four quadrants, exact points of the curve
    d = diamond_coverage(60.0, 120.0, cs[:, 0], cs[:, 1], eps=0.01)
    assert d["pair"] < 1e-5
    # shooting samples each contact segment at 201 points: the gaps are < 0.01 D
    gaps = np.hypot(*np.diff(cs, axis=0).T)
    assert d["cover"] <= 0.5 * gaps.max() + 1e-5
    assert d["covered_fraction"] == 1.0
    assert (d["L_A"], d["L_B"]) == pytest.approx(
        (r.contact_halflength_A, r.contact_halflength_B), abs=1e-12)


@pytest.mark.parametrize("h", [0.1, 0.05, 0.025])
def test_cover_of_a_sampled_line_is_half_the_spacing(h):
    sA, sB = diamond(46.5, 27.0, 3201)
    a, b = _arc_samples(sA, sB, h)
    d = diamond_coverage(46.5, 27.0, a, b, eps=h)
    assert d["pair"] < 1e-5
    # a point of the curve between two samples h apart (along the arc) is <= h/2 from one
    assert 0.4 * h < d["cover"] <= 0.5 * h + 1e-6
    assert d["covered_fraction"] == 1.0


def test_half_of_the_diamond_covers_half():
    sA, sB = diamond(90.0, 90.0, 3201)
    a, b = _arc_samples(sA, sB, 0.005)
    keep = a <= b  # the half nearer A's apex (the quadrant is symmetric for equal angles)
    d = diamond_coverage(90.0, 90.0, a[keep], b[keep], eps=0.01)
    # covered: the kept half plus eps beyond its end, in each of the four quadrants
    side = np.sum(np.hypot(np.diff(sA), np.diff(sB)))
    assert d["covered_fraction"] == pytest.approx(0.5 + 0.01 / side, abs=0.01)
    assert d["cover"] == pytest.approx(np.hypot(a[keep][-1] - sA[-1], b[keep][-1]), rel=0.05)


def test_point_contact_is_far_from_the_diamond_two_sided_only():
    # apex-corner pairs of both rods: the one-sided measure is 0, the two-sided one is not
    sA, sB = diamond(111.2, 111.2)
    L_A, L_B = sA[-1], sB[0]
    cA, cB = [0.0, L_A], [L_B, 0.0]
    assert diamond_distances(111.2, 111.2, cA, cB)["distance"] < 1e-9
    d = diamond_coverage(111.2, 111.2, cA, cB, eps=0.05)
    # the farthest diamond point is the middle of a side, about half the side from a corner
    side = np.sum(np.hypot(np.diff(sA), np.diff(sB)))
    assert 0.4 * side < d["cover"] < 0.6 * side
    assert d["covered_fraction"] == pytest.approx(2 * 0.05 / side, rel=0.1)


@pytest.mark.parametrize("args, word", [
    (([], []), "non-empty"), (([0.1, 0.2], [0.1]), "equal"),
    (([np.nan], [0.0]), "finite")])
def test_bad_contact_sets_raise(args, word):
    with pytest.raises(GeometryError, match="contact pairs"):
        diamond_coverage(60.0, 60.0, *args)


def test_bad_eps_and_angles_raise():
    with pytest.raises(GeometryError, match="eps"):
        diamond_coverage(60.0, 60.0, [0.0], [1.0], eps=0.0)
    with pytest.raises(GeometryError, match="opening angles"):
        diamond_coverage(200.0, 60.0, [0.0], [1.0])


@pytest.mark.parametrize("length, width", [(20.0, 8.0), (20.0, 6.0), (12.0, 5.0)])
def test_string_clasp_strand_reaches_the_clamp(length, width):
    theta = string_limit_angle(length, width)
    d = ideal_halves(theta, theta, n=801, strand=length)
    # the centreline, EQT plus straight strand, at the half-length: at the clamp laterally
    x_end = np.interp(length / 2, d["s_A"], d["x_A"])
    assert x_end == pytest.approx(width / 2, abs=1e-6)
    assert d["L_A"] < length / 2


def test_string_clasp_opens_with_the_clamp_width():
    angles = [string_limit_angle(20.0, w) for w in (4.0, 6.0, 8.0, 12.0)]
    assert all(b > a for a, b in zip(angles, angles[1:], strict=False))
    # clamps one diameter from the axis: the strands end vertical only as theta -> 0
    with pytest.raises(GeometryError, match="no string clasp"):
        string_limit_angle(20.0, 2.0)
