"""Cross-check of the two methods of elastic_clasp: ``bvp`` (strong form, point contacts,
solve_bvp) against ``nlp`` (energy minimisation, node-to-segment pairs, IPOPT), which share
no discretisation.

Compared: theta_A, theta_B read where the surface gap first exceeds 0.01 D, the contact
half-lengths a, b and the
wall distance h for configurations 1-3 at f_z = 0.01, 0.05, 0.1 (configuration 1 at 0.1 is a
conformal contact outside method bvp's family: bvp must refuse it there). The
tolerances are the nlp method's mesh error at its default mesh (NUMERICS.md: segment-aware
distances, theta continuous in the mesh): to be set by the lead from the two-mesh study.

Measured on a scratch merge (el-bvp + el-nlp at cbb0c60, nlp default mesh 0.05, which its own
two-mesh check calls mesh_not_converged in 6 of 9 cases): |d theta| 0.2-1.5 deg at the
extreme contact points (ill-conditioned: nearly conformal contact), 0.1-0.4 deg for
theta(eps = 0.01), |d a|, |d b| <= 0.012, |d h| <= 1e-3 (typically 2e-4 to 5e-4, nlp lower).
With the tolerances below the cases with |d theta| > 0.5 deg fail until the nlp mesh is refined.
Branch smooth (issue 13: the nlp's apex rows on the other rod's C^1 curve): configuration 3 at
f_z = 0.01 and 0.1, strict xfails before (theta_B(0.01 D) 0.59 deg, theta_A(0.01 D) 0.71 deg
apart), now pass; the two left are unchanged (run of 51 min on a loaded machine).
The apex force resultants are compared in ``test_elastic_crosscheck_effects.py``.
Branch el13b: configuration 1 at 0.05 (A wraps B's apex), a strict xfail with h off by 1.49e-3,
passes: with fine segments at the clamps (B's half-rod uniform) h is 10.21620 against bvp's
10.21565 (5.5e-4), a 0.46028 against 0.46048 (arc end from the first integral).
"""

import pytest

from claspopt import load_scene, solve

# theta(eps = 0.01 D): the nlp's halved-mesh change is 0.05-0.2 deg at mesh 0.05 (README), so
# two methods agreeing to its 2-3 fold (0.5 deg) is the nlp's mesh error; the extreme-contact
# theta is not compared: the nlp's does not converge (0.2-0.6 deg between meshes, no order),
# and a bound set from the measured 1.5 deg would be a tolerance widened to pass
TOL = {"theta_A_eps01_deg": 0.5, "theta_B_eps01_deg": 0.5, "contact_halflength_A": 0.02,
       "contact_halflength_B": 0.02, "h": 1e-3}


#: the disagreements measured (issue 13 note), kept visible as strict xfails:
#: each turns into a failure the day it is mended, so the tolerance never moves
KNOWN: dict[tuple[int, float], str] = {}


def _cases():
    for conf in (1, 2, 3):
        for f_z in (0.01, 0.05, 0.1):
            why = KNOWN.get((conf, f_z))
            yield pytest.param(conf, f_z, marks=[pytest.mark.xfail(reason=why, strict=True)]
                               if why else [])


@pytest.mark.slow
@pytest.mark.parametrize("conf,f_z", list(_cases()))
def test_bvp_agrees_with_nlp(conf, f_z):
    sc = load_scene(f"elastic_conf{conf}", f_z=f_z)
    nlp = solve(sc.with_method("nlp"))
    bvp = solve(sc.with_method("bvp"), throw=False)
    if conf == 1 and f_z > 0.05:
        assert not bvp.success and bvp.status == "complementarity_violated"
        return
    assert bvp.success, bvp.message
    for k, tol in TOL.items():
        assert abs(bvp.values[k] - nlp.values[k]) <= tol, (k, bvp.values[k], nlp.values[k])
