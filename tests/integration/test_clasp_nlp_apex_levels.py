"""Apex values of the clasp NLP over its mesh levels: can they be extrapolated? (issue 10
item 1, third attempt; numbers re-measured in the fourth, with the fine levels at tol 1e-14).

The solve runs a coarse-to-fine sequence of levels (every segment halves per level). If the
apex values converged like ``v_h = v + c h^p`` the last three levels would give the observed
order ``p = -log2((v_h - v_2h)/(v_2h - v_4h))`` and the Aitken value
``v_h + (v_h - v_2h) r/(1 - r)``, ``r = 2^-p``. The extrapolation is refused (as an
implementation in the recovery would have to) when the differences change sign or do not
shrink, or when p is outside [0.5, 3]. The closed forms (SI Sec. 4.D, D = T_A = 1) are the
independent reference: kappa_A(apex) = 1/sin(theta_B/2), Lambda_A(apex) =
1/(2 sin^2(theta_B/2)), A <-> B; the method does not use them.

Other models measured at (46.5, 27), h = 0.0125 ... 0.0015625 (not tested here): graded
node_segment crosses too (Lambda_A -4.2, -1.8, +22.6 %), graded node_curve creeps (Lambda_A
-5.1, -4.4, -3.6 %; kappa_A -2.1, +0.2, +8.4 %); the uniform mesh stays low and converges
monotonically but slowly (Lambda_A -20.8, -11.2, -5.6 %, observed order 0.77, Aitken +2.4 %;
kappa_A order 0.43, refused): no variant extrapolates to within 1 %.
"""

import numpy as np
import pytest

from claspopt import load_scene
from claspopt.clasp.bench_nlp import closed_corners
from claspopt.clasp.nlp import level_values, solve_levels
from claspopt.clasp.nlp_model import Loads

APEX_KEYS = ("curvature_A_apex", "line_pressure_A_apex", "curvature_B_apex",
             "line_pressure_B_apex")
#: the observed orders accepted by the extrapolation
ORDERS = (0.5, 3.0)


def _apex_levels(a: float, b: float, h: float) -> list[dict]:
    """Apex values of every level finer than the uniform start level (graded, default)."""
    scene = load_scene({"model": "ideal_clasp", "method": "nlp",
                        "params": {"theta_A_deg": a, "theta_B_deg": b},
                        "options": {"nlp": {"mesh_size": h}}})
    opts = scene.method_options("nlp")
    levels = solve_levels(np.radians(a), np.radians(b), opts, scene.effects)
    assert levels[-1].settled
    loads = Loads(np.radians(a), np.radians(b))
    return [{k: level_values(lv, loads, 0.5, opts["smoothing"], check=False)[k]
             for k in APEX_KEYS} for lv in levels[1:]]


def _aitken(q0: float, q1: float, q2: float) -> tuple[float | None, str]:
    """Aitken value of three successive levels, or None with the reason it is refused."""
    d1, d2 = q1 - q0, q2 - q1
    r = d2 / d1 if d1 else np.inf
    if not 0.0 < r < 1.0:
        return None, f"differences {d1:+.3g}, {d2:+.3g} do not shrink"
    p = -np.log2(r)
    if not ORDERS[0] <= p <= ORDERS[1]:
        return None, f"observed order {p:.2f} outside {ORDERS}"
    return q2 + d2 * r / (1 - r), ""


MEASURED = (
    "measured (46.5, 27), graded, levels h = 0.05 ... 0.0015625, fine levels at IPOPT tol "
    "1e-14 (nlp.FINE_TOL), error of each level: kappa_A -30.3, -15.9, -6.4, -2.0, -0.80, "
    "+0.17 %; Lambda_A -43.3, -23.9, -9.85, -3.25, -1.12, +0.08 %; kappa_B -15.1, -8.8, -2.9, "
    "-1.5, -0.28, +0.08 %; Lambda_B -23.4, -12.8, -4.6, -1.9, -0.37, +0.05 %: the raw values "
    "converge (all within 0.17 % at h = 0.0015625) but the orders drift (kappa_A 1.9 then "
    "0.27 as it passes the closed form), so kappa_A's extrapolation is refused (order 0.27) "
    "and Lambda_A's overshoots (+1.6 %, order 0.84); B's extrapolate to +0.2 %. With tol "
    "1e-10 (before) the values crossed and kept rising: Lambda_A -1.5 then +6.0 %")


@pytest.mark.slow
@pytest.mark.xfail(strict=True, raises=AssertionError, reason=MEASURED)
def test_apex_values_extrapolate_to_closed_form():
    """(46.5°, 27°), h = 0.0015625 (six graded levels; 16-45 s on the loaded 2-core machine): the
    extrapolation of each apex value over the last three levels is accepted and within 1 %
    of the closed form."""
    a, b = 46.5, 27.0
    rows = _apex_levels(a, b, 0.0015625)
    ref = closed_corners(a, b)
    for key in APEX_KEYS:
        value, why = _aitken(*(r[key] for r in rows[-3:]))
        assert value is not None, (key, why)
        assert abs(value - ref[key]) <= 0.01 * ref[key], (key, value, ref[key])
