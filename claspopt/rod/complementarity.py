"""Method ``complementarity``: the rod on a cylinder with no assumption on the contact set.

MPCC strategy (documented choice): the complementarity conditions ``gap >= 0``,
``pressure >= 0``, ``gap * pressure = 0`` are the KKT conditions of the *energy minimum with a
non-penetration constraint*. We minimise the potential of the half rod,

    Pi = int_0^{L/2} Bbar kappa^2 / 2 ds  (+ int eps^2/2 ds, effect ``extensible``)  - f_z c_z,

(with ``f_z`` prescribed; with ``c_z`` prescribed the last term is dropped and ``c_z`` is
fixed), over the centreline of the half rod discretised by Gauss-Legendre collocation
(CasADi ``collocation_coeff``; states ``theta, y, z``, controls ``kappa`` and, if
extensible, the axial strain ``eps``), subject to the clamp (SI eq:BC_*_free, left),
the symmetry conditions ``y(L/2) = 0``, ``theta(L/2) = 0`` and the non-penetration constraint
``(|r - c|^2 - 1)/2 >= 0`` at every mesh node. IPOPT's multipliers of these inequalities are
the nodal contact forces (``>= 0`` by construction: ``bound_relax_factor = 0``), and they
vanish where the gap is open, so complementarity holds exactly at the solution; the contact
set (arc, point, two points) is read off the active set (:mod:`claspopt.rod.contact`).

Accuracy: energy and clamp forces converge like ``h^2``; the contact extent read from the
active nodes only to ``~h``. For an arc the half-angle is therefore computed from the clamp
force through the conserved Hamiltonian (SI eq:hamiltonian, as the paper remarks at the end
of SI Sec. 4.C), taken as its median over the free part (the clamp value itself is spoiled by
an unresolved clamp layer at high load), which inherits the ``h^2`` accuracy; a result whose
Hamiltonian and active-set half-angles differ by more than two intervals fails with status
``mesh_not_converged``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import casadi as ca
import numpy as np

from ..numerics.collocation import (
    collocation_residuals,
    end_value,
    interval_quadrature,
    points_on_mesh,
    table,
)
from ..numerics.continuation import SolveAt, warm_start
from ..numerics.ipopt import ipopt_options, solve_checked, warm_start_options
from ..result import Result, SolverError, Status
from ..scene import Scene
from .contact import classify_contact, contact_result
from .loading import reach_scene_load
from .model import Geometry, Terms, string_guess

__all__ = ["ContactNLP", "solve", "classify_contact", "contact_result", "built"]


@dataclass
class ContactNLP:
    """The built energy-minimisation NLP of the half rod (reusable for any rod and load).

    Decision vector: ``theta, y, z`` at the mesh nodes and at the collocation points, then
    the terms' controls at the collocation points (``kappa``; ``eps`` only with
    ``extensible``), then ``c_z``.
    """

    n_intervals: int
    degree: int
    terms: Terms
    tol: float = 1e-10
    max_iter: int = 500
    nlp: dict = field(init=False)

    def __post_init__(self) -> None:
        N, d = self.n_intervals, self.degree
        self.table = table(d, "legendre")
        self.tau_c = self.table.tau
        P = ca.SX.sym("p", 4)  # L, w, theta_c, f_load
        L, w, thc, f_load = (P[i] for i in range(4))
        Xm = ca.SX.sym("Xm", 3, N + 1)  # theta, y, z at mesh nodes
        Xc = ca.SX.sym("Xc", 3, N * d)
        # one symbol per control of the present terms: an absent effect builds none
        U = {name: ca.SX.sym(name, N * d) for name, kind in self.terms.variables.items()
             if kind == "control"}
        c_z = ca.SX.sym("c_z")
        g, energy = self._half_rod(Xm, Xc, U, L / 2 / N)
        n_eq_dyn = sum(int(gi.numel()) for gi in g)
        g.append(ca.vertcat(Xm[0, 0] - thc, Xm[1, 0] + w / 2, Xm[2, 0]))  # clamp
        g.append(ca.vertcat(Xm[0, N], Xm[1, N]))  # symmetry plane
        gap = (Xm[1, :] ** 2 + (Xm[2, :] - c_z) ** 2 - 1) / 2
        g.append(gap.T)
        x = ca.vertcat(ca.vec(Xm), ca.vec(Xc), *U.values(), c_z)
        self.nlp = {"x": x, "p": P, "f": energy - f_load * c_z, "g": ca.vertcat(*g)}
        self.n_x, self.n_g = x.numel(), self.nlp["g"].numel()
        self.i_clamp = n_eq_dyn  # theta, y, z clamp rows
        self.i_gap = n_eq_dyn + 5
        self.n_strain = N * d if "eps" in U else 0
        self._fenergy = ca.Function("energy", [x, P], [energy])
        self._solvers: dict[bool, ca.Function] = {}

    def _half_rod(self, Xm: ca.SX, Xc: ca.SX, U: dict[str, ca.SX], h: ca.SX
                  ) -> tuple[list, ca.SX]:
        """Collocation of ``theta' = -kappa``, ``y' = e cos theta``, ``z' = e sin theta`` on
        every interval of length ``h``, continuity, and the stored energy (the terms'
        densities by the collocation quadrature)."""
        d, tab, terms = self.degree, self.table, self.terms
        g: list = []
        energy: Any = 0
        for k in range(self.n_intervals):
            Z = ca.horzcat(Xm[:, k], Xc[:, k * d:(k + 1) * d])
            rates, dens = [], []
            for i in range(k * d, (k + 1) * d):
                v = {name: u[i] for name, u in U.items()}
                e, th = terms.stretch(v.get("eps")), Xc[0, i]
                rates.append(ca.vertcat(-v["kappa"], e * ca.cos(th), e * ca.sin(th)))
                dens.append(terms.energy_density(v["kappa"], v.get("eps")))
            g += collocation_residuals(Z, h, rates, tab)
            g.append(end_value(Z, tab) - Xm[:, k + 1])
            energy += interval_quadrature(h, dens, tab)
        return g, energy

    def solver(self, warm: bool) -> ca.Function:
        """The IPOPT ``nlpsol`` (cold or warm-start options), built on first use."""
        if warm not in self._solvers:
            opts = ipopt_options(tol=self.tol, max_iter=self.max_iter,
                                 **(warm_start_options() if warm else {}))
            self._solvers[warm] = ca.nlpsol("rod_contact", "ipopt", self.nlp, opts)
        return self._solvers[warm]

    @property
    def s_nodes_unit(self) -> np.ndarray:
        """Mesh nodes as fractions of the half length."""
        return np.linspace(0.0, 1.0, self.n_intervals + 1)

    def unpack(self, x: np.ndarray) -> dict[str, np.ndarray]:
        """Split a decision vector into node states, controls and ``c_z``."""
        N, d = self.n_intervals, self.degree
        out: dict[str, Any] = {}
        out["Xm"] = x[:3 * (N + 1)].reshape((3, N + 1), order="F")
        o = 3 * (N + 1)
        out["Xc"] = x[o:o + 3 * N * d].reshape((3, N * d), order="F")
        o += 3 * N * d
        for name, kind in self.terms.variables.items():
            if kind == "control":
                out[name] = x[o:o + N * d]
                o += N * d
        out["c_z"] = float(x[o])
        return out

    def guess(self, geom: Geometry, f_z: float) -> np.ndarray:
        """First iterate: the string guess of :func:`string_guess` plus a circular arc."""
        N, d = self.n_intervals, self.degree
        tau = np.linspace(0, 1, 801)
        gs = string_guess(geom, f_z, self.terms, tau)
        half = geom.length / 2
        e = self.terms.stretch(gs["n_y"])  # rough strain guess
        s_free = gs["s1"] * tau
        alpha = gs["theta"][-1]
        sig = np.linspace(gs["s1"], half, 200)[1:]
        th_arc = alpha - (sig - gs["s1"]) * alpha / max(half - gs["s1"], 1e-9)
        s = np.concatenate([s_free, sig])
        th = np.concatenate([gs["theta"], th_arc])
        y = np.concatenate([gs["y"], -np.sin(th_arc)])
        z = np.concatenate([gs["z"], gs["c_z"] + np.cos(th_arc)])
        kap = np.concatenate([gs["kappa"], np.full(sig.size, alpha / max(half - gs["s1"], 1e-9))])
        sm = np.linspace(0, half, N + 1)
        sc = points_on_mesh(sm, self.tau_c)
        Xm = np.array([np.interp(sm, s, v) for v in (th, y, z)])
        Xc = np.array([np.interp(sc, s, v) for v in (th, y, z)])
        parts = [Xm.ravel(order="F"), Xc.ravel(order="F"), np.interp(sc, s, kap)]
        if self.n_strain:
            parts.append(np.full(N * d, e - 1))
        parts.append([gs["c_z"]])
        return np.concatenate(parts)

    def solve(self, geom: Geometry, load: float, mode: str = "f_z", x0=None, lam_x0=None,
              lam_g0=None) -> tuple[dict[str, Any], dict[str, Any]]:
        """Minimise the potential at one load (warm-started when ``x0`` is given)."""
        if x0 is None:
            if mode != "f_z":
                raise SolverError("a c_z-prescribed solve needs an initial iterate",
                                  Status.NO_INITIAL_ITERATE)
            x0 = self.guess(geom, load)
        lbx = np.full(self.n_x, -np.inf)
        ubx = np.full(self.n_x, np.inf)
        if self.n_strain:
            lbx[-1 - self.n_strain:-1] = -0.9  # no total compression of the rod
        if mode == "c_z":
            lbx[-1] = ubx[-1] = load
        n_gap = self.n_intervals + 1
        lbg = np.zeros(self.n_g)
        ubg = np.zeros(self.n_g)
        ubg[self.i_gap:self.i_gap + n_gap] = np.inf
        p = [geom.length, geom.width, geom.clamp_angle, load if mode == "f_z" else 0.0]
        args = {"x0": x0, "p": p, "lbx": lbx, "ubx": ubx, "lbg": lbg, "ubg": ubg}
        warm = lam_x0 is not None and lam_g0 is not None
        if warm:
            args.update(lam_x0=lam_x0, lam_g0=lam_g0)
        sol, stats = solve_checked(self.solver(warm), args,
                                   f"rod_on_cylinder/complementarity at {mode} = {load:g}")
        out = self.unpack(sol["x"])
        out.update(x=sol["x"], lam_x=sol["lam_x"], lam_g=sol["lam_g"],
                   energy_half=float(self._fenergy(sol["x"], p)))
        lam = sol["lam_g"]
        # CasADi sign convention: grad f + J' lam_g = 0; the force of a constraint on the
        # rod is -lam * grad(g); for the gap, grad(g) = r - c is the outward unit normal
        out["contact_force"] = np.maximum(-lam[self.i_gap:self.i_gap + n_gap], 0.0)
        out["contact_force_raw"] = -lam[self.i_gap:self.i_gap + n_gap]
        lam_clamp = lam[self.i_clamp:self.i_clamp + 3]
        # clamp force on the rod (y, z) and clamp moment
        out["clamp_force"] = -lam_clamp[1:3]
        out["clamp_moment"] = -lam_clamp[0]
        out["f_z"] = float(-out["clamp_force"][1])
        out["n_y"] = float(-out["clamp_force"][0])
        return out, stats

    def solve_at(self, geom: Geometry, mode: str = "f_z") -> SolveAt:
        """``(load, start) -> (solution, stats)`` for :mod:`claspopt.numerics.continuation`:
        :meth:`solve` warm-started from ``start``."""
        return lambda load, start: self.solve(geom, load, mode, **warm_start(start))


@lru_cache(maxsize=16)
def built(n_intervals: int, degree: int, extensible: bool, tol: float,
          max_iter: int) -> ContactNLP:
    """A cached :class:`ContactNLP` (build once, solve many)."""
    return ContactNLP(n_intervals, degree, Terms(extensible), tol, max_iter)


def solve(scene: Scene) -> Result:
    """Solve a ``rod_on_cylinder`` scene by energy minimisation with non-penetration; the
    scene's load is reached by continuation from the previous minimum
    (:func:`claspopt.rod.loading.reach_scene_load`)."""
    opts = scene.method_options("complementarity")
    t0 = time.perf_counter()
    terms = Terms.from_effects(scene.effects)
    nlp = built(opts["n_intervals"], opts["degree"], terms.extensible, opts["tol"],
                opts["max_iter"])
    t_build = time.perf_counter() - t0
    geom = Geometry.from_params(scene.params)
    trace = reach_scene_load(scene, opts, lambda mode: nlp.solve_at(geom, mode),
                             lambda sol: sol["c_z"])
    res = contact_result(scene, nlp, trace.state, trace.stats[-1])
    res.stats.update({"iterations": trace.sum("iterations"), "solves": trace.n_solves,
                      "build_time_s": t_build, "wall_time_s": time.perf_counter() - t0})
    return res
