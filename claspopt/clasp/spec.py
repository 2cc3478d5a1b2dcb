"""Scene specification of the ``ideal_clasp`` model."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..spec import SCALE_MAX, SCALE_MIN, ModelSpec, Param, SceneError, check_opening_angles

if TYPE_CHECKING:
    from ..scene import Scene


def _check(scene: Scene) -> None:
    """Usable angles; effects that only some methods implement."""
    check_opening_angles(scene.params, ("theta_A_deg", "theta_B_deg"))
    if "thickness" in scene.effects and scene.method != "nlp":
        raise SceneError(
            f"effects: got 'thickness' with method {scene.method!r}, expected method 'nlp' "
            "(the only method that implements the tube's non-self-intersection)")


IDEAL_CLASP = ModelSpec(
    name="ideal_clasp",
    doc="two perfectly flexible frictionless tubes of diameter D in orthogonal planes",
    params=(
        Param("theta_A_deg", float, doc="opening angle of tube A, degrees",
              low=0.0, high=180.0, low_open=True, high_open=True),
        Param("theta_B_deg", float, doc="opening angle of tube B, degrees",
              low=0.0, high=180.0, low_open=True, high_open=True),
        Param("diameter", float, 1.0, doc="D = R_A + R_B, distance of touching centrelines",
              low=SCALE_MIN, high=SCALE_MAX),
        Param("tension_A", float, 1.0, doc="tension T_A of tube A", low=SCALE_MIN,
              high=SCALE_MAX),
        Param("radius_ratio_A", float, 0.5,
              doc="R_A / D: where the contact line divides each contact chord",
              low=0.0, high=1.0, low_open=True, high_open=True),
        Param("strand_length", float, 2.0,
              doc="length of the straight strands drawn beyond touch-down (output only)",
              low=0.0, high=SCALE_MAX),
    ),
    effects=("thickness",),
    methods={
        "shooting": "claspopt.clasp.shooting:solve",
        "nlp": "claspopt.clasp.nlp_adapt:solve",
    },
    check=_check,
    default_method="shooting",
    options={
        "shooting": (
            Param("parametrisation", str, "angle",
                  doc="'angle': event-free, by the monotone EQT parameter u; "
                      "'arclength': the paper's ODE in s with the stopping event",
                  choices=("angle", "arclength")),
            Param("rtol", float, 1e-13, doc="relative tolerance of the quadrature / ODE",
                  low=1e-15, high=1e-2),
            Param("n_points", int, 201, doc="samples per contact segment in the arrays",
                  low=3, high=100000),
            Param("arrays", bool, True,
                  doc="compute the arrays (false: scalar outputs only, for sweeps)"),
        ),
        "nlp": (
            Param("mesh_size", float, 0.00625, doc="segment length h of the finest mesh, in D",
                  low=1e-4, high=0.2),
            Param("mesh", str, "auto",
                  doc="fine-level meshes: 'graded' (each apex refined to h*clip(f/"
                      "grading_width, 1e-3, 1), f = T_other sin^2(theta_other/2)/T_own the "
                      "force ratio of the apex to the partner's touch-down), 'uniform', or "
                      "'auto' (graded for planar, uniform for 3d)",
                  choices=("auto", "graded", "uniform")),
            Param("corner_rounds", int, 0,
                  doc="corner refinement after the graded levels: at most this many rounds "
                      "of bisecting the four corner patches, re-solved warm, stopping when "
                      "the two-mesh check of the local sequence passes (0: off; planar, "
                      "node_node, graded only; claspopt.clasp.nlp_adapt)",
                  low=0, high=8),
            Param("grading_width", float, 0.3,
                  doc="graded mesh: an apex whose force ratio f is below grading_width gets "
                      "the spacing h*f/grading_width", low=1e-3, high=10.0),
            Param("grading_rate", float, 10.0,
                  doc="graded mesh: the spacing grows by grading_rate*h per unit arc length "
                      "away from an apex (in D)", low=0.5, high=1000.0),
            Param("coarse_mesh_size", float, 0.1,
                  doc="largest h of the coarse-to-fine sequence (h halves per level)",
                  low=1e-4, high=0.2),
            Param("distance", str, "node_node",
                  doc="'node_node' (under-constrains), 'node_segment' (over-constrains) or "
                      "'node_curve' (planar: each node against the other tube's C^1 curve)",
                  choices=("node_node", "node_segment", "node_curve")),
            Param("variant", str, "planar",
                  doc="'planar': two-fold symmetric half tubes in orthogonal planes; "
                      "'3d': full tubes in space, no planarity or symmetry imposed",
                  choices=("planar", "3d")),
            Param("extrapolation", bool, False,
                  doc="Richardson-extrapolate the O(h^2) outputs from the last two levels"),
            Param("band", float, 4.0,
                  doc="candidate pairs closer than D + band*h (fine levels); the trust "
                      "region per round is band*h/(2 sqrt 3)", low=0.5, high=100.0),
            Param("window", int, 3,
                  doc="candidate partners per node: +-window around its nearest one",
                  low=1, high=50),
            Param("chain_halflength", float, 2.5,
                  doc="half length of each tube on the coarse mesh, in D", low=0.5,
                  high=50.0),
            Param("strand_margin", float, 0.3,
                  doc="straight strand kept beyond the coarse touch-down on finer levels, "
                      "in D", low=0.05, high=10.0),
            Param("smoothing", float, 0.5,
                  doc="half width of the pressure/curvature smoothing window, "
                      "w = smoothing * D * (h/D)^(1/3)", low=0.01, high=5.0),
            Param("tol", float, 1e-10, doc="IPOPT tolerance of the coarse start level; the "
                  "fine levels use min(tol, 1e-14) (claspopt.clasp.nlp.FINE_TOL)",
                  low=1e-14, high=1e-3),
            Param("mesh_check", bool, True,
                  doc="fail (mesh_not_converged) if the error estimate of a corner value "
                      "(apex / touch-down curvature and line pressure), its change between the "
                      "last two levels / (2^0.5 - 1), exceeds corner_tolerance"),
            Param("corner_tolerance", float, 0.01,
                  doc="relative error tolerance of the corner values (two-mesh estimate)",
                  low=1e-6,
                  high=1.0),
            Param("perturbation", float, 0.0,
                  doc="3d: amplitude (rad) of the smooth random out-of-plane, asymmetric "
                      "perturbation of the initial guess", low=0.0, high=0.5),
            Param("seed", int, 0, doc="3d: seed of the perturbation", low=0),
        ),
    },
    claims="claspopt.clasp.claims",
    benches=("claspopt.clasp.bench", "claspopt.clasp.bench_nlp",
             "claspopt.clasp.bench_nlp_speed"),
)

