"""nlp.curve with the active-set Newton corrector against IPOPT at every load (slow).

Configuration 3, extensible, mesh 0.1, eight loads 0.01 ... 0.045 across the change from
corners_B to four_corners (between 0.028 and 0.039 on this mesh): the corrector takes the
loads of one contact type and refuses the step across the change, where IPOPT takes over.
Both curves at tol = 1e-12, so that the comparison is not limited by IPOPT's barrier (at the
default 1e-9 the inactive rows beside a nearly conformal contact keep forces ~mu/gap that
move the positions by ~4e-6 D and theta by up to 1e-2 deg where such a row is counted as a
contact: README).
"""

import numpy as np
import pytest

from claspopt.elastic import nlp
from claspopt.scene import load_scene

LOADS = list(np.geomspace(0.01, 0.045, 8))


@pytest.mark.slow
def test_curve_with_newton_equals_the_ipopt_curve():
    sc = load_scene({"model": "elastic_clasp", "method": "nlp",
                     "effects": ["bending", "extensible"],
                     "params": {"l_A": 20.0, "w_A": 2.0, "l_B": 7.5, "w_B": 2.0,
                                "f_z": 0.01},
                     "options": {"nlp": {"mesh": 0.1, "tol": 1e-12, "check_mesh": False,
                                         "continuation_steps": 4}}})
    ipopt = nlp.curve(sc, LOADS, newton=False)
    newton = nlp.curve(sc, LOADS, newton=True)
    # the same statuses; both curves mark f_z = 0.0236 invariant_violated (theta_B rises by
    # 0.70 deg from 0.0191 on this coarse mesh: the IPOPT curve's own defect, kept)
    assert [r.status for r in newton] == [r.status for r in ipopt]
    assert all(r.values for r in newton)
    took = [r.stats["newton"] for r in newton[1:]]
    assert sum(took) >= 3, took  # measured: 4 of 7 (the loads before the change)
    assert any("contact set changes" in r.stats.get("newton_refused", "")
               for r in newton[1:])
    # measured: theta 3.8e-6 deg, theta(0.01 D) 2.9e-6 deg, h and z 1.9e-9, energy 9e-11
    for a, b in zip(newton, ipopt, strict=True):
        assert a.values["contact_type"] == b.values["contact_type"]
        assert a.values["n_contacts"] == b.values["n_contacts"]
        for key in ("h", "energy", "max_strain"):
            assert abs(a.values[key] - b.values[key]) < 1e-8, key
        for key in ("theta_A_deg", "theta_B_deg", "theta_A_eps01_deg", "theta_B_eps01_deg"):
            assert abs(a.values[key] - b.values[key]) < 1e-5, key
        for rod in ("A", "B"):
            assert np.max(np.abs(a.arrays[f"z_{rod}"] - b.arrays[f"z_{rod}"])) < 1e-8
