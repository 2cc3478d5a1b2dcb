"""Ideal orthogonal clasp by shooting (SI Sec. 4.D).

Two parametrisations of the same EQT ODE system (option ``parametrisation``):

``angle`` (default)
    Event-free: by the monotone parameter u of :mod:`claspopt.clasp.geometry`, in which the
    chord is closed-form and the arc lengths and x-coordinates are quadratures
    (:func:`claspopt.clasp.kinematics.quadrature`). Each quadrature is a Chebyshev interpolant
    of its (analytic) integrand on the two halves of the u-interval, with the degree doubled
    until the trailing coefficients fall below ``rtol``; its integral is exact for the
    interpolant (spectral accuracy).
``arclength``
    The paper's ODE in s with the stopping event y = 0, integrated by SciPy's DOP853
    (:mod:`claspopt.clasp.ode`).
"""

from __future__ import annotations

import time

import numpy as np

from ..result import Result, SolverError, Status
from ..scene import Scene
from . import geometry as G
from .kinematics import ClaspHalves, profile_maxima_one, quadrature
from .ode import rhs, solve_arclength
from .shooting_arrays import add_arrays, grid

# ClaspHalves and quadrature live in .kinematics (shared with the capstan); they are
# re-exported because the shooting is their first user (claspopt.clasp.bench imports them here)
__all__ = ["solve", "ClaspHalves", "quadrature", "scalar_values", "closure"]



def _max_profiles(h: ClaspHalves) -> np.ndarray:
    """Maxima over the contact of the profiles Lambda_A, Lambda_B (per unit tension),
    kappa_A, kappa_B (D = 1).

    The end values are exact; interior local maxima are located on the Chebyshev series
    (sampled eight times finer than its degree, then at the real roots of its derivative)
    and evaluated directly (:func:`claspopt.clasp.kinematics.profile_maxima_one`: the
    batch's :func:`~claspopt.clasp.kinematics.profile_maxima` for one point).
    """
    return profile_maxima_one(h)


def scalar_values(thA, D, TA, TB, totals, kappa_A, kappa_B, peaks) -> dict:
    """The scalar outputs in physical units from dimensionless (D = 1) pieces, for one point
    (floats) or many (NumPy arrays, :func:`claspopt.solve_batch`).

    ``totals`` = (L_A, L_B, X_A): half-lengths and the x-extent of A's contact;
    ``kappa_A`` = (apex, touch-down) and the same for B; ``peaks`` = maxima of
    (Lambda_A/T_A, Lambda_B/T_B, kappa_A, kappa_B).
    """
    L_A, L_B, X_A = totals
    return {
        "tension_A": TA,
        "tension_B": TB,
        "tension_ratio": TB / TA,
        "contact_halflength_A": L_A * D,
        "contact_halflength_B": L_B * D,
        "contact_length_A": 2 * L_A * D,
        "contact_length_B": 2 * L_B * D,
        "tip_gap": (np.sin(thA / 2) + X_A - 1.0) * D,
        "curvature_A_apex": kappa_A[0] / D,
        "curvature_B_apex": kappa_B[0] / D,
        "curvature_A_touchdown": kappa_A[1] / D,
        "curvature_B_touchdown": kappa_B[1] / D,
        "max_curvature_A": peaks[2] / D,
        "max_curvature_B": peaks[3] / D,
        "max_line_pressure_A": TA * peaks[0] / D,
        "max_line_pressure_B": TB * peaks[1] / D,
    }


def _scalar_values(*args) -> dict:
    """:func:`scalar_values` of one point, as Python floats."""
    return {k: float(v) for k, v in scalar_values(*args).items()}


def _series_values(h: ClaspHalves, thA: float, D: float, TA: float, TB: float) -> dict:
    """Scalar outputs straight from the Chebyshev series, without any output grid."""
    # half B spans u in [0, 1/2] (x = -1: A's apex, B's touch-down); half A spans [1/2, 1]
    # (x = +1: A's touch-down, B's apex)
    ends = {"A": h.A.ends, "B": h.B.ends}
    return _scalar_values(thA, D, TA, TB, h.totals[:3],
                          (ends["B"][2, 0], ends["A"][2, 1]), (ends["A"][3, 1], ends["B"][3, 0]),
                          tuple(_max_profiles(h)))


