"""One result type for every model and method, in the spirit of SciPy's ``OptimizeResult``."""

from __future__ import annotations

import enum
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["Result", "SolverError", "Status"]


class Status(enum.StrEnum):
    """Typed outcome of a solve: each member carries whether it counts as converged, a message
    and a remedy (in the spirit of diffrax's ``RESULTS``).

    Members compare equal to their string values (``res.status == "success"``) and serialise
    to them in JSON. IPOPT's return statuses map onto members through
    :func:`claspopt.numerics.ipopt.ipopt_status`; the raw IPOPT string stays in
    ``stats["return_status"]``.
    """

    def __new__(cls, value: str, converged: bool, message: str, remedy: str) -> Status:
        obj = str.__new__(cls, value)
        obj._value_ = value
        obj.converged = converged
        obj.message = message
        obj.remedy = remedy
        return obj

    # -- converged
    SUCCESS = ("success", True, "converged; the method's checks passed", "")
    ACCEPTABLE = ("solved_to_acceptable_level", True,
                  "IPOPT stopped at its acceptable (looser) tolerances",
                  "tighten or loosen the method's tol to reach Solve_Succeeded")
    # -- generic failures
    FAILED = ("failed", False, "the solve failed", "see the message")
    NON_FINITE_OUTPUT = ("non_finite_output", False, "an output is NaN or infinite",
                         "check the scene's magnitudes (lengths, tensions) and the mesh")
    # -- IPOPT failures (see numerics/ipopt.py for the map)
    INFEASIBLE = ("infeasible_problem", False, "IPOPT found the constraints infeasible",
                  "check the geometry (clamps, loads) or start from a nearby solved scene")
    MAX_ITERATIONS = ("maximum_iterations_exceeded", False,
                      "IPOPT reached its iteration limit",
                      "raise max_iter, refine continuation steps or start closer")
    MAX_TIME = ("maximum_time_exceeded", False, "IPOPT reached its time limit",
                "raise the time limit or use a coarser mesh")
    RESTORATION_FAILED = ("restoration_failed", False,
                          "IPOPT's feasibility restoration failed",
                          "start from a better guess (continuation) or refine the mesh")
    STEP_FAILED = ("step_computation_failed", False,
                   "IPOPT could not compute a step (tiny search direction or a singular "
                   "system)", "loosen tol or change the mesh")
    DIVERGING = ("diverging_iterates", False, "IPOPT's iterates diverged",
                 "bound the variables or start from a nearby solution")
    INVALID_NUMBER = ("invalid_number_detected", False,
                      "IPOPT met a NaN or infinity in a function or derivative",
                      "move the scene away from a degenerate limit")
    SOLVER_ERROR = ("solver_error", False,
                    "IPOPT stopped on an internal, option or problem-definition error",
                    "report this scene: it is a bug in the formulation")
    # -- method-specific failures
    NEWTON_FAILED = ("newton_failed", False, "Newton's method did not converge",
                     "the method falls back to IPOPT; if this persists, refine the load steps")
    NON_FINITE_INTEGRAND = ("non_finite_integrand", False,
                            "the EQT integrand is not finite",
                            "move the opening angles away from 0 and 180 degrees")
    QUADRATURE_NOT_CONVERGED = ("quadrature_not_converged", False,
                                "the Chebyshev quadrature did not reach rtol",
                                "loosen rtol")
    EVENT_NOT_REACHED = ("event_not_reached", False,
                         "the arc-length ODE did not reach its stopping event",
                         "use parametrisation = 'angle'")
    NOT_CONVERGED = ("not_converged", False,
                     "the adaptive Chebyshev pieces did not reach rtol",
                     "raise max_pieces or loosen rtol")
    SOLVE_BVP_FAILED = ("solve_bvp_failed", False, "SciPy's solve_bvp failed",
                        "raise max_nodes, loosen tol or add continuation steps")
    LOAD_OUT_OF_RANGE = ("load_out_of_range", False,
                         "the prescribed displacement is not reached for any load in range",
                         "prescribe the load f_z instead, or a reachable c_z")
    NO_INITIAL_ITERATE = ("no_initial_iterate", False,
                          "a displacement-prescribed solve needs an initial iterate",
                          "solve at a prescribed load first")
    NO_CONTACT = ("no_contact", False, "the bodies do not touch", "raise the load")
    INADMISSIBLE_CONTACT = ("inadmissible_contact", False,
                            "the solution violates the contact assumptions of its method",
                            "use method = 'complementarity', which finds the contact set")
    CHAIN_TOO_SHORT = ("chain_too_short", False, "the contact reaches the end of a chain",
                       "increase chain_halflength or strand_margin")
    ACTIVE_SET_NOT_CONVERGED = ("active_set_not_converged", False,
                                "the contact active-set loop did not settle",
                                "refine the mesh sequence (coarse_mesh_size) or raise band")
    # -- a-posteriori checks that failed (the solver converged, the answer is not trusted)
    COMPLEMENTARITY_VIOLATED = ("complementarity_violated", False,
                                "the complementarity residual exceeds its tolerance",
                                "refine the mesh where the contact or slip changes, or use "
                                "the MPCC penalty")
    FRICTION_RESERVE_VIOLATED = ("friction_reserve_violated", False,
                                 "friction is not saturated where the tube slides",
                                 "refine the mesh (grading) or tighten tol")
    MULTIPLIER_SIGN = ("multiplier_sign", False,
                       "a contact force or pressure has the wrong sign",
                       "refine the mesh; check the contact set")
    MESH_NOT_CONVERGED = ("mesh_not_converged", False,
                          "two meshes disagree on a reported output beyond its tolerance",
                          "refine the mesh (more intervals or a smaller mesh_size)")
    INVARIANT_VIOLATED = ("invariant_violated", False,
                          "an invariant of the integrated solution is violated",
                          "tighten rtol, or move the scene away from a degenerate limit")
    DISAGREES_WITH_ORACLE = ("disagrees_with_oracle", False,
                             "the solution fails its admissibility check against an "
                             "independent method",
                             "use the method the message names for this scene")


