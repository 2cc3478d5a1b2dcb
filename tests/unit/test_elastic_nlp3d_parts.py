"""Parts of method ``nlp_3d`` checked without IPOPT: its energy against the planar terms'
(an independent implementation of the same discrete functional), the perturbed start, the
symmetry measures, the pair selection and the bad-input errors."""

import math

import casadi as ca
import numpy as np
import pytest

import claspopt
from claspopt.elastic.nlp3d_model import (
    extended,
    point_curve_3d,
    point_segment_3d,
    rod_energy,
)
from claspopt.elastic.nlp3d_solver import select_pairs_3d
from claspopt.elastic.nlp3d_start import (
    clamp_tangents,
    min_gap,
    mirror_error,
    mirror_planar,
    node_distance,
    out_of_plane,
    perturb,
)
from claspopt.elastic.terms import ElasticTerms, RodView
from claspopt.scene import load_scene
from claspopt.spec import SceneError

BBAR = 1.0 / 16.0


def half_rod(n=40, half=3.0, clamp_deg=90.0, stretch=1.0):
    """A planar half-rod from its apex (segment angles rising to the clamp angle),
    graded segments; returns the lengths, angles and node coordinates."""
    h = np.linspace(0.05, 0.12, n)
    h *= half / h.sum()
    phi = np.radians(clamp_deg) * np.sin(np.linspace(0.1, 1.3, n)) ** 2 * 0.9
    lam = np.full(n, stretch) * (1 + 0.01 * np.cos(np.arange(n)))
    u = np.concatenate([[0.0], np.cumsum(h * lam * np.cos(phi))])
    z = np.concatenate([[0.0], np.cumsum(h * lam * np.sin(phi))])
    return h, phi, lam, u, z


def test_3d_energy_equals_twice_the_planar_half_energy():
    """The 3D functional on the mirrored half-rod is the planar method's (terms.py): two
    implementations of the turning-angle bending and the linear stretch agree to rounding."""
    for fx in (("bending",), ("bending", "extensible")):
        h, phi, lam, u, z = half_rod()
        ext = "extensible" in fx
        terms = ElasticTerms(fx)
        view = RodView(h=h, phi=phi, stretch=lam if ext else None,
                       clamp_angle=math.radians(90.0), bending=BBAR)
        if not ext:
            u = np.concatenate([[0.0], np.cumsum(h * np.cos(phi))])
            z = np.concatenate([[0.0], np.cumsum(h * np.sin(phi))])
        half = float(terms.rod_energy(view))
        whole = mirror_planar({"s_A": np.concatenate([[0], np.cumsum(h)]), "x_A": u,
                               "z_A": z, "s_B": np.concatenate([[0], np.cumsum(h)]),
                               "y_B": u, "z_B": -z}, 0.0)
        P = ca.DM(whole["A"].T)
        e3 = float(rod_energy(P, np.diff(whole["s_A"]), clamp_tangents("A", 90.0), BBAR,
                              ext))
        assert e3 == pytest.approx(2 * half, rel=1e-12), fx


def test_energy_is_invariant_under_rotation_and_smooth_at_straight_vertices():
    h, phi, lam, u, z = half_rod()
    P = np.column_stack([np.concatenate([-u[:0:-1], u]), np.zeros(2 * len(u) - 1),
                         np.concatenate([z[:0:-1], z])])
    hh = np.concatenate([h[::-1], h])
    t0, t1 = clamp_tangents("A", 90.0)
    a = 0.7
    R = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    e = float(rod_energy(ca.DM(P.T), hh, (t0, t1), BBAR, True))
    er = float(rod_energy(ca.DM((P @ R.T).T), hh, (R @ t0, R @ t1), BBAR, True))
    assert er == pytest.approx(e, rel=1e-12)
    # a straight rod: finite gradient (the square root of the turning is guarded)
    x = ca.SX.sym("x", 3, 5)
    E = rod_energy(x, np.ones(4), (np.array([1.0, 0, 0]),) * 2, BBAR, True)
    g = ca.Function("g", [x], [ca.gradient(E, ca.vec(x)), ca.hessian(E, ca.vec(x))[0]])
    straight = np.vstack([np.arange(5.0), np.zeros(5), np.zeros(5)])
    grad, hess = g(straight)
    assert np.all(np.isfinite(np.asarray(grad))) and np.all(np.isfinite(np.asarray(hess)))
    assert np.max(np.abs(np.asarray(grad))) < 1e-12


