"""Cross-check of the two methods of elastic_clasp: ``bvp`` (strong form, point contacts,
solve_bvp) against ``nlp`` (energy minimisation, node-to-segment pairs, IPOPT), which share
no discretisation. Needs branch ``el-nlp`` merged (``claspopt.elastic.nlp``); until then it
fails at the import, on purpose: it is the agreement test the merge must make pass.

Compared: theta_A, theta_B (extreme contact points), the contact half-lengths a, b and the
wall distance h for configurations 1-3 at f_z = 0.01, 0.05, 0.1 (configuration 1 at 0.1 is a
conformal contact outside method bvp's family: bvp must refuse it there). The
tolerances are the nlp method's mesh error at its default mesh (NUMERICS.md: segment-aware
distances, theta continuous in the mesh): to be set by the lead from the two-mesh study.

Measured on a scratch merge (el-bvp + el-nlp at cbb0c60, nlp default mesh 0.05, which its own
two-mesh check calls mesh_not_converged in 6 of 9 cases): |d theta| 0.2-1.5 deg at the
extreme contact points (ill-conditioned: nearly conformal contact), 0.1-0.4 deg for
theta(eps = 0.01), |d a|, |d b| <= 0.012, |d h| <= 1e-3 (typically 2e-4 to 5e-4, nlp lower).
With the tolerances below the cases with |d theta| > 0.5 deg fail until the nlp mesh is refined.
Note: the methods' ``contact_force_apex_*`` differ in definition (bvp: the resultant on the
whole rod's apex, 2 f_z for apex-on-apex; nlp: per point force); not compared here.
"""

import pytest

from claspopt import load_scene, solve

TOL = {"theta_A_deg": 0.5, "theta_B_deg": 0.5, "contact_halflength_A": 0.02,
       "contact_halflength_B": 0.02, "h": 1e-3}


@pytest.mark.slow
@pytest.mark.parametrize("conf", [1, 2, 3])
@pytest.mark.parametrize("f_z", [0.01, 0.05, 0.1])
def test_bvp_agrees_with_nlp(conf, f_z):
    import claspopt.elastic.nlp  # noqa: F401  (needs el-nlp merged)

    sc = load_scene(f"elastic_conf{conf}", f_z=f_z)
    nlp = solve(sc.with_method("nlp"))
    bvp = solve(sc.with_method("bvp"), throw=False)
    if conf == 1 and f_z > 0.05:
        assert not bvp.success and bvp.status == "complementarity_violated"
        return
    assert bvp.success, bvp.message
    for k, tol in TOL.items():
        assert abs(bvp.values[k] - nlp.values[k]) <= tol, (k, bvp.values[k], nlp.values[k])
