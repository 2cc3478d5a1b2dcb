"""The frictional tubular capstan (SI Sec. 4.E-4.F): maximal tension growth of a flexible tube
of radius alpha*D sliding over the rigid tube B of the ideal clasp.

Methods: :mod:`.shooting` (the saturated linear IVP and the closed forms of the reduced models)
and :mod:`.ocp` (a maximal-tension optimal control problem with complementarity friction and
free Dirac impulses). The scene specification is in :mod:`.spec`.
"""
