"""The elastic orthogonal clasp: two elastic rods in frictionless tight contact (beyond the
paper: its conclusion asks for 1D models of the whole elastic clasp).

Geometry (main text Fig. 1a, Fig. 2a-d), lengths in the rod diameter D, forces in EA of rod A:
rod A lies in the plane ``y = 0``, its two ends clamped to the wall ``z = h`` at
``x = +-w_A/2``; rod B lies in the plane ``x = 0``, its ends clamped to the wall ``z = 0`` at
``y = +-w_B/2``; the rods are interlocked (A's apex below B's apex) and the load pulls the walls
apart. By the symmetry of the frictionless clasp (stated assumption, checked by a 3D variant)
one half of each rod is solved: half-rod A from its apex (``s_A = 0``, ``x = 0``) to the clamp
at ``x = w_A/2``, half-rod B from its apex (``s_B = 0``, ``y = 0``) to ``y = w_B/2``; the
distance of two centreline points is ``sqrt(x_A^2 + y_B^2 + (z_A - z_B)^2)``.

Methods: ``nlp`` (energy minimisation in CasADi + IPOPT with non-penetration constraints) and
``bvp`` (the rods' equilibrium equations with point contact forces, SciPy ``solve_bvp``), which
share no discretisation.
"""

#: the default bending ratio EI/(EA D^2) of a solid circular section
SOLID_BENDING_RATIO = 1.0 / 16.0

__all__ = ["SOLID_BENDING_RATIO"]
