"""sliding_clasp method max_tension against its oracles (issue 14, section 2). Slow: each
solve builds and solves 3D NLPs of ~1000 node coordinates (minutes on 2 shared cores)."""

from __future__ import annotations

import math

import pytest
from scipy.integrate import quad

from claspopt.api import solve
from claspopt.scene import bundled_scenes, load_scene

pytestmark = pytest.mark.slow

MESH = 0.2


def _sliding(h: float, effects, mesh: float = MESH, **params):
    return load_scene({"model": "sliding_clasp", "method": "max_tension",
                       "effects": list(effects),
                       "params": {"l_B": 7.5, "w_B": 7.5, "w_A": 2.0, "h": h, "t0": 0.05,
                                  **params},
                       "options": {"max_tension": {"mesh": mesh, "mesh_check": False}}})


@pytest.fixture(scope="module")
def clasp_conf1():
    """The elastic_clasp's configuration 1 (method nlp): rod A clamped vertically at the
    walls, l_A = 20, f_z = 0.05 per clamp."""
    res = solve(load_scene(bundled_scenes()["elastic_conf1"]))
    assert res.success
    return res


def test_frictionless_sliding_clasp_is_the_elastic_clasp(clasp_conf1):
    """mu = 0: with the pulleys' guides at the elastic_clasp's clamps (h of configuration 1
    at f_z = 0.05), the dead load t0 = f_z gives K = 1 (N + B kappa^2/2 is conserved along a
    frictionless rod; the strands are mirror images) and the elastic_clasp's equilibrium:
    the material length between the guides is the clasp's l_A = 20 (measured 20.0022 on
    mesh 0.2, 20.0016 on 0.1: the two discretisations' O(h^2) difference plus the planar
    method's own error; tolerance 0.01 D), theta_A agrees within the turning of the
    tangent over one segment (the extreme contact point is read at node resolution here;
    measured 3.6 deg at mesh 0.2, 3.0 deg at 0.1) and the solution is planar (on mesh 0.1;
    on mesh 0.2 rod A leaves its plane by 0.065 D, a coarse-mesh artefact of the polyline
    contact, with K = 1 still to 3e-9)."""
    ref = clasp_conf1.values
    res = solve(_sliding(ref["h"], ("bending", "extensible"), mesh=0.1))
    v = res.values
    assert res.success, res.message
    assert v["tension_ratio"] == pytest.approx(1.0, abs=1e-6)
    assert v["length_A"] == pytest.approx(20.0, abs=0.01)
    node = math.degrees(0.1 * v["max_curvature_A"])
    # like with like: the sliding clasp reads theta at its extreme contact node; where A wraps
    # B's apex along an arc the elastic clasp reports the arc's end from the first integral
    # (stop 12) and keeps the extreme row's value as theta_A_extreme_row_deg
    extreme = ref.get("theta_A_extreme_row_deg", ref["theta_A_deg"])
    assert abs(v["theta_A_deg"] - extreme) <= node
    assert v["out_of_plane_A"] < 1e-6 and v["out_of_plane_B"] < 1e-6


def test_friction_raises_the_tension_and_pushes_rod_B_out_of_plane(clasp_conf1):
    """mu = 0.32, configuration 1 at t0 = 0.05: the solve's own checks pass (complementarity,
    saturated friction at maximal tension, nodal equilibrium, no overlap), K > 1, friction
    along A's tangent deflects rod B out of its plane, and the pressure along A is higher at
    lift-off than at touch-down."""
    res = solve(_sliding(clasp_conf1.values["h"], ("friction", "bending", "extensible")))
    v = res.values
    assert res.success, res.message
    assert v["tension_ratio"] > 1.2
    assert v["saturation_residual"] < 1e-5
    assert v["out_of_plane_B"] > 1e-5
    assert v["pressure_liftoff"] > v["pressure_touchdown"]


def _tail_offset(phi: float, t: float, bending: float) -> float:
    """Lateral distance from a free strand's end (tangent at ``phi`` from its load direction)
    to its straight asymptote: the homoclinic tail of the extensible rod under the dead
    load ``t`` (Hamiltonian ``B kappa^2/2 = t (1 - cos phi) + t^2 sin^2(phi)/2``, stretch
    ``1 + t cos phi``), ``int (1 + t cos phi) sin phi / kappa dphi`` by quadrature (the
    inextensible closed form is ``2 sqrt(B/t) sin(phi/2)``)."""
    def kappa(a: float) -> float:
        return math.sqrt(2 * (t * (1 - math.cos(a)) + t * t * math.sin(a) ** 2 / 2) / bending)
    small = math.sqrt(bending / (t + t * t))  # the integrand's limit at phi = 0
    return quad(lambda a: (1 + t * math.cos(a)) * math.sin(a) / kappa(a) if a > 0 else small,
                0.0, abs(phi))[0]


