"""Scene specification of the ``rod_on_cylinder`` model (SI Sec. 4.C)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..spec import ModelSpec, Param, SceneError

if TYPE_CHECKING:
    from ..scene import Scene

__all__ = ["ROD_ON_CYLINDER"]

_TOL = Param("tol", float, 1e-12, doc="IPOPT tolerance", low=1e-14, high=1e-3)
_MAX_ITER = Param("max_iter", int, 500, doc="IPOPT iterations per solve", low=1, high=100000)
_STEPS = Param("continuation_steps", int, 12,
               doc="load steps of the warm-started continuation from f_z = start_f_z down "
                   "to the scene's load (0: cold start at the scene's load)",
               low=0, high=10000)
_START = Param("start_f_z", float, 0.2,
               doc="load at which the continuation starts from the string guess",
               low=0.0, low_open=True)


def _check(scene: Scene) -> None:
    p = scene.params
    given = [k for k in ("f_z", "c_z") if p[k] is not None]
    if len(given) != 1:
        raise SceneError(
            "params: give exactly one load, either 'f_z' (vertical clamp force F_z/EA) or "
            f"'c_z' (cylinder height / D); got {given or 'neither'}")
    if p["f_z"] is not None and p["f_z"] <= 0.0:
        raise SceneError(f"params: f_z = {p['f_z']!r} is not allowed; expected a number > 0 "
                         "(the clamps pull the rod onto the cylinder)")
    if p["width"] >= p["length"] and "extensible" not in scene.effects:
        raise SceneError(
            f"params: width = {p['width']!r} >= length = {p['length']!r} with an "
            "inextensible rod: geometric lock. An inextensible rod whose clamps are as far "
            "apart as its length can only be straight along the chord, so it cannot bend "
            "over the cylinder and carries no load in the model of SI Sec. 4.C; add the "
            "effect 'extensible' (axial strain n3/EA) or make width < length")


ROD_ON_CYLINDER = ModelSpec(
    name="rod_on_cylinder",
    doc="planar Kirchhoff rod clamped at both ends, wrapped on a rigid cylinder "
        "(lengths in D, forces in EA, bending modulus 1/16)",
    params=(
        Param("length", float, doc="rod length l = L/D", low=0.0, high=1e4, low_open=True),
        Param("width", float, doc="distance of the clamped ends w = W/D", low=1.0, high=1e4),
        Param("f_z", float, None,
              doc="vertical force of each clamp F_z/EA (give f_z or c_z)", high=1e3),
        Param("c_z", float, None,
              doc="height of the cylinder axis above the clamps / D (give f_z or c_z)",
              low=-1e4, high=1e4),
        Param("clamp_angle_deg", float, 90.0,
              doc="tangent angle of the clamped end from the y axis (90: vertical "
                  "clamps of SI eq:BC_theta_free; 0: along the chord)",
              low=0.0, high=90.0),
        Param("n_points", int, 401, doc="samples of the half rod in the output arrays",
              low=11, high=100000),
    ),
    effects=("bending", "extensible"),
    required_effects=("bending",),
    methods={
        "collocation": "claspopt.rod.collocation:solve",
        "complementarity": "claspopt.rod.complementarity:solve",
        "shooting": "claspopt.rod.shooting:solve",
    },
    default_method="collocation",
    options={
        "collocation": (
            Param("n_intervals", int, 40, doc="collocation intervals on the free part",
                  low=2, high=100000),
            Param("degree", int, 4, doc="collocation degree d (order 2d in phi)",
                  low=1, high=9),
            Param("scheme", str, "legendre", doc="collocation points",
                  choices=("legendre", "radau")),
            _TOL, _MAX_ITER, _STEPS, _START,
        ),
        "complementarity": (
            Param("n_intervals", int, 400, doc="intervals on the half rod",
                  low=4, high=100000),
            Param("degree", int, 2, doc="collocation degree d", low=1, high=9),
            Param("gap_tol", float, 1e-6,
                  doc="a node with a positive contact force is in contact if its gap "
                      "to the cylinder is below gap_tol",
                  low=0.0),
            _TOL, _MAX_ITER, _STEPS, _START,
        ),
        "shooting": (
            Param("tol", float, 1e-10, doc="solve_bvp residual tolerance",
                  low=1e-13, high=1e-2),
            Param("max_nodes", int, 100000, doc="solve_bvp node limit", low=10,
                  high=10000000),
            _STEPS, _START,
        ),
    },
    check=_check,
    claims="claspopt.rod.claims",
    benches=("claspopt.rod.bench",),
)

