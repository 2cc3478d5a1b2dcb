"""The Chebyshev kit (claspopt.numerics.chebyshev): exact on polynomials, spectral on analytic
functions, and the same operators as NumPy's Chebyshev module where both exist."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.polynomial import chebyshev as C
from numpy.polynomial import polynomial as P

from claspopt.numerics import chebyshev as K

# a polynomial of degree 7 with coefficients in the monomial basis
POLY = np.array([0.3, -1.2, 0.7, 2.0, -0.5, 0.25, 1.5, -0.8])


def f_analytic(x: np.ndarray) -> np.ndarray:
    """Analytic in a Bernstein ellipse around [-1, 1] (poles at +-2i): spectral convergence."""
    return 1.0 / (4.0 + x**2)


F_INTEGRAL = float(np.arctan(0.5))  # int_{-1}^{1} 1/(4 + x^2) dx = atan(1/2)


@pytest.mark.parametrize("n", [7, 8, 16])
def test_first_kind_interpolation_and_quadrature_are_exact_on_polynomials(n: int) -> None:
    x = K.first_kind_points(n)
    assert x.shape == (n + 1,) and np.all(np.diff(x) > 0) and np.all(np.abs(x) < 1)
    M, w = K.first_kind_operators(n)
    coef = M @ P.polyval(x, POLY)
    expected = np.zeros(n + 1)
    expected[:len(POLY)] = C.poly2cheb(POLY)
    np.testing.assert_allclose(coef, expected, atol=1e-14)
    exact = P.polyval(1.0, P.polyint(POLY)) - P.polyval(-1.0, P.polyint(POLY))
    assert w @ P.polyval(x, POLY) == pytest.approx(exact, rel=1e-14)
    # the same coefficients as NumPy's interpolation at the same points
    np.testing.assert_allclose(coef, C.chebinterpolate(lambda t: P.polyval(t, POLY), n),
                               atol=1e-14)


def test_first_kind_quadrature_converges_spectrally() -> None:
    err = {}
    for n in (4, 8, 16, 32):
        _, w = K.first_kind_operators(n)
        err[n] = abs(w @ f_analytic(K.first_kind_points(n)) - F_INTEGRAL)
    assert err[32] < 1e-15
    # geometric decay, at least rho^-n with rho = 2 + sqrt(5) (poles at +-2i)
    assert err[8] < 3e-3 * err[4] and err[16] < 1e-5 * err[8]


def test_uniform_vandermonde_samples_a_series() -> None:
    n = 5
    V = K.uniform_vandermonde(n)
    assert V.shape == (8 * (n + 1) + 1, n + 1)
    c = np.arange(1.0, n + 2)
    np.testing.assert_allclose(V @ c, C.chebval(np.linspace(-1, 1, V.shape[0]), c), rtol=1e-14)


@pytest.mark.parametrize("n", [7, 12])
def test_lobatto_differentiation_is_exact_on_polynomials(n: int) -> None:
    x, Dx, V = K.lobatto_operators(n)
    assert x[0] == 1.0 and x[-1] == -1.0 and np.all(np.diff(x) < 0)
    f = P.polyval(x, POLY)
    np.testing.assert_allclose(Dx @ f, P.polyval(x, P.polyder(POLY)), atol=1e-11)
    np.testing.assert_allclose(Dx @ np.ones(n + 1), 0.0, atol=1e-12)
    expected = np.zeros(n + 1)
    expected[:len(POLY)] = C.poly2cheb(POLY)
    np.testing.assert_allclose(V @ f, expected, atol=1e-13)


def test_lobatto_unit_interval_maps_derivatives_and_coefficients() -> None:
    n = 10
    xi, D, V = K.lobatto_unit_interval(n)
    assert xi[0] == 0.0 and xi[-1] == 1.0 and np.all(np.diff(xi) > 0)
    g = P.polyval(xi, POLY)  # a polynomial in xi
    np.testing.assert_allclose(D @ g, P.polyval(xi, P.polyder(POLY)), atol=1e-10)
    # the coefficients are in x = 1 - 2 xi
    probe = np.linspace(0, 1, 7)
    np.testing.assert_allclose(C.chebval(1 - 2 * probe, V @ g), P.polyval(probe, POLY),
                               atol=1e-13)


def test_lobatto_derivative_converges_spectrally() -> None:
    def exact_derivative(x):
        return -2 * x / (4.0 + x**2) ** 2

    err = {}
    for n in (8, 16, 32):
        x, Dx, _ = K.lobatto_operators(n)
        err[n] = np.max(np.abs(Dx @ f_analytic(x) - exact_derivative(x)))
    assert err[32] < 1e-13
    assert err[16] < 1e-4 * err[8]  # rho^-8 with rho = 2 + sqrt(5): about 1e-5


def test_tail_and_scale() -> None:
    coef = np.array([[4.0, -2.0, 1e-3, -2e-3, 1e-4], [1.0, 0.5, 0.25, -0.125, 0.0625]])
    tail, scale = K.tail_and_scale(coef, axis=1)
    np.testing.assert_array_equal(tail, [2e-3, 0.25])
    np.testing.assert_array_equal(scale, [4.0, 1.0])
    tail0, scale0 = K.tail_and_scale(coef.T, axis=0)
    np.testing.assert_array_equal(tail0, tail)
    np.testing.assert_array_equal(scale0, scale)
