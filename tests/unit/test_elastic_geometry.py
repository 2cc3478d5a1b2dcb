"""Post-processing of the elastic clasp (claspopt/elastic/geometry.py) on curves whose answers
are known in closed form: a rod wrapped on a straight cylinder, two straight rods crossing, the
ideal clasp's own centrelines (with the shooting method as the oracle), and the A/B swap."""

from __future__ import annotations

import numpy as np
import pytest

from claspopt import solve
from claspopt.elastic import geometry as EG
from claspopt.elastic.ideal_reference import diamond, diamond_distances, ideal_halves
from tests.conftest import clasp

ALPHA = np.radians(40.0)  # wrap of the unit arc (half the contact) of the rod on a cylinder
R2, L2 = 3.0, 1.5  # then an arc of radius 3 and length 1.5 curving the same way, then straight


def _rod_on_cylinder(n: int = 1201):
    """Half-rod A: unit arc about rod B's axis (the y axis), then an arc of radius R2 tangent
    to it, then its tangent line; rod B straight along y. Returns (halves, closed forms)."""
    h0 = (ALPHA + L2 + 3.0) / n  # the two curvature jumps are samples, spacing about h0
    s = np.concatenate([np.linspace(0.0, ALPHA, round(ALPHA / h0) + 1),
                        np.linspace(ALPHA, ALPHA + L2, round(L2 / h0) + 1)[1:],
                        np.linspace(ALPHA + L2, ALPHA + L2 + 3.0, round(3.0 / h0) + 1)[1:]])
    e = lambda a: np.stack([np.sin(a), -np.cos(a)])  # noqa: E731  unit circle point at angle a
    arc = e(s)
    c2 = (1 - R2) * e(ALPHA)[:, None]
    phi2 = ALPHA + np.minimum(s - ALPHA, L2) / R2
    arc2 = c2 + R2 * e(phi2)
    tail = arc2 + np.stack([np.cos(phi2), np.sin(phi2)]) * np.maximum(s - ALPHA - L2, 0.0)
    P = np.where(s <= ALPHA, arc, tail)
    sB = np.linspace(0.0, 6.0, 301)
    h = EG.Halves(s, P[0], P[1], sB, sB, np.zeros_like(sB))
    turning = np.where(s <= ALPHA, s, phi2)
    return h, s, turning


def _eps_edge(eps: float) -> float:
    """Closed form: arc length where the gap of the radius-R2 arc reaches eps."""
    c = ((1 + eps) ** 2 - (1 - R2) ** 2 - R2 ** 2) / (2 * R2 * (1 - R2))
    return ALPHA + R2 * np.arccos(c)


def test_rod_on_cylinder_gaps_in_closed_form():
    h, s, _ = _rod_on_cylinder()
    gA, gB, pB, _ = EG.surface_gap(h)
    x, z = h.x_A, h.z_A
    assert np.max(np.abs(gA - (np.hypot(x, z) - 1.0))) < 1e-12
    assert np.max(np.abs(gA[s <= ALPHA])) < 1e-12  # on the arc: touching
    assert np.max(np.abs(pB)) < 1e-9  # B's closest point is on A's plane
    # B's gap: distance of (0, y, 0) from A's arc is sqrt(1 + y^2)
    # (against the spline of A: its O(h^4) position error, h = 0.0043)
    assert np.max(np.abs(gB - (np.sqrt(1 + h.s_B ** 2) - 1.0))) < 1e-8
    # along the tangent line the gap is sqrt(1 + t^2) - 1 about the R2 arc's end point
    assert EG.tip_gap(h) == pytest.approx(0.0, abs=1e-14)


