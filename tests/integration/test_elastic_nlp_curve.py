"""``curve`` (continuation along a list of loads) and displacement control of method
``nlp`` (slow: several continuation runs)."""

import numpy as np
import pytest

from claspopt import solve
from claspopt.elastic.nlp import curve
from claspopt.result import SolverError
from claspopt.scene import load_scene

CONF3 = {"l_A": 20.0, "w_A": 2.0, "l_B": 7.5, "w_B": 2.0}


def scene(params, effects=("bending", "extensible"), mesh=0.1):
    return load_scene({"model": "elastic_clasp", "effects": list(effects), "params": params,
                       "options": {"nlp": {"mesh": mesh, "check_mesh": False}}})


@pytest.mark.slow
def test_curve_angles_fall_with_the_load_and_h_rises():
    loads = [0.005, 0.01, 0.02, 0.05, 0.1, 0.2]
    rs = curve(scene({**CONF3, "f_z": 0.05}), loads)
    assert all(r.success for r in rs), [r.message for r in rs if not r.success]
    for rod in ("A", "B"):
        th = np.array([r.values[f"theta_{rod}_deg"] for r in rs])
        assert np.all(np.diff(th) <= 1e-6)
    assert np.all(np.diff([r.h for r in rs]) > 0)


@pytest.mark.slow
def test_prescribed_h_gives_back_the_load():
    r = solve(scene({**CONF3, "f_z": 0.05}))
    back = solve(scene({**CONF3, "h": r.h}))
    assert back.f_z == pytest.approx(0.05, rel=1e-4)
    assert back.theta_A_deg == pytest.approx(r.theta_A_deg, abs=1e-3)


@pytest.mark.slow
def test_h_beyond_the_inextensible_lock_names_extensible():
    # below the spec's bound (12.56 for these rods) but beyond the lock (about 11.6)
    with pytest.raises(SolverError, match="extensible"):
        solve(scene({**CONF3, "h": 12.4}, effects=("bending",)))
