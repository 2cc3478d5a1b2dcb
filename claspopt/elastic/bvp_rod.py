"""The planar Kirchhoff (Reissner) rod of method ``bvp`` in strong form (SI Sec. 4.A).

One half-rod lies in its own plane with coordinates ``(u, z)`` (``u = x`` for rod A, ``y``
for rod B), reference arc length ``s``, tangent angle ``theta`` from the ``u`` axis, directors
``d3 = (cos theta, sin theta)``, ``d1 = (-sin theta, cos theta)``. The state is
``(u, z, theta, kappa, n_u, n_z)`` with ``n`` the internal force (exerted by the part beyond
``s`` on the part before it, so ``n(s+) = n(s-) - F`` at a point force ``F`` and ``n = Q`` at
the clamp, ``Q`` the clamp's force on the rod). Axial and shear forces ``N = n . d3``,
``n1 = n . d1``. Equations (per reference length, forces in EA of rod A)::

    u' = e cos(theta) - g sin(theta),   z' = e sin(theta) + g cos(theta),
    theta' = kappa,   EI kappa' = -e n1 + g N,   n' = 0   (no distributed load),

with the stretch ``e`` and shear ``g``: ``e = 1``, ``g = 0`` (base, inextensible and
unshearable); ``e = 1 + N/EA`` (``extensible``); ``N/EA = (e - e^-2)/3`` (``neo_hookean``, the
paper's incompressible fit, SI Sec. 1; inverted for ``e`` by a safeguarded Newton);
``g = n1/GA_s`` with ``GA_s/EA = kappa_s/(2 (1 + nu)) = 0.3`` (``shearable``: Timoshenko with
Cowper's shear factor ``kappa_s = 0.9`` of a solid circle at ``nu = 1/2``). Rod B's ``EA`` and
``EI`` are ``stiffness_ratio_B`` times rod A's. Method ``bvp`` refuses ``shearable`` scenes
(:data:`SHEAR_REFUSAL`: its point contacts kink a Timoshenko centreline into the partner);
the shear law is kept here for the measurement of that refusal.

On a free segment the planar elastica has the first integral (SI eq:hamiltonian)
``H = EI kappa^2/2 + W*(N) + n1^2/(2 GA_s)`` with ``dW*/dN = e(N)``; :func:`hamiltonian`
evaluates it for the a-posteriori check.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["RodLaw", "SHEAR_RATIO", "SUPPORTED_EFFECTS", "SHEAR_REFUSAL", "rhs", "hamiltonian",
           "energy_density"]

#: GA_s / EA of a solid circle at nu = 1/2 with Cowper's kappa_s = 0.9: 0.9 / (2 * 1.5)
SHEAR_RATIO = 0.9 / (2.0 * 1.5)
#: the effects method ``bvp`` solves (its point contacts are inadmissible for a shearable rod:
#: :data:`SHEAR_REFUSAL`; the shear law below stays for the demonstration and its tests)
SUPPORTED_EFFECTS = ("bending", "extensible", "neo_hookean")
#: why method ``bvp`` refuses ``shearable`` (measured: tests/integration/test_elastic_bvp_shear.py)
SHEAR_REFUSAL = (
    "a point contact force F on a Timoshenko rod makes its shear force jump by F, hence its "
    "shear strain by F/GA_s: the centreline gets a corner whose two sides turn toward the "
    "partner tube, which it then overlaps by ~(F/GA_s)^2 D (configuration 3, f_z = 0.05, "
    "bvp's diamond with the shear law: overlap -0.028 D at GA_s/EA = 0.3, scaling like "
    "GA_s^-2), so no equilibrium with point contacts exists and the contact of shearable "
    "rods is distributed")


@dataclass(frozen=True)
class RodLaw:
    """Constitutive laws of one rod: ``EA`` (``stiffness``), ``EI`` and the effects."""

    stiffness: float = 1.0
    bending_ratio: float = 1.0 / 16.0
    extensible: bool = False
    neo_hookean: bool = False
    shearable: bool = False
    shear_ratio: float = SHEAR_RATIO

    @classmethod
    def of(cls, effects: tuple[str, ...], stiffness: float, bending_ratio: float) -> RodLaw:
        """The law of a rod with axial stiffness ``stiffness`` for the scene's ``effects``."""
        return cls(stiffness, bending_ratio, "extensible" in effects,
                   "neo_hookean" in effects, "shearable" in effects)

    @property
    def EI(self) -> float:
        return self.bending_ratio * self.stiffness

    @property
    def GA(self) -> float:
        return self.shear_ratio * self.stiffness

    def stretch(self, N: np.ndarray) -> np.ndarray:
        """The stretch ``e`` of the axial force ``N``."""
        if not self.extensible:
            return np.ones_like(N)
        t = N / self.stiffness
        if not self.neo_hookean:
            return 1.0 + t
        return _neo_hookean_stretch(t)

    def shear(self, n1: np.ndarray) -> np.ndarray:
        """The shear strain ``g`` of the shear force ``n1`` (0 without ``shearable``)."""
        return n1 / self.GA if self.shearable else np.zeros_like(n1)

    def complementary(self, N: np.ndarray) -> np.ndarray:
        """``W*(N)`` with ``dW*/dN = e(N)`` and ``W*(0) = 0``."""
        if not self.extensible:
            return N
        if not self.neo_hookean:
            return N + N**2 / (2 * self.stiffness)
        e = self.stretch(N)  # W* = N e - W(e), W = EA (e^2 + 2/e - 3)/6
        return N * e - self.stiffness * (e**2 + 2 / e - 3) / 6

    def strain_energy(self, N: np.ndarray) -> np.ndarray:
        """Stored axial energy per reference length ``W(e)``."""
        if not self.extensible:
            return np.zeros_like(N)
        e = self.stretch(N)
        if not self.neo_hookean:
            return self.stiffness * (e - 1) ** 2 / 2
        return self.stiffness * (e**2 + 2 / e - 3) / 6


