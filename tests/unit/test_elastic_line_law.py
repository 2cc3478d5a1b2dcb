"""The line-contact method's constitutive and contact terms, its collocation and its count.

* the contact's axial term is the derivative of ``-p G`` in the stretch (finite difference of
  the constraint with the thinned contact distance of method nlp, ``(D(lam_A) + D(lam_B))/2``);
* the axial relation is ``dpsi/dlam`` at fixed curvature (finite difference of the energy),
  for the linear and the neo-Hookean law (whose W and W' are also method nlp's, from
  claspopt.elastic.constitutive); the neo-Hookean free stretch (Newton steps) solves it;
* the collocation has its order on a DAE with a known solution;
* the collocated line problem is square (30 conditions for 30 unknowns, module docstring of
  lc_model) for any grid;
* bvp refuses the effects the line method does not solve, naming them and method nlp.
"""

import math

import casadi as ca
import numpy as np
import pytest

from claspopt import load_scene, solve
from claspopt.elastic import constitutive
from claspopt.elastic import lc_law as law
from claspopt.elastic.lc_colloc import Grid, Part
from claspopt.elastic.lc_model import LineModel, LineProblem
from claspopt.elastic.terms import Thinning
from claspopt.spec import SceneError

EI = 1.0 / 16.0


@pytest.mark.parametrize("lam", [0.9, 1.0, 1.13, 1.4])
def test_contact_axial_term_is_minus_p_times_the_gap_derivative(lam):
    """``d(-p G)/dlam_A`` with ``G = d - (D(lam_A) + D(lam_B))/2``, D from method nlp's
    Thinning term (an independent implementation of D(lam))."""
    p, d, lam_B, eps = 0.37, 1.02, 1.07, 1e-6
    thin = Thinning()

    def minus_pG(x):
        return -p * (d - (thin.diameter(x) + thin.diameter(lam_B)) / 2)

    fd = (minus_pG(lam + eps) - minus_pG(lam - eps)) / (2 * eps)
    assert law.contact_axial(p, lam) == pytest.approx(fd, rel=1e-8, abs=1e-12)
    assert law.contact_axial(p, 1.0) == pytest.approx(-p / 4)  # the p D / 4 at lam = 1


@pytest.mark.parametrize("lam,kappa", [(1.0, 0.0), (1.05, 0.8), (1.13, 1.17), (0.95, -0.6)])
def test_axial_relation_is_the_energy_derivative_at_fixed_curvature(lam, kappa):
    eps = 1e-6
    fd = (law.energy_density(lam + eps, kappa, 1.0, EI)
          - law.energy_density(lam - eps, kappa, 1.0, EI)) / (2 * eps)
    m = EI * kappa / lam ** 2  # the moment dpsi/dkappa
    mfd = (law.energy_density(lam, kappa + eps, 1.0, EI)
           - law.energy_density(lam, kappa - eps, 1.0, EI)) / (2 * eps)
    assert m == pytest.approx(mfd, rel=1e-7, abs=1e-12)
    assert law.axial_residual(lam, fd, m, 0.0, 1.0, EI) == pytest.approx(0.0, abs=1e-8)
    assert law.curvature(m, lam, EI) == pytest.approx(kappa, abs=1e-14)
    assert law.free_stretch(fd, m, 1.0, EI) == pytest.approx(lam, rel=1e-8)


@pytest.mark.parametrize("lam,kappa", [(1.0, 0.0), (1.05, 0.8), (1.13, 1.17), (0.95, -0.6),
                                        (1.4, 2.0)])
