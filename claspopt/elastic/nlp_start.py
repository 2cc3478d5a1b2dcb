"""Starts of method ``nlp`` and its branch checks: a start on a finer mesh, the hard-contact
twin of a ``compliant_contact`` session, a cold start at one load, and the comparison of two
starts' potentials that keeps the lower one.

Why a branch check (:func:`branch_check`): a continuation from a cold start at a small load
can settle on another equilibrium; configuration 4 with inextensible rods reached, from
``f_z = 0.002``, a state of elastic energy 2.284 where the hanging branch has 0.0178 (rod A
entering its clamp from below, ``h = -1.5``; README), and a second cold start a decade higher
(``BRANCH_F_Z = 0.02``) found the hanging branch. So :func:`branch_check` solves the scene's
load again from there and keeps the lower potential (the NLP objective: half the clasp's
potential at the same load).

In a curve (:func:`deferred_index`, :func:`deferred_check`) the same comparison is made where
the curve itself passes ``BRANCH_F_Z``: at its first load ``q >= BRANCH_F_Z`` (when its first
load lies below), one cold start at ``q`` against the curve's own state at ``q``, instead of
the cold start at ``BRANCH_F_Z`` continued down to the first load in ``BRANCH_STEPS`` IPOPT
solves. The question is the same (is the continued state the lower of the two starts'
minima?), asked at ``q`` instead of the first load: a curve on the wrong branch reaches ``q``
on it (it is continued there), and the cold start at ``q`` is the second start of the check
(a cold start at 0.02 found the hanging branch of configuration 4). Where it finds the lower
potential, :func:`claspopt.elastic.nlp.curve` computes the curve again with the check at its
first point as before (the curve's points below ``q`` would be on the other branch).
Measured (configuration 3, all effects, 40 loads 0.002 ... 0.2, mesh 0.05): the first
point's check was 7 IPOPT solves (177 iterations, on the hard-contact problem); the deferred
one, at ``q = 0.0212``, is 3 (102 iterations: the hard cold solve, its pair round and the
compliant solve), every output of the curve unchanged (same process, README).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ..numerics.continuation import follow, load_path
from ..result import SolverError
from .nlp_solver import Session

__all__ = ["refined_start", "hard_twin", "cold_at", "branch_check", "lower",
           "deferred_index", "deferred_check", "BRANCH_F_Z", "BRANCH_STEPS"]

#: cold start of the branch check (:func:`branch_check`) and its continuation steps
BRANCH_F_Z = 0.02
BRANCH_STEPS = 4
#: relative potential margin of a switch (the two starts' minima of one branch agree to
#: IPOPT's tolerance; measured gaps <= 3.6e-7 on the bundled scenes)
_SWITCH_REL = 1e-9


def refined_start(coarse: Session, state: dict[str, Any], fine: Session) -> dict[str, Any]:
    """A start on ``fine``'s mesh interpolated from a ``coarse`` solution (primal only)."""
    sol = state["sol"]
    out: dict[str, Any] = {"h": sol["h"]}
    for rod, mc, mf in (("A", coarse.mesh_A, fine.mesh_A), ("B", coarse.mesh_B, fine.mesh_B)):
        sc, sf = mc.nodes, mf.nodes
        r = {k: np.interp(sf, sc, sol[rod][k]) for k in ("u", "z")}
        mid_c, mid_f = sc[:-1] + np.diff(sc) / 2, sf[:-1] + np.diff(sf) / 2
        for k in ("phi", "stretch", "shear"):
            if k in sol[rod]:
                r[k] = np.interp(mid_f, mid_c, sol[rod][k])
        out[rod] = r
    return {"sol": out, "x": None, "pairs": fine.pairs_for(out, {"cutoff": 0.6, "band": 10})}


