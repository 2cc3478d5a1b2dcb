"""The sliding elastic clasp (issue 14, section 2): rod A slides over frictionless pulleys
around the clamped rod B with Amontons-Coulomb friction; K = T1/T0 at impending slip.

Units: lengths in the rod diameter D, forces in EA (both rods of the same material).
Method ``max_tension`` (CasADi + IPOPT): maximise T1 over the static equilibria of both whole
rods in 3D with contact forces ``p >= 0`` and friction ``|f| <= mu p`` at node-to-segment
contact rows (:mod:`claspopt.sliding_clasp.max_tension`).
"""

__all__: list[str] = []
