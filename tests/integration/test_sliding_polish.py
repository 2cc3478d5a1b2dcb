"""The polish of max_tension's answer (:mod:`claspopt.sliding_clasp.polish`, issue 14's
local-maximum question) on configuration 1, mesh 0.2, continued 0.05 -> 0.0525, where
max_tension's continued answer is a lower local maximum of its own NLP. Slow: two
max_tension loads (about 30 s of CPU, minutes of wall time on the shared cores)."""

from __future__ import annotations

import numpy as np
import pytest

from claspopt.scene import bundled_scenes, load_scene
from claspopt.sliding_clasp import max_tension, polish
from claspopt.sliding_clasp.outputs import COMPLEMENTARITY_TOL, EQUILIBRIUM_TOL

pytestmark = pytest.mark.slow

MESH = 0.2


@pytest.fixture(scope="module")
def unpolished():
    """max_tension at 0.05 and 0.0525 with the polish off, the scene's options and cache."""
    d = load_scene(bundled_scenes()["sliding_clasp_conf1"]).to_dict(defaults=False)
    d.setdefault("options", {})["max_tension"] = {"mesh": MESH, "mesh_check": False}
    sc = load_scene(d)
    (geo, s0), (_, s1) = max_tension.run(sc, MESH, [0.05, 0.0525], polish=False)
    o = polish.options(sc, None)
    cache = {s0["pairs"]: s0["nlp"], s1["pairs"]: s1["nlp"]}
    return sc, geo, o, cache, s0, s1, float(sc.params["mu"])


def test_polish_off_leaves_the_lower_maximum(unpolished):
    """With ``polish=False`` the continued answer is stop 14's lower maximum, unmarked."""
    *_, s1, _ = unpolished
    assert s1["K"] == pytest.approx(2.0908417, rel=1e-6)
    assert "polish" not in s1


def test_polish_keeps_the_larger_checked_maximum(unpolished):
    """Polished from the 0.05 answer: K = 2.0988674 (+0.38 %), IPOPT's KKT point of
    max_tension's NLP (its own multipliers, feasible to 1e-9), the checks' residuals within
    their tolerances, the values marked ``polished``."""
    sc, geo, o, cache, s0, s1, mu = unpolished
    kept, info = polish.polish(geo, MESH, o, cache, s1, (0.05, s0, "t0"), 0.0525, mu)
    assert info["polished"], info["polish_reason"]
    assert kept["K"] == pytest.approx(2.0988674, rel=1e-6)
    assert info["polish_gain"] == pytest.approx(kept["K"] / s1["K"] - 1) and \
        info["polish_gain"] > 3e-3
    assert info["tension_ratio_unpolished"] == s1["K"]
    assert kept["lam_g"] is not None and kept["lam_x"] is not None
    assert polish.feasibility(kept["nlp"], kept["x"], [0.0525, mu, kept["rho"]],
                              cache) <= polish.FEASIBILITY_TOL
    values, _, bad = max_tension._result(sc.with_params(t0=0.0525), geo,
                                         {**kept, "polish": info}, MESH)
    assert not bad, bad
    assert values["polished"] and values["tension_ratio"] == kept["K"]
    assert values["complementarity_residual"] <= COMPLEMENTARITY_TOL
    assert values["equilibrium_residual"] <= EQUILIBRIUM_TOL
    assert np.sum(kept["p"] > 1e-6) == 9 and np.sum(s1["p"] > 1e-6) == 6


def test_an_infeasible_polished_state_is_not_kept(unpolished, monkeypatch):
    """A polished state that violates max_tension's NLP (one contact force made negative
    after IPOPT) is refused with the reason, and max_tension's answer is kept."""
    _, geo, o, cache, s0, s1, mu = unpolished
    real = polish._ipopt

    def corrupted(nlp, x0, par, cache_):
        out = real(nlp, x0, par, cache_)
        x = np.array(out["x"], dtype=float)
        x[nlp.lay["p"] + int(np.argmax(out["p"]))] = -1e-3
        return {**out, "x": x}

    monkeypatch.setattr(polish, "_ipopt", corrupted)
    kept, info = polish.polish(geo, MESH, o, cache, s1, (0.05, s0, "t0"), 0.0525, mu)
    assert not info["polished"] and kept is s1
    assert info["polish_reason"].startswith("infeasible in max_tension's NLP"), info


def test_a_lower_corrector_root_is_not_kept(unpolished):
    """Polished at 0.05 from the 0.0525 answer back down: whatever the corrector finds, K
    is kept only if larger; the answer at 0.05 is kept with the reason."""
    _, geo, o, cache, s0, s1, mu = unpolished
    kept, info = polish.polish(geo, MESH, o, cache, s0, (0.0525, s1, "t0"), 0.05, mu)
    assert kept["K"] >= s0["K"]
    assert info["polished"] == (kept is not s0)
    if not info["polished"]:
        assert info["polish_reason"], info
