r"""Capstan by shooting: the saturated linear IVP of SI Sec. 4.F.

With ``finite_radius`` the maximal-tension equilibrium saturates the friction inequality,
P = S/mu, and (T, S) solve the linear IVP [eq:tangential_force_balance_sat],
[eq:normal_force_balance_sat] with [eq:IC] T(0) = T0, S(0) = 0. In the parameter tau of
:mod:`claspopt.capstan.geometry` (``M y_tau = A(tau) y``, ``M = diag(1, alpha D)``, so that
nothing is divided by alpha):

.. math:: T_\tau = (G\, s_\tau - \alpha D\, \psi_\tau)\, S,\qquad
          \alpha D\, S_\tau = \psi_\tau T - s_\tau S/\mu ,

with G = sec(beta/2) (``groove``) or 1. Without ``finite_radius``: the alpha -> 0 model
[eq:max_tension_delta_zero] ``T_tau = mu G psi_tau T``; without ``friction``: T constant.

The IVP is solved segment by segment (4 segments, the apex is a segment boundary) by Chebyshev
spectral collocation (:func:`claspopt.numerics.chebyshev.lobatto_unit_interval`): on n+1
Chebyshev-Lobatto points the linear system ``(M (x) D_xi - A) Y = 0`` with the rows of the
initial point replaced by the initial values is solved directly (a dense LU of size 2(n+1));
n is doubled (16, 32, 64) until the trailing
Chebyshev coefficients of the solution fall below ``rtol``, else the piece is bisected
(chebfun-style adaptivity, which resolves the touch-down layer of width ~mu alpha D for small
alpha). Spectral accuracy, no Python in any time-stepping loop. The geometry at the nodes
is cached per (scene, piece, n), so that re-solves with new (mu, alpha, T0) cost only the LU solves.

The Result also carries the reduced-model closed forms of :mod:`claspopt.capstan.closed_forms`
(``tension_ratio_alpha0``, ``tension_ratio_classic``).
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..numerics.chebyshev import lobatto_unit_interval, tail_and_scale
from ..result import Result, SolverError, Status
from ..scene import Scene
from .closed_forms import closed_forms
from .geometry import CapstanGeometry, capstan_geometry
from .terms import CapstanTerms, build_terms

__all__ = ["solve", "Shooter"]


def _solve(K: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Dense solve. NumPy's solve is fastest for small systems, but for ~100 unknowns its
    multithreaded BLAS was 60x slower than SciPy's on a loaded 2-core machine (measured)."""
    if K.shape[0] < 60:
        return np.linalg.solve(K, rhs)
    return scipy.linalg.solve(K, rhs, check_finite=False, overwrite_a=True)


