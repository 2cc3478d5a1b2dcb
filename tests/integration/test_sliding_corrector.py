"""The Newton corrector of the sliding clasp's K(t0) curve against method max_tension at the
same load (issue 14, section 4). Slow: two max_tension loads (about a minute of CPU at mesh
0.2, minutes of wall time on the shared cores)."""

from __future__ import annotations

import numpy as np
import pytest

from claspopt.scene import bundled_scenes, load_scene
from claspopt.sliding_clasp.corrector import Corrector
from claspopt.sliding_clasp.max_tension import run

pytestmark = pytest.mark.slow

MESH = 0.2


@pytest.fixture(scope="module")
def stepped():
    """Configuration 1, mu = 0.32: max_tension at t0 = 0.05 and continued (IPOPT, cold from
    that state, then polished) to 0.0525; the corrector seeded with the 0.05 answer and
    stepped to 0.0525."""
    d = load_scene(bundled_scenes()["sliding_clasp_conf1"]).to_dict(defaults=False)
    d.setdefault("options", {})["max_tension"] = {"mesh": MESH, "mesh_check": False}
    sc = load_scene(d)
    (geo, s0), (_, s1) = run(sc, MESH, [0.05, 0.0525])
    o = {**sc.method_options("max_tension"), "reverse": False}
    cor = Corrector(geo, MESH, o, {s0["pairs"]: s0["nlp"]})
    cor.seed(0.05, s0)
    mu = float(sc.params["mu"])
    out, info = cor.correct(0.0525, mu)
    return cor, mu, s1, out, info


def test_corrector_answer_passes_the_checks_and_is_a_fixed_point(stepped):
    """The corrector's root at 0.0525 passes max_tension's checks (else ``correct`` returns
    None with the reason) and Newton from it at the same load takes no step."""
    cor, mu, _, out, info = stepped
    assert out is not None, info
    again, info2 = cor.correct(0.0525, mu)
    assert again is not None and info2["newton_iterations"] == 0
    assert again["K"] == out["K"]


def test_max_tension_reports_the_larger_of_the_two_maxima_at_the_next_load(stepped):
    """Both at 0.0525: the corrector's root (K = 2.0988674, 9 contact rows) is a feasible
    point of max_tension's NLP with a better objective than the maximum IPOPT reaches cold
    from the 0.05 state (2.0908417, 6 rows: stop 14's strict xfail). max_tension's reported
    K (``run``, polished by default: :mod:`claspopt.sliding_clasp.polish`) is the larger one,
    to IPOPT's tolerance (1e-7 relative; the corrector's root is FB-smoothed, ``p gap =
    5e-15``). Fails on main before the polish (2.0908417 < 2.0988674)."""
    _, _, s1, out, info = stepped
    assert out is not None, info
    assert s1["K"] >= out["K"] * (1 - 1e-7), (s1["K"], out["K"])
    assert s1["K"] == pytest.approx(2.0988674, rel=1e-6)
    assert s1["polish"]["polished"] and s1["polish"]["polish_gain"] > 3e-3, s1["polish"]
    assert np.sum(s1["p"] > 1e-6) == np.sum(out["p"] > 1e-6) == 9
