"""Twist of rod B and the surface moment (claspopt.sliding_clasp.twist) against independent
methods: the reference twist against SciPy's rotations, the twist energy against the
closed form of a straight clamped shaft under a torque, the moment's generalised forces
against the virtual work of the moment on the material frame's rotation (finite differences
of the frame, SciPy's rotation vectors)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from claspopt.sliding_clasp import twist
from claspopt.sliding_clasp.families import N_PAR


def _unit(v):
    return v / np.linalg.norm(v)


def _director(t):
    """e_x projected on the normal plane of t (written again in NumPy)."""
    return _unit(np.array([1.0, 0, 0]) - t[0] * t)


def _ref_twist_scipy(t1, t2):
    a1, a2 = _director(t1), _director(t2)
    w = np.cross(t1, t2)
    angle = np.arctan2(np.linalg.norm(w), np.dot(t1, t2))
    pa = Rotation.from_rotvec(_unit(w) * angle).apply(a1)
    return np.arctan2(np.dot(np.cross(pa, a2), t2), np.dot(pa, a2))


def test_reference_twist_is_the_rotation_of_the_transported_director():
    """Parallel transport written as I + [w]x + [w]x^2/(1 + c) against SciPy's rotation by
    the angle between the tangents about t1 x t2; 50 random tangent pairs."""
    rng = np.random.default_rng(3)
    f = ca.Function("m", [t1 := ca.SX.sym("t1", 3), t2 := ca.SX.sym("t2", 3)],
                    [twist.reference_twist(t1, twist.reference_director(t1), t2,
                                           twist.reference_director(t2))])
    worst = 0.0
    for _ in range(50):
        u1, u2 = _unit(rng.normal(size=3)), _unit(rng.normal(size=3))
        if abs(u1[0]) > 0.9 or abs(u2[0]) > 0.9 or np.dot(u1, u2) < -0.9:
            continue
        worst = max(worst, abs(float(f(u1, u2)) - _ref_twist_scipy(u1, u2)))
    assert worst < 1e-12


def test_planar_rod_in_the_clamp_plane_has_no_reference_twist():
    """B's start lies in x = 0, where e_x is parallel-transported: reference twist 0."""
    s = np.linspace(0, np.pi, 13)
    P = np.stack([0 * s, 3 * np.cos(s), -2 * np.sin(s)])
    tangents = (_unit(P[:, 1] - P[:, 0]), _unit(P[:, -1] - P[:, -2]))
    tau = np.asarray(twist.twist_strains(ca.DM(P), ca.DM.zeros(12), tangents)).ravel()
    assert np.max(np.abs(tau)) < 1e-14


def _straight_rod(n, length):
    t = _unit(np.array([0.3, 0.8, -0.5]))  # not in the clamp plane: directors e_x projected
    return np.outer(t, np.linspace(0, length, n + 1)), (t, t)


@pytest.mark.parametrize("n", [5, 16])
def test_clamped_shaft_under_a_torque_twists_as_the_closed_form(n):
    """A straight rod clamped at both ends (ghost clamp edges) under the torque T on its
    edge k: theta_k = T s_k (L - s_k) / (GJ L) at the edge's midpoint s_k (linear
    torsion, exact for the discrete shaft: the clamp vertex's Voronoi length is h/2)."""
    L, T, gj = 3.0, 0.02, twist.torsional_stiffness(1 / 16, 2.0)
    assert gj == pytest.approx(2.0 / 16 / 1.5)
    P, tg = _straight_rod(n, L)
    th = ca.SX.sym("th", n)
    E = twist.twist_energy(ca.DM(P), th, np.full(n, L / n), tg, gj)
    H = np.asarray(ca.Function("H", [th], [ca.hessian(E, th)[0]])(np.zeros(n)))
    k = n - 2
    load = np.zeros(n)
    load[k] = T
    theta = np.linalg.solve(H, load)
    s_k = (k + 0.5) * L / n
    assert theta[k] == pytest.approx(T * s_k * (L - s_k) / (gj * L), rel=1e-12)