def test_rigid_straight_B_is_the_elastic_capstan():
    """Rod B rigid (stiffness_ratio_B = 1e4) and straight, rod A over vertical guides: the
    elastic_capstan's rod over a rigid cylinder of the same diameter (same bending,
    stretching, mu, t0; semi-infinite strands). Like with like: the capstan's strands end on
    straight asymptotes that are *not* tangent to the cylinder (the elastica's tails carry
    them out by B/(T R) ~ 0.65 D at T0 and 0.33 D at T1), so the guides are put on those
    asymptotes (w_A, x_A from the capstan's own solution and the tails' closed quadrature).
    With the guides at x = -+1 instead (w_A = 2: strands tangent to B), the strands tilt
    inwards over their 10 D, the wrap grows, and K was 2.1 % high (2.05848 on mesh 0.2,
    2.05739 on 0.1; the old strict xfail). Measured with the guides on the asymptotes:
    K = 2.011454 (mesh 0.2), 2.011445 (0.1) against 2.014220 / 2.015456 from two runs of the
    capstan (its two local maxima of the penalised NLP: threaded or single-threaded BLAS;
    its own two-mesh difference 5.5e-4): -0.14 % / -0.20 %, the mesh part 5e-6. Tolerance
    0.5 %: the original one, a few times the capstan's own run-to-run spread."""
    cap = solve(load_scene({"model": "elastic_capstan", "method": "max_tension",
                            "effects": ["bending", "extensible"],
                            "params": {"t0": 0.05, "wrap_deg": 180.0, "mu": 0.32}}))
    assert cap.success, cap.message
    a, v, bbar = cap.arrays, cap.values, 1.0 / 16.0
    low = a["y"][0] - _tail_offset(a["theta"][0], v["t0"], bbar)
    high = a["y"][-1] + _tail_offset(a["theta"][-1] - math.pi, v["t1"], bbar)
    res = solve(_sliding(10.217, ("friction", "bending", "extensible"),
                         stiffness_ratio_B=1e4, w_A=high - low, x_A=(high + low) / 2))
    assert res.success, res.message
    assert res.values["tension_ratio"] == pytest.approx(v["tension_ratio"], rel=5e-3)


def test_K_falls_from_t0_001_to_002_on_the_point_contact_branch():
    """Issue 14's dip (configuration 1, mu = 0.32): K falls from t0 = 0.01 to 0.02, and it
    is the model's physics, not the mesh or another maximum (the investigation of task
    slidet0, measured on 2 shared cores):

    * K(0.01), K(0.02) = 1.92650, 1.85717 (mesh 0.4), 1.87432, 1.84996 (0.2), 1.89009,
      1.86048 (0.1): the fall is 0.069 / 0.024 / 0.030, on mesh 0.1 twice the change of
      K(0.01) from mesh 0.2 to 0.1 (0.016); the two-mesh check (0.1 against 0.2) passes at
      both loads (0.84 %, 0.57 % < 2 %).
    * t0 = 0.02 cold and continued from 0.01 give the same K to 7e-9, t0 = 0.01 cold and
      continued from 0.02 to 8e-9: one maximum.
    * Both loads are on the point-contact branch: A's contact rows span 0.05 D on mesh 0.1
      (half a segment; theta_A = 177.8 / 177.1 deg); rod B's sag grows (0.715 -> 1.064 D).
    * The oracle shows the same fall on that branch: the elastic_capstan (rigid cylinder,
      semi-infinite extensible strands, 180 deg) gives 1.8607 / 1.8454 (its inextensible
      point branch is constant, 1.87677: the stretch makes K fall ~0.85 t0 relatively);
      the fixed pulleys (w_A = 2) tilt the strands inwards by 11.5 + 7.6 deg at mid-height
      at 0.01 and 7.6 + 4.9 deg at 0.02 (the tails' width ~ sqrt(Bbar/t0) shrinks), so the
      global wrap shrinks with the load too.

    Asserted here on mesh 0.2 (K differs from mesh 0.1 by < 0.9 %): both solves checked,
    the fall larger than 0.01 (measured 0.024), a point contact at both loads (rows within
    two segments of A), B's sag growing."""
    from claspopt.sliding_clasp.max_tension import curve

    res = curve(_sliding(10.217, ("friction", "bending", "extensible")), [0.01, 0.02])
    assert all(r.success for r in res), [r.message for r in res]
    k1, k2 = (r.values["tension_ratio"] for r in res)
    assert k1 - k2 > 0.01, (k1, k2)
    for r in res:
        extent = r.values["contact_end_A"] - r.values["contact_start_A"]
        assert extent <= 2 * MESH + 1e-9, extent
    sag = [float(abs(r.arrays["r_B"][:, 2]).max()) for r in res]
    assert sag[1] > sag[0], sag
