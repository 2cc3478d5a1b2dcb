"""sliding_clasp method ``saturated`` without a solve: scene validation and the square
system's rows against independent forms (finite differences of the stored energy, the
friction's sign from the slip direction)."""

from __future__ import annotations

import numpy as np
import pytest
from sliding_nlp_checks import bent_state

from claspopt.elastic.nlp3d_model import Pairs3D
from claspopt.scene import SceneError, load_scene
from claspopt.sliding_clasp.discrete import Geometry, Symbols, energy
from claspopt.sliding_clasp.saturated import SquareSystem, active_rows


def _scene(method="saturated", effects=("friction", "bending", "extensible"), **params):
    return {"model": "sliding_clasp", "method": method, "effects": list(effects),
            "params": {"l_B": 7.5, "w_B": 7.5, **params}}


def test_saturated_needs_extensible():
    with pytest.raises(SceneError, match="effects.*saturated"):
        load_scene(_scene(effects=("friction", "bending")))


def test_reverse_must_be_a_bool():
    with pytest.raises(SceneError, match="reverse"):
        load_scene(_scene(reverse="backwards"))
    assert load_scene(_scene(method="max_tension", reverse=True)).params["reverse"] is True


def _geometry() -> Geometry:
    return Geometry.build(2.0, 4.0, 90.0, 7.5, 7.5, 90.0, 1 / 16, 10, 9)


_state = bent_state


def test_nodal_rows_are_the_energy_gradient_over_t0():
    """Without rows and with R = 0 the equilibrium rows are grad E / t0 at every node of A
    (its held ends included) and at B's interior nodes: against central differences of the
    discrete energy (step 1e-6, error O(1e-12 / 1e-6) ~ 1e-7)."""
    import casadi as ca

    geo = _geometry()
    nA, nB = geo.n
    st = _state(geo, np.random.default_rng(3))
    system = SquareSystem(geo, Pairs3D((), ()), reverse=False)
    z = system.pack(st, 1.7, np.zeros(0))
    z[-6:] = 0.0
    t0 = 0.05
    res = np.asarray(system.residual(z, [t0, 0.3]), dtype=float).ravel()
    sym = Symbols.make(geo)
    E = ca.Function("E", [sym.A, sym.B, sym.L], [ca.substitute(
        energy(geo, sym), sym.ell, sym.L * ca.DM(geo.frac_A))])
    x0 = np.concatenate([st["A"].ravel(), st["B"].ravel()])
    k = 3 * (nA + 1)

    def e(x):
        return float(E(x[:k].reshape(-1, 3).T, x[k:].reshape(-1, 3).T, st["L"]))

    h = 1e-6
    fd = np.array([(e(x0 + h * np.eye(x0.size)[i]) - e(x0 - h * np.eye(x0.size)[i])) / (2 * h)
                   for i in range(x0.size)]) / t0
    keep = np.r_[0:k, k + 3:x0.size - 3]
    assert np.max(np.abs(res[:keep.size] - fd[keep])) < 1e-5 * np.max(np.abs(fd))
    # the axial rows: R . e - 1 at the dead load's end, R . e - K at the other
    assert res[keep.size:keep.size + 2] == pytest.approx([-1.0, -1.7])
    rev = SquareSystem(geo, Pairs3D((), ()), reverse=True)
    z = rev.pack(st, 1.7, np.zeros(0))
    z[-6:] = 0.0
    assert np.asarray(rev.residual(z, [t0, 0.3])).ravel()[keep.size:keep.size + 2] == \
        pytest.approx([-1.7, -1.0])


def test_friction_opposes_the_slip():
    """Forward A slides towards its last node: the friction on A at a row on A's node 5 is
    -mu p along A's tangent (the chord of nodes 4 and 6); reversed, +mu p. Read from the
    equilibrium rows (the residual at mu minus at mu = 0 is minus the friction force) and
    from the unpacked solution."""
    geo = _geometry()
    st = _state(geo, np.random.default_rng(4))
    pairs = Pairs3D(((5, 4),), ())
    tau = st["A"][6] - st["A"][4]
    tau /= np.linalg.norm(tau)
    for reverse, sign in ((False, -1.0), (True, 1.0)):
        system = SquareSystem(geo, pairs, reverse)
        z = system.pack(st, 1.5, np.array([0.3]))
        diff = (np.asarray(system.residual(z, [0.05, 0.32])).ravel()
                - np.asarray(system.residual(z, [0.05, 0.0])).ravel())
        assert -diff[15:18] == pytest.approx(sign * 0.32 * 0.3 * tau, abs=1e-14)
        sol, _ = system.unpack(z, [0.05, 0.32])
        assert sol["f"] == pytest.approx([sign * 0.32 * 0.3])
        assert sol["K"] == 1.5 and np.allclose(sol["A"], st["A"])


def test_active_rows_keep_the_forces_above_the_threshold():
    pairs = Pairs3D(((3, 1), (4, 1)), ((2, 7),))
    act, keep = active_rows(pairs, np.array([1e-8, 0.5, 2.0]), 1e-3)
    assert act == Pairs3D(((4, 1),), ((2, 7),)) and list(keep) == [1, 2]


def test_saturated_refuses_the_surface_moment():
    with pytest.raises(SceneError, match="'saturated'.*surface_moment"):
        load_scene({"model": "sliding_clasp", "method": "saturated",
                    "effects": ["friction", "bending", "extensible", "surface_moment"],
                    "params": {"l_B": 7.5, "w_B": 7.5}})
