"""The branch check of a curve deferred to its first load >= BRANCH_F_Z
(:mod:`claspopt.elastic.nlp_start`): where it runs, that it changes no answer, that a switch
recomputes the curve with the first point's check, and on the case the check exists for
(configuration 4, inextensible rods: a cold start there reaches the hanging branch, and a
curve state of higher potential is replaced)."""

import pytest

from claspopt.elastic import nlp, nlp_start
from claspopt.scene import load_scene

CONF4 = {"l_A": 20.0, "w_A": 14.0, "l_B": 7.5, "w_B": 7.5}
LOADS = [0.002, 0.025]


def _scene(params, effects, f_z=0.01):
    return load_scene({"model": "elastic_clasp", "method": "nlp", "effects": effects,
                       "params": {**params, "f_z": f_z},
                       "options": {"nlp": {"mesh": 0.1, "check_mesh": False}}})


def test_deferred_index():
    at = nlp_start.deferred_index
    assert at([0.002, 0.01, 0.02, 0.05], True) == 2
    assert at([0.002, 0.01, 0.03], True) == 2
    assert at([0.002, 0.01, 0.03], False) is None  # the check is off
    assert at([0.02, 0.05], True) is None  # the first point's own check (cold at 0.02)
    assert at([0.002, 0.01], True) is None  # never reaches 0.02: the first point's check
    assert at([], True) is None


@pytest.fixture(scope="module")
def conf4_curves():
    sc = _scene(CONF4, ["bending"], 0.002)
    return (nlp.curve(sc, LOADS, check_mesh=False),
            nlp.curve(sc, LOADS, check_mesh=False, defer_branch=False))


def test_deferred_check_runs_at_the_load_and_changes_no_answer(conf4_curves):
    deferred, first = conf4_curves
    assert first[0].values["branch_switched"] is False  # the first point's check
    rec = deferred[1].values
    assert rec["branch_check_load"] == LOADS[1] and rec["branch_switched"] is False
    # measured 3e-7 and 1.3e-6 (mesh 0.1, the two IPOPT minima of one branch of this nearly
    # degenerate case: rod B straight and rigid); the other branch lies 2.3 above
    assert rec["branch_potential_gap"] < 1e-4
    assert "branch_check_load" not in deferred[0].values
    for a, b in zip(deferred, first, strict=True):
        assert a.status == b.status and a.success == b.success
        for k, v in b.values.items():
            if not k.startswith("branch") and isinstance(v, float):
                assert a.values[k] == v, k


def test_a_deferred_switch_recomputes_with_the_first_points_check(conf4_curves,
                                                                  monkeypatch):
    _, first = conf4_curves
    calls = []

    def switched(session, q, state):
        calls.append(q)
        return {"branch_switched": True, "branch_potential_gap": 1.0, "branch_check_load": q}

    monkeypatch.setattr(nlp, "deferred_check", switched)
    again = nlp.curve(_scene(CONF4, ["bending"], 0.002), LOADS, check_mesh=False)
    assert calls == [LOADS[1]]  # once: the recomputation makes the first point's check
    assert all("branch_check_load" not in r.values for r in again)
    for a, b in zip(again, first, strict=True):
        assert a.status == b.status
        for k, v in b.values.items():
            if isinstance(v, float):
                assert a.values[k] == v, k


def test_conf4_kirchhoff_deferred_check_starts_on_the_hanging_branch(conf4_curves):
    # the case of the branch check: configuration 4 with inextensible rods once settled, from
    # a cold start at 0.002, where rod A enters its clamp from below (h = -1.5, energy 2.28);
    # the deferred check's second start (cold at the curve's load 0.025) must reach the
    # hanging branch (h about 5, energy < 0.05) and replace a curve state of higher potential
    deferred, _ = conf4_curves
    q = LOADS[1]
    sc = _scene(CONF4, ["bending"], q)
    session = nlp.session_of(sc)
    alt = nlp_start.cold_at(session, q)
    energy = session.problem(alt["pairs"]).energy(alt["x"], session.parameters(q))
    assert alt["sol"]["h"] > 4.0 and energy < 0.05
    # the curve's own branch: measured 3.3e-5 D apart (two IPOPT minima of this nearly
    # degenerate case, potentials 3e-7 apart); the other branch lies 6.4 D lower
    assert abs(alt["sol"]["h"] - deferred[1].h) < 1e-3
    wrong = {**alt, "f": float(alt["f"]) + 1.0}  # a continued state of higher potential
    rec = nlp_start.deferred_check(session, q, wrong)
    assert rec["branch_switched"] is True
    assert abs(rec["branch_potential_gap"] - 1.0) < 1e-6
