"""A-posteriori checks of a ``bvp`` solution, evaluated on ``solve_bvp``'s dense (C1 cubic)
solution, not on its mesh.

* surface gap ``d - 1`` between the tubes along both rods: for every sample of ``s_A`` the
  minimum over ``s_B`` on a fine sampling, each local minimum refined in ``(s_A, s_B)`` by a
  bounded quasi-Newton search; a gap below ``-gap_tol`` is a penetration and says where the
  assumed contact set is wrong;
* contact forces ``>= 0`` (a negative one: the pair should open);
* on every free segment the internal force is constant and the elastica's first integral
  (:func:`claspopt.elastic.bvp_rod.hamiltonian`) is conserved;
* clamp positions and angles, and Newton's third law between the rods' clamp forces.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize

from ..result import Status
from .bvp_rod import forces, hamiltonian
from .bvp_system import A1, A2, B1, B2, IA, IB, IF0, IFA, IFB, IH, Problem, State

__all__ = ["Evaluator", "Diagnosis", "diagnose", "surface_gaps"]


class Evaluator:
    """Half-rod states ``(u, z, theta, kappa, n_u, n_z)`` at reference arc lengths."""

    def __init__(self, prob: Problem, st: State):
        self.prob, self.st = prob, st
        self.a, self.b = float(st.p[IA]), float(st.p[IB])

    def _rod(self, s: np.ndarray, split: float, half: float, blocks) -> np.ndarray:
        s = np.clip(np.asarray(s, dtype=float), 0.0, half)
        first = s <= split
        tau = np.where(first, s / max(split, 1e-300), (s - split) / (half - split))
        y = self.st.sol.sol(np.clip(tau, 0.0, 1.0))
        return np.where(first, y[blocks[0]], y[blocks[1]])

    def A(self, s: np.ndarray) -> np.ndarray:
        return self._rod(s, self.a, self.prob.half_A, (A1, A2))

    def B(self, s: np.ndarray) -> np.ndarray:
        return self._rod(s, self.b, self.prob.half_B, (B1, B2))

    def distance(self, sA: np.ndarray, sB: np.ndarray) -> np.ndarray:
        ya, yb = self.A(sA), self.B(sB)
        return np.sqrt(ya[0] ** 2 + yb[0] ** 2 + (ya[1] - yb[1]) ** 2)


def _profile(ev: Evaluator, sA: np.ndarray, sB: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Minimum over the samples ``sB`` of the distance from each ``sA``, and its argmin."""
    ya, yb = ev.A(sA), ev.B(sB)
    best, arg = np.full(sA.size, np.inf), np.zeros(sA.size, dtype=int)
    for i0 in range(0, sA.size, 256):
        sl = slice(i0, i0 + 256)
        d2 = (ya[0, sl, None] ** 2 + yb[0, None, :] ** 2
              + (ya[1, sl, None] - yb[1, None, :]) ** 2)
        arg[sl] = np.argmin(d2, axis=1)
        best[sl] = d2[np.arange(d2.shape[0]), arg[sl]]
    return np.sqrt(best), arg


def surface_gaps(ev: Evaluator, n: int = 1201) -> dict[str, np.ndarray]:
    """Sampled surface gaps along both half-rods (each point's minimum over the other rod)
    and the partner arc lengths."""
    sA = np.linspace(0.0, ev.prob.half_A, n)
    sB = np.linspace(0.0, ev.prob.half_B, n)
    dA, iA = _profile(ev, sA, sB)
    ev_sw = _Swapped(ev)
    dB, iB = _profile(ev_sw, sB, sA)
    return {"s_A": sA, "gap_A": dA - 1.0, "partner_B": sB[iA],
            "s_B": sB, "gap_B": dB - 1.0, "partner_A": sA[iB]}


class _Swapped:
    """An evaluator with the roles of A and B exchanged (for the gap along B)."""

    def __init__(self, ev: Evaluator):
        self.A, self.B, self.prob = ev.B, ev.A, ev.prob


