"""Method ``bvp`` of elastic_clasp: constitutive laws, Jacobian, unsupported effects."""

import numpy as np
import pytest

from claspopt import load_scene, solve
from claspopt.elastic.bvp_rod import RodLaw, hamiltonian, rhs, rhs_jac
from claspopt.spec import SceneError

LAWS = [RodLaw(), RodLaw(1.3, 0.06, True), RodLaw(1.3, 0.06, True, True),
        RodLaw(1.3, 0.06, True, True, True), RodLaw(1.0, 0.06, False, False, True)]


def scene(effects, **params):
    p = {"l_A": 20.0, "w_A": 2.0, "l_B": 7.5, "w_B": 2.0, "f_z": 0.01, **params}
    return load_scene({"model": "elastic_clasp", "method": "bvp", "effects": effects,
                       "params": p})


@pytest.mark.parametrize("law", LAWS, ids=lambda w: f"ext{w.extensible:d}nh{w.neo_hookean:d}"
                         f"sh{w.shearable:d}")
def test_jacobian_matches_finite_differences(law):
    y = np.random.default_rng(0).normal(size=(6, 7)) * 0.3
    J, Jn = rhs_jac(y, law), np.zeros((6, 6, 7))
    for k in range(6):
        dy = np.zeros_like(y)
        dy[k] = 1e-6
        Jn[:, k] = (rhs(y + dy, law) - rhs(y - dy, law)) / 2e-6
    assert np.abs(J - Jn).max() < 1e-7


def test_neo_hookean_stretch_inverts_the_law():
    law = RodLaw(1.0, 1 / 16, True, True)
    N = np.array([-0.2, -0.05, 0.0, 1e-6, 0.05, 0.2, 1.0, 5.0])
    e = law.stretch(N)
    assert np.all(e > 0)
    assert np.allclose((e - e**-2) / 3, N, atol=1e-14, rtol=0)


@pytest.mark.parametrize("law", LAWS[1:], ids=str)
def test_hamiltonian_is_a_first_integral(law):
    """dH/ds = grad H . rhs = 0 for any state (SI eq:hamiltonian, per reference length)."""
    y = np.random.default_rng(1).normal(size=(6, 5)) * 0.3
    f = rhs(y, law)
    eps = 1e-6
    dH = (hamiltonian(y + eps * f, law) - hamiltonian(y - eps * f, law)) / (2 * eps)
    assert np.abs(dH).max() < 1e-8


# ``thinning`` (with ``extensible``) is solved by bvp's line contact (lc_method, stop 15); its
# refusals (other effects with it) are in test_elastic_line_law.py
@pytest.mark.parametrize("effect", ["compliant_contact", "shearable"])
def test_unsupported_effect_names_the_effect_and_nlp(effect):
    with pytest.raises(SceneError, match=rf"{effect}.*'nlp'"):
        solve(scene(["bending", "extensible", effect]))
