r"""EQT kinematics of the ideal orthogonal clasp (SI Sec. 4.D), in closed form.

Notation (SI Sec. 4.D): segment A lies in the x-y plane, segment B in the x-z plane; a contact
chord joins ``r_A = (x_A, y, 0)`` to ``r_B = (x_B, 0, z)``; with the mirror points
``(x_A, -y, 0)`` and ``(x_B, 0, -z)`` the four chords of length D form an equilateral
quadrilateral tetrahedron (EQT). The tangent angles obey the geometric relation
[eq:geometric_relation] ``x_A - x_B = y cot(psi_A) = z cot(psi_B)``.

The conserved x-force [eq:force_balance_clasp_integral] ``T_A sin(psi_A) + T_B sin(psi_B)`` and
the initial conditions [eq:initial_conditions] give, with the tension ratio
``T_B/T_A = cos(theta_A/2)/cos(theta_B/2)``, the *linear* relation between the two angles

.. math::  \sin\psi_A = p\,u,\qquad \sin\psi_B = q\,(1-u),\qquad
           p=\cos\tfrac{\theta_A}{2},\ q=\cos\tfrac{\theta_B}{2},\ 0\le u\le 1,

where u = 1 at A's touch-down (B's apex) and u = 0 at A's apex (B's touch-down). Eliminating
the angles from the unit chord ``(d, y, z)/D`` with ``y = d tan psi_A``, ``z = d tan psi_B``:

.. math:: (d, y, z) = \frac{D}{Q}\,(c_A c_B,\ s_A c_B,\ c_A s_B),\qquad
          Q = \sqrt{1 - s_A^2 s_B^2},

(``s_A = sin psi_A`` etc.). The chord is therefore an explicit function of the monotone
parameter u; only the arc lengths and the x-coordinates need a quadrature
(:mod:`claspopt.clasp.kinematics`):
``ds_A = |dy|/cos psi_A``, ``ds_B = |dz|/cos psi_B``, ``dx_A = tan psi_A |dy|``,
``dx_B = tan psi_B |dz|``. This is the event-free reparametrisation of the EQT ODE
[eq:curve_A]-[eq:curve_B]: the stopping criterion [eq:stopping_criteria] is u = 0.

Closed forms at the corners of the diamond (derived from the expressions above, tested):

* touch-down of A (u = 1): ``kappa_A = 1/D``, ``beta_A = 0``, ``Lambda_A = T_A/(2D)``,
  chord ``d = D sin(theta_A/2)``;
* apex of A (u = 0): ``kappa_A = 1/(D sin(theta_B/2))``, ``beta_A = pi - theta_B``,
  ``Lambda_A = T_A / (2 D sin^2(theta_B/2))``;

and the same with A and B swapped. In particular the tube A violates its own
non-self-intersection condition ``1 - kappa D/2 >= 0`` at its apex whenever theta_B < 60 deg.

For a quadrature that is smooth up to the degenerate limits theta -> 0 the u-interval is split
at u = 1/2 and each half is parametrised by the angle whose cosine vanishes in that limit:
psi_A on [1/2, 1] and psi_B on [0, 1/2].
"""

from __future__ import annotations

import functools
import math
import threading
from collections.abc import Callable

import casadi as ca
import numpy as np

from ..numerics.chebyshev import first_kind_points

__all__ = ["half_functions", "OUTPUTS", "supplement"]

#: names of the outputs of the functions returned by :func:`half_functions`
OUTPUTS = (
    "u", "d", "y", "z", "psi_A", "psi_B",
    "dsA_dt", "dsB_dt", "dxA_dt", "dxB_dt", "dpsiA_dt", "dpsiB_dt",
    "kappa_A", "kappa_B", "beta_A", "beta_B", "lam_A", "lam_B",
)


#: common subexpression elimination: a quarter fewer instructions, bit-identical outputs
#: (it only removes repeated operations; measured on the sample function)
_CSE = {"cse": True}


