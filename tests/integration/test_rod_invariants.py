"""Invariants of the arc solutions: Hamiltonian, energy identity, boundary layers."""

import numpy as np
import pytest

from claspopt import load_scene, solve
from claspopt.rod import BENDING_MODULUS
from claspopt.rod.layers import ASYMPTOTIC_RATIO, LAYER_CORRECTION, separatrix_ratio


def scene(method="collocation", effects=("bending",), **params):
    return load_scene({"model": "rod_on_cylinder", "method": method, "effects": list(effects),
                       "params": params})


@pytest.mark.parametrize("effects, params", [
    (("bending",), {"length": 20.0, "width": 2.0, "f_z": 0.1}),
    (("bending",), {"length": 20.0, "width": 14.0, "f_z": 0.15}),
    (("bending", "extensible"), {"length": 7.5, "width": 7.5, "f_z": 0.2,
                                 "clamp_angle_deg": 0.0}),
])
def test_hamiltonian_conserved_on_free_part(effects, params):
    r = solve(scene(effects=effects, **params))
    # SI eq:hamiltonian is not imposed by the transcription: conserved up to the
    # interpolation error of the degree-4 polynomials on the dense check grid
    assert r.hamiltonian_drift < 1e-7
    # far from the layers the rod is straight and aligned with n: H -> |n|
    if params["length"] == 20.0:
        assert r.hamiltonian == pytest.approx(r.internal_force_norm, rel=1e-4)


@pytest.mark.parametrize("effects, params", [
    (("bending",), {"length": 20.0, "width": 2.0}),
    (("bending",), {"length": 7.5, "width": 2.0}),
    (("bending", "extensible"), {"length": 7.5, "width": 7.5, "clamp_angle_deg": 0.0}),
])
def test_energy_identity(effects, params):
    """dE/dc_z = 2 f_z (the work of the two clamps), by central differences in c_z: the
    difference quotient converges like dc^2, and its Richardson extrapolation to 2 f_z."""
    base = solve(scene(effects=effects, f_z=0.12, **params))

    def slope(dc):
        up = solve(scene(effects=effects, c_z=base.c_z + dc, **params))
        dn = solve(scene(effects=effects, c_z=base.c_z - dc, **params))
        return (up.energy - dn.energy) / (2 * dc)

    s1, s2 = slope(5e-4), slope(2.5e-4)
    e1, e2 = s1 - 2 * base.f_z, s2 - 2 * base.f_z
    assert 3.5 < e1 / e2 < 4.5  # second-order difference quotient
    # budget: energies to ~1e-11 (IPOPT tol 1e-12) over 2 dc = 5e-4 -> ~1e-7 relative
    assert (4 * s2 - s1) / 3 == pytest.approx(2 * base.f_z, rel=1e-6)


def test_boundary_layer_ratio_tends_to_asymptote():
    ratios, lams = [], []
    for f in (0.1, 0.5, 2.0):
        r = solve(scene(length=20.0, width=2.0, f_z=f))
        lam = r.lambda_elastica
        assert lam == pytest.approx(np.sqrt(BENDING_MODULUS / r.internal_force_norm))
        # computed 5 % layer length equals the separatrix prediction (long free part)
        assert r.lambda1_over_lambda == pytest.approx(separatrix_ratio(lam), rel=1e-4)
        ratios.append(r.lambda1_over_lambda)
        lams.append(lam)
    lams = np.array(lams)
    err = np.abs(np.array(ratios) - ASYMPTOTIC_RATIO)
    assert np.all(np.diff(err) < 0)
    # two-term expansion ln(20)/2 + (1 - eps) lambda^2 / 16, remainder O(lambda^4)
    rem = np.abs(np.array(ratios) - ASYMPTOTIC_RATIO - LAYER_CORRECTION * lams**2)
    assert np.all(rem < lams**4)
