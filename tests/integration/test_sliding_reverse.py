"""The reversal oracle of the sliding clasp (issue 14, section 2): with the dead load on the
other strand (param ``reverse``) A slides the other way and the solution is the mirror image
x -> -x of the forward one. The solver is not told so: the reversed NLP keeps the node
numbering (A's node 0 at the guide at x < 0), the rows and the start, and only swaps which
guide's axial force is t0 and which K t0; the mirror maps A's node i to node n_A - i.
Slow: two max_tension solves (about a minute each on 2 shared cores).

Tolerances: both solves stop at IPOPT tol 1e-9 on the same discretisation (mirror-symmetric
uniform meshes), so K agrees to solver tolerance (1e-6 relative) and the node positions to
well within 1e-5 D. Measured (configuration 1, t0 = 0.05, mesh 0.2): max_tension K 3.2e-11
relative, r_A 3.4e-11 D, r_B 2.0e-11 D, B's largest out-of-plane deflection -0.0014556
forward, +0.0014556 reversed; saturated (started from the mirror-symmetric frictionless
state) 2e-15, 7e-15 D, 3e-15 D."""

from __future__ import annotations

import numpy as np
import pytest

from claspopt.api import solve
from claspopt.scene import bundled_scenes, load_scene

pytestmark = pytest.mark.slow

MIRROR = np.diag([-1.0, 1.0, 1.0])


def _solve(method: str, reverse: bool, t0: float = 0.05):
    d = load_scene(bundled_scenes()["sliding_clasp_conf1"]).to_dict(defaults=False)
    d["method"] = method
    d["params"].update(reverse=reverse, t0=t0)
    d["options"] = {"max_tension": {"mesh": 0.2, "mesh_check": False}}
    res = solve(load_scene(d))
    assert res.success, res.message
    return res


def _mirrored(fwd, rev):
    v, w = fwd.values, rev.values
    assert w["tension_ratio"] == pytest.approx(v["tension_ratio"], rel=1e-6)
    assert w["length_A"] == pytest.approx(v["length_A"], rel=1e-6)
    rA, rB = fwd.arrays["r_A"], fwd.arrays["r_B"]
    assert rev.arrays["r_A"].shape == rA.shape and rev.arrays["r_B"].shape == rB.shape
    assert np.max(np.abs(rev.arrays["r_A"][::-1] - rA @ MIRROR)) < 1e-5
    assert np.max(np.abs(rev.arrays["r_B"] - rB @ MIRROR)) < 1e-5
    # B's out-of-plane deflection is real and flips its sign
    k = int(np.argmax(np.abs(rB[:, 0])))
    assert abs(rB[k, 0]) > 1e-4 and np.sign(rev.arrays["r_B"][k, 0]) == -np.sign(rB[k, 0])
    # the friction on A changes sign with the slip, the normal force does not
    assert w["total_normal_force"] == pytest.approx(v["total_normal_force"], rel=1e-5)
    assert w["total_friction"] == pytest.approx(-v["total_friction"], rel=1e-5)
    assert v["total_friction"] < 0


def test_reversed_max_tension_is_the_mirror_image():
    """Configuration 1, t0 = 0.05, mu = 0.32, mesh 0.2: K, A's length, the nodes of both
    rods (A's numbering reversed) and the total contact forces mirror."""
    _mirrored(_solve("max_tension", False), _solve("max_tension", True))


def test_reversed_saturated_is_the_mirror_image():
    """The same for method saturated (friction +mu p along A's tangent when reversed), whose
    reversed K also agrees with the reversed max_tension solve inside it."""
    fwd, rev = _solve("saturated", False), _solve("saturated", True)
    _mirrored(fwd, rev)
    assert rev.values["max_tension_rdiff"] < 1e-6
