"""The nlp's branch check (a second cold start, the lower potential kept) on the case that
needed it: configuration 4 with inextensible rods. Rod B (l = w, inextensible) cannot deform,
so the clasp is rod A on a rigid cylinder, and ``rod_on_cylinder`` (complementarity, an
independent discretisation) gives the wall distance ``c_z``."""

from __future__ import annotations

import pytest

from claspopt import solve

CONF4 = {"l_A": 20.0, "w_A": 14.0, "l_B": 7.5, "w_B": 7.5}


def _clasp(f_z: float, mesh: float = 0.05, branch_check: bool = True):
    return solve({"model": "elastic_clasp", "method": "nlp", "effects": ["bending"],
                  "params": {**CONF4, "f_z": f_z},
                  "options": {"nlp": {"check_mesh": False, "mesh": mesh,
                                      "branch_check": branch_check}}})


def test_conf4_kirchhoff_small_load_is_the_hanging_branch():
    # from the cold start at f_z = 0.002 the continuation once settled where rod A enters its
    # clamp from below (elastic energy 2.28, h = -1.5); the hanging branch has 0.0165 and
    # h = 4.9. Since the cold start runs on the polyline rows first (stop 10) the
    # continuation reaches the hanging branch itself, and the branch check agrees with it
    on = _clasp(0.002)
    assert on.values["energy"] < 0.05 and on.h > 4.0
    assert on.values["branch_switched"] is False
    assert on.values["branch_potential_gap"] < 1e-6


def test_branch_check_keeps_the_lower_potential():
    # the decision itself: a continued state whose potential is (made) higher than the
    # second start's is replaced by it, and the gap is reported
    from claspopt.elastic import nlp
    from claspopt.numerics.continuation import follow, load_path
    from claspopt.scene import load_scene

    sc = load_scene({"model": "elastic_clasp", "effects": ["bending"],
                     "params": {**CONF4, "f_z": 0.01},
                     "options": {"nlp": {"check_mesh": False, "mesh": 0.1}}})
    session = nlp.session_of(sc)
    trace = follow(session.solve_at, load_path(0.01, 0.002, 3))
    trace.state["f"] = float(trace.state["f"]) + 1.0
    nlp._branch_check(session, 0.01, 3, trace)
    assert trace.state["branch_switched"] is True
    assert abs(trace.state["branch_potential_gap"] - 1.0) < 1e-6


@pytest.mark.slow
def test_conf4_kirchhoff_is_rod_A_on_a_rigid_cylinder():
    rod = solve({"model": "rod_on_cylinder", "method": "complementarity",
                 "effects": ["bending"],
                 "params": {"length": 20.0, "width": 14.0, "f_z": 0.05}})
    errs = [abs(_clasp(0.05, mesh=m).h - rod.values["c_z"]) for m in (0.05, 0.025)]
    # measured 3.0e-3 and 7.6e-4 (and 1.1e-2 at mesh 0.1): O(h^2), ratio 3.9
    assert 3.0 <= errs[0] / errs[1] <= 5.0
    assert errs[1] < 1e-3
