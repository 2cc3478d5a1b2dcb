"""The Newton corrector of the sliding clasp's K(t0) curve against method max_tension at the
same load (issue 14, section 4). Slow: two max_tension loads (a minute of CPU at mesh 0.2)."""

from __future__ import annotations

import numpy as np
import pytest

from claspopt.scene import bundled_scenes, load_scene
from claspopt.sliding_clasp.corrector import Corrector
from claspopt.sliding_clasp.max_tension import run

pytestmark = pytest.mark.slow

MESH = 0.2


def _conf1():
    d = load_scene(bundled_scenes()["sliding_clasp_conf1"]).to_dict(defaults=False)
    d.setdefault("options", {})["max_tension"] = {"mesh": MESH, "mesh_check": False}
    return load_scene(d)


def test_corrector_reproduces_max_tension_at_the_next_load():
    """Configuration 1, mu = 0.32: max_tension at t0 = 0.05, then continued (IPOPT, cold
    from that state) to 0.0525; the corrector seeded with the 0.05 answer and stepped to
    0.0525 (Newton on the saturated-friction complementarity system) gives the same K to
    1e-7 relative (both converge to ~1e-9 in force: max_tension leaves ~3e-8 t0 on its
    inactive rows), the same total normal force and the same nodes. The corrector's own
    checks passed (else it returns None)."""
    sc = _conf1()
    (geo, s0), (_, s1) = run(sc, MESH, [0.05, 0.0525])
    o = {**sc.method_options("max_tension"), "reverse": False}
    cor = Corrector(geo, MESH, o, {s0["pairs"]: s0["nlp"]})
    cor.seed(0.05, s0)
    out, info = cor.correct(0.0525, float(sc.params["mu"]))
    assert out is not None, info
    assert abs(out["K"] - s1["K"]) / s1["K"] < 1e-7, (out["K"], s1["K"])
    assert np.sum(out["p"]) == pytest.approx(np.sum(s1["p"]), rel=1e-6)
    for rod in ("A", "B"):
        assert np.max(np.abs(out["state"][rod] - s1["state"][rod])) < 1e-5
    # the same load again: Newton from its own answer takes no step
    again, info2 = cor.correct(0.0525, float(sc.params["mu"]))
    assert again is not None and info2["newton_iterations"] == 0
