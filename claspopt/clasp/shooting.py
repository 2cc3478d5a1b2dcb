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
from collections.abc import Callable, Iterator, Mapping

import numpy as np
from scipy.interpolate import CubicSpline

from ..result import Result, SolverError, Status
from ..scene import Scene
from . import geometry as G
from .kinematics import INTEGRANDS, ClaspHalves, profile_maxima, quadrature
from .ode import rhs, solve_arclength

# ClaspHalves and quadrature live in .kinematics (shared with the capstan); they are
# re-exported because the shooting is their first user (claspopt.clasp.bench imports them here)
__all__ = ["solve", "ClaspHalves", "quadrature", "scalar_values", "closure"]



def _grid(h: ClaspHalves, n_points: int) -> dict[str, np.ndarray]:
    """Geometry and cumulative integrals on a grid ordered by increasing u (D = 1): the
    :data:`geometry.OUTPUTS` and ``cum_<integrand>`` as rows of one matrix (two
    concatenations instead of one per key)."""
    nb = n_points // 2 + 1
    na = n_points - nb + 1
    parts = []
    for series, n, base in ((h.B, nb, np.zeros(4)), (h.A, na, h.B.total())):
        t = np.linspace(series.t0, series.t1, n)
        cum = series.cumulative_uniform(n) + base[:, None]
        parts.append(np.vstack([G.evaluate_matrix(series.half, t, h.p, h.q), cum]))
    # drop the duplicated point u = 1/2
    rows = np.hstack([parts[0], parts[1][:, 1:]])
    names = (*G.OUTPUTS, *(f"cum_{k}" for k in INTEGRANDS))
    return dict(zip(names, rows, strict=True))


def _max_profiles(h: ClaspHalves) -> np.ndarray:
    """Maxima over the contact of the profiles Lambda_A, Lambda_B (per unit tension),
    kappa_A, kappa_B (D = 1).

    The end values are exact; interior local maxima are located on the Chebyshev series
    (sampled eight times finer than its degree, then at the real roots of its derivative)
    and evaluated directly (:func:`claspopt.clasp.kinematics.profile_maxima`, here for one
    point: the batch runs the same code).
    """
    coef = np.stack([h.A.profile_coef, h.B.profile_coef])[None]
    ends = np.stack([h.A.ends, h.B.ends])[None]
    intervals = np.array([[[h.A.t0, h.A.t1], [h.B.t0, h.B.t1]]])
    return profile_maxima(coef, ends, h.degree, np.array([h.p]), np.array([h.q]), intervals)[0]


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
        g = _grid(halves, opts["n_points"]) if opts["arrays"] else None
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
        _add_arrays(res, g, D, TA, TB, rho, prm["strand_length"], thA, thB, eA)
    return res


def _add_arrays(res: Result, g: dict, D: float, TA: float, TB: float, rho: float,
                strand: float, thA: float, thB: float, eA: float) -> None:
    """Grid diagnostics, arrays and interpolants from the grid ``g`` (D = 1) into ``res``."""
    tot = g["cum_dsA_dt"][-1], g["cum_dsB_dt"][-1], g["cum_dxA_dt"][-1], g["cum_dxB_dt"][-1]
    s_A = g["cum_dsA_dt"]  # from A's apex (u = 0)
    s_B = tot[1] - g["cum_dsB_dt"]  # from B's apex (u = 1)
    x_B = tot[3] - g["cum_dxB_dt"]  # x_B = 0 at B's apex
    x_A = np.sin(thA / 2) + tot[2] - g["cum_dxA_dt"]
    y, z = g["y"], g["z"]
    # invariants along the solution, from the *integrated* x-coordinates
    dx = x_A - x_B
    p = np.sin(eA / 2)
    fx = np.sin(np.arctan2(y, dx)) + (TB / TA) * np.sin(np.arctan2(z, dx))
    res.values.update({
        "theta_A_end_deg": float(np.degrees(np.pi - 2 * np.arctan2(y[-1], dx[-1]))),
        "theta_B_end_deg": float(np.degrees(np.pi - 2 * np.arctan2(z[0], dx[0]))),
        "chord_length_error": float(np.max(np.abs(np.sqrt(dx**2 + y**2 + z**2) - 1.0))),
        "x_force_error": float(np.max(np.abs(fx - p)) / p),
    })
    res.arrays = _arrays(D, TA, TB, rho, strand, thA, thB, u=g["u"], s_A=s_A * D,
                         s_B=s_B * D, x_A=x_A * D, y=y * D, x_B=x_B * D, z=z * D,
                         kappa_A=g["kappa_A"] / D, kappa_B=g["kappa_B"] / D,
                         beta_A=g["beta_A"], beta_B=g["beta_B"],
                         lam_A=TA * g["lam_A"] / D, lam_B=TB * g["lam_B"] / D)
    res.interpolants = _interpolants(res.arrays)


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


#: 19 points of a straight strand from its outer end (1) to the touch-down (0, excluded)
_STRAND = np.linspace(1.0, 0.0, 20)[:-1]


