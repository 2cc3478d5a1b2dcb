"""The capstan's rows of the ``cost_growth`` bench section (issue 12, item 5): how the
shooting and the OCP cost grow with their sizes (:mod:`claspopt.numerics.growth`)."""

from __future__ import annotations

import numpy as np

from .bench import ALPHA, FULL, MU, THETA_A, THETA_B

__all__ = ["growth_cases"]


def growth_cases(quick: bool) -> list:
    """The capstan's rows of the ``cost_growth`` section: one shooting piece against its
    Chebyshev degree (the dense collocation solve the adaptive pieces repeat), and the OCP's
    ``solve()`` of a cached build against the mesh intervals (two-mesh check off)."""
    from ..api import solve
    from ..numerics.growth import GrowthCase
    from ..scene import load_scene
    from .geometry import capstan_geometry
    from .shooting import Shooter
    from .terms import build_terms

    sh = Shooter(capstan_geometry(np.radians(THETA_A), np.radians(THETA_B)), build_terms(FULL))
    prm, y0 = {"mu": MU, "alpha": ALPHA, "D": 1.0}, np.array([1.0, 0.0])

    def piece(n: int):
        return lambda: sh._piece(0, 0.0, 1.0, n, y0, prm, 1)

    def ocp(n: int):
        scene = load_scene({"model": "capstan", "method": "ocp", "effects": list(FULL),
                            "params": {"theta_A_deg": THETA_A, "theta_B_deg": THETA_B,
                                       "mu": MU, "alpha": ALPHA},
                            "options": {"ocp": {"intervals": n, "mesh_check": False}}})
        return lambda: solve(scene)

    return [
        GrowthCase("capstan", "shooting: one piece", "Chebyshev degree", (16, 32, 64),
                   piece, repeat=7, min_time=0.02,
                   note="segment 1 of the paper example; 64 is the pieces' top degree"),
        GrowthCase("capstan", "ocp: solve() of a cached build", "collocation intervals",
                   (8, 16, 32) if quick else (8, 16, 32, 64), ocp, repeat=3,
                   note="paper example, Legendre d = 3, cold start, no two-mesh check"),
    ]