@pytest.mark.parametrize("eps", [0.01, 0.02, 0.05])
def test_rod_on_cylinder_theta_eps_closed_form(eps):
    h, _, _ = _rod_on_cylinder()
    s_eps = EG.gap_edge(h, "A", eps)
    assert s_eps == pytest.approx(_eps_edge(eps), abs=1e-8)
    theta = EG.opening_angles(h, [ALPHA / 2], [0.0], eps=(eps,))
    exact = 180.0 - 2.0 * np.degrees(ALPHA + (_eps_edge(eps) - ALPHA) / R2)
    key = f"theta_A_eps{round(eps * 100):02d}_deg"
    assert theta[key] == pytest.approx(exact, abs=1e-6)
    assert theta["theta_A_deg"] == pytest.approx(180.0 - np.degrees(ALPHA), abs=1e-8)
    assert theta["contact_halflength_A"] == pytest.approx(ALPHA / 2)


def test_tangent_turning_and_its_continuity():
    h, s, turning = _rod_on_cylinder()
    phi = EG.tangent_turning(h.s_A, h.x_A, h.z_A)
    err, step = np.abs(phi - turning), np.max(np.diff(s))
    near = np.min(np.abs(s[:, None] - [ALPHA, ALPHA + L2]), axis=1) < 12 * step
    # O(h^4) tangent error of the C2 spline where the curve is smooth; at a jump of the
    # curvature (here 1 -> 1/3 -> 0; none on an elastic rod: kappa is continuous) O(h dkappa)
    assert np.max(err[~near]) < 1e-7
    assert np.max(err[near]) < 0.5 * step * (1 - 1 / R2)
    sc = np.linspace(0.0, s[-1], 20001)
    th = EG.opening_angle(h.s_A, h.x_A, h.z_A, sc)
    # continuous in s_c: steps no larger than the turning rate (kappa <= 1) times the step
    assert np.max(np.abs(np.diff(th))) < 2.2 * np.degrees(sc[1] - sc[0])


def _crossing(d0: float, n: int = 401):
    s = np.linspace(0.0, 3.0, n)
    return EG.Halves(s, s, np.full(n, -d0), s, s, np.zeros(n))


@pytest.mark.parametrize("d0", [1.2, 1.0, 0.9])
def test_straight_rods_crossing(d0):
    h = _crossing(d0)
    gA, gB, pB, pA = EG.surface_gap(h)
    exact = np.sqrt(h.s_A ** 2 + d0 ** 2) - 1.0
    assert np.max(np.abs(gA - exact)) < 1e-12 and np.max(np.abs(gB - exact)) < 1e-12
    assert np.max(np.abs(pB)) < 1e-12 and np.max(np.abs(pA)) < 1e-12
    assert EG.tip_gap(h) == pytest.approx(d0 - 1.0, abs=1e-14)
    if d0 < 1.0:
        edge = EG.gap_edge(h, "A", 0.0, strict=True)
        assert edge == pytest.approx(np.sqrt(1 - d0 ** 2), abs=1e-10)
        assert EG.overlap_angles(h) == pytest.approx(
            {"theta_A_overlap_deg": 180.0, "theta_B_overlap_deg": 180.0}, abs=1e-9)
    if d0 > 1.0:
        with pytest.raises(EG.GeometryError, match="never falls"):
            EG.gap_edge(h, "A", 0.01)


def test_thinning_diameters_enter_the_contact_distance():
    s = np.linspace(0.0, 3.0, 201)
    h = EG.Halves(s, s, np.full(s.size, -0.9), s, s, np.zeros(s.size),
                  diam_A=np.full(s.size, 0.8), diam_B=np.full(s.size, 1.0))
    assert EG.tip_gap(h) == pytest.approx(0.0, abs=1e-14)
    assert EG.surface_gap(h)[0][0] == pytest.approx(0.0, abs=1e-14)


@pytest.fixture(scope="module")
def ideal():
    d = ideal_halves(46.5, 27.0, n=401)
    return EG.Halves(**{k: v for k, v in d.items() if k not in ("L_A", "L_B")}), d