def _arrays(D, TA, TB, rho, strand, thA, thB, **a) -> dict[str, np.ndarray]:
    """Half-segment arrays plus the rebuilt four segments, contact line and contact set."""
    out = {
        "u": a["u"],
        "s_A": a["s_A"], "s_B": a["s_B"],
        "curvature_A": a["kappa_A"], "curvature_B": a["kappa_B"],
        "beta_A": a["beta_A"], "beta_B": a["beta_B"],
        "line_pressure_A": a["lam_A"], "line_pressure_B": a["lam_B"],
    }
    zeros = np.zeros_like(a["u"])
    rA = np.stack([a["x_A"], a["y"], zeros], axis=1)  # segment A+, by increasing u
    rB = np.stack([a["x_B"], zeros, a["z"]], axis=1)  # segment B+
    out["chord_A"], out["chord_B"] = rA, rB
    mirror_y, mirror_z = np.array([1, -1, 1]), np.array([1, 1, -1])
    # full centrelines: strand -> touch-down (+) -> apex -> touch-down (-) -> strand
    dirA = np.array([-np.cos(thA / 2), np.sin(thA / 2), 0.0])
    dirB = np.array([np.cos(thB / 2), 0.0, np.sin(thB / 2)])
    segA = rA[::-1]  # from A's touch-down (u=1) down to apex (u=0)
    tdA = rA[-1]
    strand_s = strand * _STRAND  # arc length along a straight strand, outer end first
    stA = tdA + np.outer(strand_s, dirA)
    fullA = np.vstack([stA, segA, (segA * mirror_y)[::-1][1:], (stA * mirror_y)[::-1]])
    sA = a["s_A"]
    sfullA = np.concatenate([sA[-1] + strand_s, sA[::-1], -sA[1:], -(sA[-1] + strand_s)[::-1]])
    segB = rB  # from B's touch-down (u=0) to apex (u=1)
    tdB = rB[0]
    stB = tdB + np.outer(strand_s, dirB)
    fullB = np.vstack([stB, segB, (segB * mirror_z)[::-1][1:], (stB * mirror_z)[::-1]])
    sB = a["s_B"]
    sfullB = np.concatenate([sB[0] + strand_s, sB, -sB[::-1][1:], -(sB[0] + strand_s)[::-1]])
    out["centreline_A"], out["arc_A"] = fullA, sfullA
    out["centreline_B"], out["arc_B"] = fullB, sfullB
    # the contact line: chord points dividing each chord in the ratio R_A : R_B
    pp = rA + rho * (rB - rA)  # A+ B+
    pm = rA + rho * (rB * mirror_z - rA)  # A+ B-
    mp = rA * mirror_y + rho * (rB - rA * mirror_y)  # A- B+
    mm = rA * mirror_y + rho * (rB * mirror_z - rA * mirror_y)  # A- B-
    # loop: A+B+ (u 1->0), A-B+ (0->1), A-B- (1->0), A+B- (0->1), closed
    out["contact_line"] = np.vstack([pp[::-1], mp[1:], mm[::-1][1:], pm[1:]])
    sa, sb = a["s_A"], a["s_B"]
    out["contact_set"] = np.vstack([
        np.stack([sa, sb], 1)[::-1], np.stack([-sa, sb], 1)[1:],
        np.stack([-sa, -sb], 1)[::-1][1:], np.stack([sa, -sb], 1)[1:],
    ])
    return out


class _LazySplines(Mapping):
    """Cubic-spline interpolants, each built on first access (they cost more than the solve)."""

    def __init__(self, factories: dict[str, Callable[[], CubicSpline]]):
        self._factories = factories
        self._built: dict[str, CubicSpline] = {}

    def __getitem__(self, key: str) -> CubicSpline:
        if key not in self._built:
            self._built[key] = self._factories[key]()
        return self._built[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._factories)

    def __len__(self) -> int:
        return len(self._factories)


def _interpolants(arr: dict[str, np.ndarray]) -> Mapping[str, CubicSpline]:
    """Cubic-spline interpolants of the per-tube profiles against arc length from the apex:
    ``curvature_A(s_A)``, ``beta_A``, ``line_pressure_A``, the same for B, ``s_B_of_s_A``.
    Outside the sampled range (0 <= s <= the contact half-length) they return NaN: the
    profiles are not defined beyond touch-down, and a spline would extrapolate wildly."""
    sA, sB = arr["s_A"], arr["s_B"][::-1]
    fac: dict[str, Callable[[], CubicSpline]] = {}
    for key in ("curvature", "beta", "line_pressure"):
        fac[f"{key}_A"] = lambda k=key: CubicSpline(sA, arr[f"{k}_A"], extrapolate=False)
        fac[f"{key}_B"] = lambda k=key: CubicSpline(sB, arr[f"{k}_B"][::-1],
                                                    extrapolate=False)
    fac["s_B_of_s_A"] = lambda: CubicSpline(sA, arr["s_B"], extrapolate=False)
    return _LazySplines(fac)
