"""The structure must emerge: full 3D tubes from a perturbed guess recover the planar, two-fold
symmetric EQT solution."""

import numpy as np
import pytest

import claspopt
from claspopt.clasp.nlp_model import Layout3D, Loads
from claspopt.clasp.nlp_solver import initial_guess

H = 0.1
BASE = {"model": "ideal_clasp", "params": {"theta_A_deg": 46.5, "theta_B_deg": 27.0}}
# the same uniform mesh for both variants (the 3D layout has uniform segments only)
OPTS = {"mesh_size": H / 2, "coarse_mesh_size": H, "mesh_check": False, "mesh": "uniform"}


@pytest.fixture(scope="module")
def solved():
    r3 = claspopt.solve({**BASE, "method": "nlp", "options": {"nlp": {
        **OPTS, "variant": "3d", "perturbation": 0.1, "seed": 3}}})
    r2 = claspopt.solve({**BASE, "method": "nlp", "options": {"nlp": OPTS}})
    return r3, r2


def test_initial_guess_is_far_from_planar_and_symmetric():
    loads = Loads(np.radians(46.5), np.radians(27.0))
    lay = Layout3D(25, 25, H, H)
    rA, rB = lay.positions(initial_guess(lay, loads, perturb=0.1, seed=3))
    planar = max(np.abs(rA[:, 2]).max(), np.abs(rB[:, 1]).max())
    sym = np.abs(rA - (rA * [1, -1, 1])[::-1]).max()
    assert planar > 0.05 and sym > 0.05


def test_3d_recovers_planar_symmetric(solved):
    r3, _ = solved
    assert r3.values["distance_from_planar"] < 1e-6
    assert r3.values["distance_from_symmetric"] < 1e-6
    assert r3.values["pin_reaction"] < 1e-6 and r3.values["gauge_reaction"] < 1e-6
    assert r3.values["kkt_residual"] < 1e-7


def test_3d_matches_planar_on_the_same_mesh(solved):
    r3, r2 = solved
    for key in ("contact_halflength_A", "contact_halflength_B", "tip_gap",
                "total_contact_force"):
        assert r3.values[key] == pytest.approx(r2.values[key], abs=1e-6), key


def test_3d_double_contact_chords(solved):
    """EQT: inside the contact every A+ node touches both halves of B with chords of length D."""
    r3, _ = solved
    # the 3D result keeps full tubes: rebuild the active chords from the centrelines
    A, B = r3.centreline_A, r3.centreline_B
    L = r3.values["contact_halflength_A"]
    sA = r3.arc_A
    inner = (sA > 0.2 * L) & (sA < 0.8 * L)
    d = np.linalg.norm(A[inner][:, None, :] - B[None, :, :], axis=2)
    plus = np.where(B[:, 2] > 0, d, np.inf).min(1)
    minus = np.where(B[:, 2] < 0, d, np.inf).min(1)
    assert inner.sum() >= 5
    np.testing.assert_allclose(plus, 1.0, atol=5e-3)
    np.testing.assert_allclose(minus, 1.0, atol=5e-3)
    np.testing.assert_allclose(plus, minus, atol=1e-6)
