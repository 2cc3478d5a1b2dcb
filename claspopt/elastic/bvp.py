"""Method ``bvp`` of ``elastic_clasp``: the rods' equilibrium equations in strong form with
point contact forces as unknowns, solved by SciPy's ``solve_bvp`` (4th-order Lobatto IIIA
collocation with residual control and its own adaptive mesh). It shares no discretisation
with method ``nlp`` (energy minimisation on a fixed mesh with node-to-segment
non-penetration).

Model (:mod:`claspopt.elastic.bvp_rod`, :mod:`claspopt.elastic.bvp_system`): two planar
symmetric half-rods (SI Sec. 4.A) from their apices to their clamps, frictionless hard
contact at points, each force along the line of centres, at most the pairs of the "diamond":
A's apex on B at ``s_B = +-b``, B's apex on A at ``s_A = +-a``, or apex on apex. The contact
set is not assumed: after each solve the dense solution is checked
(:mod:`claspopt.elastic.bvp_checks`: surface gap along both rods, force signs, invariants)
and the set changed where a check says so (:mod:`claspopt.elastic.bvp_active`). Contact
types outside this family (a wrapped arc, pairs off both apices) are detected by the gap
check and reported as ``success=False`` (status ``complementarity_violated``), never
mislabelled.

The scene's load is reached by continuation in ``f_z`` (``continuation_steps`` geometric steps
from ``START_F_Z``, each solve started from the previous solution); a prescribed ``h`` is
bracketed along ``f_z`` and then imposed. Effects: ``bending`` (base), ``extensible``,
``neo_hookean``; a ``thinning`` scene (with ``extensible``, optionally ``neo_hookean``) goes to
the line-contact
BVP of :mod:`claspopt.elastic.lc_method` (thinned rods touch along a line, not at points),
started from this module's point-contact solution without ``thinning``;
``compliant_contact`` is method ``nlp``'s, and so is
``shearable``: a point force kinks a Timoshenko centreline toward the partner, so this
method's point contacts cannot hold a shearable rod (:data:`claspopt.elastic.bvp_rod.SHEAR_REFUSAL`,
measured in ``tests/integration/test_elastic_bvp_shear.py``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence

import numpy as np

from ..numerics.continuation import bracket, load_path
from ..result import Result, SolverError
from ..scene import Scene, load_scene
from ..spec import SceneError
from .bvp_active import solve_checked
from .bvp_guess import guess_from_arrays, shape_guess
from .bvp_result import build_result
from .bvp_rod import SHEAR_REFUSAL, SUPPORTED_EFFECTS, RodLaw
from .bvp_system import Contacts, Problem, State
from .lc_method import solve as solve_line_contact
from .spec import clamp_angles

__all__ = ["solve", "curve", "problem_of", "solve_from", "checked_state", "START_F_Z"]

#: the load the continuation starts from (or the scene's load, if smaller)
START_F_Z = 0.01


def problem_of(scene: Scene) -> Problem:
    """The half-rod problem of a scene (raises :class:`SceneError` for unsupported
    effects)."""
    if "shearable" in scene.effects:
        raise SceneError(f"effects: 'shearable' is not supported by method 'bvp': "
                         f"{SHEAR_REFUSAL}; use method 'nlp' (node-wise contact forces), "
                         "which supports every effect of elastic_clasp")
    bad = [e for e in scene.effects if e not in SUPPORTED_EFFECTS]
    if bad:
        raise SceneError(f"effects: {bad!r} not supported by method 'bvp' (point contacts of "
                         f"hard rods; it supports {list(SUPPORTED_EFFECTS)}); use method "
                         "'nlp', which supports every effect of elastic_clasp")
    p = scene.params
    cA, cB = (math.radians(v) for v in clamp_angles(p))
    k, bb = float(p["stiffness_ratio_B"]), float(p["bending_ratio"])
    ext = "extensible" in scene.effects
    return Problem(p["l_A"] / 2, p["l_B"] / 2, p["w_A"], p["w_B"], cA, cB,
                   RodLaw.of(scene.effects, 1.0, bb), RodLaw.of(scene.effects, k, bb),
                   rigid_A=not ext and p["l_A"] == p["w_A"],
                   rigid_B=not ext and p["l_B"] == p["w_B"])


def _start_contacts(prob: Problem) -> Contacts:
    fix = min(1.0, 0.25 * min(prob.half_A, prob.half_B))
    return Contacts(a_fixed=fix, b_fixed=fix)


class _Stepper:
    """``solve_at(load, start)`` for :mod:`claspopt.numerics.continuation`, keeping every
    checked solve (a failed check stops the run with a :class:`SolverError` whose
    ``checked`` attribute holds the last state and its diagnosis)."""

    def __init__(self, prob: Problem, tol: float, max_nodes: int, control: str = "f_z"):
        self.prob, self.tol, self.max_nodes, self.control = prob, tol, max_nodes, control
        self.solves = 0
        self.failed_steps = 0
        self.last = None

    def __call__(self, load: float, start: State | None):
        if start is None:
            start = shape_guess(self.prob, load if self.control == "f_z" else START_F_Z,
                                _start_contacts(self.prob))
        st, d = solve_checked(self.prob, start, (self.control, load), self.tol,
                              self.max_nodes)
        self.solves += len(st.info["contact_sets"])
        self.last = (st, d)
        if d.status.converged:
            return st, {"iterations": st.info["niter"]}
        err = SolverError(f"elastic_clasp/bvp at {self.control} = {load:g}: "
                          + "; ".join(d.messages), d.status)
        err.checked = (st, d)
        raise err


def _run(scene: Scene, prob: Problem, start: State | None,
         steps: int | None) -> tuple[State, object, dict]:
    opts = scene.method_options("bvp")
    steps = opts["continuation_steps"] if steps is None else steps
    p = scene.params
    step = _Stepper(prob, opts["tol"], opts["max_nodes"])
    if p["f_z"] is not None:
        target = float(p["f_z"])
        loads = load_path(target, min(START_F_Z, target), steps)
        st = start
        for k, q in enumerate(loads):
            try:
                st, _ = step(float(q), st)
            except SolverError:
                # an intermediate load is only a stepping stone: where the contact set
                # changes (apex-apex -> diamond, configuration 2 near f_z = 0.029) one solve
                # can fail its checks; the path goes on from the last good state, and the
                # scene's own load must pass them
                if k == len(loads) - 1:
                    raise
                step.failed_steps += 1
    else:
        hold = _Stepper(prob, opts["tol"], opts["max_nodes"], control="h")
        first = START_F_Z if start is None else start.value("f_z")
        trace = bracket(lambda q, s: step(q, s if s is not None else start),
                        lambda s: s.value("h"), float(p["h"]), first,
                        hand_over=lambda t, s: hold(t, s), names=("f_z", "h"))
        st, step.solves = trace.state, step.solves + hold.solves
        step.last = hold.last
    return step.last[0], step.last[1], {"solves": step.solves,
                                        "failed_steps": step.failed_steps}


def checked_state(scene: Scene) -> tuple[Problem, State, object]:
    """The problem, the last state of the continuation to the scene's load and its diagnosis
    (:class:`claspopt.elastic.bvp_checks.Diagnosis`), for studies of the strong form itself;
    raises :class:`SolverError` if a solve fails outright."""
    prob = problem_of(scene)
    st, d, _ = _run(scene, prob, None, None)
    return prob, st, d


def _solve(scene: Scene, start: State | None = None, steps: int | None = None) -> Result:
    t0 = time.perf_counter()
    prob = problem_of(scene)
    try:
        st, d, stats = _run(scene, prob, start, steps)
    except SolverError as exc:
        checked = getattr(exc, "checked", None)
        if checked is None:
            raise
        st, d, stats = checked[0], checked[1], {}
    stats["wall_time_s"] = time.perf_counter() - t0
    return build_result(scene, prob, st, d, stats)


def solve(scene: Scene) -> Result:
    """Solve an ``elastic_clasp`` scene with ``solve_bvp`` (contact set found and checked);
    a ``thinning`` scene by the line-contact BVP (:mod:`claspopt.elastic.lc_method`)."""
    if "thinning" in scene.effects and "shearable" not in scene.effects:
        return solve_line_contact(scene, _solve)
    return _solve(scene)


def solve_from(scene: Scene, guess: Result, contact_type: str | None = None) -> Result:
    """Solve ``scene`` starting from another solution (e.g. method ``nlp``'s result at the
    same load): its centrelines, ``f_z``, ``h`` and contact half-lengths seed the BVP (no
    continuation)."""
    prob = problem_of(scene)
    v = guess.values
    a, b = float(v.get("contact_halflength_A", 0.0)), float(v.get("contact_halflength_B", 0.0))
    c = _start_contacts(prob)
    c = Contacts(apex_apex=(a == 0.0 and b == 0.0), a=a > 0.0, b=b > 0.0,
                 a_fixed=a if a > 0 else c.a_fixed, b_fixed=b if b > 0 else c.b_fixed)
    st = guess_from_arrays(prob, c, guess.arrays, {"f_z": v["f_z"], "h": v["h"], "a": a,
                                                   "b": b, "f_a": 1e-2, "f_b": 1e-2})
    return _solve(scene, st, steps=0)


def _at_load(scene: Scene, f_z: float) -> Scene:
    """The scene with the load ``f_z`` prescribed (and no ``h``)."""
    data = scene.to_dict(defaults=False)
    data["params"] = {**{k: v for k, v in data["params"].items() if k != "h"}, "f_z": f_z}
    return load_scene(data)


def curve(scene: Scene, f_z_values: Sequence[float]) -> list[Result]:
    """Results along the loads ``f_z_values`` (in the order given), each solve started from
    the previous solution; after a failed point the next starts from the last good one."""
    prob = problem_of(scene)
    opts = scene.method_options("bvp")
    step = _Stepper(prob, opts["tol"], opts["max_nodes"])
    out, st = [], None
    for q in np.asarray(f_z_values, dtype=float):
        sc = _at_load(scene, float(q))
        t0 = time.perf_counter()
        try:
            new, _ = step(float(q), st)
            st = new
            res = build_result(sc, prob, new, step.last[1], {})
        except SolverError as exc:
            checked = getattr(exc, "checked", None)
            if checked is None:
                res = Result.failure(sc.model, sc.method, sc.effects, sc.params, exc.status,
                                     str(exc))
            else:
                res = build_result(sc, prob, checked[0], checked[1], {})
        res.stats["wall_time_s"] = time.perf_counter() - t0
        out.append(res)
    return out
