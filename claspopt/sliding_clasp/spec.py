"""Scene specification of the ``sliding_clasp`` model (issue 14, section 2).

Rod B is clamped as in configurations 1-4 of the ``elastic_clasp`` (``l_B``, ``w_B``,
``clamp_angle_B_deg``; clamps at ``(0, -+w_B/2, 0)``). Rod A passes two frictionless pulleys
modelled as *guides*: at ``(x_A -+ w_A/2, 0, h)`` its centreline passes a fixed point in the fixed
direction ``guide_angle_A_deg`` (90: vertical, the strands leave upward as from the clamps of
the ``elastic_clasp``); a guide supplies any force across the rod and any moment, and no axial
force: the rod's axial force there is the dead load beyond the pulley, ``t0`` at the low end
(x < 0) and ``T1`` at the high end. The material length of A between the guides is an
unknown (A slides through them). Param ``reverse`` puts the dead load on the x > 0 strand
(A slides the other way). Effect ``neo_hookean`` (with ``extensible``) gives both rods the
neo-Hookean stretch law of :mod:`claspopt.elastic.constitutive`. Effect ``thinning`` (with
``extensible``; both methods) gives both rods the incompressible section of the
``elastic_clasp``: a row's contact distance is the mean of the two local diameters
``D/sqrt(lambda)`` and each bending term is scaled by ``lambda^-2``
(:mod:`claspopt.sliding_clasp.thinning`); not with ``surface_moment`` nor ``rigid_B``
(SceneError). Effects ``shearable`` (a 3D Timoshenko rod with twist is not modelled) and
``compliant_contact`` (not implemented: the contact is the hard gap) are refused (SceneError).

Methods: ``max_tension`` (:mod:`claspopt.sliding_clasp.max_tension`) and ``saturated``
(:mod:`claspopt.sliding_clasp.saturated`: the square system with saturated friction on
max_tension's contact set; its options ``active``, ``solver``, ``tol``, ``max_iter``,
``steps``, ``gap_tol``; the mesh is max_tension's).

Outputs (``Result.values``): ``tension_ratio`` K = T1/T0, ``t0``, ``t1``, ``length_A`` (the
reference length of A between the guides), ``theta_A_deg``, ``theta_B_deg`` (180 deg minus
the angle between the tangents at the extreme contact points), ``contact_halflength_A/B``,
``out_of_plane_B`` (max |x| of B: friction along A's tangent pushes B out of its plane),
``pressure_touchdown``, ``pressure_liftoff``, ``pressure_peak`` (line pressure along A, per
EA/D), ``s_pressure_peak``, ``total_normal_force``, ``total_friction``,
``complementarity_residual``, ``saturation_residual``, ``equilibrium_residual``, ``energy``,
``n_contacts``. Arrays: ``s_A``, ``r_A``, ``s_B``, ``r_B`` (nodes), ``contact_s_A``,
``contact_s_B``, ``contact_force``, ``contact_friction`` (rows in contact), ``line_pressure_s``,
``line_pressure_A`` (pressure binned per segment of A).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..spec import ModelSpec, Param, SceneError

if TYPE_CHECKING:
    from ..scene import Scene

__all__ = ["SLIDING_CLASP", "clamp_angle_B"]


def clamp_angle_B(params: dict) -> float:
    """Rod B's clamp angle (degrees from the wall): the scene's value, or 90 for a rod longer
    than its clamp distance and 0 for a straight one (as in ``elastic_clasp``)."""
    given = params["clamp_angle_B_deg"]
    if given is not None:
        return float(given)
    return 0.0 if params["l_B"] == params["w_B"] else 90.0


def _check(scene: Scene) -> None:
    p, fx = scene.params, scene.effects
    if p["w_B"] > p["l_B"]:
        raise SceneError(f"params: w_B = {p['w_B']!r} > l_B = {p['l_B']!r}: rod B is shorter "
                         "than the distance of its clamps; expected w_B <= l_B")
    if scene.method in ("max_tension", "saturated") and "extensible" not in fx:
        raise SceneError(f"effects: {list(fx)!r} is not allowed with method "
                         f"{scene.method!r}: it "
                         "needs 'extensible' (the axial forces are the stretch's; the "
                         "inextensible limit is not implemented)")
    if "shearable" in fx:
        raise SceneError(f"effects: {list(fx)!r}: 'shearable' is not modelled by the "
                         "sliding_clasp (allowed: friction, bending, extensible, neo_hookean, "
                         "thinning, surface_moment): its rods are 3D Kirchhoff polylines, and "
                         "a 3D Timoshenko rod with twist (shear strains against a material "
                         "frame) is not implemented")
    if "compliant_contact" in fx:
        raise SceneError(f"effects: {list(fx)!r}: 'compliant_contact' is not implemented for "
                         "the sliding_clasp (allowed: friction, bending, extensible, "
                         "neo_hookean, thinning, surface_moment): its contact is the hard "
                         "node-to-segment gap >= 0, and the elastic_clasp's pair energy needs a "
                         "node-pair quadrature finer than the flattened patch (~(2 delta)^(1/2) "
                         "D) with a normal force per pair for the friction cone")
    if p["rigid_B"] != "none":
        bad = [e for e in ("neo_hookean", "thinning", "surface_moment") if e in fx]
        if bad or scene.method == "saturated":
            what = f"effect {bad[0]!r}" if bad else "method 'saturated'"
            raise SceneError(f"params: rigid_B = {p['rigid_B']!r} is not allowed with {what}: "
                             "the rigid ideal-clasp B is built for method 'max_tension' with "
                             "the linear law, no thinning and centreline friction only")
    if scene.method == "saturated" and "surface_moment" in fx:
        raise SceneError(f"effects: {list(fx)!r} is not allowed with method 'saturated': its "
                         "square system has no twist and no surface moment (use "
                         "'max_tension', or leave out 'surface_moment')")
    if "neo_hookean" in fx and "extensible" not in fx:
        raise SceneError(f"effects: {list(fx)!r}: 'neo_hookean' selects the law of the "
                         "stretch and requires 'extensible'")
    if "thinning" in fx and "extensible" not in fx:
        raise SceneError(f"effects: {list(fx)!r}: 'thinning' makes the diameter and EI follow "
                         "the stretch and requires 'extensible'")
    if "thinning" in fx and "surface_moment" in fx:
        raise SceneError(f"effects: {list(fx)!r}: 'thinning' with 'surface_moment' is not "
                         "modelled (the surface moment's lever arm D/2 and B's torsional "
                         "stiffness do not follow the stretch); use one of the two")
    if p["h"] <= 1.0:
        raise SceneError(f"params: h = {p['h']!r} is not allowed; expected h > 1 (the pulleys "
                         "above rod B's clamps by more than one diameter)")


SLIDING_CLASP = ModelSpec(
    name="sliding_clasp",
    doc="rod A sliding over two frictionless pulleys around the clamped elastic rod B with "
        "Coulomb friction: maximal tension ratio K = T1/T0 (lengths in D, forces in EA)",
    params=(
        Param("l_B", float, doc="rod B length L_B/D", low=0.0, high=1e3, low_open=True),
        Param("w_B", float, doc="distance of rod B's clamps W_B/D", low=1.0, high=1e3),
        Param("w_A", float, 2.0, doc="separation of rod A's pulleys W_A/D (> 1: pulleys "
              "farther apart than one diameter)", low=1.0, low_open=True, high=1e3),
        Param("x_A", float, 0.0, doc="x of the midpoint of rod A's pulleys / D (0: centred "
              "above rod B; the guides sit at x_A -+ w_A/2)", low=-1e3, high=1e3),
        Param("h", float, 9.0, doc="height of the pulleys above rod B's clamps H/D",
              low=-1e3, high=1e3),
        Param("t0", float, 0.05, doc="dead load T0/EA on the low strand (x < 0)", low=0.0,
              low_open=True, high=1.0),
        Param("mu", float, 0.32, doc="Amontons-Coulomb friction coefficient (effect "
              "friction; without it the contact is frictionless)", low=0.0, high=5.0),
        Param("bending_ratio", float, 1.0 / 16.0, doc="EI/(EA D^2) (1/16: solid section)",
              low=0.0, low_open=True, high=1e3),
        Param("clamp_angle_B_deg", float, None, doc="tangent angle of rod B's clamped ends "
              "from the wall (default 90, or 0 if l_B = w_B)", low=0.0, high=90.0),
        Param("stiffness_ratio_B", float, 1.0, doc="EA_B/EA_A (rod B's axial and bending "
              "stiffness over rod A's; large: a rigid B)", low=0.0, low_open=True, high=1e12),
        Param("guide_angle_A_deg", float, 90.0, doc="direction of rod A at its pulleys, from "
              "the horizontal (90: the strands leave vertically)", low=0.0, high=90.0),
        Param("reverse", bool, False, doc="false: the dead load t0 on the low strand (x < 0), "
              "A slides towards x > 0; true: t0 on the x > 0 strand, A slides the other way"),
        Param("rigid_B", str, "none", doc="'ideal_clasp': rod B rigid with the ideal "
              "clasp's shape for theta_A_deg, theta_B_deg, l_B its total length, A's guides "
              "on the ideal A strands (claspopt.sliding_clasp.rigid_b; w_A, x_A, h, "
              "guide_angle_A_deg, w_B, clamp_angle_B_deg, stiffness_ratio_B unused)",
              choices=("none", "ideal_clasp")),
        Param("theta_A_deg", float, None, doc="rigid_B = 'ideal_clasp': the ideal clasp's "
              "opening angle of A, degrees", low=0.0, high=180.0, low_open=True,
              high_open=True),
        Param("theta_B_deg", float, None, doc="rigid_B = 'ideal_clasp': the ideal clasp's "
              "opening angle of B, degrees", low=0.0, high=180.0, low_open=True,
              high_open=True),
        Param("strand_A", float, 6.0, doc="rigid_B = 'ideal_clasp': length of A's ideal "
              "straight strands from the contact ends to the guides / D", low=0.0,
              low_open=True, high=1e3),
    ),
    effects=("friction", "bending", "extensible", "neo_hookean", "thinning", "shearable",
             "compliant_contact", "surface_moment"),
    required_effects=("bending",),
    methods={"max_tension": "claspopt.sliding_clasp.max_tension:solve",
             "saturated": "claspopt.sliding_clasp.saturated:solve"},
    default_method="max_tension",
    options={"max_tension": (
        Param("mesh", float, 0.1, doc="segment length of both rods / D", low=0.01, high=0.5),
        Param("tol", float, 1e-9, doc="IPOPT tolerance", low=1e-14, high=1e-3),
        Param("max_iter", int, 3000, doc="IPOPT iterations per solve", low=1, high=100000),
        Param("penalty", float, 1000.0, doc="weight of the exact complementarity penalty "
              "rho sum p_k gap_k / T0 (raised x10, at most 3 times, while violated)",
              low=0.0, low_open=True),
        Param("mu_steps", int, 4, doc="continuation steps in mu from the frictionless "
              "equilibrium to the scene's mu", low=1, high=1000),
        Param("mesh_check", bool, True, doc="solve again on the mesh twice as coarse and "
              "fail with mesh_not_converged if K differs by more than mesh_rtol"),
        Param("mesh_rtol", float, 0.02, doc="relative tolerance of the two-mesh check of K",
              low=0.0, low_open=True),
        Param("rowwise", bool, True, doc="derivatives of the equilibrium rows assembled term "
              "by term (claspopt.sliding_clasp.vector_rows); false: CasADi's own derivatives "
              "of the same NLP (the bench's baseline: 15-40 s per build)"),
        Param("polish", bool, True, doc="after each answer, follow the corrector from the "
              "previous path point and re-solve warm with a tiny barrier; keep that state only "
              "if its K is larger and it passes every check (claspopt.sliding_clasp.polish)"),
        Param("l_A_start", float, 20.0, doc="rod A's length in the planar start (the "
              "elastic_clasp at the pulleys' h; 20: the paper's l_A)", low=1.0, high=1e4),
    ), "saturated": (
        Param("active", float, 1e-3, doc="rows of the max_tension solution in the contact set: "
              "normal force above active times the largest", low=0.0, low_open=True, high=1.0),
        Param("tol", float, 1e-10, doc="tolerance of IPOPT or Newton (max norm of the "
              "residual: forces over t0, gaps in D)", low=1e-14, high=1e-3),
        Param("max_iter", int, 200, doc="iterations of IPOPT, or of Newton per homotopy step",
              low=1, high=10000),
        Param("solver", str, "ipopt", doc="ipopt: IPOPT with a zero objective on the square "
              "system in one solve; newton_homotopy: Newton along the homotopy from the "
              "frictionless start (claspopt.sliding_clasp.saturated)",
              choices=("ipopt", "newton_homotopy")),
        Param("steps", int, 4, doc="steps of the Newton homotopy (solver newton_homotopy)",
              low=1, high=1000),
        Param("gap_tol", float, 1e-6, doc="the least gap allowed on candidate rows outside "
              "the contact set (D): below -gap_tol the status is inadmissible_contact",
              low=0.0, high=1.0),
    )},
    check=_check,
    claims="claspopt.sliding_clasp.claims",
    benches=("claspopt.sliding_clasp.bench",),
    studies=("claspopt.sliding_clasp.study",),
)
