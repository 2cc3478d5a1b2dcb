"""Cross-model oracle (b) of issue 13: with the bending ratio B = EI/(EA D^2) vanishing at
fixed clamp forces, the elastic clasp's contact set tends to the ideal clasp's diamond at the
computed opening angles.

Scene: the symmetric clasp {l_A 20, w_A 8, l_B 20, w_B 8} (vertical clamps), Kirchhoff rods
(effect ``bending`` only: inextensible, so the contact pairs' reference arc lengths are the
arc lengths of the ideal clasp's diamond; with ``extensible`` they would differ by the
strain, ~f_z), load f_z = 0.05, method ``nlp``, B = 1/256, 1/1024, 1/4096.

Why "fixed tensions" is fixed f_z: an inextensible rod's energy is ``B int kappa^2/2 - f_z h``,
so only ``B/f_z`` enters, and B -> 0 at fixed f_z is the string limit. Along a frictionless
rod ``T + B kappa^2/2`` is constant, so the tension in the contact differs from the strand's
``T = f_z / cos(tilt)`` by O(B kappa^2) -> 0, and the strand's tilt converges with the
geometry. The bending layers at the contact ends and at the apices are ``sqrt(B/T)`` wide
(1.1, 0.56, 0.28, 0.14, 0.07 D for B = 1/16 ... 1/4096): the nlp mesh (its segment length
near the contact) is the layer width / 5.6 (0.05, 0.025, 0.0125), the same ratio at every B,
so that the discretisation error is the same fraction of the layer's effect along the
sequence (at B = 1/256 the unresolved mesh 0.1, ratio 2.8, gave theta 84.0 deg against 69.9
at 0.05 and 71.2 at 0.025). No default-run case: a solve that resolves the layer takes
20-80 s here, a coarser one tests the discretisation, not the limit; the fast checks of the
measure are in tests/unit/test_elastic_ideal_reference.py.

Why this scene, not configuration 2 {20, 2, 20, 2}: its clamps are D from the axis, so the
string limit has vertical strands and theta -> 0 (measured theta 111, 60, 30, 14.8 deg at
B = 1/16 ... 1/1024), where the ideal apex curvature 1/sin(theta/2) diverges faster than the
bending layer shrinks (measured two-sided distance 0.097 at B = 1/256, 0.0775 at 1/1024:
exponent 0.16). With w = 8 the string clasp is non-degenerate: theta_inf = 40.88 deg
(:func:`~claspopt.elastic.ideal_reference.string_limit_angle`, the ideal clasp's strand
reaching the clamp), a second limit checked here.

Measured on branch ``ideal`` (nlp as of main 105d1d6; check_mesh off, 12 continuation
steps; times on the shared 2-core machine under load 4-11). ``hausdorff`` is the two-sided
distance of the contact pairs from the diamond (:func:`diamond_coverage`; ``pair``: pairs to
the diamond, ``cover``: diamond to the pairs; ``frac``: covered fraction within 0.1 D); ``one``
is the output contract's one-sided ``ideal_clasp_distance``, which scores a point contact at the
apices and corners near 0 and is not a measure of this limit; ``L`` and ``tip`` are the nlp's
contact half-length and tip gap against the ideal clasp's (shooting) at the same angles:

======  =====  ======  ======  =========  ======  =====  ===============  ===============  ====
B       mesh   theta   one     hausdorff  cover   frac   L nlp / ideal    tip nlp / ideal  s
======  =====  ======  ======  =========  ======  =====  ===============  ===============  ====
1/16    0.05   166.32  0.040   0.040      0.018   1.0    0.1193 / 0.1194  0.0003 / 0.0000  20
1/64    0.05    97.88  0.012   0.482      0.482   0.25   0.7222 / 0.7189  0.0171 / 0.0086  24
1/256   0.1     83.96  0.099   0.107      0.107   --     0.8485 / 0.8425  0.0342 / 0.0146  24
1/256   0.05    69.88  0.062   0.067      0.067   1.0    0.9720 / 0.9684  0.0306 / 0.0224  53
1/256   0.025   71.23  0.061   0.062      0.062   1.0    0.9603 / 0.9563  0.0309 / 0.0216  570
1/1024  0.025   56.48  0.039   0.039      0.036   1.0    1.0918 / 1.0890  0.0371 / 0.0309  488
======  =====  ======  ======  =========  ======  =====  ===============  ===============  ====

B = 1/16 and 1/64 are point contacts (the diamond's sides untouched at 1/64; at 1/16 the
diamond is only 0.12 D long); from 1/256 on the contact is a line of pairs at every node
along the diamond. The distance is therefore monotone only from the line-contact regime on,
and the test takes B <= 1/256. Where the line is off the diamond: mid-side, outside it (the
pair at s_A = s_B is 0.0625 D outside at 1/256, 0.0343 at 1/1024), not at the corners. Rates
from 1/256 to 1/1024 (meshes in the same ratio to the layer): hausdorff 0.39, mid-side offset
0.43, theta - theta_inf (29.0 -> 15.6 deg) 0.45; expected 1/2. The mesh error of the
distance at the test's mesh: 9 % at 1/256 (0.0674 at 0.05, 0.0615 at 0.025), against a 42 %
drop per factor 4 in B. B = 1/4096 at mesh 0.0125 did not finish in 46 min (12 CPU-min).
Method ``bvp`` cannot follow: at 1/16 it refuses an overlap off both apices
(complementarity_violated), at 1/64 its contact-set loop cycles (multiplier_sign), at 1/256 it
refuses the line contact (complementarity_violated) -- outside its apex-pair family.
"""

