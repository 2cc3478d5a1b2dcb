r"""Contact geometry of the tubular capstan: kappa(s) and beta(s) of tube A (SI Sec. 4.E).

The flexible tube is tube A of the ideal clasp (:mod:`claspopt.clasp.geometry`) over its whole
contact, 0 <= s <= L = 2 L_A: touch-down at s = 0, apex at s = L/2, lift-off at s = L.

Parametrisation (a design choice, documented in ``docs/readme_capstan.md``): instead of the arc
length we use a global parameter tau in [0, 4] made of four segments, each *linear* in the angle
t of one half of the closed-form EQT chord:

======== ============ ======================================= ==============================
segment  tau          half, t                                  u
======== ============ ======================================= ==============================
0        [0, 1]       "A", t = psi_A from asin(p) to asin(p/2)  1 -> 1/2 (touch-down side)
1        [1, 2]       "B", t = psi_B from asin(q/2) to asin(q)  1/2 -> 0 (apex at tau = 2)
2        [2, 3]       mirror of segment 1                       0 -> 1/2
3        [3, 4]       mirror of segment 0                       1/2 -> 1 (lift-off at tau = 4)
======== ============ ======================================= ==============================

On each segment every coefficient is an analytic function of tau (closed form, exact CasADi
derivatives), so that a mesh node sits exactly at the apex (tau = 2, where kappa and beta have a
derivative jump) and a mesh uniform in tau is automatically graded where kappa is large
(ds/dtau is small at the apex). With kappa ds = dpsi_A the capstan equations in tau read

.. math:: T_\tau = (\sec\tfrac{\beta}{2}\, s_\tau - \alpha D\, \psi_\tau)\, S,\qquad
          \alpha D\, S_\tau = \psi_\tau\, T - s_\tau\, P,

[eq:tangential_force_balance], [eq:normal_force_balance] multiplied by ds/dtau; here
``s_tau = ds/dtau`` and ``psi_tau = |dpsi_A/dtau| = kappa s_tau``. The arc length s(tau) is a
Chebyshev quadrature (:func:`claspopt.clasp.kinematics.quadrature`, spectrally accurate).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..clasp import geometry as EQT
from ..clasp.kinematics import ClaspHalves, quadrature

__all__ = ["CapstanGeometry", "capstan_geometry", "COEFFICIENTS"]

#: names of the coefficients returned by :meth:`CapstanGeometry.at`
COEFFICIENTS = ("s", "s_tau", "psi_tau", "kappa", "beta", "sec_half_beta")


@dataclass(frozen=True)
class CapstanGeometry:
    """kappa, beta and the tau -> s map of the capstan for one (theta_A, theta_B), D = 1.

    Lengths are in units of D; multiply ``s``/``s_tau`` by D and divide ``kappa`` by D.
    """

    theta_A: float
    theta_B: float
    halves: ClaspHalves

    @property
    def p(self) -> float:
        return self.halves.p

    @property
    def q(self) -> float:
        return self.halves.q

    @property
    def half_length(self) -> float:
        """L_A, the arc length of A from touch-down to the apex (D = 1)."""
        return float(self.halves.A.total()[0] + self.halves.B.total()[0])

    @property
    def contact_length(self) -> float:
        """L = 2 L_A (D = 1)."""
        return 2.0 * self.half_length

    def segment(self, k: int) -> tuple[str, float, float]:
        """(half, t at the segment's start, t at its end) of segment ``k`` in 0..3."""
        # half A: asin(p/2) (u = 1/2), pi/2 - theta_A/2 (touch-down);
        # half B: pi/2 - theta_B/2 (u = 0, A's apex), asin(q/2) (u = 1/2)
        tA_lo, tA_hi = EQT.half_interval("A", self.theta_A, self.theta_B)
        tB_lo, tB_hi = EQT.half_interval("B", self.theta_A, self.theta_B)
        return [("A", tA_hi, tA_lo), ("B", tB_hi, tB_lo),
                ("B", tB_lo, tB_hi), ("A", tA_lo, tA_hi)][k]

    def at_segment(self, k: int, xi: np.ndarray) -> dict[str, np.ndarray]:
        """Coefficients at the local coordinates ``xi`` in [0, 1] of segment ``k`` (D = 1)."""
        half, t0, t1 = self.segment(k)
        xi = np.asarray(xi, dtype=float)
        t = t0 + (t1 - t0) * xi
        v = EQT.evaluate(half, t, self.p, self.q)
        jac = abs(t1 - t0)
        s_tau = v["dsA_dt"] * jac
        psi_tau = v["dpsiA_dt"] * jac
        # arc length of A measured from the apex, then from touch-down
        if half == "A":
            s_apex = self.halves.B.total()[0] + self.halves.A.cumulative(t)[0]
        else:
            s_apex = self.halves.B.cumulative(t)[0]
        LA = self.half_length
        s = LA - s_apex if k < 2 else LA + s_apex
        return {
            "s": np.asarray(s, dtype=float).reshape(xi.shape),
            "s_tau": s_tau,
            "psi_tau": psi_tau,
            "kappa": v["kappa_A"],
            "beta": v["beta_A"],
            # cos(beta_A/2) = sqrt(d^2 + y^2) / D, free of the cancellation in sqrt(1 - z^2)
            "sec_half_beta": 1.0 / np.hypot(v["d"], v["y"]),
        }

    def at(self, tau: np.ndarray) -> dict[str, np.ndarray]:
        """Coefficients at global parameters ``tau`` in [0, 4] (D = 1).

        A point on a segment boundary is evaluated on the segment to its right (the left one
        for tau = 4); the coefficients ``s_tau``/``psi_tau`` are one-sided there.
        """
        tau = np.atleast_1d(np.asarray(tau, dtype=float))
        k = np.clip(np.floor(tau).astype(int), 0, 3)
        out = {name: np.empty_like(tau) for name in COEFFICIENTS}
        for seg in range(4):
            m = k == seg
            if np.any(m):
                vals = self.at_segment(seg, tau[m] - seg)
                for name in COEFFICIENTS:
                    out[name][m] = vals[name]
        return out

    def turning_angle(self) -> float:
        r"""phi = \int kappa ds over the contact; equals pi - theta_A in closed form."""
        return float(np.pi - self.theta_A)

    def grooved_turning(self, n: int = 0) -> float:
        r"""\int kappa sec(beta/2) ds over the contact (SI eq:max_tension_delta_zero).

        Gauss-Legendre quadrature of the analytic integrand on each segment, the number of
        points doubled until two successive values agree to 1e-14 relative (``n`` > 0 fixes it).
        """
        if n > 0:
            return _grooved_turning(self, n)
        return _grooved_turning_cached(self.theta_A, self.theta_B)


@functools.lru_cache(maxsize=64)
def _grooved_turning_cached(theta_A: float, theta_B: float) -> float:
    return _grooved_turning(capstan_geometry(theta_A, theta_B), 0)


def _grooved_turning(g: CapstanGeometry, n: int) -> float:
    def quad(m: int) -> float:
        x, w = np.polynomial.legendre.leggauss(m)
        xi = (x + 1) / 2
        total = 0.0
        for k in (0, 1):
            c = g.at_segment(k, xi)
            total += 0.5 * float(np.dot(w, c["sec_half_beta"] * c["psi_tau"]))
        return 2.0 * total  # segments 2 and 3 mirror 0 and 1

    if n > 0:
        return quad(n)
    m, prev = 32, quad(16)
    while True:
        cur = quad(m)
        if abs(cur - prev) <= 1e-14 * abs(cur) or m >= 4096:
            return cur
        prev, m = cur, 2 * m


@functools.lru_cache(maxsize=64)
def capstan_geometry(theta_A: float, theta_B: float, rtol: float = 1e-14) -> CapstanGeometry:
    """The (cached) capstan geometry of the ideal clasp (SI Sec. 4.D).

    Parameters
    ----------
    theta_A, theta_B:
        Opening angles of the flexible tube A and of the rigid tube B, radians.
    rtol:
        Relative tolerance of the Chebyshev arc-length quadrature.
    """
    return CapstanGeometry(theta_A, theta_B, quadrature(theta_A, theta_B, rtol))