@dataclass
class Shooter:
    """A built shooting problem: geometry and terms fixed, (mu, alpha, D, T0) free."""

    geom: CapstanGeometry
    model: CapstanTerms
    rtol: float = 1e-13
    max_pieces: int = 64

    def __post_init__(self) -> None:
        self._nodes: dict[tuple[int, float, float, int], dict[str, np.ndarray]] = {}
        self._start: dict[tuple[int, float, float], int] = {}
        self._split: set[tuple[int, float, float]] = set()  # pieces known to need bisection

    def nodes(self, k: int, a: float, b: float, n: int) -> dict[str, np.ndarray]:
        """Geometry at the n+1 Lobatto points of [a, b] in segment k (cached)."""
        key = (k, a, b, n)
        if key not in self._nodes:
            xi = lobatto_unit_interval(n)[0]
            c = self.geom.at_segment(k, a + (b - a) * xi)
            c["tau"] = k + a + (b - a) * xi
            # tau-derivatives of the piece: d/dxi_local = (b - a) d/dxi
            c["s_tau"] = c["s_tau"] * (b - a)
            c["psi_tau"] = c["psi_tau"] * (b - a)
            self._nodes[key] = c
        return self._nodes[key]

    def _system(self, c: dict[str, np.ndarray], prm: dict[str, float], direction: int):
        """Mass diagonal and A(tau) blocks of the saturated linear system at the nodes."""
        m = self.model
        D = prm["D"]
        cd = {**c, "s_tau": c["s_tau"] * D}
        if not m.has("friction"):
            return [1.0], [[np.zeros_like(c["s_tau"])]]
        a = m.tension_rate(cd, {"S": 1.0, "T": 0.0}, prm)
        if not m.has("finite_radius"):
            # saturated reduced cone: S = direction * mu * kappa T
            kap = c["psi_tau"] / (c["s_tau"] * D)
            return [1.0], [[a * direction * prm["mu"] * kap]]
        fr = m.get("finite_radius")
        # alpha D S_tau = psi_tau T - s_tau P with P = direction * S / mu (saturated cone)
        b = -fr.shear_residual(cd, {"T": 1.0, "P": 0.0}, 0.0, prm)
        e = -fr.shear_residual(cd, {"T": 0.0, "P": direction / prm["mu"]}, 0.0, prm)
        return [1.0, prm["alpha"] * D], [[np.zeros_like(c["s_tau"]), a], [b, e]]

    def _piece(self, k: int, a: float, b: float, n: int, y_in: np.ndarray,
               prm: dict[str, float], direction: int):
        _, Dxi, V = lobatto_unit_interval(n)
        c = self.nodes(k, a, b, n)
        mass, A = self._system(c, prm, direction)
        ms, N = len(mass), n + 1
        K = np.zeros((ms * N, ms * N))
        diag = np.arange(N)
        for i in range(ms):
            K[i * N:(i + 1) * N, i * N:(i + 1) * N] = mass[i] * Dxi
            for j in range(ms):
                K[i * N + diag, j * N + diag] -= A[i][j]
        rhs = np.zeros(ms * N)
        row = 0 if direction > 0 else n  # the initial point of the integration
        for i in range(ms):
            K[i * N + row, :] = 0.0
            K[i * N + row, i * N + row] = 1.0
            rhs[i * N + row] = y_in[i]
        Y = _solve(K, rhs).reshape(ms, N)
        coef = Y @ V.T
        tail, scale = tail_and_scale(coef, axis=1)
        scale = np.maximum(scale, 1e-300)
        return Y, c, bool(np.all(tail <= self.rtol * scale)), coef

    def _segment(self, k: int, y_in: np.ndarray, prm: dict[str, float], direction: int):
        """Adaptive pieces of segment k: degree 16..64, else bisect (chebfun-like)."""
        todo = [(0.0, 1.0)]
        pieces, degree = [], 0
        while todo:
            a, b = todo.pop()
            can_split = len(pieces) + len(todo) < self.max_pieces
            ok = False
            if (k, a, b) not in self._split or not can_split:
                n = self._start.get((k, a, b), 16)
                while True:
                    Y, c, ok, coef = self._piece(k, a, b, n, y_in, prm, direction)
                    if ok or n >= 64:
                        break
                    n *= 2
            if not ok and can_split:
                self._split.add((k, a, b))
                mid = 0.5 * (a + b)
                # integrate the half next to the initial point first
                todo += [(mid, b), (a, mid)] if direction > 0 else [(a, mid), (mid, b)]
                continue
            self._start[(k, a, b)] = n
            degree = max(degree, n)
            pieces.append((Y, c, ok, (k, a, b, coef)))
            y_in = Y[:, -1] if direction > 0 else Y[:, 0]
        if direction < 0:
            pieces = pieces[::-1]
        Y = np.concatenate([p[0] if i == 0 else p[0][:, 1:] for i, p in enumerate(pieces)],
                           axis=1)
        c = {key: np.concatenate([p[1][key] if i == 0 else p[1][key][1:]
                                  for i, p in enumerate(pieces)]) for key in pieces[0][1]}
        return Y, c, [p[3] for p in pieces], degree, all(p[2] for p in pieces)

    def run(self, mu: float, alpha: float, D: float = 1.0, T0: float = 1.0,
            direction: int = 1) -> dict[str, object]:
        """Integrate the saturated IVP over the contact (eq:tangential_force_balance_sat,
        eq:normal_force_balance_sat, eq:IC).

        Parameters
        ----------
        mu, alpha, D, T0:
            Friction coefficient, radius ratio R_A/D, diameter and touch-down tension.
        direction:
            +1: touch-down at s = 0 (tau = 0); -1: sliding towards s = 0, the IVP starts at
            s = L and the saturated shear is S = -mu P.

        Returns
        -------
        dict
            ``end`` (the states at the lift-off end), ``parts`` (per segment: node values and
            geometry), ``series`` (Chebyshev pieces for :meth:`interpolate`), ``degree``,
            ``pieces``, ``converged``.
        """
        prm = {"mu": mu, "alpha": alpha, "D": D}
        fr = self.model.has("finite_radius")
        y = np.array([T0, 0.0]) if fr else np.array([T0])
        segs = range(4) if direction > 0 else range(3, -1, -1)
        parts, degree, ok = {}, 0, True
        series: list[tuple[int, float, float, np.ndarray]] = []
        for k in segs:
            Y, c, ser, n, good = self._segment(k, y, prm, direction)
            degree, ok = max(degree, n), ok and good
            series += ser
            y = Y[:, -1] if direction > 0 else Y[:, 0]
            parts[k] = (Y, c)
        return {"parts": parts, "degree": degree, "pieces": len(series), "converged": ok,
                "end": y, "series": series}

    @staticmethod
    def interpolate(out: dict[str, object], tau: np.ndarray) -> np.ndarray:
        """The states (T[, S]) of a :meth:`run` at parameters ``tau`` (Chebyshev series).

        A point on a piece boundary takes the first piece that contains it.
        """
        tau = np.atleast_1d(np.asarray(tau, dtype=float))
        series = out["series"]
        ms = series[0][3].shape[0]
        res = np.full((ms, tau.size), np.nan)
        for k, a, b, coef in series:
            xi = tau - k
            m = np.isnan(res[0]) & (xi >= a - 1e-15) & (xi <= b + 1e-15)
            if np.any(m):
                x = 1.0 - 2.0 * (xi[m] - a) / (b - a)
                res[:, m] = np.polynomial.chebyshev.chebval(x, coef.T)
        return res


