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
set (arc, point, two points) is read off the active set.

Accuracy: energy and clamp forces converge like ``h^2``; the contact extent read from the
active nodes only to ``~h``. For an arc the half-angle is therefore computed from the clamp
force and clamp curvature through the conserved Hamiltonian (SI eq:hamiltonian, as the
paper remarks at the end of SI Sec. 4.C), which inherits the ``h^2`` accuracy.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import casadi as ca
import numpy as np

from ..numerics.ipopt import ipopt_options, solve_checked, warm_start_options
from ..result import Result, SolverError, Status
from ..scene import Scene
from . import BENDING_MODULUS as BBAR
from .model import Geometry, Terms, n1_n3, string_guess

__all__ = ["ContactNLP", "solve", "classify_contact"]

ADM_TOL = 1e-9


@dataclass
class ContactNLP:
    """The built energy-minimisation NLP of the half rod (reusable for any rod and load)."""

    n_intervals: int
    degree: int
    terms: Terms
    tol: float = 1e-10
    max_iter: int = 500
    nlp: dict = field(init=False)

    def __post_init__(self) -> None:
        N, d = self.n_intervals, self.degree
        self.tau_c = np.array(ca.collocation_points(d, "legendre"))
        C, D, B = ca.collocation_coeff(self.tau_c.tolist())
        P = ca.SX.sym("p", 4)  # L, w, theta_c, f_load
        L, w, thc, f_load = (P[i] for i in range(4))
        h = L / 2 / N
        Xm = ca.SX.sym("Xm", 3, N + 1)  # theta, y, z at mesh nodes
        Xc = ca.SX.sym("Xc", 3, N * d)
        K = ca.SX.sym("kappa", N * d)
        E = ca.SX.sym("eps", N * d) if self.terms.extensible else None
        c_z = ca.SX.sym("c_z")
        g, energy = [], 0
        for k in range(N):
            Z = ca.horzcat(Xm[:, k], Xc[:, k * d:(k + 1) * d])
            dZ = Z @ C
            for j in range(d):
                i = k * d + j
                th = Xc[0, i]
                e = 1 + E[i] if E is not None else 1
                f = ca.vertcat(-K[i], e * ca.cos(th), e * ca.sin(th))
                g.append(dZ[:, j] - h * f)
                dens = BBAR * K[i] ** 2 / 2 + (E[i] ** 2 / 2 if E is not None else 0)
                energy += h * float(B[j]) * dens
            g.append(Z @ D - Xm[:, k + 1])
        n_eq_dyn = sum(int(gi.numel()) for gi in g)
        g.append(ca.vertcat(Xm[0, 0] - thc, Xm[1, 0] + w / 2, Xm[2, 0]))  # clamp
        g.append(ca.vertcat(Xm[0, N], Xm[1, N]))  # symmetry plane
        gap = (Xm[1, :] ** 2 + (Xm[2, :] - c_z) ** 2 - 1) / 2
        g.append(gap.T)
        parts = [ca.vec(Xm), ca.vec(Xc), K] + ([E] if E is not None else []) + [c_z]
        x = ca.vertcat(*parts)
        self.nlp = {"x": x, "p": P, "f": energy - f_load * c_z, "g": ca.vertcat(*g)}
        self.n_x, self.n_g = x.numel(), self.nlp["g"].numel()
        self.i_clamp = n_eq_dyn  # theta, y, z clamp rows
        self.i_gap = n_eq_dyn + 5
        self.n_strain = 0 if E is None else N * d
        self._fenergy = ca.Function("energy", [x, P], [energy])
        self._solvers: dict[bool, ca.Function] = {}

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
        o = 0
        out: dict[str, Any] = {}
        out["Xm"] = x[o:o + 3 * (N + 1)].reshape((3, N + 1), order="F")
        o += 3 * (N + 1)
        out["Xc"] = x[o:o + 3 * N * d].reshape((3, N * d), order="F")
        o += 3 * N * d
        out["kappa"] = x[o:o + N * d]
        o += N * d
        if self.n_strain:
            out["eps"] = x[o:o + N * d]
            o += N * d
        out["c_z"] = float(x[o])
        return out

    def guess(self, geom: Geometry, f_z: float) -> np.ndarray:
        """First iterate: the string guess of :func:`string_guess` plus a circular arc."""
        N, d = self.n_intervals, self.degree
        tau = np.linspace(0, 1, 801)
        gs = string_guess(geom, f_z, self.terms, tau)
        half = geom.length / 2
        e = 1 + gs["n_y"] if self.terms.extensible else 1.0  # rough strain guess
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
        sc = (sm[:-1, None] + np.diff(sm)[:, None] * self.tau_c[None, :]).ravel()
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


