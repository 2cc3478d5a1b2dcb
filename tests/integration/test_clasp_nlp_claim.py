"""The claim ``clasp.pressure_peaks_corners`` checks the contact NLP's apex VALUES against the
closed forms (computed here independently), not only where its nodal pressure peaks."""

import numpy as np
import pytest

from claspopt.claim import HOLDS
from claspopt.clasp import claims


def _closed_apex(a: float, b: float) -> dict[str, float]:
    """kappa_A(apex) = 1/(D sin(theta_B/2)), Lambda_A = T_A/(2 D sin^2(theta_B/2)), A <-> B,
    T_B = T_A cos(theta_A/2)/cos(theta_B/2) (D = T_A = 1)."""
    ta, tb = np.radians(a) / 2, np.radians(b) / 2
    TB = np.cos(ta) / np.cos(tb)
    return {"curvature_A_apex": 1 / np.sin(tb), "line_pressure_A_apex": 1 / (2 * np.sin(tb) ** 2),
            "curvature_B_apex": 1 / np.sin(ta), "line_pressure_B_apex": TB / (2 * np.sin(ta) ** 2)}


@pytest.fixture(scope="module")
def nlp_rows():
    pairs, h = claims.NLP_PAIRS[True]
    return {p: claims._nlp_peak_nodes(*p, h) for p in pairs}


def test_nlp_apex_errors_are_the_closed_form_errors(nlp_rows):
    """The claim's errors are the NLP's apex values against the closed forms written out
    here, and the nodal pressure peaks at the apex node of both tubes."""
    for (a, b), p in nlp_rows.items():
        for k, x in _closed_apex(a, b).items():
            assert p[f"err_{k}"] == pytest.approx((p[k] - x) / x, rel=1e-12, abs=1e-15)
        assert p["argmax_A"] == 0 and p["argmax_B"] == 0


def test_claim_counts_only_checked_values(nlp_rows):
    """Holds, and every NLP result that reports success has its apex values within
    APEX_TOL; a result that misses reports mesh_not_converged."""
    c = claims.claim_pressure_peaks_at_corners(quick=True)
    assert c.verdict == HOLDS, c.detail
    for (a, b), p in nlp_rows.items():
        errs = [abs(v) for k, v in p.items() if k.startswith("err_")]
        if p["success"]:
            assert max(errs) <= claims.APEX_TOL, (a, b, errs)
        else:
            assert p["status"] == "mesh_not_converged", p
    assert any(k.startswith("nlp h=") for k in c.computed)


def test_claim_resolves_its_quick_pairs(nlp_rows):
    """With the corner rounds the NLP certifies both quick pairs (measured: (90, 90) +0.04 %,
    (100, 15) -0.43 %, 4 rounds each); the graded mesh alone certified neither at
    h <= 0.003125 (stop 14), so the claim then checked no NLP apex value."""
    assert all(p["success"] for p in nlp_rows.values()), nlp_rows