def _grid_values(g: dict, thA: float, D: float, TA: float, TB: float) -> dict:
    """Scalar outputs from a grid (the ``arclength`` parametrisation)."""
    kA, kB = g["kappa_A"], g["kappa_B"]
    return _scalar_values(thA, D, TA, TB,
                          (g["cum_dsA_dt"][-1], g["cum_dsB_dt"][-1], g["cum_dxA_dt"][-1]),
                          (kA[0], kA[-1]), (kB[-1], kB[0]),
                          (g["lam_A"].max(), g["lam_B"].max(), kA.max(), kB.max()))


#: the closure of the chord at A's apex from the integrated x-extents is checked to this
#: multiple of rtol (in D): the integrals are converged to rtol relative to their O(1) size,
#: the closure sums three of them; measured: at most 6e-16 over the 1-degree grid of
#: [1, 179]^2 at rtol 1e-13, 2e-3 for the old rounding at 180 - 1e-13 deg
CLOSURE_FACTOR = 1e3
#: the same for ``arclength``, whose accuracy is DOP853's *global* error: measured up to 2e-10
#: relative in the apex chord at rtol 1e-13 on correct solutions (2, 2) deg, 3e-2 on the
#: wrong ones (178, 0.01) deg (the state at the stopping event, where ds_B/ds_A ~ 1/theta_B)
ARCLENGTH_FACTOR = 1e5


def closure(thA: float, thB: float, X_A: float, X_B: float) -> float:
    """Chord closure error at A's apex (u = 0), from the *integrated* x-extents alone (D = 1).

    There the chord is ``(x_A - x_B, 0, cos(theta_B/2))`` with ``x_A - x_B =
    sin(theta_A/2) + X_A - X_B``, which must equal ``sin(theta_B/2)``. A cheap invariant for
    both modes (no grid): it fails when the quadrature covers the wrong u-range (a rounded
    theta near 180 deg) or when the ODE's apex state is wrong (``arclength`` with a
    near-singular apex curvature), which the chord length on a grid cannot see there.
    """
    return abs(np.sin(thA / 2) + X_A - X_B - np.sin(thB / 2))


