"""The maximal-tension OCP, which is not told about saturation or Dirac deltas, against the
shooting of the saturated IVP (SI Sec. 4.F) and the reduced closed forms.

Tolerances follow from the discretisation: Gauss-Legendre collocation of degree d = 3 (the
default) has order 2d = 6 at the mesh nodes (T(L)), Radau IIA 2d - 1 = 5, for the
piecewise-analytic coefficients of the tau-parametrisation (mesh nodes on the apex); the stage
values (profiles, P(0+) extrapolated from the first interval) have the stage order d = 3.
"""

from __future__ import annotations

import numpy as np
import pytest

from claspopt import solve
from claspopt.capstan.ocp import _build
from claspopt.capstan.shooting import _shooter

FULL = ("friction", "groove", "finite_radius")


def scene(method: str = "ocp", effects=FULL, options=None, **params) -> dict:
    """A scene; the OCP's two-mesh self-check is off (these tests compare every mesh with the
    shooting instead; the test_self_check_* tests below test the check itself)."""
    prm = {"theta_A_deg": 46.5, "theta_B_deg": 27.0, "mu": 0.32, "alpha": 0.5, **params}
    opts = {"mesh_check": False, **(options or {})} if method == "ocp" else (options or {})
    return {"model": "capstan", "method": method, "effects": list(effects), "params": prm,
            "options": {method: opts}}


def order(e_coarse: float, e_fine: float) -> float:
    return float(np.log2(e_coarse / e_fine))


@pytest.fixture(scope="module")
def paper() -> dict:
    ref = solve(scene("shooting"))
    runs = {N: solve(scene(options={"intervals": N})) for N in (16, 32)}
    return {"ref": ref, **runs}


def test_tension_liftoff_converges_at_order_2d(paper: dict) -> None:
    ref = paper["ref"].tension_liftoff
    e16 = abs(paper[16].tension_liftoff / ref - 1)
    e32 = abs(paper[32].tension_liftoff / ref - 1)
    assert e32 <= 1e-6
    assert 4.5 <= order(e16, e32) <= 7.0  # expected 2d = 6


def test_radau_converges_at_order_2d_minus_1() -> None:
    ref = solve(scene("shooting")).tension_liftoff
    e = [abs(solve(scene(options={"intervals": N, "scheme": "radau"})).tension_liftoff / ref - 1)
         for N in (16, 32)]
    assert e[1] <= 1e-6
    assert 4.0 <= order(*e) <= 6.0  # expected 2d - 1 = 5


def test_touchdown_pressure_vanishes_without_being_imposed(paper: dict) -> None:
    p16, p32 = paper[16].pressure_touchdown, paper[32].pressure_touchdown
    assert abs(p32) < 5e-3  # against P(0+) = kappa(0) T0 = 1 of the alpha -> 0 model
    assert order(abs(p16), abs(p32)) >= 2.0  # -> 0 at about the stage order d = 3


def test_no_interior_or_touchdown_delta_but_a_liftoff_delta(paper: dict) -> None:
    ref = paper["ref"]
    errs = []
    for N in (16, 32):
        r = paper[N]
        assert r.max_interior_impulse < 1e-8
        assert r.touchdown_delta_weight < 1e-8
        # the OCP's weight w_N against the independent shooting's alpha D S(L-) (not against
        # the OCP's own S(L-), which the jump constraint makes equal by construction)
        errs.append(abs(r.liftoff_delta_weight / ref.liftoff_delta_weight - 1))
    assert errs[1] <= 1e-5
    assert errs[1] < errs[0]
    assert paper[32].liftoff_delta_weight > 0.2


def test_friction_saturates_and_complementarity_holds(paper: dict) -> None:
    r = paper[32]
    assert r.max_friction_reserve < 1e-7
    assert r.complementarity_residual < 1e-8
    assert np.all(r.pressure >= 0.0)  # bound_relax_factor = 0: bounds honoured exactly


def test_profiles_match_shooting_at_stage_order(paper: dict) -> None:
    sh = _shooter(float(np.radians(46.5)), float(np.radians(27.0)), tuple(sorted(FULL)),
                  1e-13, 64)
    out = sh.run(0.32, 0.5)
    errs = {}
    for N in (16, 32):
        r = paper[N]
        T, S = sh.interpolate(out, r.tau)
        errs[N] = (np.max(np.abs(T - r.tension)), np.max(np.abs(S - r.shear)),
                   np.max(np.abs(S / 0.32 - r.pressure)))
    for i in range(3):
        assert errs[32][i] < 1e-4
        assert order(errs[16][i], errs[32][i]) >= 2.7