@lru_cache(maxsize=16)
def built(n_intervals: int, degree: int, extensible: bool, tol: float,
          max_iter: int) -> ContactNLP:
    """A cached :class:`ContactNLP` (build once, solve many)."""
    return ContactNLP(n_intervals, degree, Terms(extensible), tol, max_iter)


def classify_contact(s: np.ndarray, force: np.ndarray, gap: np.ndarray, gap_tol: float,
                     tension_est: float, alpha_est: float | None) -> tuple[str, list]:
    """Contact type of the full (symmetric) rod from a complementarity solution.

    ``"arc"`` if the arc hypothesis is consistent: the arc tension ``tension_est`` and
    half-angle ``alpha_est`` reconstructed from the clamp through the Hamiltonian are
    nonnegative and the symmetry plane touches (gap below ``gap_tol + 10 h^4``, the size of
    the discretisation artefact of an arc only a few ``h`` long). Otherwise the largest nodal
    force decides: ``"point"`` if it is within ``2h`` of the symmetry plane, else
    ``"two_points"``. Contact nodes (returned clusters of consecutive indices) have a gap
    below ``gap_tol`` and a positive force.
    """
    on = (gap <= gap_tol) & (force > 0)
    idx = np.nonzero(on)[0]
    if idx.size == 0:
        return "none", []
    clusters = np.split(idx, np.nonzero(np.diff(idx) > 1)[0] + 1)
    h = s[1] - s[0]
    if (alpha_est is not None and alpha_est >= -ADM_TOL and tension_est >= -ADM_TOL
            and gap[-1] <= gap_tol + 10 * h**4):
        return "arc", clusters
    i = int(np.argmax(np.where(on, force, 0.0)))
    return ("point" if s[-1] - s[i] <= 2 * h + 1e-12 else "two_points"), clusters


def _point_location(cluster: np.ndarray, F: np.ndarray, psi: np.ndarray,
                    s: np.ndarray) -> tuple[float, float]:
    """Angle and arc length of an isolated point contact: force-weighted mean over the
    largest nodal force of the cluster and its two neighbours on each side."""
    i = int(cluster[np.argmax(F[cluster])])
    win = np.arange(max(i - 2, 0), min(i + 3, F.size))
    win = win[np.isin(win, cluster)]
    wgt = F[win] / F[win].sum()
    return float(np.sum(wgt * psi[win])), float(np.sum(wgt * s[win]))


def _arc_tension_from_hamiltonian(n_y: float, f_z: float, kappa0: float, theta_c: float,
                                  extensible: bool) -> float:
    """Tension ``T`` of a (would-be) contact arc from the conserved Hamiltonian
    (SI eq:hamiltonian): ``H(0) = Bbar e^2/2 + T (+ T^2/2)``, ``e = 1 (+ T)``."""
    _, n30 = n1_n3(theta_c, n_y, f_z)
    if extensible:
        H0 = BBAR * kappa0**2 / 2 + n30 + n30**2 / 2
        q = 1 + 2 * (H0 - BBAR / 2) / (BBAR + 1)
        return math.sqrt(q) - 1 if q >= 0 else -1.0
    return BBAR * kappa0**2 / 2 + n30 - BBAR / 2


