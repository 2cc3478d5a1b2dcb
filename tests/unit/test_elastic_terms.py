"""The elastic rods' effects: each adds only its own variables/rows/energy; the laws; the
graded mesh; the discrete bending energy against a closed form."""

import math

import numpy as np
import pytest

from claspopt.elastic import constitutive as law
from claspopt.elastic.nlp_mesh import graded_mesh
from claspopt.elastic.nlp_model import ElasticNLP
from claspopt.elastic.nlp_pairs import Pairs
from claspopt.elastic.terms import ElasticTerms, RodView

MA, MB = graded_mesh(2.0, 0.1, 1.0), graded_mesh(1.5, 0.1, 1.0)
PAIRS = Pairs(a_nodes=((0, 0), (0, 1), (1, 0)), b_nodes=((0, 0), (2, 1)),
              nodes=((0, 0), (1, 1)))


def build(effects):
    return ElasticNLP(ElasticTerms(["bending", *effects]), MA, MB, PAIRS)


def test_variable_and_row_counts_per_effect():
    nA, nB = MA.n, MB.n
    base = build([])
    # node coordinates (2 (n + 1)) and one angle per segment of each rod, and h
    assert base.n_x == 3 * (nA + nB) + 4 + 1
    # increments (2 n), ends (3) per rod, and one row per node-to-segment pair
    assert base.n_g == 2 * (nA + nB) + 6 + len(PAIRS.a_nodes) + len(PAIRS.b_nodes)
    ext = build(["extensible"])
    assert (ext.n_x - base.n_x, ext.n_g - base.n_g) == (nA + nB, 0)  # one stretch/segment
    for marker in (["extensible", "neo_hookean"], ["extensible", "thinning"]):
        assert (build(marker).n_x, build(marker).n_g) == (ext.n_x, ext.n_g)  # laws only
    sh = build(["shearable"])
    assert (sh.n_x - base.n_x, sh.n_g - base.n_g) == (nA + nB, 0)  # one shear/segment
    comp = build(["compliant_contact"])
    # the pair energy over node pairs; the node-to-segment rows stay as a safeguard floor
    assert (comp.n_x, comp.n_g) == (base.n_x, base.n_g)
    assert _size(comp) > _size(base) + 10 * len(PAIRS.nodes)  # the pair terms
    names = {str(v).split("_")[0] for v in _symbols(base.nlp["x"])}
    assert names == {"u", "z", "phi", "h"}


def _size(nlp):
    import casadi as ca
    return ca.Function("f", [nlp.nlp["x"], nlp.nlp["p"]], [nlp.nlp["f"]]).n_instructions()


def _symbols(x):
    import casadi as ca
    return [x[i] for i in range(x.numel())] if isinstance(x, ca.SX) else []


def test_neo_hookean_law_matches_linear_to_first_order_and_is_its_own_derivative():
    lam = np.linspace(0.7, 1.5, 41)
    dW = np.gradient(law.neo_hookean_energy(lam), lam)
    assert np.allclose(dW[1:-1], law.neo_hookean_force(lam)[1:-1], atol=2e-3)
    assert law.neo_hookean_energy(1.0) == pytest.approx(0.0, abs=1e-15)
    eps = 1e-4
    assert law.neo_hookean_force(1 + eps) == pytest.approx(eps, rel=2e-4)
    assert law.SHEAR_MODULUS == pytest.approx(0.3)


def test_graded_mesh_sums_to_the_half_length_and_is_fine_in_the_window():
    m = graded_mesh(10.0, 0.05, 3.0)
    assert sum(m.h) == pytest.approx(10.0, rel=1e-14)
    assert m.n_window == 60 and all(h == 0.05 for h in m.h[:60])
    assert max(m.h) <= 0.21  # 4 x fine, up to the final rescaling


def test_bending_energy_of_a_circular_arc():
    # a half-rod on a circle of radius R from the apex: phi_k = s_mid / R, clamp angle = L/R;
    # the discrete energy is Bbar L / (2 R^2) (exact for uniform turning)
    L, R, n = 1.5, 0.8, 30
    h = np.full(n, L / n)
    s_mid = (np.arange(n) + 0.5) * L / n
    rod = RodView(h=h, phi=s_mid / R, clamp_angle=L / R, bending=1 / 16)
    e = ElasticTerms(["bending"]).rod_energy(rod)
    assert e == pytest.approx(L / (2 * R ** 2) / 16, rel=1e-12)


def test_thinning_scales_bending_by_stretch_squared():
    n = 10
    h = np.full(n, 0.1)
    phi = np.linspace(0.05, 0.95, n)
    kw = dict(h=h, phi=phi, clamp_angle=1.0)
    plain = ElasticTerms(["bending", "extensible"])
    thin = ElasticTerms(["bending", "extensible", "thinning"])
    lam = np.full(n, 1.2)
    eb = plain.get("bending").rod_energy(RodView(stretch=lam, **kw), plain)
    et = thin.get("bending").rod_energy(RodView(stretch=lam, **kw), thin)
    assert et == pytest.approx(eb / 1.44, rel=1e-12)
    assert thin.diameter(1.21) == pytest.approx(1 / 1.1)
    assert math.isclose(plain.diameter(1.21), 1.0)