def _neo_hookean_stretch(t: np.ndarray, iters: int = 60) -> np.ndarray:
    """Solve ``(e - e^-2)/3 = t`` for ``e > 0`` (monotone in ``e``): Newton from the linear
    law, safeguarded by the bracket ``[lo, hi]`` that every step keeps (bisection when a
    Newton step leaves it)."""
    t = np.asarray(t, dtype=float)
    lo = np.full_like(t, 1e-3)
    hi = np.maximum(1.0 + 3.0 * np.abs(t) + 1.0, 2.0)
    e = np.clip(1.0 + t, lo * 2, hi)
    for _ in range(iters):
        r = (e - e**-2) / 3 - t
        lo = np.where(r < 0, e, lo)
        hi = np.where(r > 0, e, hi)
        step = e - r / ((1 + 2 * e**-3) / 3)
        bad = (step <= lo) | (step >= hi)
        e_new = np.where(bad, 0.5 * (lo + hi), step)
        if np.all(np.abs(e_new - e) <= 1e-15 * np.abs(e)):
            return e_new
        e = e_new
    return e


def forces(y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Axial and shear forces ``N = n . d3``, ``n1 = n . d1`` of states ``y`` (rows)."""
    c, s = np.cos(y[2]), np.sin(y[2])
    return y[4] * c + y[5] * s, -y[4] * s + y[5] * c


def rhs(y: np.ndarray, law: RodLaw) -> np.ndarray:
    """``d/ds`` of the state ``(u, z, theta, kappa, n_u, n_z)`` (module docstring)."""
    c, s = np.cos(y[2]), np.sin(y[2])
    N, n1 = forces(y)
    e, g = law.stretch(N), law.shear(n1)
    zero = np.zeros_like(y[0])
    return np.array([e * c - g * s, e * s + g * c, y[3], (-e * n1 + g * N) / law.EI,
                     zero, zero])


def hamiltonian(y: np.ndarray, law: RodLaw) -> np.ndarray:
    """The first integral of a free segment, ``EI kappa^2/2 + W*(N) + n1^2/(2 GA_s)``."""
    N, n1 = forces(y)
    H = law.EI * y[3] ** 2 / 2 + law.complementary(N)
    return H + n1**2 / (2 * law.GA) if law.shearable else H


def energy_density(y: np.ndarray, law: RodLaw) -> np.ndarray:
    """Stored energy per reference length: bending, axial and shear parts."""
    N, n1 = forces(y)
    w = law.EI * y[3] ** 2 / 2 + law.strain_energy(N)
    return w + n1**2 / (2 * law.GA) if law.shearable else w


def _stretch_rate(N: np.ndarray, law: RodLaw) -> np.ndarray:
    """``de/dN``."""
    if not law.extensible:
        return np.zeros_like(N)
    if not law.neo_hookean:
        return np.full_like(N, 1.0 / law.stiffness)
    e = law.stretch(N)
    return 3.0 / (law.stiffness * (1.0 + 2.0 * e**-3))


def rhs_jac(y: np.ndarray, law: RodLaw) -> np.ndarray:
    """``d rhs / d y`` of :func:`rhs`, shape ``(6, 6, m)``."""
    c, s = np.cos(y[2]), np.sin(y[2])
    N, n1 = forces(y)
    e, g = law.stretch(N), law.shear(n1)
    eN = _stretch_rate(N, law)
    gn = np.full_like(N, 1.0 / law.GA) if law.shearable else np.zeros_like(N)
    zero, one = np.zeros_like(N), np.ones_like(N)
    dN = np.array([zero, zero, n1, zero, c, s])
    dn1 = np.array([zero, zero, -N, zero, -s, c])
    de, dg = eN * dN, gn * dn1
    dth = np.array([zero, zero, one, zero, zero, zero])
    J = np.zeros((6, 6, y.shape[1]))
    J[0] = c * de - s * dg + (-e * s - g * c) * dth
    J[1] = s * de + c * dg + (e * c - g * s) * dth
    J[2, 3] = one
    J[3] = (-de * n1 - e * dn1 + dg * N + g * dN) / law.EI
    return J


def arc_rhs(y: np.ndarray, law: RodLaw) -> np.ndarray:
    """``d/ds`` on a segment wrapped on the other rod's apex (a circle of radius D about it,
    frictionless, unshearable): ``n1 = 0``, curvature ``kappa = +-e`` constant, the line load
    ``p = -N kappa d1`` (pressure ``N e`` per reference length), so ``n' = N kappa d1`` and
    ``N`` is constant (the arc of SI Sec. 4.C, here on a partner that may move)."""
    c, s = np.cos(y[2]), np.sin(y[2])
    N, _ = forces(y)
    e = law.stretch(N)
    zero = np.zeros_like(N)
    return np.array([e * c, e * s, y[3], zero, -N * y[3] * s, N * y[3] * c])


def arc_rhs_jac(y: np.ndarray, law: RodLaw) -> np.ndarray:
    """``d arc_rhs / d y``, shape ``(6, 6, m)``."""
    c, s = np.cos(y[2]), np.sin(y[2])
    N, n1 = forces(y)
    e, eN, k = law.stretch(N), _stretch_rate(N, law), y[3]
    zero, one = np.zeros_like(N), np.ones_like(N)
    dN = np.array([zero, zero, n1, zero, c, s])
    dth = np.array([zero, zero, one, zero, zero, zero])
    dk = np.array([zero, zero, zero, one, zero, zero])
    J = np.zeros((6, 6, y.shape[1]))
    J[0] = c * eN * dN - e * s * dth
    J[1] = s * eN * dN + e * c * dth
    J[2] = dk
    J[4] = -k * s * dN - N * s * dk - N * k * c * dth
    J[5] = k * c * dN + N * c * dk - N * k * s * dth
    return J
