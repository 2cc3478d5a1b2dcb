r"""The NLP of method ``max_tension``: maximise ``K = T1/T0`` over the static equilibria of
both discrete rods (:mod:`claspopt.sliding_clasp.discrete`) with friction in the cone.

Decision vector: the node positions of A and B (node by node), A's material length ``L``,
``K``, per contact row a normal force ``t0 p_i`` and a friction force ``t0 f_i`` (scaled by
the dead load), A's segment lengths, the guides' forces ``R`` (3 per end, over t0) and B's
reference lengths (fixed by bounds). NLP parameters: ``t0``, ``mu``, the penalty weight
``rho``.

Constraints, in order:

* ``ell = L f`` (A's reference segment lengths, copies of ``L``:
  :class:`claspopt.sliding_clasp.discrete.Symbols`);
* equilibrium of every node of A and every interior node of B, divided by ``t0``:
  ``grad_x E(A, B, L) - t0 (J_gap^T p + friction(f)) - R = 0`` (``R`` only at A's ends; the
  row forces of :func:`claspopt.sliding_clasp.discrete.row_forces`), as sums of local terms
  whose derivatives are assembled term by term (:mod:`claspopt.sliding_clasp.families`);
* the axial forces at the guides: the guide's force ``R`` on A's end node along the outward
  guide direction is ``1`` (``t0``) at the low end and ``K`` at the high end, swapped with
  param ``reverse`` (the guide takes the transverse force and the moment, no axial force);
* gaps ``>= 0``; the cone ``mu p - f >= 0``, ``mu p + f >= 0`` (with ``mu = 0`` the friction
  variables are fixed at 0 and the cone rows freed).
* with effect ``surface_moment`` (:mod:`claspopt.sliding_clasp.twist`): B's material angles
  ``theta_B`` (one per edge, free) are appended to the decision vector and their
  equilibrium rows ``dE/dtheta / t0 - (M . t) = 0`` to the constraints; the equilibrium rows
  also take the moments' couples. Without the effect neither exists (the layout above is
  unchanged).
* with effect ``thinning`` (:mod:`claspopt.sliding_clasp.thinning`) the layout is unchanged:
  the gaps use the contact distance of the local stretches, the rows' forces carry
  ``-p grad dc`` and the bending terms ``EI/lambda^2``.

Objective ``-K + rho sum_i p_i gap_i``: the exact complementarity penalty (both factors
nonnegative, zero exactly when complementarity holds), as in the ``elastic_capstan``.
Positions move inside a trust box of 0.5 D about the start, ``L`` within a factor 2.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from ..elastic.nlp3d_model import Pairs3D
from ..numerics.ipopt import ipopt_options, nlpsol_without_lam_p, warm_start_options
from .discrete import Geometry, Symbols, energy, gather, row_gaps
from .families import equilibrium_families
from .thinning import segment_diameters
from .twist import torsional_stiffness, twist_energy, twist_strains
from .vector_rows import derivative_functions, summed_rows

__all__ = ["MaxTension"]


class MaxTension:
    """The built NLP of one row set (module docstring)."""

    def __init__(self, geo: Geometry, pairs: Pairs3D, tol: float, max_iter: int,
                 rowwise: bool = True, reverse: bool = False) -> None:
        self.geo, self.pairs, self.rowwise, self.reverse = geo, pairs, rowwise, reverse
        self.tol, self.max_iter = tol, max_iter
        nA, nB = geo.n
        self.rows = m = len(pairs.a_nodes) + len(pairs.b_nodes)
        sym = Symbols.make(geo)
        K = ca.SX.sym("K")
        p, f = ca.SX.sym("p", m), ca.SX.sym("f", m)
        R, ell_B = ca.SX.sym("R", 6), ca.SX.sym("ell_B", nB)
        t0, mu, rho = ca.SX.sym("t0"), ca.SX.sym("mu"), ca.SX.sym("rho")
        self.twist = geo.surface_moment
        theta = ca.SX.sym("theta_B", nB if self.twist else 0)
        x = ca.vertcat(sym.x, sym.L, K, p, f, sym.ell, R, ell_B, theta)
        par = ca.vertcat(t0, mu, rho)
        self.n_pos = k = 3 * (nA + nB + 2)
        n_rows = 3 * (nA + nB)
        self.lay = lay = {"p": k + 2, "f": k + 2 + m, "ell_A": k + 2 + 2 * m,
                          "R": k + 2 + 2 * m + nA, "ell_B": k + 8 + 2 * m + nA,
                          "eq": nA, "gap": nA + n_rows + 2}
        lay["theta"] = lay["ell_B"] + nB  # with surface_moment: B's angles, twist rows last
        lay["twist"] = lay["gap"] + 3 * m
        self.i_ell_B = lay["ell_B"]
        self.n_eq = lay["gap"]
        self.families, objective = equilibrium_families(geo, pairs, lay)
        eq = summed_rows(x, par, self.families, nA, n_rows)
        gap = summed_rows(x, par, self.families, lay["gap"], m)
        penalty = summed_rows(x, par, objective, 0, 1) if m else 0
        up0 = -np.asarray(geo.tangents_A[0], dtype=float)
        up1 = np.asarray(geo.tangents_A[1], dtype=float)
        loads = (K, 1.0) if reverse else (1.0, K)  # reverse: the dead load at the high guide
        axial = ca.vertcat(ca.dot(R[0:3], ca.DM(up0)) - loads[0],
                           ca.dot(R[3:6], ca.DM(up1)) - loads[1])
        twist_rows = (summed_rows(x, par, self.families, lay["twist"], nB) if self.twist
                      else ca.SX(0, 1))
        g = ca.vertcat(sym.length_rows(geo), eq, axial, gap, mu * p - f, mu * p + f,
                       twist_rows)
        self.nlp = {"x": x, "p": par, "f": -K + penalty, "g": g}
        self._objective, self._f_rest = objective, -K
        self.n_x, self.n_g = int(x.numel()), int(g.numel())
        interior = np.r_[3:3 * nA, 3 * (nA + 1):3 * (nA + nB)]
        stored = energy(geo, sym)
        strain = ca.SX(0, 1)
        if self.twist:
            gj = torsional_stiffness(geo.bending, geo.ratio_B)
            stored = stored + twist_energy(sym.B, theta, geo.h_B, geo.tangents_B, gj)
            strain = twist_strains(sym.B, theta, geo.tangents_B)
        _, tpar = row_gaps(gather(sym.A, sym.B, pairs)) if m else (None, ca.SX(0, 1))
        self._parts = ca.Function("parts", [x, par], [
            gap, tpar, ca.vertcat(eq[interior.tolist()], twist_rows), stored, strain])
        self._solvers: dict[bool, Any] = {}
        self._derivatives: dict[str, Any] | None = None

    def solver(self, warm: bool) -> Any:
        """The IPOPT ``nlpsol`` with cold or warm-start options (built on first use)."""
        if warm not in self._solvers:
            # mu_init 1e-3: the warm starts (mu steps, penalty raises, grown rows) are not
            # near the new optimum; 1e-8 took 2.2x the iterations (439 against 201, mesh 0.2)
            extra = warm_start_options(1e-3) if warm else {}
            opts = ipopt_options(tol=self.tol, max_iter=self.max_iter, **extra)
            if self.rowwise and self._derivatives is None:  # shared: cold and warm solver
                self._derivatives = derivative_functions(
                    self.nlp["x"], self.nlp["p"], self.nlp["f"], self.nlp["g"],
                    self.families, self._objective, self._f_rest)
            if self.rowwise:  # else CasADi's own derivatives of the same f and g (bench)
                opts.update(self._derivatives)
            # without nlp_grad (numerics.ipopt.NO_NLP_GRAD): 4.6 -> 1.9 s CPU of nlpsol per
            # solve (configuration 1, t0 = 0.05, mesh 0.2), the same K
            self._solvers[warm] = nlpsol_without_lam_p("sliding_clasp", self.nlp, opts)
        return self._solvers[warm]

    # -- layout ----------------------------------------------------------------------------
    def pack(self, state: dict[str, Any], K: float, p: np.ndarray, f: np.ndarray
             ) -> np.ndarray:
        """The decision vector of a state (``A``, ``B``, ``L``), ``K`` and the row forces."""
        up0 = -np.asarray(self.geo.tangents_A[0], dtype=float)
        up1 = np.asarray(self.geo.tangents_A[1], dtype=float)
        theta = np.asarray(state.get("theta_B", np.zeros(self.geo.n[1]))) if self.twist else []
        l0, l1 = (K, 1.0) if self.reverse else (1.0, K)
        return np.concatenate([np.asarray(state["A"]).ravel(), np.asarray(state["B"]).ravel(),
                               [state["L"], K], p, f, state["L"] * self.geo.frac_A, l0 * up0,
                               l1 * up1, self.geo.h_B, theta])

    def carry(self, old: MaxTension, x: np.ndarray, lam_x: np.ndarray, lam_g: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """A primal-dual point of ``old`` (another row set of the same geometry) carried to
        this NLP's rows: shared rows keep their values, new rows start at ``p = f = 0`` with
        zero multipliers (a warm start after the rows grew)."""
        index = {r: i for i, r in enumerate(old.pairs.a_nodes + old.pairs.b_nodes)}
        take = np.array([index.get(r, -1) for r in self.pairs.a_nodes + self.pairs.b_nodes],
                        dtype=np.int64)

        def rows(v: np.ndarray, first: int, count: int) -> list[np.ndarray]:
            out = []
            for b in range(count):
                block = v[first + b * old.rows:first + (b + 1) * old.rows]
                out.append(np.where(take >= 0, block[np.maximum(take, 0)], 0.0))
            return out

        k = self.n_pos + 2
        tail = old.lay["ell_A"]

        def primal(v: np.ndarray) -> np.ndarray:
            return np.concatenate([v[:k], *rows(v, k, 2), v[tail:]])

        g0 = old.lay["gap"]
        return primal(x), primal(lam_x), np.concatenate([lam_g[:g0], *rows(lam_g, g0, 3),
                                                         lam_g[old.lay["twist"]:]])

    def unpack(self, x: np.ndarray) -> dict[str, Any]:
        """Positions (``A``, ``B``: nodes x 3), ``L``, ``K``, ``p``, ``f`` (scaled by t0) and,
        with ``surface_moment``, B's material angles ``theta_B``."""
        nA, nB = self.geo.n
        k, m = self.n_pos, self.rows
        out = {"A": np.asarray(x[:3 * (nA + 1)]).reshape(nA + 1, 3),
               "B": np.asarray(x[3 * (nA + 1):k]).reshape(nB + 1, 3),
               "L": float(x[k]), "K": float(x[k + 1]),
               "p": np.asarray(x[k + 2:k + 2 + m]), "f": np.asarray(x[k + 2 + m:k + 2 + 2 * m])}
        if self.twist:
            out["theta_B"] = np.asarray(x[self.lay["theta"]:self.lay["theta"] + nB]).ravel()
        return out

    def bounds(self, x0: np.ndarray, trust: float, frictionless: bool
               ) -> tuple[np.ndarray, ...]:
        """``lbx, ubx, lbg, ubg`` (module docstring)."""
        geo = self.geo
        nA, nB = geo.n
        k, m = self.n_pos, self.rows
        lbx, ubx = np.full(self.n_x, -np.inf), np.full(self.n_x, np.inf)
        lbx[:k], ubx[:k] = x0[:k] - trust, x0[:k] + trust
        for off, n, ends in ((0, nA, geo.ends_A), (3 * (nA + 1), nB, geo.ends_B)):
            for node, pos in ((0, ends[0]), (n, ends[1])):
                j = off + 3 * node
                lbx[j:j + 3] = ubx[j:j + 3] = pos
        lbx[k], ubx[k] = 0.5 * x0[k], 2.0 * x0[k]
        lbx[k + 1] = 0.0
        lbx[k + 2:k + 2 + m] = 0.0
        lbx[self.i_ell_B:self.i_ell_B + nB] = ubx[self.i_ell_B:self.i_ell_B + nB] = geo.h_B
        if frictionless:
            lbx[k + 2 + m:k + 2 + 2 * m] = ubx[k + 2 + m:k + 2 + 2 * m] = 0.0
        lbg, ubg = np.zeros(self.n_g), np.zeros(self.n_g)
        ubg[self.n_eq:self.lay["twist"]] = np.inf
        if frictionless:
            lbg[self.n_eq + m:self.lay["twist"]] = -np.inf
        return lbx, ubx, lbg, ubg

    def parts(self, x: np.ndarray, par: list[float]) -> dict[str, np.ndarray]:
        """The rows' gaps ``gap`` and projection parameters ``t``, and the interior nodes'
        force residual over t0 ``resid`` (and B's twist rows), the stored ``energy`` at ``x``
        and B's twist strains ``twist_strain`` (vertices 0 .. n_B; empty without
        surface_moment); with ``thinning`` the segments' diameters ``diameter_A``,
        ``diameter_B``."""
        names = ("gap", "t", "resid", "energy", "twist_strain")
        out = {k: np.asarray(v).ravel() for k, v in zip(names, self._parts(x, par),
                                                         strict=True)}
        if self.geo.thinning:  # the local diameters of the dense overlap check
            u = self.unpack(x)
            nA = self.geo.n[0]
            ell = np.asarray(x[self.lay["ell_A"]:self.lay["ell_A"] + nA], dtype=float).ravel()
            out["diameter_A"] = segment_diameters(u["A"], ell)
            out["diameter_B"] = segment_diameters(u["B"], self.geo.h_B)
        return out
