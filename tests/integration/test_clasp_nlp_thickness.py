"""Effect ``thickness``: a tube's radius of curvature >= D/2 (no local self-intersection).

Closed form (SI Sec. 4.D): kappa_A(apex) = 1/(D sin(theta_B/2)) > 2/D iff theta_B < 60 deg, so
the ideal clasp violates the condition there and the effect must change the answer; for
theta_A, theta_B > 60 deg it must not.
"""

import numpy as np
import pytest

import claspopt

H = 0.0125

#: these tests check integral outputs; the corner values have their own tests
#: (test_clasp_nlp_corners.py), so the two-mesh corner check is off here
NOCHECK = {"mesh_check": False}


def _solve(a, b, effects):
    return claspopt.solve({"model": "ideal_clasp", "method": "nlp", "effects": effects,
                           "params": {"theta_A_deg": a, "theta_B_deg": b},
                           "options": {"nlp": {"mesh_size": H, **NOCHECK}}})


def test_thickness_changes_a_violating_clasp():
    a, b = 46.5, 27.0  # kappa_A(apex) = 4.28/D, kappa_B(apex) = 2.53/D: both > 2/D
    plain, thick = _solve(a, b, []), _solve(a, b, ["thickness"])
    assert plain.values["max_nodal_curvature_A"] > 2.5  # the ideal clasp violates it
    for t in "AB":
        assert thick.values[f"max_nodal_curvature_{t}"] <= 2.0 * (1 + 1e-6)
    assert thick.values["max_thickness_multiplier"] > 1e-5
    assert thick.values["n_active_thickness"] > 0
    # the answer moves by much more than the discretisation error (<= 1.5 h^2 ~ 2.3e-4)
    assert abs(thick.values["tip_gap"] - plain.values["tip_gap"]) > 3e-4
    assert thick.values["kkt_residual"] < 1e-7
    assert thick.values["complementarity_residual"] < 1e-8


@pytest.mark.parametrize("case", [(90.0, 90.0), (120.0, 100.0)])
def test_thickness_leaves_a_valid_clasp_unchanged(case):
    plain, thick = _solve(*case, []), _solve(*case, ["thickness"])
    assert thick.values["max_thickness_multiplier"] < 1e-8
    assert thick.values["n_active_thickness"] == 0
    for key in ("contact_halflength_A", "contact_halflength_B", "tip_gap",
                "total_contact_force"):
        assert thick.values[key] == pytest.approx(plain.values[key], abs=1e-7), key
    # nodal multipliers of the (nearly degenerate) contact set are fixed by IPOPT's dual
    # tolerance, not its primal one: the smoothed pressure agrees to ~1e-6 relative
    inner = (slice(1, -1),)  # the window-smoothed profile (the ends are the corner fits)
    assert np.max(thick.arrays["line_pressure_A"][inner]) == pytest.approx(
        np.max(plain.arrays["line_pressure_A"][inner]), rel=1e-5)
    # the apex value extrapolates a least-squares fit over 6 cells (noise amplification ~20)
    assert thick.values["line_pressure_A_apex"] == pytest.approx(
        plain.values["line_pressure_A_apex"], rel=1e-4)


def test_thickness_in_3d_matches_planar():
    """The 3D form of the constraint (t_k . t_k+1 >= cos alpha) gives the planar answer."""
    out = {}
    for variant in ("3d", "planar"):
        out[variant] = claspopt.solve({
            "model": "ideal_clasp", "method": "nlp", "effects": ["thickness"],
            "params": {"theta_A_deg": 46.5, "theta_B_deg": 27.0},
            "options": {"nlp": {"variant": variant, "mesh_size": 0.05, "mesh": "uniform",
                                "perturbation": 0.05 if variant == "3d" else 0.0,
                                **NOCHECK}}}).values
    assert out["3d"]["max_nodal_curvature_A"] <= 2.0 * (1 + 1e-6)
    assert out["3d"]["distance_from_symmetric"] < 1e-6
    for key in ("contact_halflength_A", "contact_halflength_B", "tip_gap"):
        assert out["3d"][key] == pytest.approx(out["planar"][key], abs=1e-7), key
