r"""The NLP of method ``max_tension``: direct collocation of the rod's balance laws with a
contact force at every interior mesh node, friction in the cone, complementarity by an exact
penalty.

Window ``s = S (tau + sigma sin(pi tau)/pi)``, ``tau in [0, 1]`` on a uniform mesh of ``N``
intervals: the window length ``S`` and the mesh shift ``|sigma| <= 1/2`` are unknowns, so the
nodes can slide along the rod (a point contact sits exactly on a node wherever the physics
puts it; without the shift a one-node contact could not move to its neighbour, a local
optimum that gave K 15 % low at t0 = 0.01). States ``X = (x, y, theta, m, n_x, n_y)`` at the
mesh nodes (the value just after the node) and at the ``d`` Gauss-Legendre points of every
interval (:mod:`claspopt.numerics.collocation`). With ``s' = ds/dtau``:
``x' = s' e cos theta``, ``y' = s' e sin theta``, ``theta' = s' m / B``,
``m' = -s' e (t x n)``, ``n' = -s' (p r/|r| + f t)``.

Contact forces. At interior node ``k`` the cylinder pushes with ``w_k >= 0`` along the outward
radial unit vector and ``v_k`` along the tangent, so ``n`` jumps by ``-(w_k r_k/|r_k| + v_k
t_k)``; Coulomb ``|v_k| <= mu w_k``. Option ``line_pressure`` adds a line pressure ``p >= 0``
and friction ``|f| <= mu p`` at the collocation points (off by default: the variables are
fixed at 0 and the collocation gaps left free; then a line pressure is ``w_k`` per tributary
length). Non-penetration ``gap = (|r|^2 - R^2)/2 >= 0`` at the nodes (and with
``line_pressure`` at the collocation points); complementarity ``w_k gap_k = 0`` (and
``p gap = 0``) by the exact penalty ``rho sum w_k gap_k / T0`` added to the objective ``-T1/T0``
(both factors are nonnegative, so the penalty is zero exactly when complementarity holds).
At the nodes of a point contact (weights set by the solver, NLP parameters) the penalty also
holds ``w_k (r_k . t_k / R)^2``: the free-boundary condition of a point contact, tangency.
IPOPT with ``bound_relax_factor = 0`` keeps ``w_k >= 0`` and the cone exact.

Ends. Semi-infinite strands: ``n(0) = T0 e0``, ``n(1) x e1 = 0`` with ``T1 = n(1) . e1``,
the homoclinic tail moment :func:`claspopt.elastic_capstan.problem.tail_moment` at both ends,
and the window pinned at fixed polar angles ``psi0 = -90 deg - window``, ``psi1 = -90 deg + W
+ window`` (this removes the sliding of the window along the rod). Finite rod (``length``):
``S = length``, ``n(0) = T0 e0``, ``n(1) = T1 e1`` with ``T1`` prescribed, ``m = 0`` at both
ends; the objective is the penalty alone (a feasibility problem).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from ..numerics.collocation import (
    collocation_residuals,
    end_value,
    points_on_mesh,
    table,
)
from .problem import CapstanRodTerms, tail_moment

__all__ = ["Transcription", "NX", "PARAMS", "mesh_map", "stretch_of_mesh", "SIGMA_MAX"]

NX = 6  # x, y, theta, m, n_x, n_y
#: the NLP's scalar parameters, in order (then one tangency weight per interior node)
#: bound on the mesh shift sigma
SIGMA_MAX = 0.5
PARAMS = ("t0", "wrap", "mu", "bending", "radius", "rho", "window", "t1", "length")


@dataclass
class Transcription:
    """The built NLP (symbols, constraint blocks and their bounds' layout)."""

    n_intervals: int
    degree: int
    extensible: bool
    finite: bool
    nlp: dict = field(init=False)

    def __post_init__(self) -> None:
        N, d = self.n_intervals, self.degree
        self.table = table(d, "legendre")
        self.mesh = np.linspace(0.0, 1.0, N + 1)
        P = ca.SX.sym("p", len(PARAMS) + N - 1)  # the scalars, then the tangency weights
        par = {k: P[i] for i, k in enumerate(PARAMS)}
        tangency = P[len(PARAMS):]
        Xm = ca.SX.sym("Xm", NX, N + 1)
        Xc = ca.SX.sym("Xc", NX, N * d)
        F = {k: ca.SX.sym(k, n) for k, n in (("w", N - 1), ("v", N - 1), ("p", N * d),
                                             ("f", N * d))}
        S, T1, sig = ca.SX.sym("S"), ca.SX.sym("T1"), ca.SX.sym("sigma")
        # the rod model's terms give the stretch; B is a CasADi parameter here
        self.terms = CapstanRodTerms(1.0, self.extensible)
        dyn = self._dynamics(Xm, Xc, F, S, sig, par)
        ends = self._ends(Xm[:, 0], Xm[:, N], T1, par)
        R2 = par["radius"] ** 2
        gap = ((Xm[0, 1:N] ** 2 + Xm[1, 1:N] ** 2 - R2) / 2).T
        gap_c = ((Xc[0, :] ** 2 + Xc[1, :] ** 2 - R2) / 2).T
        mu = par["mu"]
        cone = ca.vertcat(mu * F["w"] - F["v"], mu * F["w"] + F["v"],
                          mu * F["p"] - F["f"], mu * F["p"] + F["f"])
        g = ca.vertcat(dyn, ends, gap, gap_c, cone)
        x = ca.vertcat(ca.vec(Xm), ca.vec(Xc), F["w"], F["v"], F["p"], F["f"], S, T1, sig)
        # line pressure times the length its collocation point stands for
        weight = np.tile(self.table.B, N) / N
        products = ca.vertcat(F["w"] * gap, S * weight * F["p"] * gap_c)
        # tangency r.t = 0 at the nodes of a point contact (weights set by the solver): a
        # one-node contact could otherwise cross the circle between the nodes (K 5 % high
        # at t0 = 0.01, N = 64)
        Xn = Xm[:, 1:N]
        slope = (Xn[0, :] * ca.cos(Xn[2, :]) + Xn[1, :] * ca.sin(Xn[2, :])).T / par["radius"]
        penalty = par["rho"] * (ca.sum1(products) + ca.dot(tangency, F["w"] * slope**2)
                                ) / par["t0"]
        objective = penalty if self.finite else -T1 / par["t0"] + penalty
        self.nlp = {"x": x, "p": P, "f": objective, "g": g}
        self.n_x, self.n_g = int(x.numel()), int(g.numel())
        self.n_eq = int(dyn.numel() + ends.numel())
        self._parts = ca.Function("parts", [x, P], [gap, gap_c, products / par["t0"]])

    def _rates(self, X: ca.SX, ds: ca.SX, bending: ca.SX, p: ca.SX, f: ca.SX) -> ca.SX:
        """``dX/dtau`` with ``ds = ds/dtau``, line pressure ``p`` (outward radial) and
        friction ``f`` (along the tangent)."""
        x, y, th, m, nx, ny = (X[i] for i in range(NX))
        c, s = ca.cos(th), ca.sin(th)
        e = self.terms.stretch(nx * c + ny * s)
        rad = ca.sqrt(x**2 + y**2)
        return ca.vertcat(ds * e * c, ds * e * s, ds * m / bending, -ds * e * (c * ny - s * nx),
                          -ds * (p * x / rad + f * c), -ds * (p * y / rad + f * s))

    def _dynamics(self, Xm: ca.SX, Xc: ca.SX, F: dict, S: ca.SX, sig: ca.SX,
                  par: dict) -> ca.SX:
        """Collocation equations, and continuity with the nodal force jumps."""
        N, d, tab = self.n_intervals, self.degree, self.table
        tc = points_on_mesh(self.mesh, tab.tau)
        g = []
        for k in range(N):
            h = float(self.mesh[k + 1] - self.mesh[k])
            Z = ca.horzcat(Xm[:, k], Xc[:, k * d:(k + 1) * d])
            rates = [self._rates(Xc[:, i], S * stretch_of_mesh(tc[i], sig, ca),
                                 par["bending"], F["p"][i], F["f"][i])
                     for i in range(k * d, (k + 1) * d)]
            g += collocation_residuals(Z, h, rates, tab)
            jump = ca.SX.zeros(NX)
            if k + 1 < N:
                xn = Xm[:, k + 1]
                rad = ca.sqrt(xn[0] ** 2 + xn[1] ** 2)
                w, v = F["w"][k], F["v"][k]
                jump[4] = w * xn[0] / rad + v * ca.cos(xn[2])
                jump[5] = w * xn[1] / rad + v * ca.sin(xn[2])
            g.append(end_value(Z, tab) - jump - Xm[:, k + 1])
        return ca.vertcat(*g)

    def _ends(self, a: ca.SX, b: ca.SX, T1: ca.SX, par: dict) -> ca.SX:
        """Boundary conditions at the window's (or the finite rod's) ends."""
        t0, W = par["t0"], par["wrap"]
        e1 = ca.vertcat(ca.cos(W), ca.sin(W))
        g = [a[4] - t0, a[5]]  # n(0) = T0 e0
        if self.finite:
            g += [a[3], b[3], b[4] - T1 * e1[0], b[5] - T1 * e1[1]]
            return ca.vertcat(*g)
        psi0 = -np.pi / 2 - par["window"]
        psi1 = -np.pi / 2 + W + par["window"]
        B, ext = par["bending"], self.extensible
        g += [-ca.sin(psi0) * a[0] + ca.cos(psi0) * a[1],
              a[3] - tail_moment(a[2], t0, B, ext, +1.0, ca),
              b[4] * e1[1] - b[5] * e1[0],
              T1 - (b[4] * e1[0] + b[5] * e1[1]),
              -ca.sin(psi1) * b[0] + ca.cos(psi1) * b[1],
              b[3] - tail_moment(b[2] - W, T1, B, ext, -1.0, ca)]
        return ca.vertcat(*g)

    # -- layout ----------------------------------------------------------------------------
    def unpack(self, x: np.ndarray) -> dict[str, Any]:
        """Split a decision vector into node states, collocation states, forces, S, T1 and
        the mesh shift."""
        N, d = self.n_intervals, self.degree
        o = NX * (N + 1)
        out: dict[str, Any] = {"Xm": x[:o].reshape((NX, N + 1), order="F")}
        out["Xc"] = x[o:o + NX * N * d].reshape((NX, N * d), order="F")
        o += NX * N * d
        for k, n in (("w", N - 1), ("v", N - 1), ("p", N * d), ("f", N * d)):
            out[k], o = x[o:o + n], o + n
        out["S"], out["T1"], out["sigma"] = float(x[-3]), float(x[-2]), float(x[-1])
        return out

    def pack(self, Xm: np.ndarray, Xc: np.ndarray, forces: dict[str, np.ndarray], S: float,
             T1: float, sigma: float = 0.0) -> np.ndarray:
        """The decision vector of the given pieces (inverse of :meth:`unpack`)."""
        return np.concatenate([Xm.ravel(order="F"), Xc.ravel(order="F"),
                               *(forces[k] for k in ("w", "v", "p", "f")), [S, T1, sigma]])

    def bounds(self, finite_length: float | None, t1: float | None,
               line_pressure: bool = False, frictionless: bool = False
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``lbx, ubx, lbg, ubg``: ``w, p >= 0``; ``S`` fixed for a finite rod; ``T1 > 0``
        (fixed when prescribed); ``|sigma| <= 1/2``; equalities, then gaps and cones
        ``>= 0``. Without ``line_pressure`` the pressure and its friction are fixed at 0 and
        the gaps at the collocation points are free (nodal forces only). ``frictionless``
        (mu = 0) fixes the friction variables at 0 and frees the cone rows (two opposite
        inequalities on v = 0 would break IPOPT's constraint qualification)."""
        N, d = self.n_intervals, self.degree
        lbx, ubx = np.full(self.n_x, -np.inf), np.full(self.n_x, np.inf)
        o = NX * (N + 1) + NX * N * d
        lbx[o:o + N - 1] = 0.0
        o += 2 * (N - 1)
        lbx[o:o + N * d] = 0.0
        if not line_pressure:
            ubx[o:o + 2 * N * d] = lbx[o:o + 2 * N * d] = 0.0
        if frictionless:
            lbx[o - (N - 1):o] = ubx[o - (N - 1):o] = 0.0
            lbx[o + N * d:o + 2 * N * d] = ubx[o + N * d:o + 2 * N * d] = 0.0
        lbx[-3], ubx[-3] = (finite_length, finite_length) if finite_length else (1e-3, 1e5)
        lbx[-2] = 1e-12
        if t1 is not None:
            lbx[-2] = ubx[-2] = t1
        lbx[-1], ubx[-1] = -SIGMA_MAX, SIGMA_MAX
        lbg, ubg = np.zeros(self.n_g), np.zeros(self.n_g)
        ubg[self.n_eq:] = np.inf
        if not line_pressure:
            lbg[self.n_eq + N - 1:self.n_eq + N - 1 + N * d] = -np.inf
        if frictionless:
            lbg[self.n_eq + N - 1 + N * d:] = -np.inf
        return lbx, ubx, lbg, ubg

    def pressure_slice(self) -> slice:
        """Where the line pressure and its friction sit in the decision vector."""
        N, d = self.n_intervals, self.degree
        o = NX * (N + 1) + NX * N * d + 2 * (N - 1)
        return slice(o, o + 2 * N * d)

    def points(self, S: float, sigma: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Arc lengths of the mesh nodes and of the collocation points for window ``S`` and
        mesh shift ``sigma``."""
        tc = points_on_mesh(self.mesh, self.table.tau)
        return S * mesh_map(self.mesh, sigma), S * mesh_map(tc, sigma)


    def gaps(self, x: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
        """Gaps at the interior nodes and at the collocation points, and the largest
        complementarity product (force times gap over T0; line pressure times its length)."""
        gap, gap_c, prod = self._parts(x, p)
        return (np.asarray(gap).ravel(), np.asarray(gap_c).ravel(),
                float(np.max(np.abs(np.asarray(prod)), initial=0.0)))

def mesh_map(tau: np.ndarray, sigma: float) -> np.ndarray:
    """The moving mesh ``s/S = tau + sigma sin(pi tau)/pi`` (ends fixed, monotone for
    ``|sigma| < 1``)."""
    return tau + sigma * np.sin(np.pi * tau) / np.pi


def stretch_of_mesh(tau: Any, sigma: Any, lib: Any = np) -> Any:
    """``d(s/S)/d tau = 1 + sigma cos(pi tau)`` of :func:`mesh_map`."""
    return 1 + sigma * lib.cos(np.pi * tau)