@functools.cache
def half_functions() -> dict[str, ca.Function]:
    """CasADi functions ``f(t, p, q) -> vertcat(OUTPUTS)`` (D = 1) for the two halves.

    ``"A"``: t = psi_A on u in [1/2, 1]; ``"B"``: t = psi_B on u in [0, 1/2]. Derivatives with
    respect to t are exact (CasADi AD); ``ds*_dt`` etc. are magnitudes (>= 0).
    """
    t, p, q = ca.SX.sym("t"), ca.SX.sym("p"), ca.SX.sym("q")
    funcs = {}
    for half in ("A", "B"):
        if half == "A":
            sa, cA = ca.sin(t), ca.cos(t)
            u = sa / p
            sb = q * (1 - u)
            cB = ca.sqrt(1 - sb**2)
            psi_A, psi_B = t, ca.asin(sb)  # asin(sin t) would lose precision near pi/2
        else:
            sb, cB = ca.sin(t), ca.cos(t)
            u = 1 - sb / q
            sa = p * u
            cA = ca.sqrt(1 - sa**2)
            psi_A, psi_B = ca.asin(sa), t
        Q = ca.sqrt(1 - sa**2 * sb**2)
        d, y, z = cA * cB / Q, sa * cB / Q, cA * sb / Q
        dy, dz = ca.fabs(ca.jacobian(y, t)), ca.fabs(ca.jacobian(z, t))
        dsA, dsB = dy / cA, dz / cB
        dpsiA, dpsiB = ca.fabs(ca.jacobian(psi_A, t)), ca.fabs(ca.jacobian(psi_B, t))
        kA, kB = dpsiA / dsA, dpsiB / dsB
        # half EQT angles: sin(beta_A/2) = z/D; the cosine sqrt(d^2 + y^2)/D has no
        # cancellation where beta -> pi (sqrt(1 - z^2) would)
        cbA, cbB = ca.sqrt(d**2 + y**2), ca.sqrt(d**2 + z**2)
        out = [
            u, d, y, z, psi_A, psi_B,
            dsA, dsB, sa / cA * dy, sb / cB * dz, dpsiA, dpsiB,
            kA, kB, 2 * ca.atan2(z, cbA), 2 * ca.atan2(y, cbB), kA / (2 * cbA), kB / (2 * cbB),
        ]
        funcs[half] = ca.Function(f"eqt_half_{half}", [t, p, q], [ca.vertcat(*out)],
                                  ["t", "p", "q"], ["outputs"], _CSE)
    return funcs


#: rows sampled by :func:`sample_function`
SERIES_ROWS = ("dsA_dt", "dsB_dt", "dxA_dt", "dxB_dt", "lam_A", "lam_B", "kappa_A", "kappa_B")


@functools.cache
def sample_function(n: int) -> ca.Function:
    """Everything the quadrature needs in one CasADi call, as one flat vector.

    ``F(e_A, e_B) -> v`` of the supplements ``e = pi - theta`` (radians, see
    :func:`supplement`) with, in order: the SERIES_ROWS at the n+1 Chebyshev points
    of the first kind of half A (column-major (8, n+1): point by point), the same for half B,
    the profiles (Lambda_A, Lambda_B, kappa_A, kappa_B) evaluated directly at the two ends
    (small u, large u) of half A, then of half B (column-major (4, 2) each), and the half-widths
    |t1 - t0|/2 of both halves. One flat output keeps the per-call overhead (conversion to
    NumPy) to a single copy; the Chebyshev algebra is done in NumPy on the result.

    In the supplements ``p = cos(theta_A/2) = sin(e_A/2)`` and the touch-down end
    ``pi/2 - theta_A/2 = e_A/2`` keep their relative accuracy as theta -> 180 deg, where
    ``cos(theta/2)`` of a rounded theta does not (issue 10: 4.7 % error in L_B at
    180 - 1e-13 deg, the end of half A no longer at u = 1).
    """
    x = first_kind_points(n)
    eA, eB = ca.SX.sym("e_A"), ca.SX.sym("e_B")
    p, q = ca.sin(eA / 2), ca.sin(eB / 2)
    t, ps, qs = ca.SX.sym("t"), ca.SX.sym("p"), ca.SX.sym("q")
    idx = [OUTPUTS.index(r) for r in SERIES_ROWS]
    ends = {"A": (ca.asin(p / 2), eA / 2), "B": (eB / 2, ca.asin(q / 2))}
    samples, end_values, jacs = [], [], []
    for half in ("A", "B"):
        o = half_functions()[half](t, ps, qs)
        t0, t1 = ends[half]
        f1 = ca.Function(f"rows_{half}", [t, ps, qs], [o[idx]]).map(n + 1)
        samples.append(ca.vec(f1(t0 + (t1 - t0) * (ca.DM(x).T + 1) / 2, p, q)))
        f_end = ca.Function(f"ends_{half}", [t, ps, qs], [o[idx[4:]]]).map(2)
        end_values.append(ca.vec(f_end(ca.horzcat(t0, t1), p, q)))
        jacs.append(ca.fabs(t1 - t0) / 2)
    return ca.Function(f"eqt_samples_{n}", [eA, eB],
                       [ca.vertcat(*samples, *end_values, *jacs)], ["e_A", "e_B"],
                       ["samples"], _CSE)


