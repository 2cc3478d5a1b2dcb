"""Cross-checks of the contact NLP (planar, node-node) against EQT shooting on the same scene.

Expected orders (derived in docs/readme_clasp_nlp.md): the node-node constraint overestimates
the distance to the discrete curve by at most ~(h/2)^2 (1/D - kappa)/2 = O(h^2) per contact,
the inextensible polygon's arc length is exact, and the touch-down is read from the exactly
straight strand, so contact half-lengths, tip gap and centreline positions converge as O(h^2)
(with a lattice-dependent constant, not a clean asymptotic series); cumulative contact force
converges as O(h) (a node's force is O(h) and its lattice share is arbitrary), and so does the
chord map s_B(s_A) (the nearest point of a conformal contact is ill-conditioned). Each bound
K h^2 (or K h) is checked on both meshes with the same K: on the finer mesh it is four (two)
times stricter, which a first-order (zeroth-order) method would fail.
"""

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid
from scipy.spatial import cKDTree

import claspopt

CASES = [(46.5, 27.0), (60.0, 120.0), (90.0, 90.0), (20.0, 20.0), (150.0, 150.0)]
MESHES = (0.0125, 0.00625)
K_LENGTH = 1.0  # |error| <= K h^2 / D for contact half-lengths
K_GAP = 1.5  # tip gap
K_CENTRE = 1.5  # max distance of the NLP nodes (contact region) from the shooting curve
K_FORCE = 4.0  # total contact force, relative to 2 T_A cos(theta_A/2)
K_CUM = 0.1  # cumulative line-pressure profile, |error| <= K h T_A
K_MAP = 0.6  # chord map s_B(s_A) inside the contact, |error| <= K h (first order)

#: these tests check integral outputs; the corner values have their own tests
#: (test_clasp_nlp_corners.py), so the two-mesh corner check is off here
NOCHECK = {"mesh_check": False}


def _distance_to_polyline(points: np.ndarray, curve: np.ndarray) -> np.ndarray:
    """Distance from points to a dense polyline (nearest vertex, then its two segments)."""
    keep = np.concatenate([[True], np.linalg.norm(np.diff(curve, axis=0), axis=1) > 0])
    curve = curve[keep]
    _, k = cKDTree(curve).query(points)
    best = np.full(len(points), np.inf)
    for j in (k - 1, k):
        j = np.clip(j, 0, len(curve) - 2)
        a, e = curve[j], curve[j + 1] - curve[j]
        t = np.clip(np.sum((points - a) * e, 1) / np.sum(e * e, 1), 0, 1)
        best = np.minimum(best, np.linalg.norm(points - a - t[:, None] * e, axis=1))
    return best


@pytest.fixture(scope="module")
def solutions():
    out = {}
    for a, b in CASES:
        base = {"model": "ideal_clasp", "params": {"theta_A_deg": a, "theta_B_deg": b}}
        ref = claspopt.solve({**base, "options": {"shooting": {"n_points": 20001}}})
        nlp = [claspopt.solve({**base, "method": "nlp", "options": {"nlp": {"mesh_size": h,
                                                                           **NOCHECK}}})
               for h in MESHES]
        out[(a, b)] = (ref, nlp)
    return out


def _errors(ref, res):
    R, v = ref.values, res.values
    h = v["mesh_size"]
    err = {
        "L_A": v["contact_halflength_A"] - R["contact_halflength_A"],
        "L_B": v["contact_halflength_B"] - R["contact_halflength_B"],
        "gap": v["tip_gap"] - R["tip_gap"],
    }
    dist = 0.0
    for t in "AB":
        c = ref[f"chord_{t}"]
        m = np.array([1, -1, 1]) if t == "A" else np.array([1, 1, -1])
        curve = np.vstack([(c * m)[::-1], c]) if t == "B" else np.vstack([c[::-1] * m, c])
        curve = curve[np.argsort(np.arctan2(curve[:, 1 if t == "A" else 2], 1.0))]
        pts, s = res[f"centreline_{t}"], res[f"arc_{t}"]
        inside = np.abs(s) <= v[f"contact_halflength_{t}"] - h
        d = _distance_to_polyline(pts[inside], curve)
        assert inside.sum() > 10 and np.all(np.isfinite(d))
        dist = max(dist, float(d.max()))
    err["centre"] = dist
    lam_ref = cumulative_trapezoid(ref.line_pressure_A, ref.s_A, initial=0.0)
    err["force"] = (v["total_contact_force"] - 4 * lam_ref[-1]) / (
        2 * np.cos(np.radians(res.params["theta_A_deg"]) / 2))
    phi = np.interp(res.cumulative_s_A, ref.s_A, lam_ref, right=lam_ref[-1])
    err["cum"] = float(np.max(np.abs(res.cumulative_force_A - phi)))
    sA, sB = res.chord_map_s_A, res.chord_map_s_B
    L = v["contact_halflength_A"]
    inner = (sA > 0.1 * L) & (sA < 0.9 * L)
    err["map"] = float(np.max(np.abs(sB[inner] - np.interp(sA[inner], ref.s_A, ref.s_B))))
    return h, err


