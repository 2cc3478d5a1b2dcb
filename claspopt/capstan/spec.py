"""Scene specification of the ``capstan`` model (SI Sec. 4.E-4.F)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..spec import (
    SCALE_MAX,
    SCALE_MIN,
    ModelSpec,
    Param,
    SceneError,
    check_opening_angles,
)

if TYPE_CHECKING:
    from ..scene import Scene

__all__ = ["CAPSTAN"]

_REVERSE = Param("reverse", bool, False,
                 doc="slide the other way: touch-down at s = L, lift-off at s = 0")


def _check(scene: Scene) -> None:
    check_opening_angles(scene.params, ("theta_A_deg", "theta_B_deg"))
    eff = set(scene.effects)
    for e in ("groove", "finite_radius"):
        if e in eff and "friction" not in eff:
            raise SceneError(
                f"effects: {e!r} requires 'friction' (without friction the shear S vanishes "
                f"and {e!r} adds no term); got {list(scene.effects)!r}")
    if scene.method == "ocp":
        n = scene.method_options("ocp")["intervals"]
        if n % 4:
            raise SceneError(f"options.ocp: intervals = {n} is not allowed; expected a "
                             "multiple of 4 (one mesh per quarter of the contact)")


CAPSTAN = ModelSpec(
    name="capstan",
    doc="flexible tube (radius alpha*D) of maximal tension growth on the rigid clasp tube B",
    params=(
        Param("theta_A_deg", float, doc="opening angle of the flexible tube A, degrees",
              low=0.0, high=180.0, low_open=True, high_open=True),
        Param("theta_B_deg", float, doc="opening angle of the rigid tube B, degrees",
              low=0.0, high=180.0, low_open=True, high_open=True),
        Param("alpha", float, 0.5, doc="R_A / D, radius ratio of the flexible tube",
              low=0.0, high=1.0, low_open=True, high_open=True),
        Param("mu", float, doc="friction coefficient (at most 100: the tension ratio "
                               "exp(mu phi) must stay finite)", low=0.0, high=100.0,
              low_open=True),
        Param("diameter", float, 1.0, doc="D = R_A + R_B", low=SCALE_MIN, high=SCALE_MAX),
        Param("tension_touchdown", float, 1.0, doc="T(0), the applied load", low=SCALE_MIN,
              high=SCALE_MAX),
    ),
    effects=("friction", "groove", "finite_radius"),
    methods={
        "shooting": "claspopt.capstan.shooting:solve",
        "ocp": "claspopt.capstan.ocp:solve",
    },
    default_method="shooting",
    options={
        "shooting": (
            Param("rtol", float, 1e-13,
                  doc="target relative size of the trailing Chebyshev coefficients",
                  low=1e-15, high=1e-3),
            Param("max_pieces", int, 64,
                  doc="most Chebyshev pieces (degree <= 64 each) per quarter of the contact",
                  low=1, high=4096),
            _REVERSE,
        ),
        "ocp": (
            Param("intervals", int, 40, doc="collocation intervals (multiple of 4)",
                  low=4, high=20000),
            Param("degree", int, 3, doc="collocation degree", low=1, high=9),
            Param("scheme", str, "legendre",
                  doc="collocation points: Gauss-'legendre' (order 2d, no point at the "
                      "lift-off, symmetric) or right-'radau' (order 2d-1)",
                  choices=("legendre", "radau")),
            Param("grading", float, 1.0,
                  doc="power-law node clustering at touch-down (1 = none); the lift-off end "
                      "is never graded (no layer there; tiny intervals would smear the delta)",
                  low=1.0, high=8.0),
            Param("layer", float, 0.5,
                  doc="first interval at touch-down as a fraction of the layer width "
                      "mu alpha D at 40 intervals (~1/intervals), geometric nodes (ratio 2) "
                      "up to the base mesh; 0 = no layer mesh", low=0.0, high=100.0),
            Param("apex_grading", float, 1.0,
                  doc="power-law node clustering at the apex (1 = none)",
                  low=1.0, high=8.0),
            Param("mpcc", str, "penalty",
                  doc="MPCC strategy: exact l1 'penalty' or 'scholtes' relaxation homotopy",
                  choices=("penalty", "scholtes")),
            Param("mpcc_rho", float, 1.0, doc="penalty weight of sigma*(mu P - S)",
                  low=0.0, low_open=True),
            Param("slip_reward", float, 1e-6,
                  doc="weight delta of the slip-rate selection delta*int(1 - sigma)",
                  low=0.0),
            Param("mpcc_eps0", float, 1e-4,
                  doc="first Scholtes relaxation sigma*(mu P - S) <= eps", low=0.0),
            Param("mpcc_factor", float, 1e-3, doc="eps reduction per homotopy step",
                  low=0.0, high=1.0, low_open=True, high_open=True),
            Param("mpcc_eps_min", float, 1e-10, doc="last relaxation of the homotopy",
                  low=0.0),
            Param("mesh_check", bool, True,
                  doc="two-mesh check: re-solve on intervals/2 (about half the cost) and "
                      "fail with MESH_NOT_CONVERGED if T(L), the lift-off weight or P(0+) "
                      "differ by more than the tolerances of ocp.CHECK_TOL"),
            Param("tol", float, 1e-10, doc="IPOPT tolerance", low=1e-14, high=1e-2),
            Param("warm_mu_init", float, 1e-9,
                  doc="IPOPT mu_init of warm-started re-solves of a built problem",
                  low=1e-14, high=1.0),
            _REVERSE,
        ),
    },
    check=_check,
    claims="claspopt.capstan.claims",
    # cost_growth (claspopt.bench_growth) covers every model; it is registered here, once
    benches=("claspopt.capstan.bench", "claspopt.bench_growth"),
)