_LOCAL = threading.local()


def _buffer(key: tuple, make: Callable[[], ca.Function]) -> tuple[Callable, list, np.ndarray]:
    """A CasADi ``FunctionBuffer`` of ``make()`` (zero-copy evaluation into NumPy memory, three
    times cheaper than a call plus conversion), cached per ``key`` and per thread (so that
    thread pools are safe): ``(evaluate, input arrays to fill, output array)``."""
    cache = _LOCAL.__dict__.setdefault("buffers", {})
    if key not in cache:
        f = make()
        buf, ev = f.buffer()
        args = [np.zeros(f.nnz_in(i)) for i in range(f.n_in())]
        res = np.zeros(f.nnz_out(0))
        for i, a in enumerate(args):
            buf.set_arg(i, memoryview(a))
        buf.set_res(0, memoryview(res))
        cache[key] = (buf, ev, args, res)
    _, ev, args, res = cache[key]
    return ev, args, res


def samples(n: int, e_A: float, e_B: float) -> np.ndarray:
    """Evaluate :func:`sample_function` (n) at the supplements (radians): a new flat array."""
    ev, args, res = _buffer(("samples", n), lambda: sample_function(n))
    args[0][0], args[1][0] = e_A, e_B
    ev()
    return res.copy()


def supplement(theta_deg: float | np.ndarray) -> float | np.ndarray:
    """``pi - theta`` in radians from theta in degrees, to full relative accuracy.

    For theta >= 90 deg, ``180 - theta`` is exact in floating point (Sterbenz's lemma), so
    the supplement keeps every digit as theta -> 180 deg, where ``pi - radians(theta)`` keeps
    none; below 90 deg the supplement exceeds pi/2 and both forms are equally accurate.
    """
    if np.ndim(theta_deg) == 0:  # the single solve: plain floats, 20x cheaper than where
        th = float(theta_deg)
        return math.radians(180.0 - th) if th >= 90.0 else math.pi - math.radians(th)
    th = np.asarray(theta_deg, dtype=float)
    return np.where(th >= 90.0, np.radians(180.0 - th), np.pi - np.radians(th))


def half_interval(half: str, theta_A: float, theta_B: float) -> tuple[float, float]:
    """The t-interval of a half, ordered by increasing u (angles in radians).

    The end at the touch-down of the half's tube is ``pi/2 - theta/2`` exactly (not
    ``asin(cos(theta/2))``, which loses all precision as theta -> 0).
    """
    if half == "A":
        return float(np.arcsin(np.cos(theta_A / 2) / 2)), float(np.pi / 2 - theta_A / 2)
    return float(np.pi / 2 - theta_B / 2), float(np.arcsin(np.cos(theta_B / 2) / 2))


def evaluate_matrix(half: str, t: np.ndarray, p: float, q: float) -> np.ndarray:
    """All OUTPUTS of one half at the points ``t`` (D = 1), as rows: (len(OUTPUTS), len(t))."""
    t = np.asarray(t, dtype=float).ravel()
    n = t.size
    ev, args, res = _buffer(("grid", half, n), lambda: half_functions()[half].map(n))
    args[0][:], args[1][:], args[2][:] = t, p, q  # map(n) repeats every input n times
    ev()
    # the mapped output is (len(OUTPUTS), n), column-major
    return res.reshape(n, len(OUTPUTS)).T.copy()


def evaluate(half: str, t: np.ndarray, p: float, q: float) -> dict[str, np.ndarray]:
    """Evaluate all OUTPUTS of one half at the points ``t`` (D = 1)."""
    return dict(zip(OUTPUTS, evaluate_matrix(half, t, p, q), strict=True))
