"""sliding_clasp method ``saturated`` (the second method of issue 14, section 2) against
method ``max_tension``. Slow: each solve runs max_tension (the contact set) and then the
square system from the frictionless start (about 2 minutes on 2 shared cores).

Tolerance of K: both methods solve the same discrete equations on the same mesh, so they
agree to solver tolerance, not to discretisation error. max_tension stops at IPOPT tol 1e-9
and carries rows below the contact set's threshold with forces up to 1e-7 t0 (their
complementarity residual); the square system drops them and converges to 1e-10. A relative
difference of 1e-6 is ten times that budget; a larger one would mean friction not saturated
somewhere at the maximum (measured on mesh 0.2: 2.6e-8 at t0 = 0.05, see the tests)."""

from __future__ import annotations

import numpy as np
import pytest

from claspopt.api import solve
from claspopt.result import Status
from claspopt.scene import bundled_scenes, load_scene

pytestmark = pytest.mark.slow

MESH = 0.2
RTOL_K = 1e-6


def _scene(t0: float, effects=None, **saturated):
    d = load_scene(bundled_scenes()["sliding_clasp_conf1"]).to_dict(defaults=False)
    d["method"] = "saturated"
    if effects is not None:
        d["effects"] = list(effects)
    d["params"]["t0"] = t0
    d["options"] = {"max_tension": {"mesh": MESH, "mesh_check": False},
                    "saturated": saturated}
    return load_scene(d)


def _agrees(res):
    v = res.values
    assert res.success, res.message
    assert v["max_tension_status"] == "success"
    assert v["max_tension_rdiff"] < RTOL_K, v["max_tension_rdiff"]
    assert v["residual_norm"] < 1e-9
    assert np.all(res.arrays["contact_force"] > 0)
    assert v["min_gap_other_rows"] >= -1e-6
    assert v["friction_sign_mismatch"] == 0
    return v


def test_saturated_agrees_with_max_tension_on_the_arc():
    """Configuration 1, t0 = 0.05 (A wraps B along an arc, 8 rows in contact): K from the
    square system started from the frictionless state equals max_tension's maximum
    (measured 2.07177471 against 2.07177466, 2.6e-8 relative)."""
    v = _agrees(solve(_scene(0.05)))
    assert v["n_active_rows"] >= 6 and v["tension_ratio"] > 2.0


def test_saturated_agrees_with_max_tension_at_a_point_contact():
    """Configuration 1, t0 = 0.01 (A touches B at a point: 3 rows, contact within 0.05 D of
    A; measured K = 1.87431996 against 1.87431995, 5.5e-9 relative)."""
    v = _agrees(solve(_scene(0.01)))
    assert v["contact_halflength_A"] < 0.2


def test_a_contact_set_missing_rows_fails_its_check():
    """The check can fail: keeping only the rows above 0.3 times the largest force (3 of
    the 8 at t0 = 0.05; measured: 2 rows) the square system still has a root (K = 2.16294,
    4.4 % above max_tension), but 40 candidate rows penetrate (min gap -0.021 D) and the
    solve says so."""
    res = solve(_scene(0.05, active=0.3), throw=False)
    assert not res.success
    assert res.status in (Status.INADMISSIBLE_CONTACT, Status.MULTIPLIER_SIGN)


def test_saturated_agrees_with_max_tension_neo_hookean():
    """Effect neo_hookean (both rods' stretch with the neo-Hookean law), configuration 1,
    t0 = 0.05: the two methods agree as with the linear law, and K moves off the linear
    law's value (the laws differ at second order in the strain; measured K = 2.0741330
    against 2.0741329 from max_tension, 2.8e-8 relative; the linear law's K is 2.0717747)."""
    v = _agrees(solve(_scene(0.05, ("friction", "bending", "extensible", "neo_hookean"))))
    assert v["tension_ratio"] > 2.0
