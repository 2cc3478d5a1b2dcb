"""Direct-collocation transcription of the capstan OCP (:mod:`claspopt.capstan.ocp`) into an NLP.

The collocation tables and interval equations are the shared ones of
:mod:`claspopt.numerics.collocation`; the physics comes from the terms
(:mod:`claspopt.capstan.terms`). The order of the NLP's variables and constraints is part of
its interface (warm starts reuse the primal and dual vectors, the variable/constraint-count
tests name the groups):

variables
    the Dirac weights ``w`` (N+1, with ``finite_radius``), then interval by interval:
    ``T`` (d+1), ``S`` (d+1 as a state with ``finite_radius``, else d) and ``sigma`` (d)
    with ``friction``, ``P`` (d) with ``finite_radius``;
constraints, interval by interval
    ``continuity_T`` (from the second interval on), ``jump_S`` at the left node, then per
    collocation point ``collocation_T``, ``collocation_S``, the terms' path constraints;
    finally ``jump_S`` at the last node and ``touchdown_T``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from ..numerics.collocation import (
    Table,
    collocation_residuals,
    end_value,
    interval_quadrature,
    points_on_mesh,
)
from .geometry import CapstanGeometry
from .terms import CapstanTerms

__all__ = ["PARAMS", "Transcription", "transcribe", "mesh", "layer_nodes", "layer_first",
           "wrong_sign"]

#: the first lift-off interval over the first touch-down one (see :func:`mesh`)
LIFTOFF_LAYER = 4.0

#: the NLP's parameter vector, in order
PARAMS = ("mu", "alpha", "D", "T0", "eps", "delta", "rho")


def mesh(intervals: int, grading: float = 1.0, apex_grading: float = 1.0,
         layer: float = 0.0, direction: int = 1) -> np.ndarray:
    """Mesh nodes in tau in [0, 4] with the touch-down at tau = 0 (``direction`` = -1: at 4).

    Parameters
    ----------
    intervals:
        Intervals of the base mesh (a multiple of 4): ``intervals / 4`` per segment, so that
        the apex (tau = 2) and the quarter points are nodes.
    grading:
        Power-law clustering ``xi**grading`` of the touch-down segment only. The lift-off end
        is never graded: there is no layer there (S(L-) is finite, the delta sits on the end
        node), and intervals of ~1e-7 D at lift-off let the optimum smear the delta over
        them at a cost below the IPOPT tolerance (issue 10: ``pressure_liftoff`` 15,847
        instead of 1.5645 at ``grading = 4``, 160 intervals).
    apex_grading:
        Clustering ``1 - (1 - xi)**apex_grading`` at the apex on both sides (sharp kappa
        peak, small theta_B).
    layer:
        Target length in tau of the first interval at touch-down (0: none): nodes
        ``layer * 2**k`` are inserted below the first base node (see :func:`layer_nodes`);
        at lift-off the same with ``LIFTOFF_LAYER * layer``.

    Returns
    -------
    numpy.ndarray
        Increasing nodes; the mirror image for ``direction = -1``.
    """
    m = intervals // 4
    x = np.linspace(0.0, 1.0, m + 1)
    seg0 = x**grading
    seg1 = 1.0 + (1.0 - (1.0 - x) ** apex_grading)
    seg2 = 4.0 - seg1[::-1]
    seg3 = 3.0 + x  # uniform: the lift-off end is not graded
    nodes = np.concatenate([seg0, seg1[1:], seg2[1:], seg3[1:]])
    if layer > 0.0:
        # Gauss collocation is not L-stable: on intervals >> mu alpha D the node errors of
        # the stiff shear equation do not decay, and S(L-) (the delta weight) is only the
        # end value of a polynomial; geometric nodes down to 4x the touch-down interval (not
        # tiny: the delta stays on the end node) make it converge (alpha = 1e-3, 40
        # intervals: weight error 3e-3 -> 1e-7)
        tail = 4.0 - layer_nodes(LIFTOFF_LAYER * layer, 4.0 - nodes[-2])[::-1]
        nodes = np.concatenate([layer_nodes(layer, nodes[1]), nodes[1:-1], tail])
    return nodes if direction > 0 else (4.0 - nodes)[::-1]


def layer_first(geom: CapstanGeometry, mu: float, alpha: float, intervals: int,
                fraction: float) -> float:
    """First interval at touch-down, in tau: ``fraction`` of the layer width mu alpha D at 40
    intervals, shrinking like 1/intervals (so that P(0+) converges under refinement).

    mu alpha is rounded down to a power of 2, so that nearby (mu, alpha) share one built
    problem (warm-started re-solves); the mesh is then at most 2x finer than asked for.
    """
    if fraction <= 0.0:
        return 0.0
    width = 2.0 ** np.floor(np.log2(mu * alpha))  # units of D, like s
    s_tau0 = float(geom.at_segment(0, np.array([0.0]))["s_tau"][0])
    return fraction * width / s_tau0 * (40.0 / intervals)


def layer_nodes(first: float, end: float, ratio: float = 2.0) -> np.ndarray:
    """Geometric nodes 0, first, first*ratio, ... below ``end`` (the first base node).

    The touch-down layer of alpha D S' = kappa T - P is exp(-s / (mu alpha D)): intervals
    growing by ``ratio`` = 2 keep each interval within a fixed fraction of the local scale of
    the solution, so a degree-d polynomial resolves it with O(log(end / first)) intervals.
    The last geometric node is at most end / 1.5 (no sliver interval before ``end``).
    """
    if first >= end / 1.5:
        return np.array([0.0])
    k = int(np.floor(np.log(end / (1.5 * first)) / np.log(ratio)))
    return np.concatenate([[0.0], first * ratio ** np.arange(k + 1)])


@dataclass
class Transcription:
    """The NLP of a capstan OCP with its bounds, initial guess and bookkeeping."""

    nlp: dict[str, Any]  # {"x", "p", "f", "g"} for casadi.nlpsol
    lbx: np.ndarray
    ubx: np.ndarray
    x0: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    groups: dict[str, np.ndarray]  # variable name -> its indices in x, in creation order
    constraint_counts: dict[str, int]
    pts_tau: np.ndarray  # the collocation points in tau, interval by interval
    pts: dict[str, np.ndarray]  # the geometry coefficients there (D = 1)

    @property
    def variable_counts(self) -> dict[str, int]:
        return {k: len(v) for k, v in self.groups.items()}


@dataclass
class _Builder:
    """Decision variables and constraints in creation order (the order of the NLP vectors)."""

    kinds: dict[str, str]
    w: list[Any] = field(default_factory=list)
    lbw: list[np.ndarray] = field(default_factory=list)
    ubw: list[np.ndarray] = field(default_factory=list)
    w0: list[np.ndarray] = field(default_factory=list)
    size: int = 0
    g: list[Any] = field(default_factory=list)
    lbg: list[float] = field(default_factory=list)
    ubg: list[float] = field(default_factory=list)
    gname: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.groups: dict[str, list[int]] = {k: [] for k in self.kinds}

    def var(self, name: str, n: int, lb: float, ub: float, guess: np.ndarray | float
            ) -> list[Any]:
        """``n`` new variables ``name`` with bounds and initial guess; their scalar symbols."""
        sym = ca.SX.sym(name, n)
        self.w.append(sym)
        self.lbw.append(np.full(n, lb))
        self.ubw.append(np.full(n, ub))
        self.w0.append(np.broadcast_to(np.asarray(guess, dtype=float), (n,)).copy())
        self.groups[name] += range(self.size, self.size + n)
        self.size += n
        return ca.vertsplit(sym)

    def con(self, name: str, expr: Any, lb: float, ub: Any) -> None:
        """The constraint ``lb <= expr <= ub``; a symbolic ``ub`` becomes ``expr - ub <= 0``."""
        if isinstance(ub, ca.SX):
            expr, ub = expr - ub, 0.0
        self.g.append(expr)
        self.lbg.append(lb)
        self.ubg.append(float(ub))
        self.gname.append(name)


@dataclass
class _Carry:
    """What one interval passes to the next and to the boundary conditions."""

    T_first: Any = None
    T_end: Any = None  # T at the right end of the last interval transcribed
    S_end: Any = None
    slip_reg: Any = 0.0  # delta * int (1 - sigma) dtau (see the ocp module docstring)
    comp_pen: Any = 0.0  # rho * int sigma (mu P - S) dtau


def _interval_variables(b: _Builder, model: CapstanTerms, d: int, kappa: np.ndarray
                        ) -> tuple[list[Any], list[Any] | None, list[Any] | None,
                                   list[Any] | None]:
    """The variables of one interval: T, and S, sigma, P where the terms ask for them."""
    kinds = b.kinds
    T = b.var("T", d + 1, -np.inf, np.inf, 1.0)
    S = P = sig = None
    if "S" in kinds:
        S = b.var("S", d + 1 if kinds["S"] == "state" else d, -np.inf, np.inf, 0.0)
        sig = b.var("sigma", d, 0.0, 1.0, 0.5)
    if model.has("finite_radius"):
        P = b.var("P", d, 0.0, np.inf, kappa)
    return T, S, P, sig


def _point_values(kinds: dict[str, str], j: int, T: list[Any], S: list[Any] | None,
                  P: list[Any] | None, sig: list[Any] | None) -> dict[str, Any]:
    """The variables at collocation point j (states at index j + 1: index 0 is the node)."""
    v = {"T": T[j + 1]}
    if S is not None:
        v["S"] = S[j + 1] if kinds["S"] == "state" else S[j]
        v["sigma"] = sig[j]
    if P is not None:
        v["P"] = P[j]
    return v


def _interval(b: _Builder, model: CapstanTerms, tab: Table, prm: dict[str, Any], i: int,
              h: float, c: dict[str, np.ndarray], impulses: list[Any] | None, carry: _Carry,
              direction: int, h_mean: float) -> None:
    """Variables and constraints of interval i of length h (geometry ``c`` at its points)."""
    d, fr = tab.degree, model.has("finite_radius")
    T, S, P, sig = _interval_variables(b, model, d, c["kappa"])
    if sig is not None:
        carry.slip_reg = carry.slip_reg + interval_quadrature(
            prm["delta"] * h, [1.0 - sig[j] for j in range(d)], tab)
    # continuity / boundary conditions at the left node
    if i == 0:
        carry.T_first = T[0]
    else:
        b.con("continuity_T", T[0] - carry.T_end, 0.0, 0.0)
    if fr:
        left = 0.0 if i == 0 else carry.S_end
        b.con("jump_S", prm["alpha"] * prm["D"] * (S[0] - left) + impulses[i], 0.0, 0.0)
    cjD, vals = [], []
    for j in range(d):
        cj = {key: float(val[j]) for key, val in c.items()}
        cjD.append({**cj, "s_tau": cj["s_tau"] * prm["D"]})
        vals.append(_point_values(b.kinds, j, T, S, P, sig))
    ZT = ca.horzcat(*T)
    res_T = collocation_residuals(ZT, h, [model.tension_rate(cjD[j], vals[j], prm)
                                          for j in range(d)], tab)
    dS = (ca.horzcat(*S) @ tab.C) if fr else None
    for j in range(d):
        b.con("collocation_T", res_T[j], 0.0, 0.0)
        if fr:
            # the shear equation multiplied through by h (no division by alpha)
            ch = {**cjD[j], "s_tau": cjD[j]["s_tau"] * h, "psi_tau": float(c["psi_tau"][j]) * h}
            b.con("collocation_S",
                  model.get("finite_radius").shear_residual(ch, vals[j], dS[:, j], prm), 0.0, 0.0)
        for name, expr, kind in model.path(cjD[j], vals[j], prm, direction):
            if kind == "ge0":
                b.con(name, expr, 0.0, np.inf)
            else:
                b.con(name, expr, -np.inf, prm["eps"])
                # weight max(h, mean h): the l1 penalty stays exact at any positive weight,
                # and intervals far below the mean (strong grading) are not left unsaturated
                # at a cost below the IPOPT tolerance
                carry.comp_pen = carry.comp_pen + prm["rho"] * max(h, h_mean) * float(
                    tab.B[j]) * expr
    carry.T_end = end_value(ZT, tab)
    if fr:
        carry.S_end = end_value(ca.horzcat(*S), tab)


def transcribe(geom: CapstanGeometry, model: CapstanTerms, nodes: np.ndarray, tab: Table,
               direction: int) -> Transcription:
    """The maximal-tension NLP on the mesh ``nodes`` (in tau) with the collocation ``tab``.

    Parameters
    ----------
    geom, model:
        Contact geometry and terms.
    nodes:
        Increasing mesh nodes in tau in [0, 4] (apex and quarter points among them).
    tab:
        Collocation table (:func:`claspopt.numerics.collocation.table`).
    direction:
        +1: touch-down at tau = 0, maximise T(L); -1: T(L) = T0, maximise T(0).

    Returns
    -------
    Transcription
        ``nlp["f"]`` = -T(lift-off)/T0 + slip reward + complementarity penalty; the
        parameters :data:`PARAMS` symbolic.
    """
    N = len(nodes) - 1
    prm_sym = ca.SX.sym("p", len(PARAMS))
    prm = dict(zip(PARAMS, ca.vertsplit(prm_sym), strict=True))
    b = _Builder(model.variables)
    # the segment of each mesh interval: the one holding its midpoint (nodes sit on segment ends)
    k_seg = np.clip(np.floor(0.5 * (nodes[:-1] + nodes[1:])).astype(int), 0, 3)
    pts_tau = points_on_mesh(nodes, tab.tau).reshape(N, tab.degree)
    pts_coef = []
    impulses = b.var("w", N + 1, 0.0, np.inf, 0.0) if "w" in b.kinds else None
    carry = _Carry()
    for i in range(N):
        k = int(k_seg[i])
        c = {key: np.asarray(val) for key, val in geom.at_segment(k, pts_tau[i] - k).items()}
        pts_coef.append(c)
        _interval(b, model, tab, prm, i, nodes[i + 1] - nodes[i], c, impulses, carry, direction,
                  4.0 / N)
    if model.has("finite_radius"):
        b.con("jump_S", prm["alpha"] * prm["D"] * (0.0 - carry.S_end) + impulses[N], 0.0, 0.0)
    if direction > 0:
        b.con("touchdown_T", carry.T_first - prm["T0"], 0.0, 0.0)
        obj_end = carry.T_end
    else:
        b.con("touchdown_T", carry.T_end - prm["T0"], 0.0, 0.0)
        obj_end = carry.T_first
    nlp = {"x": ca.vertcat(*b.w), "p": prm_sym,
           "f": -obj_end / prm["T0"] + carry.slip_reg + carry.comp_pen, "g": ca.vertcat(*b.g)}
    return Transcription(
        nlp=nlp, lbx=np.concatenate(b.lbw), ubx=np.concatenate(b.ubw), x0=np.concatenate(b.w0),
        lbg=np.array(b.lbg, dtype=float), ubg=np.array(b.ubg, dtype=float),
        groups={k: np.array(v, dtype=int) for k, v in b.groups.items()},
        constraint_counts={n: b.gname.count(n) for n in dict.fromkeys(b.gname)},
        pts_tau=pts_tau.ravel(),
        pts={key: np.concatenate([c[key] for c in pts_coef]) for key in pts_coef[0]})


def wrong_sign(sol: dict[str, np.ndarray], lbg: np.ndarray, ubg: np.ndarray, lbx: np.ndarray,
               ubx: np.ndarray) -> float:
    """Largest multiplier of the wrong sign, relative to the largest one (0 if none).

    CasADi's convention: lam < 0 at an active lower bound, > 0 at an active upper one; a
    one-sided constraint or bound (lower only, or upper only) has a one-signed multiplier at
    a KKT point.
    """
    lg, lx = np.asarray(sol["lam_g"]).ravel(), np.asarray(sol["lam_x"]).ravel()
    scale = max(float(np.max(np.abs(lg), initial=0.0)), float(np.max(np.abs(lx), initial=0.0)),
                1e-300)
    wrong = np.concatenate([
        lg[np.isinf(ubg) & np.isfinite(lbg)].clip(min=0.0),
        -lg[np.isinf(lbg) & np.isfinite(ubg)].clip(max=0.0),
        lx[np.isinf(ubx) & np.isfinite(lbx)].clip(min=0.0),
        -lx[np.isinf(lbx) & np.isfinite(ubx)].clip(max=0.0)])
    return float(np.max(wrong, initial=0.0)) / scale
