"""The frictional tubular capstan (SI Sec. 4.E-4.F): maximal tension growth of a flexible tube
of radius alpha*D sliding over the rigid tube B of the ideal clasp.

Physics: :mod:`.geometry` (the contact geometry, tube A of the ideal clasp), :mod:`.terms` (the
effects as term objects) and :mod:`.closed_forms` (the reduced models). Methods:
:mod:`.shooting` (the saturated linear IVP) and :mod:`.ocp` (a maximal-tension optimal control
problem with complementarity friction and free Dirac impulses, transcribed in
:mod:`.ocp_transcription`). The scene specification is in :mod:`.spec`.
"""
