"""Arc solutions of the rod on a cylinder: outputs, admissibility and invariants.

Every arc solution (from ``collocation`` or ``shooting``) is turned into a
:class:`~claspopt.result.Result` by :func:`arc_result`, which checks the four conditions under
which the one-arc contact assumed by SI Sec. 4.C is physical:

1. contact half-angle ``alpha >= 0`` (else the contact is a point),
2. arc pressure ``p1 = T e >= 0`` (``T = n3`` on the arc),
3. touch-down point force ``P = n1(s1-) >= 0`` (the jump of n1 at touch-down),
4. the free part does not penetrate the cylinder.

A failed condition gives ``success=False``, status ``"inadmissible_contact"`` and a message
that names it and suggests ``method = "complementarity"``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq

from ..result import Result, Status
from ..scene import Scene
from . import BENDING_MODULUS as BBAR
from .model import Geometry, Terms, n1_n3

__all__ = ["ArcSolution", "arc_result", "boundary_layer_length", "ADMISSIBILITY_TOL"]

#: tolerance of the admissibility checks (forces in EA, lengths in D)
ADMISSIBILITY_TOL = 1e-9
#: the paper's criterion of SI eq:boundary_layer_thickness_FEM
LAYER_EPS = 0.05


@dataclass
class ArcSolution:
    """A solution of the arc BVP: scalars and the free-part states ``free(tau)`` (4 x n).

    ``quad(fun)`` integrates ``fun(X)`` over the free part in ``s`` with the method's own
    quadrature, where ``X`` holds states at the method's nodes (or is ``None`` if unknown).
    """

    geom: Geometry
    terms: Terms
    s1: float
    n_y: float
    f_z: float
    c_z: float
    free: Callable[[np.ndarray], np.ndarray]
    nodes_tau: np.ndarray | None = None
    quad: Callable | None = None
    #: the states at touch-down (``tau = 1``) when the method has them as unknowns; then
    #: ``alpha``, ``phi`` and the forces need no evaluation of ``free``
    end: np.ndarray | None = None

    @property
    def theta1(self) -> float:
        """Tangent angle at touch-down."""
        if self.end is not None:
            return float(self.end[0])
        return float(self.free(np.array([1.0]))[0, 0])

    @property
    def stretch1(self) -> float:
        """Stretch on the arc (1 if inextensible)."""
        _, n3 = n1_n3(self.theta1, self.n_y, self.f_z)
        return float(self.terms.stretch(n3))

    @property
    def alpha(self) -> float:
        """Contact half-angle ``alpha = e (L/2 - s1)`` (SI Sec. 4.C)."""
        return self.stretch1 * (self.geom.length / 2 - self.s1)

    @property
    def phi(self) -> float:
        """Opening angle ``phi = pi - 2 alpha`` (radians)."""
        return math.pi - 2 * self.alpha

    def tension_arc(self) -> float:
        """Tension ``T = n3(s1)`` on the contact arc (= the arc pressure per unit ``e``)."""
        return float(n1_n3(self.alpha, self.n_y, self.f_z)[1])

    def point_force(self) -> float:
        """Normal point force at touch-down, ``P = n1(s1-) - n1(s1+) = n1(s1-)``."""
        return float(n1_n3(self.alpha, self.n_y, self.f_z)[0])

    def hamiltonian(self, theta: np.ndarray, kappa: np.ndarray) -> np.ndarray:
        """SI eq:hamiltonian in the variables of eq:theta..eq:u2:
        ``H = Bbar kappa^2/2 + n3`` (``+ n3^2/2`` when extensible)."""
        _, n3 = n1_n3(theta, self.n_y, self.f_z)
        return self.terms.hamiltonian(kappa, n3)

    def energy(self) -> float:
        """Elastic energy of the whole rod (both halves): bending plus, if extensible, strain."""
        terms = self.terms

        def dens(X: np.ndarray) -> np.ndarray:
            _, n3 = n1_n3(X[0], self.n_y, self.f_z)
            return terms.energy_density(X[1], terms.strain(n3))

        if self.quad is not None:
            free = self.quad(dens)
        else:  # dense Gauss-Legendre over the free part
            t, wq = np.polynomial.legendre.leggauss(200)
            tau = np.concatenate([(t + 1) / 4, (t + 3) / 4])
            free = self.s1 * float(np.sum(np.concatenate([wq, wq]) / 4 * dens(self.free(tau))))
        T, e = self.tension_arc(), self.stretch1
        arc = terms.energy_density(e, terms.strain(T)) * (self.geom.length / 2 - self.s1)
        return 2 * (free + arc)


def boundary_layer_length(arc: ArcSolution, eps: float = LAYER_EPS) -> float:
    """Boundary-layer length ``lambda1`` at touch-down by the paper's criterion
    SI eq:boundary_layer_thickness_FEM: the distance back from ``s1`` at which
    ``(|n| - n3(s)) / (|n| - n3(s1))`` has fallen to ``eps``. NaN-free: raises
    ``ValueError`` if the free part is too short for the criterion to be met."""
    nn = math.hypot(arc.n_y, arc.f_z)
    d1 = nn - arc.tension_arc()

    def ratio(x: float) -> float:
        tau = 1.0 - x / arc.s1
        th = arc.free(np.array([tau]))[0, 0]
        return (nn - n1_n3(th, arc.n_y, arc.f_z)[1]) / d1 - eps

    xs = np.linspace(0.0, arc.s1, 2001)
    # the scan in one vectorised evaluation of the interpolant (issue 12: the loop of 2001
    # scalar evaluations was half of the rod figures' time); the root is refined by brentq
    th = arc.free(1.0 - xs / arc.s1)[0]
    r = (nn - n1_n3(th, arc.n_y, arc.f_z)[1]) / d1 - eps
    below = np.nonzero(r <= 0)[0]
    if d1 <= 0 or below.size == 0:
        raise ValueError("the 5 % boundary-layer criterion is not met on the free part")
    i = int(below[0])
    return float(brentq(ratio, xs[i - 1], xs[i], xtol=1e-13))


def _free_samples(arc: ArcSolution, s: np.ndarray) -> dict[str, np.ndarray]:
    X = arc.free(s / arc.s1)
    n1, n3 = n1_n3(X[0], arc.n_y, arc.f_z)
    return {"theta": X[0], "curvature": X[1], "y": X[2], "z": X[3], "n1": n1, "n3": n3}


def _arc_arrays(arc: ArcSolution, n_points: int) -> dict[str, np.ndarray]:
    """The half rod sampled from the clamp: ``n_points`` (about) over the free part and the
    contact arc, in proportion to their lengths."""
    alpha, T, P, e = arc.alpha, arc.tension_arc(), arc.point_force(), arc.stretch1
    half = arc.geom.length / 2
    n_free = int(max(n_points * arc.s1 / max(half, arc.s1), 11))
    s_free = np.linspace(0.0, arc.s1, n_free)
    fr = _free_samples(arc, s_free)
    n_arc = max(int(n_points - s_free.size), 2) if alpha > 0 else 0
    sig = np.linspace(arc.s1, half, n_arc)[1:] if n_arc else np.zeros(0)
    th_arc = alpha - e * (sig - arc.s1)
    arrays = {
        "s": np.concatenate([s_free, sig]),
        "y": np.concatenate([fr["y"], -np.sin(th_arc)]),
        "z": np.concatenate([fr["z"], arc.c_z + np.cos(th_arc)]),
        "theta": np.concatenate([fr["theta"], th_arc]),
        "curvature": np.concatenate([fr["curvature"], np.full(sig.size, e)]),
        "n1": np.concatenate([fr["n1"], np.zeros(sig.size)]),
        "n3": np.concatenate([fr["n3"], np.full(sig.size, T)]),
        "contact_pressure": np.concatenate([np.zeros(s_free.size), np.full(sig.size, T * e)]),
        "point_force_s": np.array([arc.s1]),
        "point_force": np.array([P]),
    }
    if arc.terms.extensible:
        arrays["strain"] = arrays["n3"].copy()
    arrays["centreline"] = np.stack([arrays["y"], arrays["z"]], axis=1)
    return arrays


def _arc_values(arc: ArcSolution, clamp_curvature: float) -> dict[str, Any]:
    """Scalar outputs, the free-part gap and the Hamiltonian invariants (checked on the
    method's nodes plus a fine uniform grid)."""
    alpha, T, P, e = arc.alpha, arc.tension_arc(), arc.point_force(), arc.stretch1
    tau_chk = np.linspace(0.0, 1.0, 4001)
    if arc.nodes_tau is not None:
        tau_chk = np.union1d(tau_chk, arc.nodes_tau)
    Xc = arc.free(tau_chk)
    gap = np.hypot(Xc[2], Xc[3] - arc.c_z) - 1.0
    H = arc.hamiltonian(Xc[0], Xc[1])
    H_arc = float(arc.hamiltonian(np.array(alpha), np.array(e)))
    nn = math.hypot(arc.n_y, arc.f_z)
    return {
        "phi_deg": math.degrees(arc.phi),
        "contact": "arc",
        "contact_half_angle": alpha,
        "contact_half_angle_deg": math.degrees(alpha),
        "s_touchdown": arc.s1,
        "c_z": arc.c_z,
        "f_z": arc.f_z,
        "clamp_force_y": -arc.n_y,
        "clamp_force_z": -arc.f_z,
        "clamp_moment": BBAR * clamp_curvature,
        "internal_force_norm": nn,
        "tension_arc": T,
        "arc_pressure": T * e,
        "point_force_touchdown": P,
        "min_gap_free": float(gap.min()),
        "hamiltonian": float(H[0]),
        "hamiltonian_drift": float(np.max(np.abs(H - H[0]))),
        "hamiltonian_jump_touchdown": float(H_arc - H[-1]),
        "energy": arc.energy(),
        "lambda_elastica": math.sqrt(BBAR / nn),
        "lambda_fem_fit": 1.0 / (2.63 * math.sqrt(nn)),
    }


def _failed_conditions(arc: ArcSolution, min_gap: float) -> list[str]:
    """The admissibility conditions of the module docstring that the solution violates."""
    tol, alpha, T, P, e = (ADMISSIBILITY_TOL, arc.alpha, arc.tension_arc(), arc.point_force(),
                           arc.stretch1)
    failed = []
    if alpha < -tol:
        failed.append(f"contact half-angle alpha = {alpha:.6g} < 0 (the rod touches the "
                      "cylinder at a single point, not along an arc)")
    if T * e < -tol:
        failed.append(f"arc pressure p1 = {T * e:.6g} < 0 (the rod would have to be pulled "
                      "onto the cylinder along the arc)")
    if P < -tol:
        failed.append(f"touch-down point force P = {P:.6g} < 0")
    if min_gap < -1e-8:
        failed.append(f"the free part penetrates the cylinder (minimum gap {min_gap:.3g})")
    return failed


def arc_result(scene: Scene, arc: ArcSolution, n_points: int) -> Result:
    """Values, arrays, invariants and admissibility of an arc solution (SI Sec. 4.C)."""
    arrays = _arc_arrays(arc, n_points)
    values = _arc_values(arc, float(arrays["curvature"][0]))
    failed = _failed_conditions(arc, values["min_gap_free"])
    if not failed:
        try:
            lam1 = boundary_layer_length(arc)
            values["lambda1"] = lam1
            values["lambda1_over_lambda"] = lam1 / values["lambda_elastica"]
        except ValueError:
            pass
    res = Result(model=scene.model, method=scene.method, effects=scene.effects,
                 params=dict(scene.params), success=not failed,
                 status=Status.INADMISSIBLE_CONTACT if failed else Status.SUCCESS,
                 values=values, arrays=arrays)
    res.values["admissible"] = not failed
    if failed:
        res.message = ("the arc solution of SI Sec. 4.C is not physical: " + "; ".join(failed)
                       + '. Use method = "complementarity", which finds the contact set.')
    else:
        res.message = "one contact arc (SI Sec. 4.C), admissible"
    res.interpolants = {k: CubicSpline(arrays["s"], arrays[k])
                        for k in ("theta", "curvature", "y", "z")
                        if np.all(np.diff(arrays["s"]) > 0)}
    return res
