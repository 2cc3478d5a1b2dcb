"""Planar Kirchhoff rod clamped at both ends and wrapped on a rigid cylinder (SI Sec. 4.A-4.C).

Units: lengths in the rod diameter D, forces in EA, so the dimensionless bending modulus is
``B/(EA D^2) = 1/16`` (:data:`BENDING_MODULUS`). Methods: ``collocation`` (the paper's
free-boundary arc BVP by direct collocation), ``complementarity`` (energy minimum with
non-penetration, no assumption on the contact set) and ``shooting`` (SciPy ``solve_bvp``
cross-check of the arc BVP).
"""

BENDING_MODULUS = 1.0 / 16.0

__all__ = ["BENDING_MODULUS"]