def test_ideal_clasp_touches_all_along_its_contact(ideal):
    h, d = ideal
    gA, gB, pB, pA = EG.surface_gap(h)
    onA, onB = h.s_A <= d["L_A"] + 1e-9, h.s_B <= d["L_B"] + 1e-9
    # the string's curvature jumps at its touch-down (1/D -> 0): the spline's O(h^2) there
    assert np.max(np.abs(gA[onA])) < 2e-6 and np.max(np.abs(gB[onB])) < 2e-6
    assert np.all(gA[~onA] > 0) and np.all(gB[~onB] > 0)
    r = solve(clasp(46.5, 27.0))  # the shooting method as the oracle
    assert EG.tip_gap(h) == pytest.approx(r.tip_gap, abs=1e-10)
    assert (d["L_A"], d["L_B"]) == pytest.approx(
        (r.contact_halflength_A, r.contact_halflength_B), abs=1e-10)
    ang = EG.opening_angles(h, [d["L_A"]], [d["L_B"]], eps=())
    # read at the string's curvature jump 1/D -> 0 (an elastic rod has none): a C2 spline's
    # tangent error there is (1/(4 sqrt 3)) h dkappa (the spline of max(s, 0)^2 / 2), the
    # opening angle's twice that
    for rod, theta, L, s in (("A", 46.5, d["L_A"], h.s_A), ("B", 27.0, d["L_B"], h.s_B)):
        step = s[np.searchsorted(s, L)] - s[np.searchsorted(s, L) - 1]
        tol = np.degrees(2 * step / (4 * np.sqrt(3))) * 1.05
        assert ang[f"theta_{rod}_deg"] == pytest.approx(theta, abs=tol)


def test_diamond_matches_the_shooting_contact_set():
    r = solve(clasp(60.0, 120.0))
    cs = r.contact_set  # closed loop over the four quadrants
    d = diamond_distances(60.0, 120.0, cs[:, 0], cs[:, 1], n=801)
    assert d["distance"] < 1e-5
    sA, sB = diamond(60.0, 120.0, 801)
    assert (sA[-1], sB[0]) == pytest.approx((r.contact_halflength_A, r.contact_halflength_B),
                                            abs=1e-12)


def test_ideal_clasp_distance_is_zero_to_second_order(ideal):
    h, d = ideal
    # pairs from the gaps: a point at the other rod's centre of curvature (B's apex vs A's
    # arc of curvature 1/D at its touch-down) has its partner fixed only to the cube root of
    # the distance error, so these pairs sit ~1e-4 D off the diamond (first order in h)
    sa, sb = EG.contact_pairs(h, tol=1e-6)
    assert EG.ideal_clasp_distance(46.5, 27.0, sa, sb) < 1e-3
    fa, fb = diamond(46.5, 27.0, 3201)  # exact pairs between the coarse diamond's vertices
    errs = [diamond_distances(46.5, 27.0, fa, fb, n=n)["pair"] for n in (101, 201)]
    assert 3.0 < errs[0] / errs[1] < 5.0  # the polyline error, O(n^-2)
    # an apex-to-apex contact lies in the diamond's tip gap; contact at the corners only
    far = diamond_distances(46.5, 27.0, [0.0], [0.0])
    assert far["pair"] > 0.1 and far["corner_A"] == pytest.approx(d["L_A"], rel=1e-9)


def test_swapping_A_and_B_swaps_the_outputs():
    d = ideal_halves(60.0, 120.0, n=301)
    h = EG.Halves(**{k: v for k, v in d.items() if k not in ("L_A", "L_B")})
    w = h.swapped()
    v1, a1 = EG.assemble(h, [d["L_A"]], [d["L_B"]], [1.0])
    v2, a2 = EG.assemble(w, [d["L_B"]], [d["L_A"]], [1.0])
    for key, val in v1.items():
        other = key.replace("_A", "_X").replace("_B", "_A").replace("_X", "_B")
        assert v2[other] == pytest.approx(val, abs=1e-9), key
    assert np.allclose(a1["gap_A"], a2["gap_B"], atol=1e-12)