def hard_twin(session: Session) -> Session:
    """The same scene with hard contact (the start of a ``compliant_contact`` solve), made
    once per session and kept with it (so that a curve's later cold start at another load,
    :func:`deferred_check`, finds the cold guess's problem built: the guess does not depend
    on the load)."""
    if session.twin is None:
        session.twin = Session(session.params, tuple(e for e in session.effects
                                                     if e != "compliant_contact"),
                               session.clamps_deg, session.mesh, session.tol,
                               session.max_iter, counters=session.counters,
                               rowwise=session.rowwise)
    return session.twin


def cold_at(session: Session, f_z: float) -> dict[str, Any]:
    """The minimum from the cold guess at the load ``f_z`` (with ``compliant_contact``: the
    hard-contact minimum first, then the compliant solve from it, as
    :func:`claspopt.elastic.nlp._reach` does); raises :class:`SolverError`."""
    if not session.compliant:
        return session.solve_at(f_z, None)[0]
    hard = hard_twin(session)
    state, _ = hard.solve_at(f_z, None)
    return session.solve_at(f_z, refined_start(hard, state, session))[0]


def lower(kept: dict[str, Any], other: dict[str, Any]) -> bool:
    """Whether ``other``'s potential is below ``kept``'s by more than the switch margin."""
    f_main, f_alt = float(kept["f"]), float(other["f"])
    return f_alt < f_main - _SWITCH_REL * max(1.0, abs(f_main))


def branch_check(session: Session, f_z: float, steps: int, trace: Any) -> None:
    """Solve the same load again from a second cold start, at ``BRANCH_F_Z`` continued to
    ``f_z`` (``min(steps, BRANCH_STEPS)`` steps), and keep the lower of the two potentials
    (module docstring). Records ``branch_potential_gap`` (the other start's potential minus
    the kept one, >= 0) and ``branch_switched`` in the last state; a failed second start is
    recorded as ``branch_check_failed`` and changes nothing.

    Cost and record (kept on by default, issue 13): at configuration 3 (extensible,
    f_z = 0.05) the check is 7 of 22 IPOPT solves and 11 of 28 s CPU; on the eight bundled
    elastic scenes and configuration 3's 7- and 40-point curves it never switched (potential
    gaps <= 2e-13, 3.6e-7 on the nearly degenerate straight rod B)."""
    alt = follow(session.solve_at, load_path(f_z, BRANCH_F_Z, min(steps, BRANCH_STEPS)),
                 stop_on_error=True)
    kept = trace.state
    if alt.error is not None or alt.state is None:
        kept["branch_check_failed"] = str(alt.error)
        return
    switch = lower(kept, alt.state)
    if switch:
        trace.append(f_z, alt.state, alt.stats[-1])
    trace.state["branch_potential_gap"] = abs(float(alt.state["f"]) - float(kept["f"]))
    trace.state["branch_switched"] = bool(switch)


def deferred_index(loads: Sequence[float], enabled: bool) -> int | None:
    """The index of the curve's load at which :func:`deferred_check` runs: the first load
    ``>= BRANCH_F_Z`` after a first load below it; ``None`` (the check at the first point,
    as in :func:`claspopt.elastic.nlp.solve`) otherwise, and when the check is off."""
    if not enabled or not len(loads) or float(loads[0]) >= BRANCH_F_Z:
        return None
    later = [k for k in range(1, len(loads)) if float(loads[k]) >= BRANCH_F_Z]
    return later[0] if later else None


def deferred_check(session: Session, q: float, state: dict[str, Any]) -> dict[str, Any]:
    """The branch check at the curve's load ``q`` (module docstring): a cold start there
    against the curve's ``state``. Returns ``branch_switched``, ``branch_potential_gap`` and
    ``branch_check_load`` (or ``branch_check_failed``: the cold start failed, nothing
    changes)."""
    try:
        alt = cold_at(session, q)
    except SolverError as exc:
        return {"branch_check_failed": str(exc), "branch_check_load": q}
    return {"branch_switched": lower(state, alt),
            "branch_potential_gap": abs(float(alt["f"]) - float(state["f"])),
            "branch_check_load": q}