def solve(scene: Scene) -> Result:
    """Solve an ``ideal_clasp`` scene by shooting. See the module docstring.

    With ``options.shooting.arrays = false`` only the scalar outputs are computed (for sweeps):
    no arrays and no grid diagnostics (``chord_length_error``, ``x_force_error``,
    ``theta_*_end_deg``). Both modes report ``stats["closure_error"]`` (:func:`closure`) and
    fail with ``invariant_violated`` when it exceeds ``CLOSURE_FACTOR * rtol`` (``arclength``: also
    when the apex chord ``sin(theta_B/2)`` is off by more than ``ARCLENGTH_FACTOR * rtol``
    relative to itself).
    """
    prm = scene.params
    opts = scene.method_options("shooting")
    t_start = time.perf_counter()
    thA, thB = np.radians(prm["theta_A_deg"]), np.radians(prm["theta_B_deg"])
    eA, eB = G.supplement(prm["theta_A_deg"]), G.supplement(prm["theta_B_deg"])
    D, TA, rho = prm["diameter"], prm["tension_A"], prm["radius_ratio_A"]
    TB = TA * np.sin(eA / 2) / np.sin(eB / 2)  # T_A cos(theta_A/2) / cos(theta_B/2)
    if opts["parametrisation"] == "arclength":
        g, stats = _arclength_grid(thA, thB, opts["rtol"], opts["n_points"])
        values = _grid_values(g, thA, D, TA, TB)
        X_A, X_B = g["cum_dxA_dt"][-1], g["cum_dxB_dt"][-1]
        apex = abs(g["d"][0] / np.sin(thB / 2) - 1)
    else:
        halves = quadrature(thA, thB, opts["rtol"], supplements=(eA, eB))
        values = _series_values(halves, thA, D, TA, TB)
        stats = {"chebyshev_degree": halves.degree}
        g = grid(halves, opts["n_points"]) if opts["arrays"] else None
        X_A, X_B = halves.totals[2:]
        apex = 0.0
    # a diagnostic in stats (values are the outputs every method of the model reports)
    stats.update({"solve_time_s": time.perf_counter() - t_start,
                  "parametrisation": opts["parametrisation"],
                  "closure_error": float(closure(thA, thB, X_A, X_B)) * D})
    arc = opts["parametrisation"] == "arclength"
    tol = (ARCLENGTH_FACTOR if arc else CLOSURE_FACTOR) * opts["rtol"]
    ok = stats["closure_error"] / D <= tol and apex <= tol
    status = Status.SUCCESS if ok else Status.INVARIANT_VIOLATED
    msg = f"EQT shooting ({opts['parametrisation']} parametrisation)"
    if not ok:
        msg += (f": chord closure at A's apex {stats['closure_error'] / D:.1e} D, apex chord "
                f"relative error {apex:.1e} > {tol:.0e}; the angles are too close to a "
                "degenerate limit for this parametrisation")
    res = Result(model=scene.model, method=scene.method, effects=scene.effects,
                 params=dict(prm), success=ok, status=status, message=msg,
                 values=values, stats=stats)
    if g is not None:
        add_arrays(res, g, D, TA, TB, rho, prm["strand_length"], thA, thB, eA)
    return res


def _arclength_grid(thA: float, thB: float, rtol: float, n_points: int):
    """The grid of :func:`_grid` computed from the paper's ODE in arc length."""
    sol = solve_arclength(thA, thB, rtol=rtol)
    if sol.status != 1 or len(sol.t_events[0]) == 0:
        raise SolverError(f"EQT ODE did not reach the apex event: {sol.message}",
                          Status.EVENT_NOT_REACHED)
    L = float(sol.t_events[0][0])
    s = np.linspace(L, 0.0, n_points)  # increasing u = decreasing s
    v = sol.sol(s)
    v[:, 0] = sol.y_events[0][0]
    xa, y, xb, z, sb = v
    y = np.maximum(y, 0.0)
    TB = np.cos(thA / 2) / np.cos(thB / 2)
    d = xa - xb
    r = np.array([rhs(0.0, v[:, i], 1.0, TB) for i in range(n_points)]).T
    dd = r[0] - r[2]
    dpsiA = np.abs((r[1] * d - y * dd) / (d**2 + y**2))
    dpsiB = np.abs((r[3] * d - z * dd) / (d**2 + z**2))
    L_B = float(sb[0])
    g = {
        "u": np.sin(np.arctan2(y, d)) / np.cos(thA / 2),
        "d": d, "y": y, "z": z,
        "dsA_dt": np.ones(n_points), "dsB_dt": r[4],
        "dpsiA_dt": dpsiA, "dpsiB_dt": dpsiB,
        "kappa_A": dpsiA, "kappa_B": dpsiB / r[4],
        "beta_A": 2 * np.arctan2(z, np.hypot(d, y)), "beta_B": 2 * np.arctan2(y, np.hypot(d, z)),
        "lam_A": dpsiA / (2 * np.hypot(d, y)), "lam_B": dpsiB / r[4] / (2 * np.hypot(d, z)),
        "cum_dsA_dt": L - s, "cum_dsB_dt": L_B - sb,
        "cum_dxA_dt": xa[0] - xa, "cum_dxB_dt": xb[0] - xb,
    }
    # x_A at u=1 is sin(theta_A/2) + tot - cum: consistent with xa since xa(s=0)=sin(thA/2)
    return g, {"ode_steps": int(sol.t.size), "ode_rhs_evals": int(sol.nfev)}
