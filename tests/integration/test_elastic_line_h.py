"""Thinning, method bvp's line contact with the wall distance prescribed: the inverse of the
f_z = 0.05 solve (configuration 3, bending + extensible + thinning). Measured (lcbvp): at
f_z = 0.05 h = 12.3876717; at h = 12.387672 f_z = 0.05000002 (the point solution without
thinning at that h has f_z = 0.0675: the line problem is solved there first, then at h)."""

import pytest

from claspopt import load_scene, solve

pytestmark = pytest.mark.slow


def test_prescribed_h_returns_the_load_of_the_f_z_solve():
    sc = load_scene({"model": "elastic_clasp", "method": "bvp",
                     "effects": ["bending", "extensible", "thinning"],
                     "params": {"l_A": 20.0, "w_A": 2.0, "l_B": 7.5, "w_B": 2.0,
                                "h": 12.3876717}})
    r = solve(sc)
    assert r.success, r.message
    assert r.values["h"] == pytest.approx(12.3876717, abs=1e-9)
    # dh/df_z ~ 17 D per unit load here: 1e-6 in f_z is 2e-5 D in h, twice h_mesh_error's tol
    assert r.values["f_z"] == pytest.approx(0.05, abs=1e-6)