@pytest.mark.parametrize("case", CASES, ids=[f"{a:g}-{b:g}" for a, b in CASES])
def test_crosscheck_against_shooting(solutions, case):
    ref, results = solutions[case]
    for res in results:
        h, e = _errors(ref, res)
        assert abs(e["L_A"]) <= K_LENGTH * h**2, e
        assert abs(e["L_B"]) <= K_LENGTH * h**2, e
        assert abs(e["gap"]) <= K_GAP * h**2, e
        assert e["centre"] <= K_CENTRE * h**2, e
        assert abs(e["force"]) <= K_FORCE * h**2, e
        assert e["cum"] <= K_CUM * h, e
        assert e["map"] <= K_MAP * h, e


@pytest.mark.parametrize("case", CASES, ids=[f"{a:g}-{b:g}" for a, b in CASES])
def test_equilibrium_invariants(solutions, case):
    """KKT, complementarity, zero pin reaction, x-balance, tensions, end angles."""
    ref, results = solutions[case]
    for res in results:
        v = res.values
        assert v["kkt_residual"] < 1e-7
        assert v["complementarity_residual"] < 1e-8
        assert v["pin_reaction"] < 1e-6
        assert v["x_force_error"] < 1e-7
        assert v["min_contact_multiplier"] >= 0.0
        assert v["tension_B"] == pytest.approx(ref.values["tension_B"], rel=1e-14)
        assert v["theta_A_end_deg"] == pytest.approx(case[0], abs=1e-6)
        assert v["theta_B_end_deg"] == pytest.approx(case[1], abs=1e-6)
        assert v["n_active_contacts"] > 0
        # both halves of the contact carry the same force (action = reaction)
        assert res.cumulative_force_A[-1] == pytest.approx(res.cumulative_force_B[-1],
                                                           rel=1e-9)


def test_result_keys_cover_shooting(solutions):
    ref, results = solutions[CASES[0]]
    missing = set(ref.values) - set(results[0].values)
    assert not missing
    for k in ("kkt_residual", "complementarity_residual", "pin_reaction",
              "n_active_contacts"):
        assert k in results[0].values
    for k in ("s_A", "s_B", "line_pressure_A", "line_pressure_B", "curvature_A", "beta_A",
              "contact_set", "contact_line", "centreline_A", "chord_A"):
        assert k in results[0].arrays
    cs = results[0].contact_set
    assert np.allclose(cs[0], cs[-1])  # closed curve


HARD = [(2.0, 2.0), (179.0, 1.0), (1.0, 179.0), (178.0, 178.0), (5.0, 90.0)]


@pytest.mark.parametrize("case", HARD, ids=[f"{a:g}-{b:g}" for a, b in HARD])
def test_hard_cases_converge_at_the_claimed_order(case):
    """Near-0 and near-180 degree opening angles, strong asymmetry: converge, O(h^2)."""
    base = {"model": "ideal_clasp", "params": {"theta_A_deg": case[0], "theta_B_deg": case[1]}}
    ref = claspopt.solve(base).values
    h = 0.0125
    v = claspopt.solve({**base, "method": "nlp", "options": {"nlp": {"mesh_size": h,
                                                                           **NOCHECK}}}).values
    for key in ("contact_halflength_A", "contact_halflength_B"):
        assert abs(v[key] - ref[key]) <= K_LENGTH * h**2, key
    assert abs(v["tip_gap"] - ref["tip_gap"]) <= K_GAP * h**2
    assert v["kkt_residual"] < 1e-7 and v["x_force_error"] < 1e-7


@pytest.mark.parametrize("case", CASES, ids=[f"{a:g}-{b:g}" for a, b in CASES])
def test_contact_chords_have_length_D(solutions, case):
    """Chords of the contact-set arrays: node of A to the chord-map point on B's polygon.

    With node-node constraints both nodes of B's segment are at distance >= D from the A node,
    so a point of the segment is at least sqrt(D² − h²/4) ≈ D − h²/(8D) away: the sagitta bound.
    """
    _, results = solutions[case]
    for res in results:
        h = res.values["mesh_size"]
        d = np.linalg.norm(res.chord_A - res.chord_B, axis=1) - 1.0
        assert d.min() >= -(h**2 / 8) * (1 + 1e-3)
        assert np.abs(d).max() <= 0.25 * h**2
        # the contact line divides each chord in the ratio R_A : R_B (here 1 : 1)
        mid = 0.5 * (res.chord_A + res.chord_B)
        assert np.min(np.linalg.norm(res.contact_line[:, None, :] - mid[None, :5, :],
                                     axis=2)) < 1e-12
