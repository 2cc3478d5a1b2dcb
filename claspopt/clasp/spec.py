"""Scene specification of the ``ideal_clasp`` model."""

from __future__ import annotations

from ..models import register
from ..scene import ModelSpec, Param

IDEAL_CLASP = register(
    ModelSpec(
        name="ideal_clasp",
        doc="two perfectly flexible frictionless tubes of diameter D in orthogonal planes",
        params=(
            Param("theta_A_deg", float, doc="opening angle of tube A, degrees",
                  low=0.0, high=180.0, low_open=True, high_open=True),
            Param("theta_B_deg", float, doc="opening angle of tube B, degrees",
                  low=0.0, high=180.0, low_open=True, high_open=True),
            Param("diameter", float, 1.0, doc="D = R_A + R_B, distance of touching centrelines",
                  low=0.0, low_open=True),
            Param("tension_A", float, 1.0, doc="tension T_A of tube A", low=0.0, low_open=True),
            Param("radius_ratio_A", float, 0.5,
                  doc="R_A / D: where the contact line divides each contact chord",
                  low=0.0, high=1.0, low_open=True, high_open=True),
            Param("strand_length", float, 2.0,
                  doc="length of the straight strands drawn beyond touch-down (output only)",
                  low=0.0),
        ),
        effects=(),
        methods={
            "shooting": "claspopt.clasp.shooting:solve",
        },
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
        },
    )
)
