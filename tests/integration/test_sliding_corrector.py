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
    that state) to 0.0525; the corrector seeded with the 0.05 answer and stepped to 0.0525."""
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


@pytest.mark.xfail(strict=True, reason="measured (mesh 0.2, 2 shared cores): the corrector's "
                   "K = 2.0988674 at t0 = 0.0525 against max_tension's 2.0908417 (+0.38 %); "
                   "max_tension cold from the corrector's state also ends at 2.0908416: the "
                   "corrector's root passes every check but is another saturated state; it is "
                   "feasible for max_tension's own NLP (violation 2.6e-13, p gap 5e-15, 9 "
                   "active rows against 6) with the better objective -2.098867 against "
                   "-2.090840, so max_tension's answer is a lower local maximum (stop 14)")
def test_corrector_reproduces_max_tension_at_the_next_load(stepped):
    """Both at 0.0525: the same K to 1e-7 relative (both converge to ~1e-9 in force), the
    same total normal force and the same nodes."""
    _, _, s1, out, info = stepped
    assert out is not None, info
    assert abs(out["K"] - s1["K"]) / s1["K"] < 1e-7, (out["K"], s1["K"])
    assert np.sum(out["p"]) == pytest.approx(np.sum(s1["p"]), rel=1e-6)
    for rod in ("A", "B"):
        assert np.max(np.abs(out["state"][rod] - s1["state"][rod])) < 1e-5
