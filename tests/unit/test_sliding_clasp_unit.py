"""sliding_clasp without IPOPT: scene validation, the bundled configurations, and the
discrete pieces against independent forms (issue 14, section 2)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from claspopt.elastic.nlp3d_model import Pairs3D, rod_energy
from claspopt.scene import SceneError, bundled_scenes, load_scene
from claspopt.sliding_clasp.discrete import (
    Geometry,
    Symbols,
    energy,
    gather,
    gather_numeric,
    row_forces,
    row_gaps,
    tangent_at_rows,
)

CONFIGS = {1: (7.5, 7.5, 2.0), 2: (20.0, 2.0, 2.0), 3: (7.5, 2.0, 2.0), 4: (7.5, 7.5, 14.0)}


def _scene(effects=("friction", "bending", "extensible"), **params):
    base = {"l_B": 7.5, "w_B": 7.5}
    return {"model": "sliding_clasp", "method": "max_tension", "effects": list(effects),
            "params": {**base, **params}}


@pytest.mark.parametrize("params, key", [
    ({"mu": -0.1}, "mu"), ({"t0": 0.0}, "t0"), ({"t0": -0.01}, "t0"), ({"w_A": 1.0}, "w_A"),
    ({"w_A": 0.5}, "w_A"), ({"w_B": 8.0}, "w_B"), ({"h": 0.5}, "h"),
    ({"bending_ratio": 0.0}, "bending_ratio"),
])
def test_bad_params_name_the_key(params, key):
    with pytest.raises(SceneError, match=key):
        load_scene(_scene(**params))


def test_max_tension_needs_extensible():
    with pytest.raises(SceneError, match="extensible"):
        load_scene(_scene(effects=("friction", "bending")))


def test_bundled_configurations():
    scenes = bundled_scenes()
    for c, (l_B, w_B, w_A) in CONFIGS.items():
        sc = load_scene(scenes[f"sliding_clasp_conf{c}"])
        p = sc.params
        assert (p["l_B"], p["w_B"], p["w_A"], p["t0"], p["mu"]) == (l_B, w_B, w_A, 0.05, 0.32)
        assert "friction" in sc.effects and sc.method == "max_tension"


def _state(n_A=12, n_B=10, seed=3):
    geo = Geometry.build(2.0, 4.0, 90.0, 3.0, 3.0, 0.0, 1.0 / 16.0, n_A, n_B)
    rng = np.random.default_rng(seed)
    L = 9.0
    sA = geo.s_A(L)
    A = np.column_stack([np.sin(sA / 3), 0.1 * np.cos(sA), 0.2 * sA ** 2])
    A[0], A[-1] = geo.ends_A
    B = np.column_stack([np.zeros(n_B + 1), np.linspace(-1.5, 1.5, n_B + 1), np.zeros(n_B + 1)])
    B += rng.normal(0.0, 0.05, B.shape)
    pairs = Pairs3D(((3, 4), (5, 6), (6, 2)), ((4, 5), (2, 7)))
    return geo, A, B, L, pairs


def test_energy_of_A_is_the_elastic_rod_energy_on_its_reference_lengths():
    """A's bending and stretching with the copies ell = L f equal
    :func:`claspopt.elastic.nlp3d_model.rod_energy` with the fixed reference lengths L f."""
    geo, A, B, L, _ = _state()
    sym = Symbols.make(geo)
    f = ca.Function("E", [sym.A, sym.B, sym.L, sym.ell], [energy(geo, sym)])
    mine = float(f(A.T, B.T, L, L * geo.frac_A))
    ref = (rod_energy(ca.DM(A.T), L * geo.frac_A, geo.tangents_A, geo.bending, True)
           + rod_energy(ca.DM(B.T), geo.h_B, geo.tangents_B, geo.bending, True))
    assert mine == pytest.approx(float(ref), rel=1e-12)


def _forces(geo, A, B, pairs, p, f):
    sym = Symbols.make(geo)
    m = len(pairs.a_nodes) + len(pairs.b_nodes)
    Z = ca.SX.sym("Z", 9, m)
    ps, fs = ca.SX.sym("p", m), ca.SX.sym("f", m)
    F = ca.Function("F", [sym.A, sym.B, Z, ps, fs], [row_forces(geo, sym, Z, pairs, ps, fs)])
    return np.asarray(F(A.T, B.T, gather_numeric(A, B, pairs), p, f)).ravel(), sym


def test_normal_row_forces_are_the_gradient_of_the_gaps():
    """The analytic normal forces (envelope theorem) equal CasADi's gradient of
    sum_i p_i gap_i(x)."""
    geo, A, B, _, pairs = _state()
    p = np.array([0.3, 0.1, 0.7, 0.2, 0.4])
    F, sym = _forces(geo, A, B, pairs, p, np.zeros(5))
    gap, _ = row_gaps(gather(sym.A, sym.B, pairs))
    G = ca.Function("G", [sym.A, sym.B], [ca.gradient(ca.dot(ca.DM(p), gap), sym.x)])
    assert np.allclose(F, np.asarray(G(A.T, B.T)).ravel(), atol=1e-12)


def test_friction_does_the_work_of_the_relative_slip():
    """For any virtual displacement, the friction forces' work is sum_i f_i tau_i . (slip of
    A's contact point relative to B's), the projection parameters held."""
    geo, A, B, _, pairs = _state()
    fr = np.array([0.3, -0.1, 0.7, -0.2, 0.4])
    F, _ = _forces(geo, A, B, pairs, np.zeros(5), fr)
    Zn = gather_numeric(A, B, pairs)
    _, t = row_gaps(ca.DM(Zn))
    t = np.asarray(t).ravel()
    tau = tangent_at_rows(A.T.copy(), pairs)
    rng = np.random.default_rng(0)
    dA, dB = rng.normal(size=A.shape), rng.normal(size=B.shape)
    work = 0.0
    na = len(pairs.a_nodes)
    for r, (i, j) in enumerate(pairs.a_nodes):
        slip = dA[i] - (1 - t[r]) * dB[j] - t[r] * dB[j + 1]
        work += fr[r] * tau[:, r] @ slip
    for q, (b, k) in enumerate(pairs.b_nodes):
        r = na + q
        slip = (1 - t[r]) * dA[k] + t[r] * dA[k + 1] - dB[b]
        work += fr[r] * tau[:, r] @ slip
    assert F @ np.concatenate([dA.ravel(), dB.ravel()]) == pytest.approx(work, rel=1e-12)


def test_opening_angle_is_read_at_the_extreme_contacts_off_the_middle():
    """Friction slides A's contact off its middle (conf. 1, t0 = 0.01: every contact at
    s_A in [0.46, 0.56]); the opening angle and the contact ends are read at the extreme
    contacts themselves. Rod A a circle arc of radius R = 2 (s in [-3, 3], 25 nodes),
    contacts at its nodes with s = 1 and 2: the tangent turns by (2 - 1)/R between them, so
    theta_A = 180 - deg(1/2) (reading from s = 0, as a clamped minimum did, gives 180 - deg(1))."""
    from claspopt.sliding_clasp.outputs import outputs

    R, s_A = 2.0, np.linspace(-3.0, 3.0, 25)
    A = np.column_stack([R * np.sin(s_A / R), np.zeros(25), -R * np.cos(s_A / R)])
    s_B = np.linspace(-2.0, 2.0, 5)
    B = np.column_stack([np.zeros(5), s_B, np.full(5, -R - 1.0)])
    pairs = Pairs3D(a_nodes=((16, 2), (20, 2)))
    sol = {"A": A, "B": B, "K": 1.5, "L": 6.0, "p": np.array([1.0, 2.0]),
           "f": np.array([0.3, 0.6])}
    values, _ = outputs(sol, {"t": np.array([0.5, 0.5])}, pairs, {"A": s_A, "B": s_B},
                        0.01, 0.32, 0.0)
    assert values["contact_start_A"] == pytest.approx(1.0)
    assert values["contact_end_A"] == pytest.approx(2.0)
    assert values["contact_halflength_A"] == pytest.approx(0.5)
    # the cubic spline of the nodes (spacing R/8): its tangent angle to ~1e-3 rad
    assert values["theta_A_deg"] == pytest.approx(180.0 - np.degrees(0.5), abs=0.1)
