"""claspopt: reduced-order models of the orthogonal clasp, executable and cross-checked.

The small public API::

    from claspopt import load_scene, solve
    res = solve("problems/clasp_friction_example.toml")
    res.contact_halflength_A, res.arrays["curvature_A"], res.interp("curvature_A")(0.3)
"""

from .api import solve
from .batch import solve_batch
from .result import Result, SolverError
from .scene import Scene, SceneError, load_scene

__all__ = ["solve", "solve_batch", "load_scene", "Scene", "SceneError", "Result", "SolverError"]
__version__ = "0.1.0"
