"""Effect ``thinning`` of the sliding clasp solved (configuration 1, mesh 0.2, t0 = 0.05):
the frictionless oracle K = 1 and the second method (saturated) against max_tension. Slow:
max_tension with thinning takes 100-400 s on 2 shared cores (CPU about 110 s), saturated
runs it again before its square system (measured: 653 s and 34 s wall at load 7-10).

Tolerances: mu = 0 gives K = 1 where the strands leave the pulleys as mirror images (the
first integral of a frictionless rod: its density does not depend on the material
coordinate, and the thinned contact distance depends on the local stretch only); on the
discrete rods it held to 3e-9 without thinning (tests/integration/test_sliding_clasp.py) and
1e-6 is the same tolerance. saturated and max_tension solve the same discrete equations on
the same mesh: they agree to solver tolerance (1e-6 relative in K, as for the other effects,
tests/integration/test_sliding_saturated.py)."""

from __future__ import annotations

import numpy as np
import pytest

from claspopt.api import solve
from claspopt.scene import bundled_scenes, load_scene

pytestmark = pytest.mark.slow

MESH = 0.2
THIN = ("friction", "bending", "extensible", "thinning")


def _scene(effects, method: str = "max_tension", **params):
    d = load_scene(bundled_scenes()["sliding_clasp_conf1"]).to_dict(defaults=False)
    d["method"] = method
    d["effects"] = list(effects)
    d["params"].update(t0=0.05, **params)
    d["options"] = {"max_tension": {"mesh": MESH, "mesh_check": False}}
    return load_scene(d)


def test_frictionless_thinned_clasp_has_K_one():
    """mu = 0 with thinning: K = 1 (measured 1 - 3.8e-12), every check of the solve passing
    (complementarity, equilibrium, the dense overlap test against the local diameters)."""
    res = solve(_scene(THIN, mu=0.0))
    assert res.success, res.message
    assert res.values["tension_ratio"] == pytest.approx(1.0, abs=1e-6)
    assert res.values["n_contacts"] >= 3


def test_saturated_agrees_with_max_tension_with_thinning():
    """Both methods with thinning agree (measured K = 2.2356159 against max_tension's
    2.2356159, 3.9e-8 relative; 14 rows in contact), and K moves off the unthinned value
    solved here (2.0717747) by +7.9 %: A wraps further (theta_A 85.0 against 101.9 deg)."""
    res = solve(_scene(THIN, "saturated"))
    v = res.values
    assert res.success, res.message
    assert v["max_tension_status"] == "success"
    assert v["max_tension_rdiff"] < 1e-6, v["max_tension_rdiff"]
    assert v["residual_norm"] < 1e-9
    assert np.all(res.arrays["contact_force"] > 0)
    assert v["min_gap_other_rows"] >= -1e-6
    assert v["friction_sign_mismatch"] == 0
    plain = solve(_scene(THIN[:3]))
    assert plain.success, plain.message
    assert abs(v["tension_ratio"] / plain.values["tension_ratio"] - 1.0) > 0.01