class SolverError(RuntimeError):
    """A solve failed. ``status`` is a :class:`Status`; ``result`` the last iterate, if any.

    :func:`claspopt.solve` guarantees that every ``SolverError`` it raises carries a
    ``result`` (a failed :class:`Result` when the method had no iterate to return).
    """

    def __init__(self, message: str, status: Status | str = Status.FAILED,
                 result: Result | None = None):
        super().__init__(message)
        self.status = Status(status)
        self.result = result


@dataclass
class Result:
    """Outcome of solving a scene.

    Attributes
    ----------
    success, status, message:
        Whether the solve converged and its checks passed, a :class:`Status` (no default:
        every method states its outcome) and a readable message.
    model, method, effects, params:
        What was solved.
    values:
        Scalar outputs (floats, ints, strings, bools), e.g. ``contact_halflength_A``.
    arrays:
        Array outputs (NumPy arrays), e.g. ``s_A``, ``curvature_A``.
    interpolants:
        Callables for arrays that have a natural interpolant, e.g. ``curvature_A(s_A)``.
    stats:
        Solver statistics: ``wall_time_s`` and, where relevant, iterations, build/solve times,
        IPOPT return status.

    Values and arrays are also reachable as attributes: ``res.tension_B``, ``res.s_A``;
    interpolants through :meth:`interp`: ``res.interp("curvature_A")(0.3)``.
    """

    model: str
    method: str
    effects: tuple[str, ...]
    params: Mapping[str, Any]
    success: bool
    status: Status
    message: str = ""
    values: dict[str, Any] = field(default_factory=dict)
    arrays: dict[str, np.ndarray] = field(default_factory=dict)
    interpolants: Mapping[str, Callable[..., Any]] = field(default_factory=dict)
    stats: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.status = Status(self.status)  # a ValueError for a status outside the enumeration
        if self.success and not self.status.converged:
            raise ValueError(f"Result: success=True with the failure status {self.status!r}")

    @classmethod
    def failure(cls, model: str, method: str, effects: tuple[str, ...],
                params: Mapping[str, Any], status: Status | str, message: str) -> Result:
        """A failed result without outputs (a method that raised before it had an iterate)."""
        return cls(model=model, method=method, effects=tuple(effects), params=dict(params),
                   success=False, status=Status(status), message=message)

    def __getattr__(self, name: str) -> Any:
        # only called when normal lookup fails
        for table in ("values", "arrays", "interpolants"):
            d = self.__dict__.get(table, {})
            if name in d:
                return d[name]
        raise AttributeError(
            f"Result of {self.__dict__.get('model')!r}/{self.__dict__.get('method')!r} has no "
            f"output {name!r}; values: {', '.join(self.__dict__.get('values', {}))}"
        )

    def __getitem__(self, name: str) -> Any:
        return getattr(self, name)

    def interp(self, name: str) -> Callable[..., Any]:
        """The interpolant of array ``name`` (e.g. ``curvature_A`` as a function of ``s_A``).

        Interpolants return NaN outside the sampled range of their argument (they never
        extrapolate).
        """
        if name not in self.interpolants:
            raise KeyError(f"no interpolant {name!r}; available: {', '.join(self.interpolants)}")
        return self.interpolants[name]

    def check_finite(self, throw: bool = True) -> None:
        """Mark a successful result that holds a NaN or infinity as failed (status
        ``non_finite_output``) and, if ``throw``, raise :class:`SolverError`."""
        if not self.success:
            return
        bad = [k for k, v in self.values.items() if isinstance(v, float) and not math.isfinite(v)]
        bad += _non_finite_arrays(self.arrays)
        if bad:
            self.success = False
            self.status = Status.NON_FINITE_OUTPUT
            self.message = f"non-finite output(s) {', '.join(bad)}"
            if throw:
                raise SolverError(f"{self.model}/{self.method}: {self.message}",
                                  Status.NON_FINITE_OUTPUT, self)

    def to_dict(self, arrays: bool = False) -> dict[str, Any]:
        """JSON-ready dictionary: status fields, params, values, stats (and arrays if asked).

        Strict JSON: a NaN or infinity (possible only in a failed result) becomes ``null``, so
        ``json.dumps(res.to_dict(), allow_nan=False)`` never fails.
        """
        out: dict[str, Any] = {
            "success": bool(self.success),
            "status": str(self.status),
            "message": self.message,
            "model": self.model,
            "method": self.method,
            "effects": list(self.effects),
            "wall_time_s": float(self.stats.get("wall_time_s", float("nan"))),
            "params": dict(self.params),
        }
        for k, v in self.values.items():
            out[k] = _jsonable(v)
        out["stats"] = {k: _jsonable(v) for k, v in self.stats.items()}
        if arrays:
            out["arrays"] = {k: _json_array(v) for k, v in self.arrays.items()}
        return out

    def summary(self) -> str:
        """A readable multi-line summary."""
        lines = [
            f"{self.model} / {self.method}  effects: {', '.join(self.effects) or '(none)'}",
            f"  status: {self.status}  ({'converged' if self.success else 'FAILED'})"
            + (f"  {self.message}" if self.message else ""),
            f"  wall time: {self.stats.get('wall_time_s', float('nan')) * 1e3:.3f} ms",
        ]
        width = max((len(k) for k in self.values), default=0)
        for k, v in self.values.items():
            text = f"{v:.12g}" if isinstance(v, float) else str(v)
            lines.append(f"  {k:<{width}}  {text}")
        return "\n".join(lines)