def planar_state():
    h, phi, lam, u, z = half_rod()
    s = np.concatenate([[0], np.cumsum(h)])
    hb, _, _, ub, zb = half_rod(30, 2.0)
    sb = np.concatenate([[0], np.cumsum(hb)])
    return mirror_planar({"s_A": s, "x_A": u, "z_A": z, "s_B": sb, "y_B": ub,
                          "z_B": 1.5 - zb}, float(z[-1]))


def test_mirrored_state_is_planar_and_symmetric():
    st = planar_state()
    for rod in ("A", "B"):
        assert out_of_plane(rod, st[rod]) == 0.0
        assert mirror_error(rod, st[rod]) < 1e-15
    assert st["A"][0, 0] == pytest.approx(-st["A"][-1, 0])


@pytest.mark.parametrize("delta", [0.05, 0.2])
def test_start_is_perturbed_by_the_stated_amount(delta):
    """The start the 3D solver must come back from: A's apex moved by delta sideways, both
    rods out of plane and asymmetric by a fraction of delta, the clamps untouched."""
    st = planar_state()
    p = perturb(st, delta, seed=1)
    mA = (len(st["A"]) - 1) // 2
    assert p["A"][mA, 1] == pytest.approx(delta, rel=0.3)
    assert out_of_plane("A", p["A"]) >= 0.8 * delta
    assert out_of_plane("B", p["B"]) >= 0.3 * delta
    assert mirror_error("A", p["A"]) >= 0.4 * delta
    assert mirror_error("B", p["B"]) >= 0.1 * delta
    assert node_distance(p["A"], st["A"]) >= delta
    for rod in ("A", "B"):
        np.testing.assert_allclose(p[rod][[0, -1]], st[rod][[0, -1]], atol=1e-14)
    assert np.isfinite(p["min_gap"]) and p["min_gap"] == pytest.approx(
        min_gap(p["A"], p["B"]))
    again = perturb(st, delta, seed=1)
    assert node_distance(again["A"], p["A"]) == 0.0
    assert node_distance(perturb(st, delta, seed=2)["A"], p["A"]) > 0.0


def test_pairs_of_a_symmetric_state_are_symmetric():
    st = planar_state()
    p = select_pairs_3d(st, cutoff=0.6, band=3)
    nA, nB = len(st["A"]) - 1, len(st["B"]) - 1
    assert p.a_nodes and p.b_nodes
    mirrored = {(nA - i, nB - 1 - j) for i, j in p.a_nodes}
    assert mirrored == set(p.a_nodes)


BASE = {"model": "elastic_clasp", "method": "nlp_3d",
        "params": {"l_A": 20.0, "w_A": 2.0, "l_B": 7.5, "w_B": 2.0, "f_z": 0.05}}


@pytest.mark.parametrize("effect", ["shearable", "compliant_contact"])
def test_unsupported_effect_names_it(effect):
    with pytest.raises(SceneError, match=rf"'{effect}'.*nlp_3d.*only.*bending.*extensible"):
        claspopt.solve({**BASE, "effects": ["bending", "extensible", effect]})


@pytest.mark.parametrize("opt, value", [("perturbation", -0.1), ("perturbation", 2.0),
                                        ("mesh", 0.0), ("seed", -1), ("tol", 1.0)])
def test_bad_option_value_is_a_scene_error(opt, value):
    with pytest.raises(SceneError, match=opt):
        load_scene({**BASE, "effects": ["bending"], "options": {"nlp_3d": {opt: value}}})


def _circle_rows(h):
    """The centre of a unit circle (sampled every ``h`` radians in the plane z = 0) against
    the interior segments: the rows of the C^1 curve and of the polyline."""
    a = np.arange(0.0, 2.0 + 1e-12, h)
    Q = np.array([np.cos(a), np.sin(a), 0.0 * a])
    Qe, j = extended(Q, np), np.arange(2, a.size - 3)
    p = np.zeros((3, j.size))
    d2, _ = point_curve_3d(p, *(Qe[:, j + k] for k in range(4)), lib=np)
    ds2, _ = point_segment_3d(p, Q[:, j], Q[:, j + 1], lib=np)
    return np.abs(np.sqrt(d2) - 1.0).max(), np.abs(np.sqrt(ds2) - 1.0).max()


def test_curve_rows_remove_the_polyline_sagitta():
    """Bisector tangents of a sampled circle are its tangents, so the Hermite curve is
    O(h^4) off the circle (measured 1.25e-5 / 7.8e-7 / 4.9e-8 at h = 0.2 / 0.1 / 0.05: ratio
    16), where the polyline is off by its sagitta h^2/8 (order 2)."""
    errs = [_circle_rows(h) for h in (0.2, 0.1, 0.05)]
    for (c0, p0), (c1, p1) in zip(errs, errs[1:], strict=False):
        assert 14.0 < c0 / c1 < 18.0 and 3.5 < p0 / p1 < 4.5
        assert c1 < 1e-3 * p1