def test_assemble_outputs_and_bad_input(ideal):
    h, d = ideal
    values, arrays = EG.assemble(h, [0.0, d["L_A"]], [0.0, d["L_B"]], [0.3, 0.2])
    for key in ("theta_A_deg", "theta_B_eps05_deg", "tip_gap", "max_curvature_A",
                "ideal_clasp_distance", "contact_halflength_B"):
        assert np.isfinite(values[key])
    assert {"s_A", "z_B", "gap_A", "gap_B", "contact_force"} <= set(arrays)
    # the ideal apex curvature 1/sin(theta_B/2) (SI 4.D closed form, kinematics docstring)
    assert values["max_curvature_A"] == pytest.approx(1 / np.sin(np.radians(13.5)), rel=1e-2)
    with pytest.raises(EG.GeometryError, match="apex"):
        EG.Halves([0.1, 1, 2, 3], [0, 1, 2, 3], [0, 0, 0, 0], [0, 1, 2, 3], [0, 1, 2, 3],
                  [0, 0, 0, 0])
    with pytest.raises(EG.GeometryError, match="contact point"):
        EG.opening_angles(h, [], [1.0])
    # candidate pairs with no force do not move the extreme contact points
    v2, a2 = EG.assemble(h, [0.0, d["L_A"], 2.0], [0.0, d["L_B"], 2.5], [0.3, 0.2, 0.0],
                         min_force=0.0)
    assert v2["contact_halflength_A"] == values["contact_halflength_A"]
    assert a2["contact_s_A"].size == 3
    with pytest.raises(EG.GeometryError, match="differ in length"):
        EG.assemble(h, [0.0], [0.0, 1.0], [1.0])


