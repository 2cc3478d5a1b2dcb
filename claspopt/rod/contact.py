"""Contact set and outputs of a ``complementarity`` solution (SI Sec. 4.C).

The energy minimum with non-penetration gives nodal contact forces (the multipliers of the
gap constraints); this module reads the contact type off them (:func:`classify_contact`),
locates the contact and turns the solution into a :class:`~claspopt.result.Result`
(:func:`contact_result`). For an arc the half-angle comes from the clamp force through the
conserved Hamiltonian (SI eq:hamiltonian), its median over the free part (not its value at
the clamp, where an unresolved clamp layer at high load made it wrong by up to 22 deg in
phi), which is accurate to the ``h^2`` of the energy, instead of from the active nodes
(accurate to ``~h``); the two estimates must agree to two intervals
(:func:`_arc_extent_check`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..numerics.collocation import lagrange_extrapolate, points_on_mesh
from ..result import Result, SolverError, Status
from ..scene import Scene
from .model import Geometry, Terms, n1_n3

if TYPE_CHECKING:
    from .complementarity import ContactNLP

__all__ = ["classify_contact", "contact_result", "free_hamiltonian", "ADM_TOL"]

#: tolerance of the arc-consistency checks (forces in EA)
ADM_TOL = 1e-9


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


def free_hamiltonian(sol: dict[str, Any], s_colloc: np.ndarray, s_end: float,
                     terms: Terms) -> np.ndarray:
    """SI eq:hamiltonian at the collocation points ``s_colloc < s_end`` of the first free
    part (before the first contact node), where the internal force is the clamp force
    ``(n_y, f_z)``."""
    free = s_colloc < s_end
    _, n3 = n1_n3(sol["Xc"][0][free], sol["n_y"], sol["f_z"])
    return np.asarray(terms.hamiltonian(sol["kappa"][free], n3), dtype=float)


def _arc_tension_from_hamiltonian(H: float, terms: Terms) -> float | None:
    """Tension ``T`` of a (would-be) contact arc from the conserved Hamiltonian
    (SI eq:hamiltonian), ``H = Bbar e^2/2 + T (+ T^2/2)`` with ``e = 1 (+ T)`` on the arc;
    ``None`` if no real ``T`` solves it (extensible rod)."""
    B = terms.bending.modulus
    if terms.extensible:
        q = 1 + 2 * (H - B / 2) / (B + 1)
        return math.sqrt(q) - 1 if q >= 0 else None
    return H - B / 2


def _alpha_from_tension(n_y: float, f_z: float, T: float | None) -> float | None:
    """Contact half-angle of an arc of tension ``T``: the Hamiltonian is conserved on the
    free part and continuous at touch-down, and ``n = T d3(alpha) + P d1(alpha)`` with
    ``P = sqrt(|n|^2 - T^2) >= 0`` gives ``alpha`` (``None`` if ``|T| > |n|``)."""
    nn2 = n_y**2 + f_z**2
    if T is None or T * T > nn2:
        return None
    return math.atan2(f_z, n_y) - math.atan2(math.sqrt(nn2 - T * T), T)


@dataclass
class _Nodes:
    """The half rod at the mesh nodes: arc length, states, gap, angular position on the
    circle (0 at the top) and nodal contact forces."""

    s: np.ndarray
    theta: np.ndarray
    y: np.ndarray
    z: np.ndarray
    gap: np.ndarray
    psi: np.ndarray
    force: np.ndarray

    @classmethod
    def of(cls, s: np.ndarray, sol: dict[str, Any]) -> _Nodes:
        th, y, z = sol["Xm"]
        c_z = sol["c_z"]
        return cls(s, th, y, z, np.hypot(y, z - c_z) - 1.0, np.arctan2(-y, z - c_z),
                   sol["contact_force"])


def _locate(kind: str, clusters: list, nd: _Nodes, half: float, a_h: float | None,
            sol: dict[str, Any], terms: Terms) -> tuple[float, float]:
    """Contact half-angle and touch-down arc length of a contact of type ``kind`` (``"arc"``,
    ``"point"`` or ``"two_points"``)."""
    n_y, f_z = sol["n_y"], sol["f_z"]
    if kind == "arc":
        alpha = float(a_h)
        return alpha, half - alpha / terms.stretch(_arc_tension(n_y, f_z, alpha))
    if kind == "point":
        return 0.0, half
    big = max(clusters, key=lambda c: float(nd.force[c].max()))  # two points
    return _point_location(big, nd.force, nd.psi, nd.s)


def _contact_values(kind: str, clusters: list, nd: _Nodes, alpha: float, s_td: float,
                    kappa0: float, sol: dict[str, Any], B: float) -> dict[str, Any]:
    """Scalar outputs; point forces of the full rod (the node on the symmetry plane carries
    both halves)."""
    c_z, f_z, n_y, F = sol["c_z"], sol["f_z"], sol["n_y"], nd.force
    return {
        "phi_deg": math.degrees(math.pi - 2 * alpha),
        "contact_half_angle": float(alpha),
        "contact_half_angle_deg": math.degrees(alpha),
        "s_touchdown": float(s_td),
        "c_z": c_z, "f_z": f_z,
        "clamp_force_y": float(sol["clamp_force"][0]),
        "clamp_force_z": float(sol["clamp_force"][1]),
        "clamp_moment": B * kappa0,
        "internal_force_norm": math.hypot(n_y, f_z),
        "energy": 2 * (sol["energy_half"]),
        "n_contact_nodes": int(sum(c.size for c in clusters)),
        "min_gap": float(nd.gap.min()),
        "min_contact_force_raw": float(sol["contact_force_raw"].min()),
        "contact_force_total_z": float(np.sum(F * (nd.z - c_z) / np.hypot(nd.y, nd.z - c_z))),
        "point_force_apex": float(2 * F[-1]) if kind == "point" else 0.0,
        "point_force_touchdown": float(F[clusters[-1]].sum()) if kind == "two_points"
        else (_touchdown_force(n_y, f_z, alpha) if kind == "arc" else 0.0),
    }


def _contact_arrays(clusters: list, nd: _Nodes, sc: np.ndarray, sol: dict[str, Any],
                    terms: Terms) -> dict[str, np.ndarray]:
    """Arrays of the half rod at the nodes (curvature and strain also at the collocation
    points ``sc``); nodal point forces of the full rod."""
    Ffull = nd.force.copy()
    Ffull[-1] *= 2
    n1, n3 = _internal_forces(nd.s, nd.force, nd.theta, nd.psi, sol["n_y"], sol["f_z"])
    on = np.concatenate(clusters) if clusters else None
    arrays = {
        "s": nd.s, "y": nd.y, "z": nd.z, "theta": nd.theta,
        "curvature": np.interp(nd.s, sc, sol["kappa"]),
        "curvature_s": sc, "curvature_colloc": sol["kappa"],
        "n1": n1, "n3": n3,
        "contact_force": Ffull,  # nodal point forces (full rod at the symmetry plane)
        "contact_pressure": Ffull / np.gradient(nd.s),  # nodal forces per unit length
        "centreline": np.stack([nd.y, nd.z], axis=1),
        "point_force_s": nd.s[on] if on is not None else np.zeros(0),
        "point_force": Ffull[on] if on is not None else np.zeros(0),
    }
    if terms.extensible:
        arrays["strain"] = np.interp(nd.s, sc, sol["eps"])
    return arrays


def contact_result(scene: Scene, nlp: ContactNLP, sol: dict[str, Any],
                   stats: dict[str, Any]) -> Result:
    """Values and arrays of a complementarity solution: contact type, location, forces."""
    opts = scene.method_options("complementarity")
    geom, terms = Geometry.from_params(scene.params), nlp.terms
    half = geom.length / 2
    nd = _Nodes.of(nlp.s_nodes_unit * half, sol)
    # clamp curvature: the control polynomial of the first interval at s = 0
    kappa0 = lagrange_extrapolate(sol["kappa"][:nlp.degree], nlp.tau_c, 0.0)
    sc = points_on_mesh(nd.s, nlp.tau_c)
    on = np.nonzero((nd.gap <= opts["gap_tol"]) & (nd.force > 0))[0]
    H = free_hamiltonian(sol, sc, nd.s[on[0]] if on.size else half, terms)
    # H is conserved on the free part; the median over it is the value of the resolved bulk,
    # not that of an unresolved clamp or touch-down layer (issue 10: the clamp value made
    # (l, w, f_z) = (20, 19.5, 5) read phi = 174.7 deg instead of 161.9 deg)
    T_h = _arc_tension_from_hamiltonian(float(np.median(H)), terms) if H.size else None
    a_h = _alpha_from_tension(sol["n_y"], sol["f_z"], T_h)
    T_est = -1.0 if T_h is None else T_h
    kind, clusters = classify_contact(nd.s, nd.force, nd.gap, opts["gap_tol"], T_est, a_h)
    values: dict[str, Any] = {"contact": kind, "tension_arc_hamiltonian": T_est}
    if kind == "none":
        msg = f"no contact found at f_z = {sol['f_z']:g}: the rod does not touch the cylinder"
        values.update(c_z=sol["c_z"], f_z=sol["f_z"], min_gap=float(nd.gap.min()))
        raise SolverError(msg, Status.NO_CONTACT, Result(
            model=scene.model, method=scene.method, effects=scene.effects,
            params=dict(scene.params), success=False, status=Status.NO_CONTACT,
            message=msg, values=values, stats=dict(stats)))
    if kind == "arc":
        values["contact_half_angle_nodes"] = float(nd.psi[clusters[-1][0]])
    alpha, s_td = _locate(kind, clusters, nd, half, a_h, sol, terms)
    values.update(_contact_values(kind, clusters, nd, alpha, s_td, kappa0, sol,
                                  terms.bending.modulus))
    values["hamiltonian_spread_free"] = float(np.ptp(H)) if H.size else 0.0
    arrays = _contact_arrays(clusters, nd, sc, sol, terms)
    bad = _arc_extent_check(kind, values, nd.s[1] - nd.s[0])
    status = Status.SUCCESS if bad is None else Status.MESH_NOT_CONVERGED
    if not 0.0 <= values.get("phi_deg", 0.0) <= 180.0:  # a rod draped over the cylinder
        bad = (f"complementarity: opening angle phi = {values['phi_deg']:.4g} deg outside "
               "[0, 180]: not a rod draped over the cylinder (a wrong local minimum; found "
               "with 'extensible', issue 13); use method = \"collocation\" or "
               "\"shooting\"")
        status = Status.INVARIANT_VIOLATED
    res = Result(model=scene.model, method=scene.method, effects=scene.effects,
                 params=dict(scene.params), success=bad is None, status=status,
                 values=values, arrays=arrays,
                 message=bad or f"energy minimum with non-penetration: {kind} contact")
    res.stats.update(stats)
    res.stats.update({"n_variables": nlp.n_x, "n_constraints": nlp.n_g,
                      "n_strain_variables": nlp.n_strain})
    return res


def _arc_extent_check(kind: str, values: dict[str, Any], h: float) -> str | None:
    """A-posteriori check of an arc: the half-angle from the Hamiltonian (accurate to ``h^2``)
    and the angular position of the first contact node (accurate to about one interval, i.e.
    ``h`` radians on the unit circle) are two estimates of the same touch-down; if they differ
    by more than ``2 h`` the mesh does not resolve the solution (the message says so)."""
    if kind != "arc":
        return None
    a, a_nodes = values["contact_half_angle"], values["contact_half_angle_nodes"]
    if abs(a - a_nodes) <= 2 * h:
        return None
    return (f"complementarity: the contact half-angle from the Hamiltonian ({math.degrees(a):.4g}"
            f" deg) and from the contact nodes ({math.degrees(a_nodes):.4g} deg) differ by more "
            f"than two intervals (2h = {math.degrees(2 * h):.3g} deg): the mesh does not resolve "
            "the boundary layers. Refine n_intervals, or use method = \"collocation\" (the arc "
            "BVP), whose admissibility check decides whether the contact is one arc")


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
