"""Scene specification of the ``elastic_capstan`` model (issue 14, section 1)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..spec import ModelSpec, Param, SceneError

if TYPE_CHECKING:
    from ..scene import Scene

__all__ = ["ELASTIC_CAPSTAN"]


def _check(scene: Scene) -> None:
    p = scene.params
    if (p["length"] is None) != (p["t1"] is None):
        raise SceneError(
            f"params: length = {p['length']!r}, t1 = {p['t1']!r} is not allowed; give both "
            "(a finite rod in equilibrium under the prescribed loads t0 and t1) or neither "
            "(semi-infinite strands, t1 maximal)")
    if scene.method == "saturated":
        if "extensible" in scene.effects:
            raise SceneError(
                f"effects: {list(scene.effects)!r} is not allowed with method 'saturated' "
                "(its closed-form arc assumes an inextensible rod); use method "
                "'max_tension' or effects = ['bending']")
        if p["length"] is not None:
            raise SceneError(
                f"params: length = {p['length']!r} is not allowed with method 'saturated' "
                "(it solves the semi-infinite strands only); leave length and t1 out")
    if scene.method == "max_tension":
        window = scene.method_options("max_tension")["window_deg"]
        if p["wrap_deg"] + 2 * window >= 360.0:
            raise SceneError(
                f"options.max_tension: window_deg = {window!r} is not allowed with wrap_deg "
                f"= {p['wrap_deg']!r}; expected wrap_deg + 2 window_deg < 360 (the window's "
                "ends are pinned at polar angles that must not overlap)")


_TOL = Param("tol", float, 1e-10, doc="IPOPT tolerance", low=1e-14, high=1e-3)

ELASTIC_CAPSTAN = ModelSpec(
    name="elastic_capstan",
    doc="planar Kirchhoff rod over a rigid cylinder with Coulomb friction, dead loads T0 and "
        "T1 in fixed directions (lengths in D, forces in EA)",
    params=(
        Param("t0", float, 0.05, doc="low tension T0/EA (dead load at the touch-down end)",
              low=0.0, high=10.0, low_open=True),
        Param("wrap_deg", float, 180.0,
              doc="angle (degrees) from the low end's load direction e0 to the high end's "
                  "e1, counter-clockwise around the cylinder (180: parallel strands leaving "
                  "on the same side)", low=0.0, high=300.0, low_open=True),
        Param("mu", float, 0.32, doc="Amontons-Coulomb friction coefficient", low=0.0,
              high=5.0),
        Param("bending_ratio", float, 1.0 / 16.0, doc="bending modulus EI/(EA D^2)",
              low=1e-12, high=1e3),
        Param("contact_radius", float, 1.0,
              doc="least distance of the centreline from the cylinder axis / D (1: rod and "
                  "cylinder both of diameter D)", low=1e-3, high=1e3),
        Param("length", float, None,
              doc="finite rod length / D (with t1): equilibrium under prescribed t0, t1; "
                  "not given: semi-infinite strands", low=0.0, high=1e4, low_open=True),
        Param("t1", float, None, doc="prescribed high tension T1/EA (with length)",
              low=0.0, high=1e3, low_open=True),
    ),
    effects=("bending", "extensible"),
    required_effects=("bending",),
    methods={
        "max_tension": "claspopt.elastic_capstan.ocp:solve",
        "saturated": "claspopt.elastic_capstan.saturated:solve",
    },
    default_method="max_tension",
    options={
        "max_tension": (
            Param("n_intervals", int, 32, doc="uniform collocation intervals of the window "
                  "(a contact force may act at every interior mesh node)", low=8,
                  high=100000),
            Param("degree", int, 3, doc="Gauss-Legendre collocation degree", low=1, high=9),
            Param("window_deg", float, 45.0,
                  doc="the window reaches this far (polar angle, degrees) beyond the "
                      "string's touch-down and lift-off; the rest are exact elastica tails",
                  low=5.0, high=85.0),
            Param("penalty", float, 1000.0,
                  doc="weight rho of the exact complementarity penalty rho sum w_k gap_k/T0 "
                      "(raised x10, at most 3 times, while complementarity is violated)",
                  low=0.0, low_open=True),
            Param("line_pressure", bool, True,
                  doc="a line pressure (and its friction) at the collocation points besides "
                      "the point forces at the nodes, with non-penetration there too (false: "
                      "point forces only, faster, the rod sags between the nodes and K errs "
                      "by ~1e-3 at 64 intervals); switched off where the contact is points"),
            Param("gap_tol", float, 1e-7, doc="a node is in contact if its gap is below this",
                  low=0.0),
            Param("mesh_check", bool, True,
                  doc="re-solve on n_intervals/2 and fail with mesh_not_converged if K "
                      "differs by more than mesh_rtol"),
            Param("mesh_rtol", float, 0.02, doc="relative tolerance of the two-mesh check "
                  "of K", low=0.0, low_open=True),
            _TOL,
            Param("max_iter", int, 3000, doc="IPOPT iterations per solve", low=1,
                  high=100000),
        ),
        "saturated": (
            Param("xtol", float, 1e-14, doc="root-finder tolerance", low=1e-16, high=1e-3),
        ),
    },
    check=_check,
    benches=("claspopt.elastic_capstan.bench",),
)