from __future__ import annotations

import numpy as np
import pytest

from claspopt import solve
from claspopt.elastic.ideal_reference import diamond_coverage, string_limit_angle
from claspopt.scene import load_scene

WIDE = {"l_A": 20.0, "w_A": 8.0, "l_B": 20.0, "w_B": 8.0}
F_Z = 0.05
#: (B, nlp mesh): mesh = sqrt(B / F_Z) / 5.6; B = 1/4096 at mesh 0.0125 is left out (more
#: than 45 min on the shared 2-core machine; see the module docstring)
SEQUENCE = ((1 / 256, 0.05), (1 / 1024, 0.025))
#: smallest accepted rate of the two-sided distance and of theta - theta_inf in B: half the
#: expected 1/2 (the layer width sqrt(B/T)); measured from B = 1/256 to 1/1024: 0.39 and
#: 0.45; configuration 2 (theta -> 0) gave 0.16, no limit at all gives 0
P_MIN = 0.25
Q_MIN = 0.25


def _solve(bbar: float, mesh: float):
    return solve(load_scene({
        "model": "elastic_clasp", "method": "nlp", "effects": ["bending"],
        "params": {**WIDE, "f_z": F_Z, "bending_ratio": bbar},
        "options": {"nlp": {"mesh": mesh, "check_mesh": False}}}))


def _ideal(theta_A: float, theta_B: float):
    return solve(load_scene({"model": "ideal_clasp",
                             "params": {"theta_A_deg": theta_A, "theta_B_deg": theta_B},
                             "options": {"shooting": {"arrays": False}}}))


def _measure(bbar: float, mesh: float) -> dict:
    r = _solve(bbar, mesh)
    assert r.success, r.message
    th_A, th_B = r.theta_A_deg, r.theta_B_deg
    d = diamond_coverage(th_A, th_B, r.arrays["contact_s_A"], r.arrays["contact_s_B"],
                         eps=0.1)
    ideal = _ideal(th_A, th_B)
    return {"theta_A": th_A, "theta_B": th_B, **d, "L_A_nlp": r.contact_halflength_A,
            "L_A_ideal": ideal.contact_halflength_A, "L_B_nlp": r.contact_halflength_B,
            "L_B_ideal": ideal.contact_halflength_B, "tip_gap": r.tip_gap,
            "tip_gap_ideal": ideal.tip_gap}


def _exponent(bbar, values) -> float:
    """Least-squares slope of log(values) against log(B)."""
    return float(np.polyfit(np.log(bbar), np.log(values), 1)[0])


@pytest.fixture(scope="module")
def sequence() -> list[dict]:
    out = []
    for b, mesh in SEQUENCE:
        out.append(_measure(b, mesh))
        print(f"B = 1/{1 / b:.0f} mesh {mesh}: " + ", ".join(  # the numbers, shown with -s
            f"{k} {v:.5g}" for k, v in out[-1].items()), flush=True)
    return out


@pytest.mark.slow
def test_contact_set_tends_to_the_diamond(sequence):
    bbar = [b for b, _ in SEQUENCE]
    haus = [m["hausdorff"] for m in sequence]
    # monotone, strictly: each factor 4 in B must bring the contact set nearer the diamond
    assert all(b < a for a, b in zip(haus, haus[1:], strict=False)), haus
    # the bending layer is sqrt(B/T) wide: p = 1/2 expected; P_MIN below
    assert _exponent(bbar, haus) > P_MIN, haus
    for m in sequence:
        assert m["theta_A"] == pytest.approx(m["theta_B"], abs=1e-6)  # the A/B symmetry


@pytest.mark.slow
def test_opening_angle_tends_to_the_string_clasp(sequence):
    bbar = [b for b, _ in SEQUENCE]
    theta_inf = string_limit_angle(WIDE["l_A"], WIDE["w_A"])
    err = [m["theta_A"] - theta_inf for m in sequence]
    assert all(0.0 < b < a for a, b in zip(err, err[1:], strict=False)), err
    assert _exponent(bbar, err) > Q_MIN, err


@pytest.mark.slow
def test_half_lengths_and_tip_gap_tend_to_the_ideal(sequence):
    # the contact half-lengths against the ideal clasp's (shooting) at the same angles: the
    # extreme contact pair is a node against a segment, so one segment (the mesh) bounds the
    # location error (measured 0.0036 at mesh 0.05, 0.0028 at 0.025)
    for m, (_, mesh) in zip(sequence, SEQUENCE, strict=True):
        for rod in ("A", "B"):
            assert abs(m[f"L_{rod}_nlp"] - m[f"L_{rod}_ideal"]) < mesh, (rod, m)
    # the tip gap (apex to apex) against the ideal one: measured 0.0082, 0.0062
    dg = [abs(m["tip_gap"] - m["tip_gap_ideal"]) for m in sequence]
    assert all(b < a for a, b in zip(dg, dg[1:], strict=False)), dg


