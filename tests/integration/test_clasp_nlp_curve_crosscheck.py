"""Contact model ``distance = "node_curve"`` (nodes against the other tube's C^1 curve
samples, claspopt.clasp.nlp_curve) against EQT shooting, and its refusal in 3D.

Expected order: the rows hold each node at D from sample points of the other tube's C^1
curve, h/SAMPLES apart, so the distance error is at most the sagitta of the sample spacing
(O(h^2), SAMPLES^2 times smaller than node-node's) and the integral outputs (half-lengths,
tip gap) converge as O(h^2) as for node_node: the same K h^2 bounds as
test_clasp_nlp_crosscheck.py, on a coarser mesh (the curve rows' build is slower).
"""

import pytest

import claspopt
from claspopt.result import Status

CASE = (46.5, 27.0)
H = 0.025
K_LENGTH, K_GAP = 1.0, 1.5


@pytest.fixture(scope="module")
def pair():
    base = {"model": "ideal_clasp", "params": {"theta_A_deg": CASE[0], "theta_B_deg": CASE[1]}}
    ref = claspopt.solve({**base, "options": {"shooting": {"n_points": 20001}}})
    nlp = claspopt.solve({**base, "method": "nlp", "options": {"nlp": {
        "mesh_size": H, "distance": "node_curve", "mesh_check": False}}})
    return ref, nlp


@pytest.mark.slow  # ~60 s on the loaded 2-core machine (the curve rows' CasADi build)
def test_node_curve_integral_outputs_within_h2_bounds(pair):
    ref, nlp = pair
    assert nlp.success and nlp.status is Status.SUCCESS, nlp.message
    v, r = nlp.values, ref.values
    for key in ("contact_halflength_A", "contact_halflength_B"):
        assert abs(v[key] - r[key]) <= K_LENGTH * H**2, (key, v[key] - r[key])
    assert abs(v["tip_gap"] - r["tip_gap"]) <= K_GAP * H**2, v["tip_gap"] - r["tip_gap"]
    assert v["kkt_residual"] < 1e-7 and v["complementarity_residual"] < 1e-8
    assert v["min_contact_multiplier"] >= -1e-8
    assert v["x_force_error"] < 1e-6  # the contact forces balance the strands' x-load


def test_node_curve_refused_in_3d():
    with pytest.raises(claspopt.SceneError, match="node_curve"):
        claspopt.solve({"model": "ideal_clasp", "method": "nlp",
                        "params": {"theta_A_deg": 90.0, "theta_B_deg": 90.0},
                        "options": {"nlp": {"distance": "node_curve", "variant": "3d"}}})
