"""The two methods of elastic_clasp on the material laws beyond ``extensible``: the
neo-Hookean law N/EA = (lambda - lambda^-2)/3 (SI Sec. 1) enters method ``bvp`` as its
constitutive inverse in the strong form and method ``nlp`` as a stored energy; they share no
code beyond the law's formula. The tolerances are those of ``test_elastic_crosscheck.py``
(the nlp's mesh error at mesh 0.05: theta(0.01 D) within 0.5 deg, h within 1e-3).

Measured before the nlp's contact rows changed (stop 10): configuration 3 at f_z = 0.05,
theta_A/B(0.01 D) 79.592/47.812 (nlp) against 79.516/47.632 (bvp), h 12.1477 for both.
``shearable`` is not compared, and cannot be by this bvp: its point contacts are inadmissible
for a Timoshenko rod (a point force F kinks the centreline by F/GA_s toward the partner, which
it then overlaps by ~(F/GA_s)^2 D: -0.028 D at configuration 3, f_z = 0.05, scaling like
GA_s^-2; ``test_elastic_bvp_shear.py``), so method bvp refuses ``shearable`` with a SceneError.
The nlp's shearable numbers stay unverified by a second method (README).
"""

import pytest

from claspopt import solve

TOL = {"theta_A_eps01_deg": 0.5, "theta_B_eps01_deg": 0.5, "h": 1e-3}
CONFS = {2: {"l_A": 20.0, "w_A": 2.0, "l_B": 20.0, "w_B": 2.0},
         3: {"l_A": 20.0, "w_A": 2.0, "l_B": 7.5, "w_B": 2.0}}


@pytest.mark.slow
@pytest.mark.parametrize("conf", [2, 3])
def test_neo_hookean_bvp_agrees_with_nlp(conf):
    base = {"model": "elastic_clasp", "effects": ["bending", "extensible", "neo_hookean"],
            "params": {**CONFS[conf], "f_z": 0.05},
            "options": {"nlp": {"check_mesh": False}}}
    nlp = solve({**base, "method": "nlp"})
    bvp = solve({**base, "method": "bvp"})
    for k, tol in TOL.items():
        assert abs(bvp.values[k] - nlp.values[k]) <= tol, (k, bvp.values[k], nlp.values[k])


@pytest.mark.slow
@pytest.mark.parametrize("conf,f_z", [(2, 0.01), (3, 0.01), (3, 0.05)])
def test_apex_force_resultants_agree(conf, f_z):
    # contact_force_apex_*: the vertical resultant at the apex point (the output contract);
    # measured (stop 10, nlp mesh 0.05): 3e-4 (apex on apex), 1.3 % (A's apex on B), 0.3 % /
    # 0.1 % (diamond) relative to bvp; an arc (configuration 1 at 0.05) spreads the force
    # over A's rows beside B's apex (0.0944 against 0.1) and is not compared
    from claspopt import load_scene

    sc = load_scene(f"elastic_conf{conf}", f_z=f_z)
    nlp, bvp = solve(sc.with_method("nlp")), solve(sc.with_method("bvp"))
    for rod in ("A", "B"):
        k = f"contact_force_apex_{rod}"
        assert abs(nlp.values[k] - bvp.values[k]) <= 0.02 * max(bvp.values[k], 1e-3 * f_z)
