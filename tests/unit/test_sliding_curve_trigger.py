"""The branch-check trigger of the sliding clasp's curve (no solves): contact clusters along
A and the reasons for a cold solve, each of which can fire and stay quiet."""

from __future__ import annotations

import numpy as np

from claspopt.elastic.nlp3d_model import Pairs3D
from claspopt.result import SolverError, Status
from claspopt.sliding_clasp.max_tension import BRANCH_DROP, _trigger, contact_clusters


def _sol(a_rows, b_rows, p, K=2.0):
    return {"pairs": Pairs3D(tuple(a_rows), tuple(b_rows)), "p": np.asarray(p, float), "K": K}


def test_clusters_split_where_contacts_are_apart():
    # A's nodes 10, 11, 12 and B's node against A's segment 11 (at 11.5): one cluster
    one = _sol([(10, 3), (11, 3), (12, 4)], [(5, 11)], [1.0, 0.5, 0.2, 0.3])
    assert contact_clusters(one) == 1
    # A's nodes 10 and 20: two clusters; a row below ACTIVE times the largest is not contact
    two = _sol([(10, 3), (20, 8), (30, 9)], [], [1.0, 0.4, 1e-9])
    assert contact_clusters(two) == 2
    assert contact_clusters(_sol([], [], [])) == 0


def test_trigger_fires_on_clusters_drop_failure_and_last_load():
    prev = _sol([(10, 3), (11, 3)], [], [1.0, 1.0], K=2.0)
    same = _sol([(10, 3), (11, 3), (12, 3)], [], [1.0, 1.0, 0.5], K=2.01)
    assert _trigger(prev, same, last=False) == ""
    assert _trigger(prev, same, last=True) == "last load"
    split = _sol([(10, 3), (20, 3)], [], [1.0, 1.0], K=2.01)
    assert _trigger(prev, split, last=False).startswith("contact clusters 1 -> 2")
    small_drop = _sol([(10, 3)], [], [1.0], K=2.0 * (1 - 0.5 * BRANCH_DROP))
    assert _trigger(prev, small_drop, last=False) == ""
    big_drop = _sol([(10, 3)], [], [1.0], K=2.0 * (1 - 2 * BRANCH_DROP))
    assert _trigger(prev, big_drop, last=False).startswith("K dropped")
    failed = SolverError("no", Status.ACTIVE_SET_NOT_CONVERGED)
    assert _trigger(prev, failed, last=False) == "continuation failed"