@functools.lru_cache(maxsize=32)
def _shooter(theta_A: float, theta_B: float, effects: tuple[str, ...], rtol: float,
             max_pieces: int) -> Shooter:
    return Shooter(capstan_geometry(theta_A, theta_B), build_terms(effects), rtol, max_pieces)


def solve(scene: Scene) -> Result:
    """Solve a ``capstan`` scene by shooting (see the module docstring).

    Returns
    -------
    Result
        values ``tension_liftoff`` (T at lift-off / T0), ``shear_liftoff`` (S on the contact
        side of lift-off, in the sliding direction), ``liftoff_delta_weight`` (alpha D S(L-)),
        ``pressure_touchdown`` P(0+), ``max_interior_impulse`` (0 by construction),
        ``contact_length``, ``tension_ratio_alpha0``, ``tension_ratio_classic``,
        ``min_capstan_coefficient`` (min of G - alpha kappa D on the nodes); arrays ``s``,
        ``tension``, ``shear``, ``pressure``, ``curvature``, ``beta``.
    """
    prm = scene.params
    opts = scene.method_options("shooting")
    t0 = time.perf_counter()
    thA, thB = np.radians(prm["theta_A_deg"]), np.radians(prm["theta_B_deg"])
    sh = _shooter(float(thA), float(thB), tuple(sorted(scene.effects)), opts["rtol"],
                  opts["max_pieces"])
    mu, alpha, D, T0 = prm["mu"], prm["alpha"], prm["diameter"], prm["tension_touchdown"]
    direction = -1 if opts["reverse"] else 1
    t1 = time.perf_counter()
    out = sh.run(mu, alpha, D, T0, direction)
    t_solve = time.perf_counter() - t1
    status = Status.SUCCESS if out["converged"] else Status.NOT_CONVERGED
    res = _result(scene, sh, out, direction, status)
    res.stats.update({"solve_time_s": t_solve, "setup_time_s": t1 - t0,
                      "chebyshev_degree": out["degree"], "chebyshev_pieces": out["pieces"]})
    if not out["converged"]:
        res.message = (
            f"capstan/shooting: Chebyshev pieces did not reach rtol={opts['rtol']:g} with "
            f"max_pieces={opts['max_pieces']} per segment (alpha={alpha:g}, mu={mu:g}: the "
            "touch-down layer of width ~mu*alpha*D is too thin; use the reduced model or raise "
            "max_pieces); the arrays are the last, unconverged iterate")
        raise SolverError(res.message, status, res)
    return res