def test_figures_draw_synthetic_data(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from claspopt.elastic import figures as F

    d = ideal_halves(60.0, 120.0, n=201)
    h = EG.Halves(**{k: v for k, v in d.items() if k not in ("L_A", "L_B")})
    # a synthetic "elastic" result: A's apex short of B's touch-down, A's touch-down at the
    # ideal corner, and one pair off the diamond (drawn in four quadrants)
    cA, cB = [0.0, d["L_A"], 0.3], [d["L_B"] * 0.9, 0.0, 0.8]
    values, arrays = EG.assemble(h, cA, cB, [0.5, 1.0, 0.2])
    f = np.geomspace(0.002, 0.2, 12)
    curves = {"Kirchhoff": {"f_z": f, "theta_A_deg": 150 - 60 * f ** 0.3,
                            "theta_B_deg": 140 - 50 * f ** 0.3, "h": 8 + 3 * f ** 0.5},
              "+ extensible": {"f_z": f, "theta_A_deg": 145 - 60 * f ** 0.3,
                               "theta_B_deg": 135 - 50 * f ** 0.3, "h": 8 + 4 * f ** 0.5}}
    cyl = {"f_z": f, "theta_deg": 170 - 70 * f ** 0.3}
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    F.plot_contact_over_diamond(axes[0], {"values": values, "arrays": arrays})
    F.plot_angles_vs_load(axes[1], curves, cylinder=cyl, title="configuration 3")
    F.plot_force_displacement(axes[2], curves)
    out = tmp_path / "elastic_figures.png"
    fig.savefig(out, dpi=80)
    plt.close(fig)
    assert out.stat().st_size > 10000
    assert values["theta_A_deg"] == pytest.approx(60.0, abs=0.15)  # at the jump, h ~ 6e-3
    # diamond loop, gap contours, the 3 pairs in 4 quadrants; 2 curves x 2 rods + the
    # cylinder; 2 h curves
    from matplotlib.contour import ContourSet

    assert len(axes[0].lines) >= 1
    assert any(isinstance(c, ContourSet) for c in axes[0].collections)
    assert axes[0].collections[-1].get_offsets().shape == (12, 2)
    assert len(axes[1].lines) == 5 and len(axes[2].lines) == 2
    # the pair-gap field is 0 on the ideal clasp's own contact curve (mirrored too)
    A, B, gap = F._pair_gap_field(arrays, 1.0, n=101)
    assert np.nanmin(gap) > -1e-3 and np.nanmin(np.abs(gap)) < 1e-3


PHI1 = 0.6  # touch-down angle of the nearly conformal curve below


def _nearly_conformal(n: int = 2001):
    """Half-rod A around a straight rod B (the y axis) at the distance r(phi) from B's axis:
    touching at the apex and at phi = PHI1 with a gap of at most 0.005 D between (the
    'nearly conformal' hard-contact solution of issue 13), then r - 1 = (phi - PHI1)^2 / 2."""
    from scipy.integrate import cumulative_trapezoid

    phi = np.linspace(0.0, PHI1 + 1.0, 200001)
    dip = 0.005 * np.sin(np.pi * phi / PHI1) ** 2
    r = np.where(phi < PHI1, 1 + dip, 1 + 0.5 * (phi - PHI1) ** 2)
    dr = np.where(phi < PHI1, 0.005 * np.pi / PHI1 * np.sin(2 * np.pi * phi / PHI1),
                  phi - PHI1)
    s = cumulative_trapezoid(np.hypot(r, dr), phi, initial=0.0)
    tangent = np.arctan2(-dr * np.cos(phi) + r * np.sin(phi), dr * np.sin(phi) + r * np.cos(phi))
    pick = np.linspace(0, phi.size - 1, n).round().astype(int)
    sB = np.linspace(0.0, 4.0, 201)
    h = EG.Halves(s[pick], (r * np.sin(phi))[pick], (-r * np.cos(phi))[pick],
                  sB, sB, np.zeros_like(sB))
    return h, phi, s, r, tangent


@pytest.mark.parametrize("eps, inside", [(0.01, False), (0.02, False), (0.004, True)])
def test_theta_eps_reads_the_first_exceedance_from_the_apex(eps, inside):
    h, phi, s, r, tangent = _nearly_conformal()
    if inside:  # eps below the dip's depth: the edge is inside the dip, before PHI1/2
        phi_e = PHI1 / np.pi * np.arcsin(np.sqrt(eps / 0.005))
    else:
        phi_e = PHI1 + np.sqrt(2 * eps)
    s_e = np.interp(phi_e, phi, s)
    assert EG.gap_edge(h, "A", eps) == pytest.approx(s_e, abs=1e-6)
    theta = EG.opening_angles(h, [np.interp(PHI1, phi, s)], [0.0], eps=(eps,))
    exact = 180.0 - 2.0 * np.degrees(np.interp(phi_e, phi, tangent))
    assert theta[f"theta_A_{EG._eps_key(eps)}_deg"] == pytest.approx(exact, abs=1e-4)
    s1 = np.interp(PHI1, phi, s)
    assert EG.inner_gap_max(h, "A", s1) == pytest.approx(0.005, abs=1e-6)  # the dip's depth
    # the extreme contact point is the touch-down at PHI1, where the tangent is normal to r
    # (a curvature jump of ~0.7/D there: the spline's h dkappa / (4 sqrt 3), h = 8e-4)
    assert theta["theta_A_deg"] == pytest.approx(180.0 - 2 * np.degrees(PHI1), abs=0.02)


def test_current_arclength_of_a_stretched_sampling():
    """A unit arc sampled in a reference arc length s_ref = s / 1.2 (a uniform 20 % stretch):
    the current arc length is recovered, O(h^4)."""
    s = np.linspace(0.0, 2.0, 201)
    h = EG.Halves(s / 1.2, np.sin(s), -np.cos(s), s, s, np.zeros_like(s))
    new, map_A, map_B = EG.current_arclength(h)
    assert np.max(np.abs(new.s_A - s)) < 1e-9
    assert map_A(1.0 / 1.2) == pytest.approx(1.0, abs=1e-9)
    assert np.max(np.abs(new.s_B - s)) < 1e-12 and map_B(0.5) == pytest.approx(0.5)


def test_diamond_limits_and_refusals():
    # theta = 180 deg (a straight rod A, contact at its apex only): L_A -> 0, B wraps 90 deg
    sA, sB = diamond(180.0, 90.0)
    assert sA[-1] < 1e-8 and sB[0] == pytest.approx(np.pi / 4, abs=1e-8)
    with pytest.raises(EG.GeometryError, match="0 <= theta <= 180"):
        diamond_distances(-5.0, 90.0, [0.0], [0.0])
    with pytest.raises(EG.GeometryError, match="non-empty"):
        diamond_distances(90.0, 90.0, [], [])
