"""Configurations 1-3 of main text Fig. 2 (bundled scenes, extensible Kirchhoff rods) by
method ``bvp`` along f_z = 0.01, 0.05, 0.1 (continuation, each solve from the previous one).

Each point either passes every check of the method (surface gap >= -tol along both rods,
forces >= 0, conserved internal force and Hamiltonian, clamps) or fails with the status that
says why. Measured (tol 1e-6): configurations 2 and 3 pass at all three loads (apex-apex at
0.01 for 2, A's apex on B at +-b for 3; the diamond at 0.05 and 0.1); configuration 1 passes
at 0.01 (apex-apex) and 0.05 (rod A wraps B's nearly straight apex along an arc) and fails at
0.1 with ``complementarity_violated``: B's apex curvature exceeds 1/D there, so A's arc
presses into B off B's apex (a conformal line contact, outside the method's family; method
``nlp`` handles it).
"""

import pytest

from claspopt import load_scene, solve
from claspopt.elastic.bvp import curve

LOADS = (0.01, 0.02, 0.05, 0.07, 0.1)
EXPECTED = {  # configuration -> contact type at 0.01, 0.05, 0.1 (None: the arc, refused)
    1: ("apex_apex", "A_wraps_B_apex", None),
    2: ("apex_apex", "diamond", "diamond"),
    3: ("A_apex_on_B", "diamond", "diamond"),
}


@pytest.mark.slow
@pytest.mark.parametrize("conf", [1, 2, 3])
def test_configurations(conf):
    sc = load_scene(f"elastic_conf{conf}", method="bvp")
    res = {r.params["f_z"]: r for r in curve(sc, LOADS)}
    for f_z, kind in zip((0.01, 0.05, 0.1), EXPECTED[conf], strict=True):
        r = res[f_z]
        if kind is None:
            assert not r.success and r.status == "complementarity_violated"
            assert "penetrates" in r.message or "arc" in r.message
            continue
        assert r.success, r.message
        assert r.contact_type == kind
        assert r.min_gap >= -1e-6
        assert r.contact_force_a >= 0 and r.contact_force_b >= 0
        # vertical balance of rod A: its contact forces carry both clamps' load
        total = (r.contact_force_apex_A if kind == "apex_apex"
                 else r.contact_force_apex_B if kind == "A_wraps_B_apex"
                 else r.contact_force_apex_A + r.contact_force_apex_B)
        assert total == pytest.approx(2 * f_z, rel=1e-6)
    good = [res[q] for q in LOADS if res[q].success]
    thetas = [r.theta_A_deg for r in good]
    assert all(x >= y - 1e-9 for x, y in zip(thetas[:-1], thetas[1:], strict=True))  # monotone


@pytest.mark.slow
def test_continuation_steps_over_a_failed_contact_change():
    # configuration 2 switches from apex-apex to the diamond near f_z = 0.029, where one
    # solve of the path fails its gap check (-9.2e-6 D off both apices); the path goes on from
    # the last good state and the scene's load (0.05) must still pass every check: the same
    # diamond as the curve through 0.01 -> 0.05 directly (theta 113.0789 deg)
    r = solve(load_scene("elastic_conf2", f_z=0.05).with_method("bvp"))
    assert r.success and r.values["contact_type"] == "diamond"
    assert r.stats["failed_steps"] >= 1
    assert abs(r.theta_A_deg - 113.0789) < 1e-3