def _alpha_from_hamiltonian(n_y: float, f_z: float, kappa0: float, theta_c: float,
                            extensible: bool) -> float | None:
    """Contact half-angle of an arc from clamp force and clamp curvature: the Hamiltonian
    (SI eq:hamiltonian) is conserved on the free part and continuous at touch-down, so
    ``H(0) = Bbar e^2/2 + T (+T^2/2)`` gives the arc tension ``T``, and ``n = T d3(alpha) +
    P d1(alpha)`` with ``P = sqrt(|n|^2 - T^2) >= 0`` gives ``alpha``."""
    _, n30 = n1_n3(theta_c, n_y, f_z)
    if extensible:
        H0 = BBAR * kappa0**2 / 2 + n30 + n30**2 / 2
        q = 1 + 2 * (H0 - BBAR / 2) / (BBAR + 1)
        if q < 0:
            return None
        T = math.sqrt(q) - 1
    else:
        T = BBAR * kappa0**2 / 2 + n30 - BBAR / 2
    nn2 = n_y**2 + f_z**2
    if T * T > nn2:
        return None
    return math.atan2(f_z, n_y) - math.atan2(math.sqrt(nn2 - T * T), T)


def _kappa0(nlp: ContactNLP, kappa: np.ndarray) -> float:
    """Clamp curvature: the control polynomial of the first interval at s = 0."""
    t = nlp.tau_c
    k = kappa[: nlp.degree]
    return float(np.polyval(np.polyfit(t, k, nlp.degree - 1), 0.0)) if nlp.degree > 1 \
        else float(k[0])


def contact_result(scene: Scene, nlp: ContactNLP, sol: dict[str, Any],
                   stats: dict[str, Any]) -> Result:
    """Values and arrays of a complementarity solution."""
    opts = scene.method_options("complementarity")
    geom, ext = Geometry.from_params(scene.params), nlp.terms.extensible
    half = geom.length / 2
    s = nlp.s_nodes_unit * half
    th, y, z = sol["Xm"]
    c_z, f_z, n_y = sol["c_z"], sol["f_z"], sol["n_y"]
    F = sol["contact_force"]
    gap = np.hypot(y, z - c_z) - 1.0
    psi = np.arctan2(-y, z - c_z)  # angular position on the circle (0 at the top)
    kappa0 = _kappa0(nlp, sol["kappa"])
    T_est = _arc_tension_from_hamiltonian(n_y, f_z, kappa0, geom.clamp_angle, ext)
    a_h = _alpha_from_hamiltonian(n_y, f_z, kappa0, geom.clamp_angle, ext)
    kind, clusters = classify_contact(s, F, gap, opts["gap_tol"], T_est, a_h)
    values: dict[str, Any] = {"contact": kind, "tension_arc_hamiltonian": T_est}
    alpha_nodes = float(psi[clusters[-1][0]]) if clusters else float("nan")
    if kind == "arc":
        alpha = float(a_h)
        values["contact_half_angle_nodes"] = alpha_nodes
        s_td = half - alpha / (1.0 if not ext else 1.0 + _arc_tension(n_y, f_z, alpha))
    elif kind == "point":
        alpha, s_td = 0.0, half
    elif kind == "two_points":
        big = max(clusters, key=lambda c: float(F[c].max()))
        alpha, s_td = _point_location(big, F, psi, s)
    else:
        raise SolverError(f"no contact found at f_z = {f_z:g}: the rod does not touch the "
                          "cylinder", Status.NO_CONTACT)
    # point forces of the full rod: the node on the symmetry plane carries both halves
    Ffull = F.copy()
    Ffull[-1] *= 2
    values.update({
        "phi_deg": math.degrees(math.pi - 2 * alpha),
        "contact_half_angle": float(alpha),
        "contact_half_angle_deg": math.degrees(alpha),
        "s_touchdown": float(s_td),
        "c_z": c_z, "f_z": f_z,
        "clamp_force_y": float(sol["clamp_force"][0]),
        "clamp_force_z": float(sol["clamp_force"][1]),
        "clamp_moment": BBAR * kappa0,
        "internal_force_norm": math.hypot(n_y, f_z),
        "energy": 2 * (sol["energy_half"]),
        "n_contact_nodes": int(sum(c.size for c in clusters)),
        "min_gap": float(gap.min()),
        "min_contact_force_raw": float(sol["contact_force_raw"].min()),
        "contact_force_total_z": float(np.sum(F * (z - c_z) / np.hypot(y, z - c_z))),
        "point_force_apex": float(Ffull[-1]) if kind == "point" else 0.0,
        "point_force_touchdown": float(F[clusters[-1]].sum()) if kind == "two_points"
        else (_touchdown_force(n_y, f_z, alpha) if kind == "arc" else 0.0),
    })
    sc = ((s[:-1, None] + np.diff(s)[:, None] * nlp.tau_c[None, :]).ravel())
    kap_nodes = np.interp(s, sc, sol["kappa"])
    n1, n3 = _internal_forces(s, F, th, psi, n_y, f_z)
    arrays = {
        "s": s, "y": y, "z": z, "theta": th, "curvature": kap_nodes,
        "curvature_s": sc, "curvature_colloc": sol["kappa"],
        "n1": n1, "n3": n3,
        "contact_force": Ffull,  # nodal point forces (full rod at the symmetry plane)
        "contact_pressure": Ffull / np.gradient(s),  # nodal forces per unit length
        "centreline": np.stack([y, z], axis=1),
        "point_force_s": s[np.concatenate(clusters)] if clusters else np.zeros(0),
        "point_force": Ffull[np.concatenate(clusters)] if clusters else np.zeros(0),
    }
    if ext:
        arrays["strain"] = np.interp(s, sc, sol["eps"])
    res = Result(model=scene.model, method=scene.method, effects=scene.effects,
                 params=dict(scene.params), success=True, status=Status.SUCCESS,
                 values=values, arrays=arrays,
                 message=f"energy minimum with non-penetration: {kind} contact")
    res.stats.update(stats)
    res.stats.update({"n_variables": nlp.n_x, "n_constraints": nlp.n_g,
                      "n_strain_variables": nlp.n_strain})
    return res


