"""The compliant contact law (claspopt/elastic/contact_law.py), checked independently of its
docstring's algebra: the pair energy integrated by 2D adaptive quadrature over two straight
rods crossing at right angles, in Cartesian coordinates (no polar reduction), against the
Hertz energy and force; the Hertz constants against Johnson, Contact Mechanics (1985), Sec. 4.2
written out here from the definitions (E* of two bodies, the equivalent radius of crossed
cylinders), not from the module's formula."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import dblquad

from claspopt.elastic import contact_law as CL

OVERLAPS = [1e-3, 1e-2, 0.05, 0.1, 0.2]
QUAD = {"epsabs": 0.0, "epsrel": 1e-11}


def _johnson_force(delta: float, diameter: float = 1.0, e_ratio: float = 1.0) -> float:
    """Hertz (Johnson 1985, Sec. 4.2, eqs. 4.22-4.23): ``delta = (9 P^2 / (16 R E*^2))^(1/3)``
    solved for P; ``1/E* = (1 - nu_1^2)/E_1 + (1 - nu_2^2)/E_2``; two cylinders of radii R1, R2
    crossed at right angles: relative curvatures 1/R1 and 1/R2 in the two principal
    directions, equivalent radius ``R = sqrt(R1 R2)``. Units D = 1, EA = 1: E = 4/pi."""
    E1 = 4.0 / math.pi
    E2 = e_ratio * E1
    nu = 0.5
    e_star = 1.0 / ((1 - nu ** 2) / E1 + (1 - nu ** 2) / E2)
    R = math.sqrt((diameter / 2) * (diameter / 2))
    return math.sqrt(16.0 * R * e_star ** 2 * delta ** 3 / 9.0)


def _crossed(integrand, d0: float, c: float = 1.0) -> float:
    """Integral over the whole (s_A, s_B) plane of a function of the centreline distance
    d = sqrt(s_A^2 + s_B^2 + d0^2), supported where d < c: 4 times the first quadrant."""
    rho = math.sqrt(c * c - d0 * d0)
    val, err = dblquad(lambda b, a: integrand(math.sqrt(a * a + b * b + d0 * d0)),
                       0.0, rho, 0.0, lambda a: math.sqrt(max(rho * rho - a * a, 0.0)), **QUAD)
    return 4.0 * val


def _energy(d0: float, c: float = 1.0, k: float | None = None) -> float:
    f = (lambda d: float(CL.pair_energy(d, c))) if k is None else (
        lambda d: float(CL.pair_energy(d, c, k=k)))
    return _crossed(f, d0, c)


@pytest.mark.parametrize("delta", OVERLAPS)
def test_pair_energy_integrates_to_the_hertz_energy(delta):
    U = _energy(1.0 - delta)
    exact = 4 * math.pi * CL.HERTZ_K / 5 * delta ** 2.5
    assert U == pytest.approx(exact, rel=1e-8)


@pytest.mark.parametrize("delta", OVERLAPS)
def test_its_derivative_is_the_hertz_force(delta):
    d0, k = 1.0 - delta, CL.HERTZ_K
    # -dU/dd0 under the integral: -k f'(d) d0/d with f(d) = (1 - d)^(3/2)/d
    dfdd = lambda d: -1.5 * math.sqrt(1 - d) / d - (1 - d) ** 1.5 / d ** 2  # noqa: E731
    F = _crossed(lambda d: -k * dfdd(d) * d0 / d, d0)
    # and by a central difference of the integrated energy (O(step^2), step = delta/100)
    h = delta / 100
    F_fd = -(_energy(d0 + h) - _energy(d0 - h)) / (2 * h)
    hertz = float(CL.hertz_force_crossed(delta))
    assert F == pytest.approx(hertz, rel=1e-8)
    assert F_fd == pytest.approx(hertz, rel=1e-4)
    assert hertz == pytest.approx(_johnson_force(delta), rel=1e-14)


def test_hertz_constants_from_johnson():
    # E* = E / (2 (1 - nu^2)) = 8 / (3 pi) for two identical bodies of E = 4/pi, nu = 1/2
    assert 2 * math.pi * CL.HERTZ_K == pytest.approx(_johnson_force(1.0), rel=1e-14)
    assert CL.HERTZ_K == pytest.approx(16 / (9 * math.pi ** 2 * math.sqrt(2)), rel=1e-15)
    assert CL.HERTZ_K == pytest.approx(0.1274, abs=5e-5)


@pytest.mark.parametrize("c", [0.8, 1.0, 1.15])
def test_thinned_rods_keep_the_hertz_force_of_their_diameter(c):
    """With thinning the contact distance is the mean diameter c: the law must give the Hertz
    force of cylinders of diameter c (R = c/2, same material)."""
    delta = 0.05 * c
    d0 = c - delta
    h = delta / 100
    F = -(_energy(d0 + h, c) - _energy(d0 - h, c)) / (2 * h)
    assert F == pytest.approx(_johnson_force(delta, c), rel=1e-4)
    assert float(CL.hertz_force_crossed(delta, c)) == pytest.approx(
        _johnson_force(delta, c), rel=1e-14)


@pytest.mark.parametrize("ratio", [1.0, 4.0, 1e12])
def test_prefactor_for_unequal_stiffness(ratio):
    """``stiffness_ratio_B`` = E_B/E_A: the prefactor follows E*; a rigid B doubles it."""
    k = CL.pair_prefactor(ratio)
    delta = 0.02
    h = delta / 100
    F = -(_energy(1 - delta + h, k=k) - _energy(1 - delta - h, k=k)) / (2 * h)
    assert F == pytest.approx(_johnson_force(delta, 1.0, ratio), rel=1e-4)


def test_parallel_rods_line_contact_stiffness():
    """Two parallel rods: the law gives a force per length linear in the overlap,
    p = (4 / (3 pi)) delta + O(delta^2) (per unit length of the pair, from the energy per
    length k int (1 - d)^(3/2)/d ds with d = sqrt(s^2 + d0^2)); Hertz line contact is also
    linear up to a logarithm: the law is Hertz for crossing rods only, stated in the docs."""
    from scipy.integrate import quad

    def energy_per_length(d0: float) -> float:
        rho = math.sqrt(1 - d0 * d0)
        return 2 * quad(lambda s: float(CL.pair_energy(math.hypot(s, d0))), 0, rho,
                        epsabs=0, epsrel=1e-12)[0]

    delta = 1e-4
    h = delta / 100
    p = -(energy_per_length(1 - delta + h) - energy_per_length(1 - delta - h)) / (2 * h)
    assert p == pytest.approx(4 / (3 * math.pi) * delta, rel=5e-3)


def test_vectorised_and_casadi():
    d = np.array([0.5, 0.99, 1.0, 1.2])
    v = CL.pair_energy(d)
    assert v[2] == 0.0 and v[3] == 0.0 and np.all(v[:2] > 0)
    import casadi as ca

    x = ca.SX.sym("x")
    f = ca.Function("f", [x], [CL.pair_energy(x, 1.0, lib=ca)])
    assert float(f(0.9)) == pytest.approx(float(CL.pair_energy(0.9)), rel=1e-15)
