"""The elastic capstan (issue 14, section 1): a planar Kirchhoff rod pulled over a rigid
cylinder with Amontons-Coulomb friction, dead loads in fixed directions at its two ends.

Units: lengths in the rod diameter D, forces in EA; the bending modulus is the param
``bending_ratio`` = EI/(EA D^2) (default 1/16, a solid round rod). Methods: ``max_tension``
(CasADi + IPOPT: maximise T1 over the equilibria with friction in the cone, nodal contact
forces with complementarity) and ``saturated`` (the saturated-friction free-boundary problem
for the contact type it finds, solved in closed form for the semi-infinite elastica strands and
by a scalar root find; shares no discretisation with ``max_tension``).
"""

__all__: list[str] = []