def _touchdown_force(n_y: float, f_z: float, alpha: float) -> float:
    return float(n1_n3(alpha, n_y, f_z)[0])


def _arc_tension(n_y: float, f_z: float, alpha: float) -> float:
    return float(n1_n3(alpha, n_y, f_z)[1])


def _internal_forces(s, F, th, psi, n_y, f_z):
    """Internal force components from the clamp force minus the contact forces passed."""
    ny = np.full(s.size, n_y)
    nz = np.full(s.size, f_z)
    # force of node i on the rod: F_i * (-sin psi, cos psi); n jumps by minus that
    cum_y = np.cumsum(F * -np.sin(psi))
    cum_z = np.cumsum(F * np.cos(psi))
    ny = ny + np.concatenate([[0.0], cum_y[:-1]])
    nz = nz - np.concatenate([[0.0], cum_z[:-1]])
    return n1_n3(th, ny, nz)


def solve(scene: Scene) -> Result:
    """Solve a ``rod_on_cylinder`` scene by energy minimisation with non-penetration."""
    opts = scene.method_options("complementarity")
    t0 = time.perf_counter()
    terms = Terms.from_effects(scene.effects)
    nlp = built(opts["n_intervals"], opts["degree"], terms.extensible, opts["tol"],
                opts["max_iter"])
    t_build = time.perf_counter() - t0
    geom, p = Geometry.from_params(scene.params), scene.params
    start, steps = opts["start_f_z"], opts["continuation_steps"]
    state, iters, n = None, 0, 0

    def step(q: float, mode: str = "f_z"):
        nonlocal state, iters, n
        kw = {} if state is None else {"x0": state["x"], "lam_x0": state["lam_x"],
                                       "lam_g0": state["lam_g"]}
        state, st = nlp.solve(geom, q, mode, **kw)
        iters, n = iters + st["iterations"], n + 1
        return st

    if p["f_z"] is not None:
        first = max(start, p["f_z"]) if steps else p["f_z"]
        loads = np.geomspace(first, p["f_z"], steps + 1) if steps else [p["f_z"]]
        for q in loads:
            st = step(float(q))
    else:
        st = step(start)
        q, down = start, state["c_z"] > p["c_z"]
        while (state["c_z"] > p["c_z"]) == down:
            q = q / 1.5 if down else q * 1.5
            if q < 1e-7 or q > 1e4:
                raise SolverError(f"c_z = {p['c_z']:g} not reached for f_z in [1e-7, 1e4]",
                                  Status.LOAD_OUT_OF_RANGE)
            st = step(q)
        st = step(p["c_z"], "c_z")
    res = contact_result(scene, nlp, state, st)
    res.stats.update({"iterations": iters, "solves": n, "build_time_s": t_build,
                      "wall_time_s": time.perf_counter() - t0})
    return res
