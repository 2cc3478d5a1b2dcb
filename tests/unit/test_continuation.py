"""The model-free load continuation (claspopt.numerics.continuation) on a toy model.

Toy: the equilibrium ``x + x^3 = q`` (a hardening spring under the load ``q``), solved by
Newton's method from the start it is given; the state records the start, so that the tests
see what each solve was started from.
"""

import math

import numpy as np
import pytest

from claspopt.numerics import continuation as cont
from claspopt.result import SolverError, Status


def spring(q: float, start: dict | None, fail_below: float = -math.inf):
    """One solve of ``x + x^3 = q``; ``start`` = ``{"x": x0, ...}`` or ``None`` (x0 = 0)."""
    if q < fail_below:
        raise SolverError(f"toy: no solution at q = {q:g}", Status.NEWTON_FAILED)
    x = 0.0 if start is None else float(start["x"])
    x0, it = x, 0
    while abs(x + x**3 - q) > 1e-13:
        x -= (x + x**3 - q) / (1 + 3 * x**2)
        it += 1
    return {"x": x, "x0": x0, "q": q}, {"iterations": it}


def predict(older: dict, newer: dict, ratio: float) -> dict:
    return {**newer, "x": newer["x"] + ratio * (newer["x"] - older["x"])}


def test_load_path_is_geometric_and_inclusive():
    p = cont.load_path(0.01, 1.0, 4)
    assert p[0] == 1.0 and p[-1] == pytest.approx(0.01) and p.size == 5
    assert np.allclose(p[1:] / p[:-1], 10 ** -0.5)
    assert cont.load_path(0.5, 1.0, 0).tolist() == [0.5]
    assert cont.load_path(0.5, 0.5 * (1 + 1e-12), 12).tolist() == [0.5]


def test_secant_ratio_in_log_load():
    p = cont.load_path(0.01, 1.0, 6)
    assert cont.secant_ratio(p, 1) == pytest.approx(1.0)  # equal steps in log-load
    assert cont.log_secant_ratio(1.0, 0.5, 0.125) == pytest.approx(2.0)
    assert cont.log_secant_ratio(0.5, 0.5, 0.1) == 0.0  # zero-length last step


def test_follow_warm_starts_and_predicts():
    loads = cont.load_path(1.0, 8.0, 6)
    plain = cont.follow(spring, loads)
    pred = cont.follow(spring, loads, predict=predict)
    assert plain.n_solves == pred.n_solves == loads.size
    assert plain.loads == pytest.approx(list(loads))
    for a, b, q in zip(plain.states, pred.states, loads, strict=True):
        assert a["x"] + a["x"] ** 3 == pytest.approx(q, abs=1e-12)
        assert b["x"] == pytest.approx(a["x"], abs=1e-12)
    # the first solve is cold, the second starts from the first solution, then the predictor
    assert pred.states[0]["x0"] == 0.0
    assert pred.states[1]["x0"] == pred.states[0]["x"]
    x0, x1 = pred.states[0]["x"], pred.states[1]["x"]
    assert pred.states[2]["x0"] == pytest.approx(x1 + (x1 - x0))  # equal log steps
    # ... which needs fewer Newton steps than starting from the previous solution
    assert pred.sum("iterations") < plain.sum("iterations")


def test_follow_from_a_given_state():
    first, _ = spring(8.0, None)
    tr = cont.follow(spring, [4.0, 2.0], state=first, predict=predict)
    assert tr.states[0]["x0"] == first["x"]  # no predictor with fewer than two states of the run
    assert tr.states[1]["x0"] == tr.states[0]["x"]


def test_follow_stops_on_error_when_asked():
    loads = cont.load_path(0.1, 8.0, 8)

    def solve_at(q, start):
        return spring(q, start, fail_below=0.5)

    with pytest.raises(SolverError):
        cont.follow(solve_at, loads)
    tr = cont.follow(solve_at, loads, stop_on_error=True)
    assert tr.error is not None and tr.error.status == Status.NEWTON_FAILED
    assert tr.n_solves == int(np.sum(loads >= 0.5)) and min(tr.loads) >= 0.5


@pytest.mark.parametrize("start", [100.0, 0.01])
def test_bracket_then_hand_over(start):
    target = 1.3  # the displacement x to reach

    def hand_over(x_target, state):
        # the "displacement-prescribed" solve: q = x + x^3, started from the bracketing state
        return {"x": x_target, "x0": state["x"], "q": x_target + x_target**3}, {"iterations": 1}

    tr = cont.bracket(spring, lambda s: s["x"], target, start, hand_over, factor=1.5)
    steps = np.array(tr.loads[:-1])
    assert steps[0] == start
    assert np.allclose(steps[1:] / steps[:-1], 1 / 1.5 if start > 1 else 1.5)
    xs = [s["x"] for s in tr.states[:-1]]
    above = [x > target for x in xs]
    assert len(set(above[:-1])) == 1 and above[-1] != above[0]  # crossed at the last step
    assert tr.states[-1]["x"] == target and tr.states[-1]["x0"] == xs[-1]
    assert tr.loads[-1] == target and tr.n_solves == len(xs) + 1
    assert tr.sum() == sum(s["iterations"] for s in tr.stats)


def test_bracket_out_of_range():
    with pytest.raises(SolverError, match=r"x = -1 is not reached for q in \[1e-7, 1e4\]") as e:
        cont.bracket(spring, lambda s: s["x"], -1.0, 1.0, names=("q", "x"))
    assert e.value.status == Status.LOAD_OUT_OF_RANGE
    with pytest.raises(ValueError):
        cont.bracket(spring, lambda s: s["x"], 1.0, 1.0, factor=1.0)


def test_ipopt_state_adaptors():
    assert cont.warm_start(None) == {}
    st = {"x": np.array([1.0, 2.0]), "lam_x": np.zeros(2), "lam_g": np.ones(1), "s1": 3.0}
    kw = cont.warm_start(st)
    assert set(kw) == {"x0", "lam_x0", "lam_g0"} and kw["lam_g0"] is st["lam_g"]
    old = {**st, "x": np.array([0.0, 1.0])}
    p = cont.secant_primal(old, st, 0.5)
    assert p["x"].tolist() == [1.5, 2.5] and p["lam_g"] is st["lam_g"] and p["s1"] == 3.0
    assert st["x"].tolist() == [1.0, 2.0]  # the state itself is not moved