def test_curve_row_is_the_closest_point_and_the_same_in_casadi():
    """Newton's parameter gives the distance to the segment of the curve (against a dense
    sampling of it, 2e-4 in t), and CasADi's expression equals NumPy's."""
    s = np.linspace(0.0, 3.0, 31)
    Q = np.array([np.cos(s), np.sin(s), 0.3 * s])  # a helix, nodes every 0.1
    Qe = extended(Q, np)
    rng = np.random.default_rng(0)
    j = rng.integers(0, 30, 100)
    p = Q[:, j] + rng.normal(0.0, 0.05, (3, 100)) + np.outer([1.0, 0, 0], rng.normal(0, 0.5, 100))
    d2, t = point_curve_3d(p, *(Qe[:, j + k] for k in range(4)), lib=np)
    tt = np.linspace(0.0, 1.0, 5001)
    for k in range(100):  # the segment on a dense grid: Newton's distance is its minimum
        grid = _hermite_points(Qe, j[k], tt)
        dense = np.min(np.sum((grid - p[:, k:k + 1]) ** 2, axis=0))
        assert d2[k] <= dense + 1e-12 and d2[k] >= dense - 1e-6
    P, Z = ca.SX.sym("p", 3, 1), [ca.SX.sym(f"q{k}", 3, 1) for k in range(4)]
    f = ca.Function("f", [P, *Z], list(point_curve_3d(P, *Z)))
    for k in range(5):
        out = f(p[:, k], *(Qe[:, j[k] + d] for d in range(4)))
        assert abs(float(out[0]) - d2[k]) < 1e-14 and abs(float(out[1]) - t[k]) < 1e-14


def _hermite_points(Qe, j, t):
    """The Hermite segment from node j to j + 1 (ghost-extended nodes ``Qe``), written out
    directly: unit bisector tangents times the chord length."""
    qm, q0, q1, qp = (Qe[:, j + d] for d in range(4))

    def unit(v):
        return v / np.linalg.norm(v)

    L = np.linalg.norm(q1 - q0)
    c = unit(q1 - q0)
    m0, m1 = L * unit(unit(q0 - qm) + c), L * unit(c + unit(qp - q1))
    t2, t3 = t * t, t ** 3
    return (np.outer(q0, 2 * t3 - 3 * t2 + 1) + np.outer(m0, t3 - 2 * t2 + t)
            + np.outer(q1, -2 * t3 + 3 * t2) + np.outer(m1, t3 - t2))


@pytest.mark.parametrize("delta,gap", [(0.0, 0.0), (0.1, -0.05), (0.2, -0.2), (0.5, -0.4)])
def test_first_box_cannot_let_the_rods_pass_through_each_other(delta, gap):
    """Two points of different rods move relative to each other by at most twice the box
    half-width; passing through the other tube from a start overlap of -gap D needs 2 + gap
    D. The box stays below that (by PASS_SAFETY), and is the plain 0.5 + 2 delta D where
    that is already safe."""
    from claspopt.elastic.nlp3d import PASS_SAFETY, TRUST, cold_trust
    t = cold_trust(delta, gap)
    assert 2 * t <= PASS_SAFETY * (2.0 + gap) + 1e-15
    assert t == pytest.approx(min(TRUST[0] + 2 * delta, PASS_SAFETY * (2.0 + gap) / 2))
    assert t > 0.0
    if delta <= 0.1:
        assert t == TRUST[0] + 2 * delta


def test_box_stays_inside_the_rows_windows():
    """A node's rows reach BUILD['band'] segments either side of its nearest one; within one
    solve two rods' points move relative to each other by at most twice the box half-width:
    the box must stay inside that reach on the finest segments (mesh 0.05: 0.2 D)."""
    from claspopt.elastic.nlp3d_model import Rods3D
    from claspopt.elastic.nlp3d_solver import BUILD, WINDOW_SAFETY, window_trust
    end = (np.zeros(3), np.ones(3))
    for h_min in (0.2, 0.05, 0.0125):
        h = np.concatenate([np.full(5, 4 * h_min), np.full(20, h_min), np.full(5, 3 * h_min)])
        rods = Rods3D(h_A=h, h_B=2 * h, ends_A=end, ends_B=end, tangents_A=end,
                      tangents_B=end, bending=BBAR, ratio_B=1.0, extensible=True)
        t = window_trust(rods)
        assert 2 * t == pytest.approx(WINDOW_SAFETY * BUILD["band"] * h_min, rel=1e-12)
        assert 2 * t < BUILD["band"] * h_min
