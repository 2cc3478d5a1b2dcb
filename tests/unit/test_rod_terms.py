"""Effects build only their own variables; boundary-layer formula; contact classification."""

import math

import numpy as np
import pytest

from claspopt.rod import collocation as colloc
from claspopt.rod import complementarity as comp
from claspopt.rod.layers import (
    ASYMPTOTIC_RATIO,
    FEM_FIT_RATIO,
    LAYER_CORRECTION,
    separatrix_ratio,
)
from claspopt.rod.model import Geometry, Terms, _string_alpha


def test_complementarity_strain_variables_only_with_extensible():
    plain = comp.ContactNLP(20, 2, Terms(False))
    ext = comp.ContactNLP(20, 2, Terms(True))
    assert plain.n_strain == 0
    assert ext.n_strain == 20 * 2
    assert ext.n_x - plain.n_x == 20 * 2  # exactly one strain per collocation point
    assert ext.n_g == plain.n_g
    names = [str(v) for v in ca_symbols(plain.nlp["x"])]
    assert not any(n.startswith("eps") for n in names)
    assert any(str(v).startswith("eps") for v in ca_symbols(ext.nlp["x"]))


def ca_symbols(x):
    import casadi as ca

    return ca.symvar(x)


def test_collocation_extensible_adds_no_variables():
    # in the arc BVP the strain n3/EA is algebraic (n is constant on the free part)
    plain = colloc.ArcCollocation(10, 3, "legendre", Terms(False))
    ext = colloc.ArcCollocation(10, 3, "legendre", Terms(True))
    assert (plain.n_x, plain.n_g) == (ext.n_x, ext.n_g)
    assert plain.n_x == 4 * (10 + 1) + 4 * 10 * 3 + 4
    # the free-boundary BVP is square: 7 boundary conditions + the load equation close the
    # 4 states, s1, n_y, f_z and c_z
    assert plain.n_g == plain.n_x


def test_string_alpha_limits():
    assert _string_alpha(Geometry(20.0, 2.0, math.pi / 2), 0.1, False) == pytest.approx(
        math.pi / 2)
    a = _string_alpha(Geometry(20.0, 14.0, math.pi / 2), 0.1, False)
    # straight strand from (-7, 0) tangent to the unit circle, strand + arc = L/2
    ell = (7 - math.sin(a)) / math.cos(a)
    assert ell + a == pytest.approx(10.0, abs=1e-10)


def test_separatrix_ratio_asymptote_and_fem_fit():
    assert ASYMPTOTIC_RATIO == pytest.approx(0.5 * math.log(20))
    lam = np.array([1e-3, 1e-2, 1e-1])
    r = separatrix_ratio(lam)
    # two-term expansion, remainder O(lambda^4)
    assert np.all(np.abs(r - ASYMPTOTIC_RATIO - LAYER_CORRECTION * lam**2) < lam**4)
    assert np.all(np.diff(r) > 0)
    # the paper's FEM fit constant 2.63 is within 2 % of the asymptotic ratio
    assert abs(FEM_FIT_RATIO / ASYMPTOTIC_RATIO - 1) < 0.02
    with pytest.raises(ValueError):
        separatrix_ratio(2.5)


def _synthetic(kind):
    s = np.linspace(0, 1, 11)
    gap = np.full(11, 1e-2)
    F = np.zeros(11)
    if kind == "point":
        gap[-1], F[-1] = 0.0, 1.0
    elif kind == "two_points":
        gap[5], F[5] = 0.0, 1.0
    else:
        gap[6:], F[6:] = 0.0, 0.1
    return s, F, gap


@pytest.mark.parametrize("kind, T, alpha", [("point", -0.1, None), ("two_points", -0.1, 0.3),
                                            ("arc", 0.1, 0.4), ("two_points", 0.1, -0.1)])
def test_classify_contact(kind, T, alpha):
    s, F, gap = _synthetic(kind if kind != "arc" else "arc")
    if (kind, alpha) == ("two_points", -0.1):
        s, F, gap = _synthetic("two_points")
    got, clusters = comp.classify_contact(s, F, gap, 1e-6, T, alpha)
    assert got == kind
    assert clusters


def test_classify_no_contact():
    s = np.linspace(0, 1, 11)
    assert comp.classify_contact(s, np.zeros(11), np.ones(11), 1e-6, 0.1, 0.1)[0] == "none"
