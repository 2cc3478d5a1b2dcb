"""First iterates of the line-contact method from sampled centrelines.

Any pair of sampled half-rods (``s_A, x_A, z_A, s_B, y_B, z_B`` of the output contract, e.g.
method ``bvp``'s point-contact solution of the same scene without ``thinning``) with contact
ends ``a``, ``b`` and the wall distance ``h``: tangent angle, curvature and axial force from
the samples' finite differences, the stretch and moment of the thinned rod at that force
and curvature (no pressure), the internal force of each free part
a constant (its vertical part ``+-f_z``, its horizontal part the least-squares fit of the
axial relation over the free part), linear from the apex value across the contact part; the
contact curve a straight line from ``(0, b)`` to ``(a, 0)``, ``beta = b``.
"""

from __future__ import annotations

import numpy as np

from . import lc_law as law
from .lc_model import LineModel, LineProblem

__all__ = ["set_guess"]


def _rod(s: np.ndarray, u: np.ndarray, z: np.ndarray, EA: float, EI: float,
         thinned: bool, neo: bool) -> tuple:
    """Samples ``(s, u, z, theta, m, lam, N)``: the axial force of the samples' own law
    (thinned or not; linear or neo-Hookean ``W'``), ``m`` and ``lam`` those of the thinned
    rod at that force and curvature."""
    du, dz = np.gradient(u, s), np.gradient(z, s)
    th = np.unwrap(np.arctan2(dz, du))
    th -= th[0]
    lam = np.hypot(du, dz)
    kappa = np.gradient(th, s)
    N = law.axial_force(lam, EA, neo) - (EI * kappa ** 2 / lam ** 3 if thinned else 0.0)
    for _ in range(20):  # lam of the thinned law at (N, kappa), m = EI kappa / lam^2
        lam = law.free_stretch(N, EI * kappa / lam ** 2, EA, EI, neo)
    return s, u, z, th, EI * kappa / lam ** 2, lam, N


def _force(G: tuple, nz: float, split: float) -> tuple[float, float]:
    """Horizontal internal force of the free part and the axial force at the apex."""
    s, _, _, th, m, lam, N = G
    sel = s > split + 0.5 * (s[-1] - split)
    c = np.cos(th[sel])
    H = float(np.sum((N[sel] - nz * np.sin(th[sel])) * c) / max(np.sum(c ** 2), 1e-12))
    return H, float(N[0])


def _states(G: tuple, s: np.ndarray, H: float, nz: float, N0: float, split: float
            ) -> np.ndarray:
    ss, u, z, th, m, _, _ = G
    w = np.clip(s / max(split, 1e-9), 0.0, 1.0)
    return np.array([np.interp(s, ss, u), np.interp(s, ss, z), np.interp(s, ss, th),
                     np.interp(s, ss, m), N0 + (H - N0) * w, nz * w])


def set_guess(model: LineModel, arrays: dict, a: float, b: float, h: float,
              f_z: float | None = None, thinned: bool = False) -> None:
    """Set the initial values of ``model`` from the sampled centrelines ``arrays`` (and the
    load ``f_z`` when the problem prescribes ``h``); ``thinned``: the samples are a thinned
    solution (their axial force has the ``EI kappa^2/lam^3`` term), else a plain
    extensible one (method ``bvp``'s point contact)."""
    P: LineProblem = model.prob
    fz = P.f_z if P.f_z is not None else f_z
    if fz is None:
        raise ValueError("f_z: the problem prescribes h; give the first iterate's f_z")
    if P.f_z is None:
        model.opti.set_initial(model.f_z, fz)
    GA = _rod(*(np.asarray(arrays[k], float) for k in ("s_A", "x_A", "z_A")), P.EA_A, P.EI_A,
              thinned, P.neo_hookean)
    GB = _rod(*(np.asarray(arrays[k], float) for k in ("s_B", "y_B", "z_B")), P.EA_B, P.EI_B,
              thinned, P.neo_hookean)
    HA, NA0 = _force(GA, fz, a)
    HB, NB0 = _force(GB, -fz, b)

    def y_contact(t: np.ndarray) -> np.ndarray:
        sa, sb = a * t, b * (1 - t)
        return np.vstack([_states(GA, sa, HA, fz, NA0, a),
                          _states(GB, sb, HB, -fz, NB0, b), sa, sb,
                          np.interp(sb, GB[0], GB[5])])

    def z_contact(t: np.ndarray) -> np.ndarray:
        return np.vstack([np.log(np.interp(a * t, GA[0], GA[5])), np.full(t.size, b)])

    model.C.set_initial(y_contact, z_contact)
    model.FA.set_initial(lambda t: _states(GA, a + (P.half_A - a) * t, HA, fz, NA0, a))
    model.FB.set_initial(lambda t: _states(GB, b + (P.half_B - b) * t, HB, -fz, NB0, b))
    for var, val in ((model.a, a), (model.b, b), (model.h, h)):
        model.opti.set_initial(var, val)