def test_cantilever_under_an_end_torque_from_the_term_functions():
    """The vertex term functions of the NLP's rows (first clamp and inner vertices only: the
    far end free) with the end torque T applied as a moment T t on the last edge through
    edge_moment_forces: theta at the last edge's midpoint is T (L - h/2) / GJ, i.e. T L / GJ
    at the free end (the closed form of a shaft under an end torque)."""
    n, L, T = 8, 2.5, 0.01
    gj = twist.torsional_stiffness(1 / 16)
    P, tg = _straight_rod(n, L)
    h = L / n
    th = ca.SX.sym("th", n)
    par = ca.DM([1.0, 0.0, 0.0])
    first = twist.twist_term_function("twist_first", gj, tg, N_PAR)
    inner = twist.twist_term_function("twist_inner", gj, tg, N_PAR)
    rows = [first(ca.vertcat(P[:, 0], P[:, 1], th[0], h), par)[6]]
    rows += [0] * (n - 1)
    for i in range(1, n):
        g = inner(ca.vertcat(P[:, i - 1], P[:, i], P[:, i + 1], th[i - 1], th[i], h, h), par)
        rows[i - 1] = rows[i - 1] + g[9]
        rows[i] = rows[i] + g[10]
    _, mt = twist.edge_moment_forces(ca.DM(P[:, -2]), ca.DM(P[:, -1]), ca.DM(T * tg[1]))
    resid = ca.vertcat(*rows) - ca.vertcat(ca.DM.zeros(n - 1), mt)
    theta = np.asarray(ca.rootfinder("r", "newton", ca.Function("f", [th], [resid]))(
        np.zeros(n))).ravel()
    assert float(mt) == pytest.approx(T, rel=1e-14)
    assert theta[-1] == pytest.approx(T * (L - h / 2) / gj, rel=1e-12)
    assert theta[-1] + T * (h / 2) / gj == pytest.approx(T * L / gj, rel=1e-12)


def _frame(P0, P1, theta):
    t = _unit(P1 - P0)
    a = _director(t)
    b = np.cross(t, a)
    d1 = np.cos(theta) * a + np.sin(theta) * b
    return np.column_stack([d1, np.cross(t, d1), t])


def test_moment_forces_do_the_work_of_the_moment_on_the_material_frame():
    """Generalised forces (F on P1, -F on P0, M . t on theta) against M . omega with omega
    the rotation vector of the material frame under a virtual motion (central differences
    of the frame, SciPy's rotation vectors: error O((eps/l)^2) ~ 1e-9 for a unit motion of
    the segment of length l = 0.3, checked to 1e-7)."""
    rng = np.random.default_rng(7)
    P0, P1, M = ca.SX.sym("P0", 3), ca.SX.sym("P1", 3), ca.SX.sym("M", 3)
    F, mt = twist.edge_moment_forces(P0, P1, M)
    fun = ca.Function("q", [P0, P1, M], [F, mt])
    eps = 1e-5
    for _ in range(10):
        p0 = rng.normal(size=3)
        p1 = p0 + _unit(np.array([rng.normal() * 0.4, 1.0, rng.normal()])) * 0.3
        m, th = rng.normal(size=3), rng.normal()
        d = _unit(rng.normal(size=7))
        plus = _frame(p0 + eps * d[:3], p1 + eps * d[3:6], th + eps * d[6])
        minus = _frame(p0 - eps * d[:3], p1 - eps * d[3:6], th - eps * d[6])
        omega = Rotation.from_matrix(plus @ minus.T).as_rotvec() / (2 * eps)
        f, q = (np.asarray(v).ravel() for v in fun(p0, p1, m))
        work = -f @ d[:3] + f @ d[3:6] + q[0] * d[6]
        assert work == pytest.approx(m @ omega, abs=1e-7 * np.linalg.norm(m) / 0.3)


def test_row_moment_is_half_the_friction_times_the_normal_cross_the_tangent():
    """The clasp's crossing: A's node at distance 1 above B's segment (along +y) in +z,
    friction f along A's tangent +x: n_AB = -z, M = (1/2) f (-z) x x = -(f/2) y, along B's
    edge: B's edge takes the whole moment as twist (no couple, no spin: B's tangent is in
    its clamp plane); on A it is the bending couple of its two segments (+-x, lengths 0.4):
    forces -+(f/2)(1/2)/0.4 along z at A's outer nodes, 0 on A's node (the two segments'
    couples cancel there; the moment of the pair is -(f/2) y); the forces sum to zero."""
    f, sign = 0.3, 1.0
    A_i, B_j, B_j1 = np.array([0.0, 0, 1]), np.array([0, -0.5, 0]), np.array([0, 0.5, 0])
    A_m, A_p = np.array([-0.4, 0, 1]), np.array([0.4, 0, 1])
    a = np.r_[A_i, B_j, B_j1, 0.7, f, A_m, A_p]
    out = -np.asarray(twist.moment_term_function(sign, N_PAR)(a, [1.0, 0, 0])).ravel()
    forces, mt = out[:15].reshape(5, 3), out[15]
    assert mt == pytest.approx(-f / 2, rel=1e-14)
    assert np.max(np.abs(forces.sum(axis=0))) < 1e-15
    assert np.max(np.abs(forces[3:])) < 1e-15
    c = (f / 2) * 0.5 / 0.4
    assert forces[:3] == pytest.approx(np.array([[0, 0, -c], [0, 0, 0], [0, 0, c]]),
                                       abs=1e-15)
