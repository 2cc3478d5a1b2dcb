"""The elastic clasp's claims on real solves (quick grid: configurations 1-4, two effect sets,
three loads on the quick mesh 0.1 D; minutes on 2 cores, hence slow). The verdicts are the ones
the README reports; the numbers behind them are asserted against the independent bvp method."""

from __future__ import annotations

import pytest

from claspopt import solve
from claspopt.claim import HOLDS
from claspopt.elastic import claims
from claspopt.elastic.curves import QUICK_MESH, scene

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def evidence():
    return [claims.curve_point(p) for p in claims.reproduce_points(True)]


@pytest.mark.parametrize("check", claims.CHECKS, ids=lambda c: c.__name__)
def test_verdict(evidence, check) -> None:
    c = check(True, evidence)
    assert c.verdict == HOLDS, c.detail


def test_curve_rows_agree_with_bvp(evidence) -> None:
    # configuration 3, extensible, f_z = 0.05: the diamond contact both methods find; the
    # nlp at mesh 0.05 D is within its own halved-mesh difference (0.6 deg) of the bvp and
    # 1e-3 in h; the quick curves run on QUICK_MESH, and h's error is O(mesh^2)
    row = next(r for v in evidence if isinstance(v, list) for r in v
               if r["config"] == 3 and r["effects"] == "+ extensible" and r["f_z"] == 0.05)
    ref = solve(scene(3, ("bending", "extensible"), 0.05, method="bvp"))
    assert abs(row["theta_A_eps01_deg"] - ref.theta_A_eps01_deg) < 0.6
    assert abs(row["theta_A_deg"] - ref.theta_A_deg) < 1.0
    assert abs(row["h"] - ref.h) < 1e-3 * (QUICK_MESH / 0.05) ** 2
