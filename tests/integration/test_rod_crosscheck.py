"""Cross-checks of the three rod_on_cylinder methods (issue 5, item 5; issue 10, item 5).

Oracle: :mod:`rod_oracle` (tests/integration), the arc BVP written from the paper in SciPy
``solve_bvp`` (tol 1e-10) with no code shared with ``claspopt.rod`` (the package's
``shooting`` method shares ``free_rhs``/``arc_bc`` with ``collocation``, so it only checks the
discretisation, not the equations). Its error in phi is below 1e-9 deg here, far below the
collocation errors compared.
Expected orders in phi (a function of the mesh-point values): Gauss-Legendre of degree d is
superconvergent, O(h^(2d)); Radau IIA, O(h^(2d-1)). Complementarity: O(h^2).
"""

import math

import pytest
from rod_oracle import arc_oracle

from claspopt import load_scene, solve

ROD = {"length": 7.5, "width": 2.0, "f_z": 0.1}  # rod B of configuration 3, arc admissible


def scene(method, params=ROD, effects=("bending",), **options):
    return load_scene({"model": "rod_on_cylinder", "method": method, "effects": list(effects),
                       "params": dict(params),
                       "options": {method: options} if options else {}})


@pytest.fixture(scope="module")
def reference():
    return arc_oracle(ROD["length"], ROD["width"], ROD["f_z"], tol=1e-10)


@pytest.fixture(scope="module")
def shooting():
    return solve(scene("shooting"))


def test_oracle_agrees_with_the_package_shooting(reference, shooting):
    # two codes, two formulations of the same equations (tol 1e-10 each)
    assert abs(reference.phi_deg - shooting.phi_deg) < 1e-7
    assert reference.c_z == pytest.approx(shooting.c_z, rel=1e-8)
    assert -reference.n_y == pytest.approx(shooting.clamp_force_y, rel=1e-7)
    assert reference.energy == pytest.approx(shooting.energy, rel=1e-7)


@pytest.mark.parametrize("degree, scheme, order", [(2, "legendre", 4), (3, "legendre", 6),
                                                   (2, "radau", 3)])
def test_collocation_order_on_two_meshes(reference, degree, scheme, order):
    errs = []
    for n in (16, 32):  # asymptotic range (the d = 2 error changes sign near n = 7)
        # coarse meshes may be flagged inadmissible (interpolant dips below the cylinder by
        # ~1e-5); the discretisation error in phi is what is measured here
        r = solve(scene("collocation", n_intervals=n, degree=degree, scheme=scheme),
                  throw=False)
        assert r.status in ("success", "inadmissible_contact")
        errs.append(abs(r.phi_deg - reference.phi_deg))
    observed = math.log2(errs[0] / errs[1])
    assert abs(observed - order) < 0.5, (errs, observed)


def test_default_collocation_matches_shooting(reference, shooting):
    r = solve(scene("collocation"))
    assert r.contact == "arc" and r.admissible
    # default mesh (40 intervals, degree 4): O(h^8) error well below 1e-8 deg
    assert abs(r.phi_deg - reference.phi_deg) < 1e-7
    assert abs(r.phi_deg - shooting.phi_deg) < 1e-8
    for key in ("c_z", "s_touchdown", "clamp_force_y", "tension_arc",
                "point_force_touchdown", "energy"):
        assert r.values[key] == pytest.approx(shooting.values[key], rel=1e-8, abs=1e-11)


def test_complementarity_converges_to_arc_solution(reference):
    h_err = []
    for n in (100, 200):
        r = solve(scene("complementarity", n_intervals=n))
        assert r.contact == "arc"
        h = ROD["length"] / 2 / n
        e = {"phi": abs(math.radians(r.phi_deg - reference.phi_deg)),
             "c_z": abs(r.c_z - reference.c_z), "energy": abs(r.energy - reference.energy)}
        for k, v in e.items():  # second order: error below h^2 (unit constant)
            assert v < h**2, (k, v, h)
        h_err.append(e)
    for k in h_err[0]:  # and it decreases with the mesh
        assert h_err[1][k] < h_err[0][k] / 2, (k, h_err)
    # the contact forces balance the clamp force
    assert r.contact_force_total_z == pytest.approx(r.f_z, rel=1e-6)
    assert r.min_contact_force_raw > -1e-12


def test_prescribed_height_matches_prescribed_force(reference):
    cz = reference.c_z
    for method in ("collocation", "shooting"):
        r = solve(scene(method, params={"length": 7.5, "width": 2.0, "c_z": cz}))
        assert r.f_z == pytest.approx(ROD["f_z"], rel=1e-8)
        assert r.phi_deg == pytest.approx(reference.phi_deg, abs=1e-8)


def test_complementarity_with_prescribed_height(reference):
    r = solve(scene("complementarity", params={"length": 7.5, "width": 2.0,
                                               "c_z": reference.c_z}, n_intervals=200))
    h = ROD["length"] / 2 / 200
    assert r.contact == "arc"
    assert abs(r.f_z - ROD["f_z"]) < h**2
    assert abs(math.radians(r.phi_deg - reference.phi_deg)) < h**2


def test_extensible_rod_B_collocation_vs_shooting():
    params = {"length": 7.5, "width": 7.5, "f_z": 0.2, "clamp_angle_deg": 0.0}
    eff = ("bending", "extensible")
    a = solve(scene("collocation", params, eff))
    b = solve(scene("shooting", params, eff))
    assert a.contact == "arc"
    assert abs(a.phi_deg - b.phi_deg) < 1e-8
    assert "strain" in a.arrays and a.strain.max() > 0.05  # the lock is lifted by stretching
    c = solve(scene("complementarity", params, eff, n_intervals=200))
    assert c.contact == "arc"
    assert abs(math.radians(c.phi_deg - a.phi_deg)) < (7.5 / 2 / 200) ** 2


def test_block_continuation_equals_load_by_load():
    import numpy as np

    from claspopt.rod import collocation as colloc
    from claspopt.rod.model import Geometry, Terms

    geom = Geometry(20.0, 2.0, math.pi / 2)
    col = colloc.ArcCollocation(10, 6, "legendre", Terms(False))
    loads = np.geomspace(0.2, 0.05, 25)
    seq, _ = colloc.continue_to(col, geom, loads)
    blk, _ = colloc.block_curve(col, geom, loads, block=10)
    assert len(blk) == loads.size
    for a, b, q in zip(seq, blk, loads, strict=True):
        assert b["f_z"] == pytest.approx(q, rel=1e-12)
        assert col.arc_solution(geom, b).phi == pytest.approx(col.arc_solution(geom, a).phi,
                                                             abs=1e-11)