def test_neo_hookean_axial_relation_is_the_energy_derivative(lam, kappa):
    """``W' = EA (lam - lam^-2)/3``: the finite difference of ``psi`` in ``lam`` at fixed
    curvature, with ``W`` and ``W'`` method nlp's (constitutive.py, EA = 1 there; here
    EA = 1.7 scales both)."""
    EA, eps = 1.7, 1e-6

    def psi(x, k):
        return law.energy_density(x, k, EA, EI, neo=True)

    fd = (psi(lam + eps, kappa) - psi(lam - eps, kappa)) / (2 * eps)
    m = EI * kappa / lam ** 2
    assert law.stored_energy(lam, EA, True) == pytest.approx(
        EA * constitutive.neo_hookean_energy(lam), rel=1e-14, abs=1e-15)
    assert law.axial_force(lam, EA, True) == pytest.approx(
        EA * constitutive.neo_hookean_force(lam), rel=1e-14, abs=1e-15)
    assert law.axial_residual(lam, fd, m, 0.0, EA, EI, neo=True) == pytest.approx(0.0, abs=1e-8)
    fd2 = (law.axial_force(lam + eps, EA, True) - law.axial_force(lam - eps, EA, True)) / (2 * eps)
    assert law.axial_stiffness(lam, EA, True) == pytest.approx(fd2, rel=1e-7)
    # the free stretch (Newton steps from the linear value) recovers lam from (N, m)
    assert law.free_stretch(fd, m, EA, EI, neo=True) == pytest.approx(lam, rel=1e-8)


def test_neo_hookean_free_stretch_newton_converges():
    """Over N in [-0.1, 0.4] EA and |m| <= 0.3 EI^(1/2) (stretch 0.91 to 1.7, beyond conf 3's
    0.87 to 1.13), the largest residual after each Newton step from the linear value falls
    quadratically and NEWTON_STEPS leaves it at rounding (measured 0.17, 2.0e-2, 2.5e-4,
    3.7e-8, 7.8e-16 after 0 .. 4 steps)."""
    N, m = np.meshgrid(np.linspace(-0.1, 0.4, 41), np.linspace(-0.3, 0.3, 21) * EI ** 0.5)

    def res(steps):
        lam = law.free_stretch(N, m, 1.0, EI, neo=True, steps=steps)
        return float(np.max(np.abs(law.axial_residual(lam, N, m, 0.0, 1.0, EI, neo=True))))

    r = [res(k) for k in range(law.NEWTON_STEPS + 1)]
    assert r[0] > 1e-3                      # the linear value is not the neo-Hookean stretch
    assert all(b < a ** 1.5 for a, b in zip(r[:3], r[1:4], strict=True)), r  # superlinear
    assert r[-1] < 1e-14, r


@pytest.mark.parametrize("d", [2, 4])
def test_collocation_order_on_an_index_one_dae(d):
    """``y' = z``, ``0 = z - y`` (so ``y = e^t``), ``y(0) = 1``: the end value's error falls
    at least like ``K^-d`` (Gauss-Legendre: 2d at the element ends for ODEs; measured 4.0
    and 8.1; grids coarse enough to stay above IPOPT's tolerance)."""
    errs = []
    for K in ((2, 4, 8) if d == 2 else (1, 2)):
        opti = ca.Opti()
        part = Part(opti, Grid(np.linspace(0, 1, K + 1), d), 1, 1)
        part.impose(lambda y, z: z, lambda y, z, zt: z - y)
        opti.subject_to(part.start == 1)
        opti.minimize(0)
        opti.solver("ipopt", {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
                               "ipopt.tol": 1e-14})
        sol = opti.solve()
        errs.append(abs(float(sol.value(part.end)) - math.e))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders > d - 0.2), (errs, orders)


@pytest.mark.parametrize("K", [2, 5])
def test_line_problem_is_square(K):
    prob = LineProblem(10.0, 3.75, 2.0, 2.0, math.pi / 2, math.pi / 2, 1.0, EI, 1.0, EI, 0.05)
    x = np.linspace(0, 1, K + 1)
    m = LineModel(prob, (Grid(x), Grid(x ** 2), Grid(x)))
    assert m.opti.nx == m.opti.ng


def _scene(effects, **params):
    p = {"l_A": 20.0, "w_A": 2.0, "l_B": 7.5, "w_B": 2.0, "f_z": 0.05, **params}
    return load_scene({"model": "elastic_clasp", "method": "bvp", "effects": effects,
                       "params": p})


@pytest.mark.parametrize("effect", ["compliant_contact"])
def test_bvp_refuses_other_effects_with_thinning(effect):
    with pytest.raises(SceneError, match=rf"{effect}.*'thinning'.*'nlp'"):
        solve(_scene(["bending", "extensible", effect, "thinning"]))
