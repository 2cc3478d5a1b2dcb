"""Scene specification of the ``elastic_clasp`` model, and the outputs every method returns.

Outputs (``Result.values``), the contract both methods (``nlp``, ``bvp``) keep:

* ``theta_A_deg``, ``theta_B_deg``: local opening angles, 180 deg minus the turning of the
  centreline tangent between touch-down and lift-off, read at the extreme contact points;
* ``theta_A_eps01_deg``, ``theta_A_eps02_deg``, ``theta_A_eps05_deg`` (and ``_B_``): the same
  angle read where the surface gap first exceeds 0.01, 0.02, 0.05 D going out from the apex;
* ``theta_A_overlap_deg``, ``theta_B_overlap_deg``: read at the overlap edge (effect
  ``compliant_contact`` only);
* ``f_z`` and ``h``: the given load and the computed wall distance, or the reverse;
* ``contact_halflength_A``, ``contact_halflength_B``: arc length from the apex to the extreme
  contact point; ``tip_gap``: surface gap between the two apices;
* ``max_curvature_A``, ``max_curvature_B`` (kappa D), ``max_strain``, ``max_shear``;
* ``max_line_pressure_A``, ``max_line_pressure_B`` (distributed contact) and the point forces
  ``contact_force_apex_A``, ``contact_force_apex_B``: the resultant (vertical by the symmetry,
  per EA of rod A) of all contact forces acting at that rod's apex point (the jump of its
  shear force there), 0 when the apex is lifted off;
* ``energy`` (elastic energy of the whole clasp), ``contact_type`` (a string), and
  ``ideal_clasp_distance`` (distance in the (s_A, s_B) plane from the contact set to the ideal
  clasp's diamond at the same opening angles).

Arrays: ``s_A``, ``x_A``, ``z_A``, ``s_B``, ``y_B``, ``z_B`` (half-rod centrelines from the
apex), ``gap_A``, ``gap_B`` (surface gap along each rod), ``contact_s_A``, ``contact_s_B``,
``contact_force`` (contact pairs of the half-rods and their forces), and, for distributed
contact, ``line_pressure_A``, ``line_pressure_B``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from ..spec import ModelSpec, Param, SceneError
from . import SOLID_BENDING_RATIO

if TYPE_CHECKING:
    from ..scene import Scene

__all__ = ["ELASTIC_CLASP", "clamp_angles", "inextensible_reach"]

_STEPS = Param("continuation_steps", int, 12,
               doc="load steps of the warm-started continuation up to the scene's load "
                   "(0: cold start at the scene's load)", low=0, high=10000)
_TOL = Param("tol", float, 1e-9, doc="solver tolerance", low=1e-14, high=1e-3)

#: options of method ``nlp`` (owned by claspopt/elastic/nlp*.py)
_NLP_OPTIONS = (
    Param("mesh", float, 0.05, doc="segment length of the half-rods near the contact / D",
          low=1e-4, high=1.0),
    _TOL,
    Param("max_iter", int, 3000, doc="IPOPT iterations per solve", low=1, high=100000),
    _STEPS,
    Param("theta_tol_deg", float, 0.1,
          doc="largest change of theta_A, theta_B on the halved mesh (else the status is "
              "mesh_not_converged)", low=0.0, low_open=True, high=180.0),
    Param("check_mesh", bool, True,
          doc="re-solve on the halved mesh and report theta_mesh_error_deg", ),
    Param("branch_check", bool, True,
          doc="solve a load-controlled scene again from a second cold start (f_z = 0.02 "
              "continued to the load) and keep the lower potential (branch_potential_gap)"),
)

#: options of method ``bvp`` (owned by claspopt/elastic/bvp.py)
_BVP_OPTIONS = (
    Param("tol", float, 1e-6,
          doc="solve_bvp residual tolerance (relative residual of its C1 interpolant; the "
              "outputs are far more accurate, and the surface-gap check uses it)",
          low=1e-13, high=1e-2),
    Param("max_nodes", int, 100000, doc="solve_bvp node limit", low=10, high=10000000),
    _STEPS,
)


#: options of method ``nlp_3d`` (owned by claspopt/elastic/nlp3d*.py)
_NLP3D_OPTIONS = (
    Param("mesh", float, 0.05, doc="segment length of the rods near the contact / D (the "
          "planar start is solved on the same mesh)", low=1e-3, high=1.0),
    _TOL,
    Param("max_iter", int, 3000, doc="IPOPT iterations per solve", low=1, high=100000),
    Param("perturbation", float, 0.2,
          doc="size (D) of the asymmetric out-of-plane perturbation of the planar start",
          low=0.0, high=0.5),
    Param("seed", int, 1, doc="seed of the random part of the perturbation", low=0,
          high=2 ** 31 - 1),
)


def clamp_angles(params: dict) -> tuple[float, float]:
    """The clamp tangent angles (degrees from the wall) of rods A and B: the scene's values,
    or 90 (vertical clamps) for a rod longer than its clamp distance and 0 (along the chord)
    for a rod as long as its clamp distance (straight at rest)."""
    out = []
    for rod in ("A", "B"):
        given = params[f"clamp_angle_{rod}_deg"]
        if given is not None:
            out.append(float(given))
        else:
            out.append(0.0 if params[f"l_{rod}"] == params[f"w_{rod}"] else 90.0)
    return out[0], out[1]


def inextensible_reach(params: dict) -> float:
    """An upper bound of the wall distance ``h`` inextensible rods can reach: each half-rod
    straight from its clamp to a common point, minus the centreline distance D (the true lock,
    with bending and wrapping, is lower; the solver reports it as infeasible)."""
    a = math.sqrt(max(params["l_A"] ** 2 - params["w_A"] ** 2, 0.0)) / 2.0
    b = math.sqrt(max(params["l_B"] ** 2 - params["w_B"] ** 2, 0.0)) / 2.0
    return a + b - 1.0


def _check(scene: Scene) -> None:
    p, fx = scene.params, scene.effects
    given = [k for k in ("f_z", "h") if p[k] is not None]
    if len(given) != 1:
        raise SceneError(
            "params: give exactly one load, either 'f_z' (force per clamp F_z/EA) or 'h' "
            f"(wall distance H/D); got {given or 'neither'}")
    if p["f_z"] is not None and p["f_z"] <= 0.0:
        raise SceneError(f"params: f_z = {p['f_z']!r} is not allowed; expected a number > 0 "
                         "(the walls pull the interlocked rods together)")
    for rod in ("A", "B"):
        if p[f"w_{rod}"] > p[f"l_{rod}"]:
            raise SceneError(
                f"params: w_{rod} = {p[f'w_{rod}']!r} > l_{rod} = {p[f'l_{rod}']!r}: rod {rod} "
                "is shorter than the distance of its clamps; expected w <= l")
    for needs in ("neo_hookean", "thinning"):
        if needs in fx and "extensible" not in fx:
            raise SceneError(
                f"effects: {needs!r} requires 'extensible' (it is a law of the axial "
                f"stretch); got {list(fx)!r}")
    if p["h"] is not None and "extensible" not in fx and p["h"] > inextensible_reach(p):
        raise SceneError(
            f"params: h = {p['h']!r} is beyond the reach of inextensible rods (at most "
            f"{inextensible_reach(p):.4g} for these lengths and clamps); add the effect "
            "'extensible' or give a smaller h")


ELASTIC_CLASP = ModelSpec(
    name="elastic_clasp",
    doc="two clamped elastic rods in frictionless tight contact, in orthogonal planes "
        "(lengths in D, forces in EA of rod A)",
    params=(
        Param("l_A", float, doc="rod A length L_A/D", low=0.0, high=1e4, low_open=True),
        Param("w_A", float, doc="distance of rod A's clamps W_A/D", low=1.0, high=1e4),
        Param("l_B", float, doc="rod B length L_B/D", low=0.0, high=1e4, low_open=True),
        Param("w_B", float, doc="distance of rod B's clamps W_B/D", low=1.0, high=1e4),
        Param("f_z", float, None, doc="vertical force of each clamp F_z/EA (give f_z or h)",
              high=1e3),
        Param("h", float, None, doc="wall distance H/D (give f_z or h)", low=-1e4, high=1e4),
        Param("bending_ratio", float, SOLID_BENDING_RATIO,
              doc="EI/(EA D^2) (1/16: solid circular section)", low=0.0, high=1e3,
              low_open=True),
        Param("clamp_angle_A_deg", float, None,
              doc="tangent angle of rod A's clamped ends from the wall (90: vertical; 0: "
                  "along the chord; default 90, or 0 if l_A = w_A)", low=0.0, high=90.0),
        Param("clamp_angle_B_deg", float, None,
              doc="the same for rod B", low=0.0, high=90.0),
        Param("stiffness_ratio_B", float, 1.0,
              doc="EA_B/EA_A (rod B's axial and bending stiffness over rod A's)",
              low=0.0, high=1e12, low_open=True),
        Param("n_points", int, 401, doc="samples of each half-rod in the output arrays",
              low=11, high=100000),
    ),
    effects=("bending", "extensible", "neo_hookean", "thinning", "shearable",
             "compliant_contact"),
    required_effects=("bending",),
    methods={
        "nlp": "claspopt.elastic.nlp:solve",
        "bvp": "claspopt.elastic.bvp:solve",
        "nlp_3d": "claspopt.elastic.nlp3d:solve",
    },
    default_method="nlp",
    options={"nlp": _NLP_OPTIONS, "bvp": _BVP_OPTIONS, "nlp_3d": _NLP3D_OPTIONS},
    check=_check,
    claims="claspopt.elastic.claims",
    benches=("claspopt.elastic.bench",),
    studies=("claspopt.elastic.study",),
)