def _local_minima(g: np.ndarray) -> np.ndarray:
    interior = np.flatnonzero((g[1:-1] <= g[:-2]) & (g[1:-1] <= g[2:])) + 1
    ends = [i for i in (0, g.size - 1) if g[i] <= g[max(i - 1, 0)] and g[i] <= g[min(i + 1,
                                                                                   g.size - 1)]]
    return np.unique(np.concatenate([interior, np.array(ends, dtype=int)]))


def refined_minima(ev: Evaluator, gaps: dict, limit: float = 0.05) -> list[tuple]:
    """The local minima of the gap along A below ``limit``, refined in ``(s_A, s_B)``:
    ``(gap, s_A, s_B)`` sorted by gap."""
    out = []
    hA, hB = ev.prob.half_A, ev.prob.half_B
    for i in _local_minima(gaps["gap_A"]):
        if gaps["gap_A"][i] > limit:
            continue
        x0 = np.array([gaps["s_A"][i], gaps["partner_B"][i]])
        r = minimize(lambda q: ev.distance(q[:1], q[1:])[0], x0, method="L-BFGS-B",
                     bounds=[(0.0, hA), (0.0, hB)], options={"ftol": 1e-15, "gtol": 1e-12})
        out.append((float(r.fun) - 1.0, float(r.x[0]), float(r.x[1])))
    return sorted(out)


@dataclass
class Diagnosis:
    """Outcome of the checks: ``status`` (``Status.SUCCESS`` if all pass), messages, the
    refined gap minima, the values checked, and what the contact set should become."""

    status: Status = Status.SUCCESS
    messages: list[str] = field(default_factory=list)
    minima: list = field(default_factory=list)
    checked: dict = field(default_factory=dict)
    suggest: tuple | None = None

    def fail(self, status: Status, message: str, suggest: tuple | None = None) -> None:
        if self.status == Status.SUCCESS:
            self.status, self.suggest = status, suggest
        self.messages.append(message)


def _check_forces(st: State, d: Diagnosis, force_tol: float) -> None:
    c = st.contacts
    for on, idx, name, pair in ((c.apex_apex, IF0, "f0 (apex on apex)", "apex_apex"),
                                (c.a, IFA, "f_a (B's apex on A at s_A = a)", "a"),
                                (c.b, IFB, "f_b (A's apex on B at s_B = b)", "b")):
        if on and st.p[idx] < -force_tol:
            arc = (pair == "a" and c.arc_A) or (pair == "b" and c.arc_B)
            d.fail(Status.MULTIPLIER_SIGN,
                   f"contact force {name} = {st.p[idx]:.3g} < 0: the pair pulls, so the "
                   "assumed contact set is wrong (" + ("the touch-down of a wrapped arc "
                   "pulls: not an admissible arc)" if arc else "this pair should open)"),
                   None if arc else ("open", pair))


def _check_arc(ev: Evaluator, d: Diagnosis, force_tol: float) -> None:
    """A wrapped segment presses with ``N e`` per reference length: ``N >= 0``."""
    c = ev.st.contacts
    for on, rod, fn, end in ((c.arc_A, "A", ev.A, ev.a), (c.arc_B, "B", ev.B, ev.b)):
        if on:
            N, _ = forces(fn(np.linspace(0.0, end, 51)))
            d.checked[f"arc_tension_{rod}"] = float(N.min())
            if N.min() < -force_tol:
                d.fail(Status.MULTIPLIER_SIGN, f"the arc wrapped by rod {rod} is in "
                       f"compression (N = {N.min():.3g}): negative pressure, not an arc")


