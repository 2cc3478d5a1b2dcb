r"""Rod B rigid with the ideal clasp's shape (``rigid_B = "ideal_clasp"``): the sliding clasp
against the ``capstan`` model (issue 14, section 2, the oracle "B rigid, B̄ -> 0").

Geometry (D = 1). The ideal orthogonal clasp of the opening angles (theta_A, theta_B)
(:mod:`claspopt.clasp.geometry`, :mod:`claspopt.clasp.kinematics`: the closed-form EQT chord
in the parameter u and the Chebyshev quadratures of the x-coordinates) in the clasp's frame
(A in the x-y plane, B in the x-z plane, x the common axis) is mapped to the sliding clasp's
frame by ``(X, Y, Z) = (y, z, -x)``: rod A in the plane Y = 0 with its strands rising to
the guides (Z up), rod B in the plane X = 0 spanning Y, B's apex at Z = 0.

* Rod B: its contact curve ``(0, +-z(u), -x_B(u))``, sampled uniformly in the angle t of each
  half of the u-interval (segments at most ``mesh`` long), continued by straight strands of
  length ``(l_B - 2 L_B)/2`` along ``(0, +-sin(theta_B/2), -cos(theta_B/2))`` (L_B the ideal
  contact half-length; ``l_B`` is B's total length). Every node is fixed by its bounds; B's
  stiffness enters nowhere (``ratio_B = 0``: no energy, and B's equilibrium rows are freed:
  the rigid B takes any reaction).
* Rod A: the guides sit on the ideal clasp's straight A strands, ``strand_A`` beyond A's
  touch-down and lift-off points, with the guide direction along the strand (the tangent of the
  ideal strand, ``theta_A/2`` from the vertical). In the limit B̄ -> 0 the equilibrium is
  A's ideal shape. The start is A's ideal centreline resampled on the uniform mesh of A's
  ideal length ``2 (L_A + strand_A)``.

The parameters ``w_A``, ``x_A``, ``h``, ``guide_angle_A_deg``, ``w_B``, ``clamp_angle_B_deg``
and ``stiffness_ratio_B`` are not used in this mode (the geometry above fixes them).

Assumptions: the friction acts at the centrelines (no surface moment), so the oracle is the
``capstan`` at alpha -> 0 with the groove factor (A's node touches B at two mirror points, as
in the EQT: the friction is mu times the sum of both normal forces), effects
``friction, groove`` (or ``finite_radius`` at small alpha; its K falls linearly in alpha,
-1.17 alpha at (90, 90), -0.81 alpha at (120, 45): -0.07 % / -0.05 % at alpha = 1e-3).

Measured (t0 = 0.05, mu = 0.32, strand_A = 3; tests/integration/test_sliding_capstan.py has
the table): at (90, 90) K = 1.75990, 1.74633, 1.73675 (mesh 0.2), 1.80287, 1.76782, 1.75012
(mesh 0.1), 1.79803, 1.75242, 1.74196 (mesh 0.05) for B̄ = 1e-2, 3e-3, 1e-3 against the
capstan's 1.736267 (extrapolated to B̄ = 0 on mesh 0.05: 1.733 +- 0.006); at (120, 45)
the meshes 0.2 and 0.1 disagree by up to 18 % (A's ideal apex radius 0.38 D) and mesh 0.05
at 1e-3 fails its saturation check.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..clasp import geometry as EQT
from ..clasp.kinematics import ClaspHalves, quadrature
from ..spec import SceneError
from .discrete import Geometry
from .equilibrium import MaxTension

__all__ = ["RigidGeometry", "RigidMaxTension", "ideal_curves", "rigid_setup", "nlp_class",
           "to_sliding"]

_MAX_DOUBLINGS = 20


def to_sliding(xyz: np.ndarray) -> np.ndarray:
    """Clasp frame (x, y, z) -> sliding-clasp frame (X, Y, Z) = (y, z, -x), rows of points."""
    xyz = np.atleast_2d(xyz)
    return np.column_stack([xyz[:, 1], xyz[:, 2], -xyz[:, 0]])


def _contact(h: ClaspHalves, thA: float, thB: float, m: int) -> dict[str, np.ndarray]:
    """Both halves sampled at ``m`` points uniform in t each, by increasing u (u = 1/2 once):
    ``u, y, z, x_A, x_B, s_A`` (from A's apex), ``s_B`` (from B's apex), clasp frame."""
    rows: dict[str, list[np.ndarray]] = {k: [] for k in ("u", "y", "z", "cum")}
    offset = np.zeros(4)
    for half, series in (("B", h.B), ("A", h.A)):
        t = np.linspace(*EQT.half_interval(half, thA, thB), m)
        if half == "A":
            t = t[1:]
        ev = EQT.evaluate(half, t, h.p, h.q)
        for k in ("u", "y", "z"):
            rows[k].append(ev[k])
        rows["cum"].append(series.cumulative(t) + offset[:, None])
        offset = offset + series.total()
    cum = np.hstack(rows["cum"])
    tot = h.totals
    return {"u": np.concatenate(rows["u"]), "y": np.concatenate(rows["y"]),
            "z": np.concatenate(rows["z"]), "s_A": cum[0], "s_B": tot[1] - cum[1],
            "x_A": math.sin(thA / 2) + tot[2] - cum[2], "x_B": tot[3] - cum[3]}


def _sampled(h: ClaspHalves, thA: float, thB: float, mesh: float) -> dict[str, np.ndarray]:
    """:func:`_contact` with ``m`` doubled until B's and A's contact chords are <= mesh."""
    m = 9
    for _ in range(_MAX_DOUBLINGS):
        c = _contact(h, thA, thB, m)
        if (np.max(np.abs(np.diff(c["s_B"]))) <= mesh
                and np.max(np.abs(np.diff(c["s_A"]))) <= mesh):
            return c
        m = 2 * m - 1
    raise SceneError(f"options: mesh = {mesh!r} is too fine for the rigid B's sampling")


def _strand(start: np.ndarray, direction: np.ndarray, length: float, mesh: float
            ) -> np.ndarray:
    """Points of a straight strand after ``start`` (excluded) up to ``length``."""
    n = max(int(math.ceil(length / mesh)), 1)
    return start + np.outer(np.arange(1, n + 1) * (length / n), direction)


def ideal_curves(theta_A_deg: float, theta_B_deg: float, mesh: float, strand_A: float,
                 strand_B: float) -> dict[str, Any]:
    """The ideal clasp's centrelines in the sliding clasp's frame (D = 1).

    Returns ``B`` (nodes x 3, from Y < 0 to Y > 0: strand, contact curve, strand; segments at
    most ``mesh``), ``A_dense`` and ``s_A_dense`` (A's ideal centreline from the low guide,
    X < 0, to the high one, finely sampled, with its arc length from A's apex), ``L_A``,
    ``L_B`` (the contact half-lengths), ``guides`` and ``guide_tangents`` (A's end points and
    unit tangents in the direction of increasing node index)."""
    eA, eB = EQT.supplement(theta_A_deg), EQT.supplement(theta_B_deg)
    thA, thB = math.pi - eA, math.pi - eB
    h = quadrature(thA, thB, supplements=(eA, eB))
    L_A, L_B = float(h.totals[0]), float(h.totals[1])
    c = _sampled(h, thA, thB, mesh)
    # B: u from 1 (apex, z = 0) to 0 (touch-down) on the z > 0 side; the mirror on z < 0
    half_B = np.column_stack([c["x_B"], np.zeros_like(c["z"]), c["z"]])[::-1]  # apex first
    dir_B = np.array([math.cos(thB / 2), 0.0, math.sin(thB / 2)])
    up = np.vstack([half_B, _strand(half_B[-1], dir_B, strand_B, mesh)])
    down = up[1:][::-1] * np.array([1.0, 1.0, -1.0])
    B = to_sliding(np.vstack([down, up]))
    # A: u from 0 (apex, y = 0) to 1 (touch-down), y > 0 side; strands along dir_A
    half_A = np.column_stack([c["x_A"], c["y"], np.zeros_like(c["y"])])
    dir_A = np.array([-math.cos(thA / 2), math.sin(thA / 2), 0.0])
    fine = min(mesh, 0.01)
    strand = _strand(half_A[-1], dir_A, strand_A, fine)
    up_A = np.vstack([half_A, strand])
    s_up = np.concatenate([c["s_A"], L_A + np.linalg.norm(strand - half_A[-1], axis=1)])
    mirror = np.array([1.0, -1.0, 1.0])
    A = to_sliding(np.vstack([(up_A[1:] * mirror)[::-1], up_A]))
    s_A = np.concatenate([-s_up[1:][::-1], s_up])
    t_high = to_sliding(dir_A)[0]  # at the high guide: up and out (increasing s)
    t_low = -to_sliding(dir_A * mirror)[0]  # at the low guide: down and in
    return {"B": B, "A_dense": A, "s_A_dense": s_A, "L_A": L_A, "L_B": L_B,
            "guides": (A[0].copy(), A[-1].copy()),
            "guide_tangents": (t_low, t_high)}


@dataclass(frozen=True)
class RigidGeometry(Geometry):
    """:class:`~claspopt.sliding_clasp.discrete.Geometry` with rod B's nodes fixed at
    ``B_nodes`` (nodes x 3)."""

    B_nodes: np.ndarray | None = None


def _check(p: dict) -> None:
    for key in ("theta_A_deg", "theta_B_deg"):
        v = p[key]
        if v is None or not 0.0 < v < 180.0:
            raise SceneError(f"params: {key} = {v!r} is not allowed with rigid_B = "
                             f"'ideal_clasp'; expected a number with 0 < {key} < 180")


def rigid_setup(params: dict, mesh: float) -> tuple[RigidGeometry, dict[str, Any]]:
    """The geometry and the start (A's ideal shape, B's fixed nodes, ``L``) of a scene with
    ``rigid_B = "ideal_clasp"`` on a mesh of segment length ~``mesh`` (module docstring)."""
    _check(params)
    probe = ideal_curves(params["theta_A_deg"], params["theta_B_deg"], 0.5, 1.0, 1.0)
    strand_B = 0.5 * (params["l_B"] - 2.0 * probe["L_B"])
    if strand_B <= 0.0:
        raise SceneError(f"params: l_B = {params['l_B']!r} is not allowed with rigid_B = "
                         f"'ideal_clasp'; expected l_B > 2 L_B = {2 * probe['L_B']:.6g} (the "
                         "ideal contact length of B for these angles)")
    cur = ideal_curves(params["theta_A_deg"], params["theta_B_deg"], mesh,
                       params["strand_A"], strand_B)
    L = 2.0 * (cur["L_A"] + params["strand_A"])
    B = cur["B"]
    n_A = max(int(round(L / mesh)), 8)
    geo = RigidGeometry(frac_A=np.full(n_A, 1.0 / n_A),
                        h_B=np.linalg.norm(np.diff(B, axis=0), axis=1),
                        ends_A=cur["guides"], ends_B=(B[0].copy(), B[-1].copy()),
                        tangents_A=cur["guide_tangents"],
                        tangents_B=(_unit(B[1] - B[0]), _unit(B[-1] - B[-2])),
                        bending=params["bending_ratio"], ratio_B=0.0, B_nodes=B)
    s = geo.s_A(L)
    A = np.column_stack([np.interp(s, cur["s_A_dense"], cur["A_dense"][:, k])
                         for k in range(3)])
    A[0], A[-1] = cur["guides"]
    return geo, {"A": A, "B": B.copy(), "L": L}


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


class RigidMaxTension(MaxTension):
    """:class:`~claspopt.sliding_clasp.equilibrium.MaxTension` with rod B's nodes fixed at
    the rigid shape and B's equilibrium rows freed (the rigid B takes any reaction); the
    equilibrium residual of :meth:`parts` is A's alone."""

    def bounds(self, x0: np.ndarray, trust: float, frictionless: bool
               ) -> tuple[np.ndarray, ...]:
        lbx, ubx, lbg, ubg = super().bounds(x0, trust, frictionless)
        nA, nB = self.geo.n
        k = 3 * (nA + 1)
        lbx[k:self.n_pos] = ubx[k:self.n_pos] = np.asarray(self.geo.B_nodes).ravel()
        i = self.lay["eq"] + 3 * (nA + 1)
        lbg[i:i + 3 * (nB - 1)], ubg[i:i + 3 * (nB - 1)] = -np.inf, np.inf
        return lbx, ubx, lbg, ubg

    def parts(self, x: np.ndarray, par: list[float]) -> dict[str, np.ndarray]:
        out = super().parts(x, par)
        out["resid"] = out["resid"][:3 * (self.geo.n[0] - 1)]
        return out


def nlp_class(geo: Geometry) -> type[MaxTension]:
    """The NLP class of a geometry: :class:`RigidMaxTension` for a :class:`RigidGeometry`."""
    return RigidMaxTension if isinstance(geo, RigidGeometry) else MaxTension
