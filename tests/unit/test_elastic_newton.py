"""The active-set Newton corrector of method nlp's continuation (claspopt/elastic/nlp_newton.py).

Configuration 3 with extensible rods on the coarse mesh 0.1 (a few seconds of CPU). The
IPOPT reference runs at tol = 1e-12: at the default 1e-9 its barrier leaves the inactive
rows beside a nearly conformal contact with forces of ~mu/gap, which move the positions by
~4e-6 D (measured), the tolerance-level difference between the two methods' answers.
"""

import numpy as np
import pytest
import scipy.linalg

from claspopt.elastic import nlp
from claspopt.elastic.nlp_newton import _negative_parity, contact_nodes, one_per_node
from claspopt.scene import load_scene

CONF3 = {"l_A": 20.0, "w_A": 2.0, "l_B": 7.5, "w_B": 2.0}


def _scene(f_z, tol=1e-12):
    return load_scene({"model": "elastic_clasp", "method": "nlp",
                       "effects": ["bending", "extensible"], "params": {**CONF3, "f_z": f_z},
                       "options": {"nlp": {"mesh": 0.1, "tol": tol, "check_mesh": False,
                                           "branch_check": False,
                                           "continuation_steps": 3}}})


@pytest.fixture(scope="module")
def solved():
    """A session at tol 1e-12 and its IPOPT state at f_z = 0.02 (contact type corners_B)."""
    session = nlp.session_of(_scene(0.02))
    return session, nlp._reach(session, _scene(0.02)).state


def _positions(state):
    sol = state["sol"]
    return np.concatenate([sol["A"]["u"], sol["A"]["z"], sol["B"]["u"], sol["B"]["z"],
                           [sol["h"]]])


def test_newton_reproduces_the_ipopt_solution_of_the_next_load(solved):
    session, state = solved
    for q in (0.021, 0.022):
        ipopt, _ = session.solve_at(q, state)
        assert ipopt["pairs"] == state["pairs"]
        newton, stats = session.correct_at(q, state)
        assert newton is not None, stats["newton_why"]
        assert 1 <= stats["newton_steps"] <= 5
        # measured: 1.8e-9 and 2.0e-9 D (and 1e-14 in the potential)
        assert np.max(np.abs(_positions(newton) - _positions(ipopt))) < 1e-8
        assert abs(newton["f"] - ipopt["f"]) < 1e-12
        # the same contact forces: IPOPT's active rows carry them, Newton's inactive rows 0
        nlp_ = session.problem(state["pairs"])
        lam_n, lam_i = -newton["lam_g"][nlp_.i_contact:], -ipopt["lam_g"][nlp_.i_contact:]
        assert abs(lam_n.sum() - lam_i.sum()) < 1e-7 * lam_i.max()
        assert np.min(lam_n) >= 0.0
        # its result passes the IPOPT path's checks with the same outputs
        a = nlp.assess(_scene(q), session, newton, None, None, q, {})
        b = nlp.assess(_scene(q), session, ipopt, None, None, q, {})
        assert a.success and b.success, (a.message, b.message)
        assert a.values["contact_type"] == b.values["contact_type"]
        for key in ("h", "energy"):
            assert abs(a.values[key] - b.values[key]) < 1e-8, key
        # theta at the extreme contact point amplifies the positions' 2e-9 (a nearly
        # conformal contact): measured 2.2e-6 deg
        for key in ("theta_A_deg", "theta_B_deg"):
            assert abs(a.values[key] - b.values[key]) < 1e-5, key


@pytest.fixture(scope="module")
def crossing(solved):
    """IPOPT's states at f_z = 0.02779 (corners_B) and 0.03861 (four_corners) on mesh 0.1,
    the second warm-started from the first."""
    session, state = solved
    before, _ = session.solve_at(0.02779, state)
    after, _ = session.solve_at(0.03861, before)
    return before, after


def test_newton_refuses_a_step_across_a_contact_type_change(solved, crossing):
    session, _ = solved
    before, after = crossing
    newton, stats = session.correct_at(0.03861, before)
    assert newton is None
    assert "contact set changes" in stats["newton_why"]
    types = [nlp.assess(_scene(q), session, s, None, None, q, {}).values["contact_type"]
             for q, s in ((0.02779, before), (0.03861, after))]
    assert types == ["corners_B", "four_corners"]


def test_curve_takes_ipopt_where_newton_refuses(solved, crossing):
    """``nlp._advance``: a refused correction falls back to IPOPT's solve at the load (the
    same solve from the same state: the same answer)."""
    session, _ = solved
    before, after = crossing
    tries = session.counters["newton_tries"]
    new, took, why = nlp._advance(session, 0.03861, [(0.02779, before)], True)
    assert not took and "contact set changes" in why
    assert session.counters["newton_tries"] == tries + 1
    assert np.max(np.abs(_positions(new) - _positions(after))) < 1e-12


def test_the_active_rows_hold_one_row_per_contact_node(solved):
    session, state = solved
    nlp_ = session.problem(state["pairs"])
    contact = np.arange(nlp_.i_contact, nlp_.n_g)
    kept = one_per_node(nlp_, contact, state["g"][contact])
    assert len(kept) == len(contact_nodes(nlp_, contact)) == len(contact_nodes(nlp_, kept))


@pytest.mark.parametrize("seed", range(6))
def test_the_determinant_parity_counts_negative_eigenvalues(seed):
    rng = np.random.default_rng(seed)
    n, m = 12, 1 + seed % 4
    a = rng.standard_normal((n, n))
    h = a @ a.T if seed % 2 else a + a.T  # definite or indefinite
    j = rng.standard_normal((m, n))
    kkt = np.block([[h, j.T], [j, np.zeros((m, m))]])
    from scipy import sparse
    from scipy.sparse.linalg import splu

    negative = int(np.sum(scipy.linalg.eigvalsh(kkt) < 0))
    assert _negative_parity(splu(sparse.csc_matrix(kkt))) == negative % 2