def test_reverse_sliding_is_the_mirror(paper: dict) -> None:
    """Reversed: T(L) = T0 given, max T(0), sigma _|_ mu P + S. On the mirror-symmetric mesh
    with the symmetric Gauss points this discrete problem is the mirror image of the forward
    one, so the solutions agree to the IPOPT tolerance, not only to discretisation error."""
    r = solve(scene(options={"intervals": 32, "reverse": True}))
    f = paper[32]
    np.testing.assert_allclose(r.s[::-1], f.contact_length - f.s, atol=1e-13)
    np.testing.assert_allclose(r.tension[::-1], f.tension, atol=1e-8)
    np.testing.assert_allclose(r.shear[::-1], -f.shear, atol=1e-8)
    np.testing.assert_allclose(r.pressure[::-1], f.pressure, atol=1e-8)
    np.testing.assert_allclose(r.impulse[::-1], f.impulse, atol=1e-8)
    for key in ("tension_liftoff", "shear_liftoff", "liftoff_delta_weight",
                "pressure_touchdown"):
        assert r.values[key] == pytest.approx(f.values[key], rel=1e-7, abs=1e-9)
    assert r.impulse[0] == pytest.approx(r.liftoff_delta_weight)  # the delta sits at s = 0
    assert r.tension[0] > r.tension[-1]  # tension grows towards s = 0


def test_reduced_models_against_closed_forms() -> None:
    g = solve(scene(effects=("friction", "groove"), options={"intervals": 32}))
    c = solve(scene(effects=("friction",), options={"intervals": 32}))
    assert g.tension_liftoff == pytest.approx(g.tension_ratio_alpha0, rel=1e-7)
    assert c.tension_liftoff == pytest.approx(c.tension_ratio_classic, rel=1e-7)
    assert solve(scene(effects=(), options={"intervals": 8})).tension_liftoff == \
        pytest.approx(1.0, rel=1e-12)


def test_dropping_finite_radius_equals_alpha_to_zero() -> None:
    """Same T(L) whether the reduced model is reached by dropping finite_radius or alpha->0:
    the OCP's gap T_reduced - T(alpha) is the shooting's gap (to the 1e-6 accuracy of both
    OCPs) and shrinks like alpha (SI: alpha is a regular perturbation of T)."""
    red = solve(scene(effects=("friction", "groove"), options={"intervals": 32}))
    gaps = []
    for a in (1e-2, 1e-3):
        ocp = solve(scene(alpha=a, options={"intervals": 32, "grading": 3.0}))
        ref = solve(scene("shooting", alpha=a))
        gap_ocp = red.tension_liftoff - ocp.tension_liftoff
        gap_ref = ref.tension_ratio_alpha0 - ref.tension_liftoff
        assert gap_ocp == pytest.approx(gap_ref, abs=5e-6 * ref.tension_liftoff)
        gaps.append(gap_ocp)
    assert gaps[0] / gaps[1] == pytest.approx(10.0, rel=0.05)


def test_warm_started_resolves_with_new_parameters() -> None:
    ocp = _build(float(np.radians(46.5)), float(np.radians(27.0)), tuple(sorted(FULL)), 32, 3,
                 "legendre", 1.0, 1.0, 1, 1e-10)
    ocp.solve(0.32, 0.5)
    for mu, alpha in ((0.4, 0.3), (0.25, 0.7)):
        sol, st = ocp.solve(mu, alpha, warm=True)
        values, _ = ocp.unpack(sol, mu, alpha, 1.0, 1.0)
        ref = solve(scene("shooting", mu=mu, alpha=alpha)).tension_liftoff
        assert st["success"]
        assert values["tension_liftoff"] == pytest.approx(ref, rel=1e-6)


def test_scholtes_homotopy_agrees_with_penalty(paper: dict) -> None:
    r = solve(scene(options={"intervals": 16, "mpcc": "scholtes"}))
    assert r.tension_liftoff == pytest.approx(paper[16].tension_liftoff, rel=1e-9)
    assert r.complementarity_residual <= 1e-10 * (1 + 1e-6)
    # a warm re-solve of a built problem solves only the last step; a cold one all of them
    again = solve(scene(options={"intervals": 16, "mpcc": "scholtes"}))
    assert again.stats["solves"] == 1
    ocp = _build(float(np.radians(46.5)), float(np.radians(27.0)), tuple(sorted(FULL)), 16, 3,
                 "legendre", 1.0, 1.0, 1, 1e-10, 1e-9, 0.0)
    steps = ((1e20, 0.0), (1e-4, 0.0), (1e-7, 0.0), (1e-10, 0.0))
    sol, st = ocp.solve(0.32, 0.5, steps=steps, warm=False)
    assert st["solves"] == 4  # relaxed LP, then eps = 1e-4, 1e-7, 1e-10
    assert ocp.unpack(sol, 0.32, 0.5, 1.0, 1.0)[0]["tension_liftoff"] == pytest.approx(
        r.tension_liftoff, rel=1e-9)


