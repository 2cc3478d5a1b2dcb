"""Method ``nlp_3d``: from an asymmetric, out-of-plane perturbed start the whole rods in 3D
return to the planar symmetric solution of method ``nlp`` (issue 13: the planar symmetric
half-rods are an assumption, checked here).

Tolerances (claspopt/elastic/nlp3d.py): the discrete 3D problem is exactly mirror-symmetric,
so out-of-plane and asymmetry go to the solver's precision (<= 1e-5 D, measured ~1e-8 D);
the node distance to this problem's own planar symmetric minimum (the solve from the
unperturbed mirrored start, through the same polyline and curve stages) also goes to the
solver's precision (<= 1e-4 D, measured 1.7e-8 D on configuration 3 at mesh 0.2, 3.6e-6 D
on configuration 2 at mesh 0.05, whose asymmetry 7.1e-6 D is the closest to its bound).
The start is perturbed by 0.2 D: a solver that did nothing would fail
every one of these by three orders of magnitude.
"""

import numpy as np
import pytest

import claspopt
from claspopt.elastic.nlp3d import PLANAR_TOL, SYMMETRY_TOL

pytestmark = pytest.mark.slow

CONFIG = {"2": {"l_A": 20.0, "w_A": 2.0, "l_B": 20.0, "w_B": 2.0},
          "3": {"l_A": 20.0, "w_A": 2.0, "l_B": 7.5, "w_B": 2.0}}
DELTA = 0.2


def solve3d(config, effects, mesh=0.2, delta=DELTA, seed=1):
    return claspopt.solve({"model": "elastic_clasp", "method": "nlp_3d", "effects": effects,
                           "params": {**CONFIG[config], "f_z": 0.05},
                           "options": {"nlp_3d": {"mesh": mesh, "perturbation": delta,
                                                  "seed": seed}}})


@pytest.fixture(scope="module")
def config3():
    return solve3d("3", ["bending", "extensible"])


def test_start_really_was_perturbed(config3):
    v = config3.values
    assert v["perturbation"] == DELTA
    assert v["planar_distance_start"] >= DELTA
    assert v["out_of_plane_A_start"] >= 0.8 * DELTA
    assert v["out_of_plane_B_start"] >= 0.3 * DELTA
    assert v["asymmetry_A_start"] >= 0.4 * DELTA and v["asymmetry_B_start"] >= 0.1 * DELTA


def test_returns_to_the_planar_symmetric_solution(config3):
    v = config3.values
    assert config3.success and config3.status == "success"
    for key in ("out_of_plane_A", "out_of_plane_B", "asymmetry_A", "asymmetry_B"):
        assert v[key] <= SYMMETRY_TOL, (key, v[key])
    assert v["planar_distance"] <= PLANAR_TOL
    assert v["planar_distance"] < 1e-3 * v["planar_distance_start"]


def test_outputs_and_the_planar_method(config3):
    v = config3.values
    # the two independently written functionals agree on the planar solution
    assert v["planar_energy_3d"] == pytest.approx(v["energy_planar"], rel=1e-9)
    assert v["contact_type"] == "four_corners"
    assert v["complementarity_residual"] < 1e-6
    # since stop 10 the planar method's apex rows act on a C^1 curve and these on the
    # polyline: theta, h and the energy differ by the two discretisations' difference, which
    # is reported (theta_*_difference, h_difference, planar_method_distance), not asserted
    for key in ("theta_A_deg_difference", "h_difference", "planar_method_distance"):
        assert np.isfinite(v[key])



def _assert_returned(r):
    """A solve from the perturbed start that returned to its planar symmetric minimum: success,
    the start at least DELTA away, symmetric and planar within the method's tolerances; its
    values."""
    v = r.values
    assert r.success, r.message
    assert v["planar_distance_start"] >= DELTA
    assert max(v["out_of_plane_A"], v["out_of_plane_B"], v["asymmetry_A"],
               v["asymmetry_B"]) <= SYMMETRY_TOL
    assert v["planar_distance"] <= PLANAR_TOL
    return v


def test_kirchhoff_rods_return_too():
    """Configuration 3, inextensible, mesh 0.1 (measured with the curve stage: success, 96
    polyline + 70 curve iterations, planar_distance 7.2e-7 D, asymmetry 1.5e-6 D, 950 s wall
    at a load of 8-15 on 2 cores; configuration 2 Kirchhoff at mesh 0.2 did not finish in 25
    min before it)."""
    r = solve3d("3", ["bending"], mesh=0.1)
    _assert_returned(r)



def test_configuration_2_returns_on_the_curve_rows():
    """Configuration 2 (l_A = l_B = 20, w_A = w_B = 2), extensible, f_z = 0.05, mesh 0.05:
    the case that did not return before the curve rows (IPOPT stopped 0.01 D away) and
    whose first run after them was stopped at 35 CPU minutes (the 0.9 D box let rod A pass
    through rod B, nlp3d.cold_trust, nlp3d_solver.window_trust). Measured: success from
    0.305 D away, planar_distance 3.6e-6 D, asymmetry 7.1e-6 D, out of plane 3.6e-6 D (the
    flattest return measured: the tolerances are met with a margin of 1.4 on the
    asymmetry), 88 polyline + 21 curve iterations, 153 s CPU (440 s wall at a load of 8-9
    on 2 cores)."""
    r = solve3d("2", ["bending", "extensible"], mesh=0.05)
    v = _assert_returned(r)
    assert v["tip_gap"] > -1.0