def _check_gap(ev: Evaluator, d: Diagnosis, gap_tol: float, apex_zone: float) -> None:
    c = ev.st.contacts
    gaps = surface_gaps(ev)
    d.minima = refined_minima(ev, gaps)
    sampled = float(min(gaps["gap_A"].min(), gaps["gap_B"].min()))
    d.checked["min_gap"] = min(d.minima[0][0], sampled) if d.minima else sampled
    bad = [m for m in d.minima if m[0] < -gap_tol]
    if not bad:
        return
    g, sA, sB = bad[0]
    near_B_apex = sB < sA and sB <= max(apex_zone, sA / 3)  # B's apex region presses into A
    near_A_apex = sA <= sB and sA <= max(apex_zone, sB / 3)
    if (near_B_apex and c.a) or (near_A_apex and c.b):
        rod, other = ("A", "B") if near_B_apex else ("B", "A")
        wrapped = c.arc_A if rod == "A" else c.arc_B
        hint = None if wrapped or c.arc_A or c.arc_B else ("arc", rod, 0.0)
        where = (f"rod {rod} dips into {other}'s apex between its point contacts: it wraps "
                 f"{other}'s apex along an arc" if not wrapped else
                 f"rod {rod} overlaps {other}'s apex beyond its wrapped arc (a contact type "
                 "method 'bvp' does not model; method 'nlp' finds it)")
    elif near_B_apex:
        hint = ("close", "a", sA)
        where = "B's apex penetrates A off A's apex: a contact at s_A = +-a is missing"
    elif near_A_apex:
        hint = ("close", "b", sB)
        where = "A's apex penetrates B off B's apex: a contact at s_B = +-b is missing"
    elif not (c.a or c.b):
        hint = ("close", "ab", max(sA, sB))
        where = ("the tubes overlap off both apices next to the apex pair: both off-apex "
                 "pairs (the diamond) are tried")
    else:
        hint = None
        where = ("the tubes overlap off both apices (a wrapped arc or an off-apex pair, "
                 "contact types method 'bvp' does not model; method 'nlp' finds them)")
    d.fail(Status.COMPLEMENTARITY_VIOLATED,
           f"surface gap {g:.3g} < -{gap_tol:g} at s_A = {sA:.4g}, s_B = {sB:.4g}: {where}",
           hint)


def _check_invariants(prob: Problem, st: State, d: Diagnosis, inv_tol: float) -> None:
    tau = np.linspace(0.0, 1.0, 401)
    y = st.sol.sol(tau)
    worst_n = worst_h = 0.0
    c = st.contacts
    for blk, law, arc in ((A1, prob.law_A, c.arc_A), (A2, prob.law_A, False),
                          (B1, prob.law_B, c.arc_B), (B2, prob.law_B, False)):
        Y = y[blk]
        if not arc:  # a wrapped segment carries a line load: n varies there
            worst_n = max(worst_n, float(np.ptp(Y[4]) + np.ptp(Y[5])))
        H = hamiltonian(Y, law)
        worst_h = max(worst_h, float(np.ptp(H)))
    ye = st.sol.sol(np.array([1.0]))[:, 0]
    clamp = max(abs(ye[A2][0] - prob.w_A / 2), abs(ye[A2][1] - st.p[IH]),
                abs(ye[A2][2] - prob.clamp_A), abs(ye[B2][0] - prob.w_B / 2),
                abs(ye[B2][1]), abs(ye[B2][2] + prob.clamp_B))
    third = abs(ye[A2][5] + ye[B2][5])
    d.checked.update({"force_constancy": worst_n, "hamiltonian_drift": worst_h,
                      "clamp_residual": clamp, "action_reaction": third})
    for name, v in (("internal force on a free segment varies by", worst_n),
                    ("first integral (Hamiltonian) drifts by", worst_h),
                    ("clamp conditions are violated by", clamp),
                    ("clamp forces of A and B differ (action-reaction) by", third)):
        if v > inv_tol:
            d.fail(Status.INVARIANT_VIOLATED, f"{name} {v:.3g} > {inv_tol:g}")


def diagnose(prob: Problem, st: State, tol: float) -> Diagnosis:
    """All checks of the module docstring. Tolerances follow from ``solve_bvp``'s ``tol``."""
    d = Diagnosis()
    ev = Evaluator(prob, st)
    scale = max(abs(float(st.p[IF0])), abs(float(st.p[IFA])), abs(float(st.p[IFB])), 1e-6)
    _check_forces(st, d, 10 * tol * scale)
    _check_arc(ev, d, 10 * tol * scale)
    _check_gap(ev, d, max(1e-9, tol), apex_zone=0.05)
    _check_invariants(prob, st, d, max(1e-7, 1e3 * tol))
    return d