@pytest.mark.parametrize("params,options,rtol", [
    (dict(alpha=0.99), {}, 1e-6),
    (dict(mu=0.01), {}, 1e-6),
    (dict(mu=2.0), {}, 1e-6),
    (dict(theta_B_deg=2.0), {"apex_grading": 2.0}, 1e-6),
    (dict(alpha=0.01), {"intervals": 64, "grading": 3.0}, 1e-6),
])
def test_hard_cases(params: dict, options: dict, rtol: float) -> None:
    r = solve(scene(options={"intervals": 32, **options}, **params))
    ref = solve(scene("shooting", **params))
    assert r.tension_liftoff == pytest.approx(ref.tension_liftoff, rel=rtol)
    assert r.max_interior_impulse < 1e-7
    assert r.liftoff_delta_weight == pytest.approx(ref.liftoff_delta_weight, rel=1e-4)


@pytest.mark.parametrize("params,options", [
    (dict(mu=0.01), {"intervals": 32, "grading": 3.0}),
    (dict(alpha=0.01), {"intervals": 32, "grading": 3.0}),
])
def test_graded_mesh_resolves_the_touchdown_layer(params: dict, options: dict) -> None:
    """The layer of width ~mu alpha D: with grading the OCP's P(0+) -> 0 is recovered."""
    r = solve(scene(options=options, **params))
    assert abs(r.pressure_touchdown) < 1e-3
    assert r.touchdown_delta_weight < 1e-8


# ------------------------------------------------------------------ issue 10 regressions
@pytest.mark.parametrize("alpha", [1e-3, 1e-2, 0.9])
def test_default_mesh_resolves_the_touchdown_layer(alpha: float) -> None:
    """Default options: P(0+) -> 0 (was 0.95 T0/D at alpha = 1e-3, 0.59 at 1e-2), T(L) and
    the lift-off weight against the shooting, and the self-checks pass."""
    r = solve(scene(alpha=alpha, options={"mesh_check": True}))
    ref = solve(scene("shooting", alpha=alpha))
    assert r.success, r.message
    assert abs(r.pressure_touchdown) < 1e-3  # against kappa(0) T0 = 1 of the unresolved layer
    assert r.tension_liftoff == pytest.approx(ref.tension_liftoff, rel=1e-6)
    assert r.liftoff_delta_weight == pytest.approx(ref.liftoff_delta_weight, rel=1e-5)
    fine = solve(scene(alpha=alpha, options={"intervals": 80}))
    assert abs(fine.pressure_touchdown) < 0.5 * abs(r.pressure_touchdown)  # converges to 0


@pytest.mark.parametrize("intervals", [64, pytest.param(160, marks=pytest.mark.slow)])
def test_liftoff_delta_stays_on_the_end_node_under_strong_grading(intervals: int) -> None:
    """grading = 4 once smeared the delta over tiny lift-off intervals (pressure_liftoff
    6.19 / 15,847 instead of 1.5645, weight off by 26 %) and reported success."""
    r = solve(scene(options={"intervals": intervals, "grading": 4.0, "mesh_check": True}))
    ref = solve(scene("shooting"))
    assert r.success, r.message
    assert r.pressure_liftoff == pytest.approx(ref.pressure_liftoff, rel=1e-5)
    assert r.liftoff_delta_weight == pytest.approx(ref.liftoff_delta_weight, rel=1e-5)
    assert r.max_interior_impulse < 1e-8
    assert r.complementarity_residual < 1e-8


def test_self_check_fails_an_unresolved_mesh() -> None:
    """theta_B = 5 deg on 8 intervals: T(L) is wrong by more than 1e-5, and the two-mesh
    check says so instead of reporting success."""
    opts = {"intervals": 8, "mesh_check": True}
    r = solve(scene(theta_B_deg=5.0, options=opts), throw=False)
    ref = solve(scene("shooting", theta_B_deg=5.0))
    assert abs(r.tension_liftoff / ref.tension_liftoff - 1) > 1e-5  # the answer is wrong ...
    assert not r.success  # ... and says so
    assert r.status == "mesh_not_converged"
    assert "raise intervals" in r.message


def test_self_check_verdicts_name_the_failed_check() -> None:
    from claspopt.capstan.ocp import CHECK_TOL, _verdict

    ok = {k: 0.1 * v for k, v in CHECK_TOL.items()}
    assert _verdict(ok)[0] == "success"
    for key, status in (("complementarity", "complementarity_violated"),
                        ("friction_reserve", "friction_reserve_violated"),
                        ("multiplier_sign", "multiplier_sign"),
                        ("mesh_weight", "mesh_not_converged")):
        st, msg = _verdict({**ok, key: 10 * CHECK_TOL[key]})
        assert st == status and "check failed" in msg
    assert _verdict({**ok, "mesh_tension": float("nan")})[0] == "mesh_not_converged"
