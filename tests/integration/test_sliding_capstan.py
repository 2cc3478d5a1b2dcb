"""The sliding clasp on a rigid rod B of the ideal clasp's shape (``rigid_B = "ideal_clasp"``)
against the ``capstan`` model (issue 14, section 2): as B̄ -> 0 rod A takes the ideal shape and
K tends to the capstan's ``tension_liftoff`` (tension_touchdown 1). The friction acts at the
centrelines (no surface moment yet), so the oracle is the capstan at alpha -> 0 with the groove
factor (A touches B at two mirror points): effects ``friction, groove`` (shooting method, an
independent 1D model). Slow: each solve is a 3D NLP of ~3000 variables (4-7 min on 2 shared
cores at a load of 13, mesh 0.1).

Measured (t0 = 0.05, mu = 0.32, strand_A = 3, l_B = 8; K_cap(90, 90) = 1.736267,
K_cap(120, 45) = 1.525816):

=========== ======= ========= ========= =========
(thA, thB)  mesh    B̄ = 1e-2  3e-3      1e-3
=========== ======= ========= ========= =========
(90, 90)    0.2     1.75990   1.74633   1.73675
(90, 90)    0.1     1.80287   1.76782   1.75012
(90, 90)    0.05    1.79803   1.75242   1.74196
(120, 45)   0.2     1.71976   1.63761   1.61914
(120, 45)   0.1     1.82236   1.81519   1.67877
(120, 45)   0.05    --        --        failed
=========== ======= ========= ========= =========

(120, 45) at B̄ = 1e-3 on mesh 0.05 fails its own check (friction_reserve_violated: a row
unsaturated by 0.27 max p). The mesh sequences are not monotone ((90, 90), 1e-3: 1.73675,
1.75012, 1.74196), so no mesh order is claimed. (90, 90), K - K_cap on mesh 0.05: 0.0618,
0.0162, 0.0057 (local powers B̄^1.11, B̄^0.87: faster than sqrt(B̄); on mesh 0.1 B̄^0.62,
B̄^0.69). Extrapolated to B̄ = 0 on mesh 0.05: 1.73884 (K0 + c B̄^a through all three, a =
1.22) and 1.72767 (K0 + c sqrt(B̄) through 3e-3, 1e-3): K0 = 1.733 +- 0.006, i.e. -0.5 % to
+0.15 % of K_cap (on mesh 0.1 the same fits give 1.73206 and 1.72594).
"""

from __future__ import annotations

import pytest

from claspopt.api import solve
from claspopt.scene import load_scene

pytestmark = pytest.mark.slow

MU = 0.32


def _capstan(theta_A: float, theta_B: float) -> float:
    res = solve(load_scene({"model": "capstan", "method": "shooting",
                            "effects": ["friction", "groove"],
                            "params": {"theta_A_deg": theta_A, "theta_B_deg": theta_B,
                                       "mu": MU}}))
    assert res.success, res.message
    return float(res.values["tension_liftoff"])


def _rigid(theta_A: float, theta_B: float, bbar: float, mesh: float):
    return solve(load_scene({
        "model": "sliding_clasp", "method": "max_tension",
        "effects": ["friction", "bending", "extensible"],
        "params": {"l_B": 8.0, "w_B": 1.0, "t0": 0.05, "mu": MU, "bending_ratio": bbar,
                   "rigid_B": "ideal_clasp", "theta_A_deg": theta_A, "theta_B_deg": theta_B,
                   "strand_A": 3.0},
        "options": {"max_tension": {"mesh": mesh, "mesh_check": False, "mu_steps": 2}}}))


def test_rigid_ideal_B_90_90_tends_to_the_capstan():
    """(90, 90), B̄ = 1e-3 on mesh 0.1: the solve's own checks pass, A stays in its plane (the
    clasp's mirror symmetry), K is above the capstan (bending raised K at every measured B̄ and
    mesh) and within 1 % of it. The tolerance is the measured B̄-convergence: on mesh 0.1
    K - K_cap = 0.0666, 0.0316 at B̄ = 1e-2, 3e-3 (a power B̄^0.62), which predicts 0.0149
    (0.86 %) at 1e-3; measured 0.0139 (0.80 %). 1 % is that prediction plus 0.14 %; it is
    not a mesh-converged statement: K(1e-3) = 1.73675, 1.75012, 1.74196 on meshes 0.2, 0.1,
    0.05 (0.03 %, 0.80 %, 0.33 % above K_cap)."""
    k_cap = _capstan(90.0, 90.0)
    res = _rigid(90.0, 90.0, 1e-3, 0.1)
    assert res.success, res.message
    v = res.values
    assert v["out_of_plane_A"] < 1e-8
    assert v["tension_ratio"] > k_cap
    assert v["tension_ratio"] == pytest.approx(k_cap, rel=1e-2)


@pytest.mark.xfail(strict=True, reason="(120, 45): K is not mesh-converged on meshes 0.2/0.1 "
                   "(A's ideal apex radius is 0.38 D: 15 deg per segment at 0.1) and is 10 % "
                   "above the capstan at B̄ = 1e-3: K = 1.67877 (mesh 0.1), 1.61914 (0.2) "
                   "against K_cap = 1.525816")
def test_rigid_ideal_B_120_45_tends_to_the_capstan():
    """(120, 45), B̄ = 1e-3 on mesh 0.1 within 2 % of the capstan (measured: 10.0 % above)."""
    k_cap = _capstan(120.0, 45.0)
    res = _rigid(120.0, 45.0, 1e-3, 0.1)
    assert res.success, res.message
    assert res.values["tension_ratio"] == pytest.approx(k_cap, rel=2e-2)
