"""Hard cases of issue 5: low and high loads, near-full wrap, w close to l, inadmissible arcs."""

import math

import pytest

from claspopt import SolverError, load_scene, solve


def scene(method, effects=("bending",), options=None, **params):
    return load_scene({"model": "rod_on_cylinder", "method": method, "effects": list(effects),
                       "params": params, "options": {method: options} if options else {}})


def test_point_contact_inadmissible_arc_and_complementarity():
    p = {"length": 20.0, "width": 14.0, "f_z": 0.05}
    arc = solve(scene("collocation", **p), throw=False)
    assert not arc.success and arc.status == "inadmissible_contact"
    assert "alpha" in arc.message and "complementarity" in arc.message
    assert arc.contact_half_angle < 0 and arc.admissible is False
    with pytest.raises(SolverError, match="inadmissible_contact"):
        solve(scene("collocation", **p))  # raised by default
    c = solve(scene("complementarity", options={"n_intervals": 200}, **p))
    assert c.contact == "point" and c.phi_deg == 180.0
    assert c.point_force_apex == pytest.approx(2 * c.f_z, rel=1e-6)


def test_two_point_contact_where_arc_pressure_is_negative():
    p = {"length": 7.5, "width": 2.0, "f_z": 0.01}
    arc = solve(scene("collocation", **p), throw=False)
    assert arc.status == "inadmissible_contact" and "arc pressure" in arc.message
    assert arc.contact_half_angle > 0  # only the pressure condition fails
    with pytest.raises(SolverError, match="arc pressure"):
        solve(scene("shooting", **p))
    alphas = []
    for n in (100, 200):
        c = solve(scene("complementarity", options={"n_intervals": n}, **p))
        assert c.contact == "two_points"
        assert c.min_gap > -1e-9 and c.min_contact_force_raw > -1e-12
        assert c.contact_force_total_z == pytest.approx(c.f_z, rel=1e-6)
        gap = (c.y**2 + (c.z - c.c_z) ** 2) ** 0.5 - 1
        assert gap[-1] > 1e-4  # a real gap on the symmetry plane
        assert c.tension_arc_hamiltonian < 0  # compressed between the contacts
        alphas.append(c.contact_half_angle)
    # the contact point is located to within the mesh size
    assert abs(alphas[1] - alphas[0]) < 7.5 / 2 / 100


def test_very_low_load():
    p = {"length": 20.0, "width": 2.0, "f_z": 0.002}
    with pytest.raises(SolverError, match="complementarity"):
        solve(scene("collocation", **p))
    c = solve(scene("complementarity", options={"n_intervals": 200}, **p))
    assert c.contact == "point" and math.isfinite(c.c_z)


@pytest.mark.parametrize("width, f_z", [(2.0, 5.0), (1.2, 0.5)])
def test_high_load_and_near_full_wrap(width, f_z):
    p = {"length": 20.0, "width": width, "f_z": f_z}
    a = solve(scene("collocation", **p))
    # oracle: solve_bvp for the wrap, a twice finer mesh for the very high load (thin layers
    # of width 0.11 D, where solve_bvp needs ~10 s)
    b = solve(scene("shooting", **p)) if width < 2 else solve(
        scene("collocation", options={"n_intervals": 80}, **p))
    assert a.contact == "arc" and abs(a.phi_deg - b.phi_deg) < 1e-7
    assert a.phi_deg < 60.0  # more than 60 deg of the half circle wrapped
    if width < 2:
        assert a.contact_half_angle > math.pi / 2 - 0.6


def test_width_close_to_length():
    p = {"length": 7.5, "width": 7.4, "f_z": 0.1}
    arc = solve(scene("collocation", **p), throw=False)
    assert arc.status == "inadmissible_contact"  # a nearly straight rod touches at a point
    c = solve(scene("complementarity", options={"n_intervals": 200}, **p))
    assert c.contact == "point"


def test_results_are_finite_and_json_ready():
    r = solve(scene("collocation", length=20.0, width=2.0, f_z=0.05))
    d = r.to_dict(arrays=True)
    for key in ("phi_deg", "s_touchdown", "contact_half_angle", "c_z", "f_z", "clamp_force_y",
                "clamp_force_z", "contact"):
        assert key in d
    for key in ("centreline", "n1", "n3", "curvature", "contact_pressure", "point_force"):
        assert key in d["arrays"]
    assert r.contact_pressure.max() == pytest.approx(r.tension_arc)


def test_bundled_rod_scenes():
    from pathlib import Path

    files = sorted((Path(__file__).resolve().parents[2] / "problems").glob("rod_*.toml"))
    assert len(files) >= 10
    for f in files:
        sc = load_scene(f)
        if sc.method == "collocation":  # the fast ones; all are solved by `reproduce`
            r = solve(sc)
            assert r.contact == "arc" and r.admissible


@pytest.mark.parametrize("length, width, f_z", [
    (50.0, 49.5, 1.0), (50.0, 49.5, 5.0),
    pytest.param(20.0, 19.5, 5.0, marks=pytest.mark.slow)])
def test_complementarity_width_close_to_length_at_high_load(length, width, f_z):
    # issue 10 item 4: on the start commit these read phi = 180 deg ("point") and 174.66 deg
    # with status success. Reference: the arc BVP, admissible and converged in the mesh
    # (collocation, cross-checked against the independent oracle in test_rod_crosscheck.py)
    p = {"length": length, "width": width, "f_z": f_z}
    ref = solve(scene("collocation", options={"n_intervals": 80}, **p))
    assert ref.contact == "arc" and ref.admissible
    assert abs(ref.phi_deg - solve(scene("collocation", **p)).phi_deg) < 1e-4
    c = solve(scene("complementarity", **p), throw=False)
    h = length / 2 / 400  # default mesh; the method's phi is O(h^2) (unit constant, radians)
    assert c.success and c.contact == "arc"
    assert abs(math.radians(c.phi_deg - ref.phi_deg)) < h**2