def _result(scene: Scene, sh: Shooter, out: dict, direction: int, status: Status) -> Result:
    """The Result of a :meth:`Shooter.run`; ``status`` says whether its pieces converged
    (an unconverged run is the last iterate of a failed solve)."""
    prm = scene.params
    mu, alpha, D, T0 = prm["mu"], prm["alpha"], prm["diameter"], prm["tension_touchdown"]
    m = sh.model
    fr, fric = m.has("finite_radius"), m.has("friction")
    cols: dict[str, list[np.ndarray]] = {k: [] for k in
                                         ("tau", "s", "tension", "shear", "pressure", "curvature",
                                          "beta", "coef")}
    for k in range(4):
        Y, c = out["parts"][k]
        sl = slice(0, None) if k == 0 else slice(1, None)
        T = Y[0]
        kap = c["kappa"] / D
        if fr:
            S = Y[1]
            P = direction * S / mu
        elif fric:
            S = direction * mu * kap * T
            P = kap * T
        else:
            S = np.zeros_like(T)
            P = kap * T
        G = c["sec_half_beta"] if m.has("groove") else np.ones_like(T)
        coefficient = G - (alpha * D * kap if fr else 0.0)
        for name, arr in (("tau", c["tau"]), ("s", c["s"] * D), ("tension", T), ("shear", S),
                          ("pressure", P),
                          ("curvature", kap), ("beta", c["beta"] if m.has("groove")
                                               else np.zeros_like(T)),
                          ("coef", coefficient)):
            cols[name].append(np.asarray(arr)[sl])
    arrays = {k: np.concatenate(v) for k, v in cols.items() if k != "coef"}
    coef = np.concatenate(cols["coef"])
    T, S, P = arrays["tension"], arrays["shear"], arrays["pressure"]
    lo, td = (-1, 0) if direction > 0 else (0, -1)  # lift-off index, touch-down index
    shear_lo = float(direction * S[lo]) if fr else 0.0
    values = {
        "tension_liftoff": float(T[lo] / T0),
        "shear_liftoff": shear_lo,
        "liftoff_delta_weight": alpha * D * shear_lo,
        "pressure_touchdown": float(P[td]),
        "pressure_liftoff": float(P[lo]),
        "touchdown_delta_weight": 0.0,
        "max_interior_impulse": 0.0,
        "contact_length": sh.geom.contact_length * D,
        **closed_forms(sh.geom, mu),
        "min_capstan_coefficient": float(coef.min()),
    }
    return Result(model=scene.model, method=scene.method, effects=scene.effects,
                  params=dict(prm), success=status.converged, status=status,
                  message="saturated IVP by Chebyshev spectral collocation", values=values,
                  arrays=arrays, stats={})