def _finite_array(v: Any) -> bool:
    """Whether a numeric array holds no NaN or infinity (non-numeric arrays: True).

    A float array whose sum is finite has no NaN or infinity (they propagate through the
    sum); only when the sum is not finite (a non-finite entry, or an overflow of finite
    ones) are the entries tested one by one. One reduction instead of three passes."""
    a = v if isinstance(v, np.ndarray) else np.asarray(v)
    kind = a.dtype.kind
    if kind in "biu":
        return True
    if kind == "f" and math.isfinite(a.sum()):
        return True
    return kind not in "fcm" or bool(np.isfinite(a).all())


def _non_finite_arrays(arrays: Mapping[str, Any]) -> list[str]:
    """The names of the arrays holding a NaN or infinity. Arrays that are views of one float
    buffer (a method that writes all its arrays into one) are covered by one finite sum of
    that buffer; only if it is not finite is each view tested on its own."""
    bad, bases = [], {}
    with np.errstate(over="ignore", invalid="ignore"):  # the sums of a non-finite array
        for k, v in arrays.items():
            base = v.base if isinstance(v, np.ndarray) else None
            if isinstance(base, np.ndarray) and base.dtype.kind == "f" and base.dtype == v.dtype:
                if id(base) not in bases:
                    bases[id(base)] = math.isfinite(base.sum())
                if bases[id(base)]:
                    continue
            if not _finite_array(v):
                bad.append(k)
    return bad


def _jsonable(v: Any) -> Any:
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, np.ndarray):
        return _json_array(v)
    if isinstance(v, list | tuple):
        return [_jsonable(x) for x in v]
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    return v


def _json_array(v: Any) -> Any:
    """Nested lists of an array with NaN and infinities as ``None`` (strict JSON)."""
    a = np.asarray(v)
    if np.issubdtype(a.dtype, np.floating) and not np.all(np.isfinite(a)):
        a = np.where(np.isfinite(a), a, None)
    return a.tolist()
