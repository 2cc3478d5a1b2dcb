"""The ideal orthogonal clasp (SI Sec. 4.D): EQT kinematics, shooting, contact NLP."""
