"""The fast arrays of the ideal clasp's shooting against a plain rebuild (issue 12, item 1).

The reference below is written the slow, obvious way, sharing only the quadrature's series
with the package: the geometry per half through :func:`geometry.evaluate` at ``numpy.linspace``
points, the cumulative integrals by ``chebint`` + ``chebval``, and every curve stacked piece
by piece (mirror, reverse, concatenate). The fast path (one expanded CasADi evaluation, one
product per half, one gather) must agree to 1e-14 of each array's scale: the geometry and
the assembly are the same floating-point operations (bit-identical), and the cumulative
integral differs only by the rounding of a product against chebval's recurrence (~1e-16).
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.polynomial import chebyshev as C

from claspopt import solve
from claspopt.clasp import geometry as G
from claspopt.clasp.kinematics import INTEGRANDS, quadrature
from claspopt.clasp.shooting_arrays import STRAND, _linspace
from claspopt.result import _non_finite_arrays
from tests.conftest import clasp

CASES = [(46.5, 27.0), (60.0, 120.0), (5.0, 170.0), (179.9, 0.5), (1.0, 1.0), (133.3, 71.7)]


def _reference_grid(h, n):
    nb = n // 2 + 1
    parts = []
    for s, m, base in ((h.B, nb, np.zeros(4)), (h.A, n - nb + 1, h.B.total())):
        t = np.linspace(s.t0, s.t1, m)
        geo = G.evaluate(s.half, t, h.p, h.q)
        cum = C.chebval(s.x_of_t(t), C.chebint(s.coef, lbnd=-1)) + base[:, None]
        parts.append({**geo, **{f"cum_{k}": cum[i] for i, k in enumerate(INTEGRANDS)}})
    return {k: np.concatenate([parts[0][k], parts[1][k][1:]]) for k in parts[0]}


def _reference_arrays(g, D, TA, TB, rho, strand, thA, thB):
    tot = [g[f"cum_{k}"][-1] for k in INTEGRANDS]
    sA, sB = g["cum_dsA_dt"] * D, (tot[1] - g["cum_dsB_dt"]) * D
    xA = (np.sin(thA / 2) + tot[2] - g["cum_dxA_dt"]) * D
    xB = (tot[3] - g["cum_dxB_dt"]) * D
    y, z, zero = g["y"] * D, g["z"] * D, np.zeros_like(sA)
    rA, rB = np.stack([xA, y, zero], 1), np.stack([xB, zero, z], 1)
    my, mz = np.array([1, -1, 1]), np.array([1, 1, -1])
    st = strand * STRAND
    stA = rA[-1] + np.outer(st, [-np.cos(thA / 2), np.sin(thA / 2), 0.0])
    stB = rB[0] + np.outer(st, [np.cos(thB / 2), 0.0, np.sin(thB / 2)])
    segA = rA[::-1]
    line = [rA + rho * (rB * m2 - rA) for m2 in (1, mz)]  # A+B+, A+B-
    line += [rA * my + rho * (rB * m2 - rA * my) for m2 in (1, mz)]  # A-B+, A-B-
    pair = np.stack([sA, sB], 1)
    return {
        "u": g["u"], "s_A": sA, "s_B": sB,
        "curvature_A": g["kappa_A"] / D, "curvature_B": g["kappa_B"] / D,
        "beta_A": g["beta_A"], "beta_B": g["beta_B"],
        "line_pressure_A": TA * g["lam_A"] / D, "line_pressure_B": TB * g["lam_B"] / D,
        "chord_A": rA, "chord_B": rB,
        "centreline_A": np.vstack([stA, segA, (segA * my)[::-1][1:], (stA * my)[::-1]]),
        "arc_A": np.concatenate([sA[-1] + st, sA[::-1], -sA[1:], -(sA[-1] + st)[::-1]]),
        "centreline_B": np.vstack([stB, rB, (rB * mz)[::-1][1:], (stB * mz)[::-1]]),
        "arc_B": np.concatenate([sB[0] + st, sB, -sB[::-1][1:], -(sB[0] + st)[::-1]]),
        "contact_line": np.vstack([line[0][::-1], line[2][1:], line[3][::-1][1:],
                                   line[1][1:]]),
        "contact_set": np.vstack([pair[::-1], (pair * [-1, 1])[1:], (-pair)[::-1][1:],
                                  (pair * [1, -1])[1:]]),
    }


@pytest.mark.parametrize("angles", CASES)
@pytest.mark.parametrize("n_points", [201, 3, 50])
def test_fast_arrays_equal_a_plain_rebuild(angles, n_points):
    D, TA, rho, strand = 1.7, 2.3, 0.3, 1.25
    r = solve(clasp(*angles, diameter=D, tension_A=TA, radius_ratio_A=rho,
                    strand_length=strand, options={"shooting": {"n_points": n_points}}))
    thA, thB = np.radians(angles)
    h = quadrature(thA, thB, 1e-13, supplements=(G.supplement(angles[0]),
                                                G.supplement(angles[1])))
    ref = _reference_arrays(_reference_grid(h, n_points), D, TA, r.tension_B, rho, strand,
                            thA, thB)
    assert set(r.arrays) == set(ref)
    for k, v in ref.items():
        assert r.arrays[k].shape == v.shape, k
        np.testing.assert_allclose(r.arrays[k], v, rtol=0, atol=1e-14 * np.max(np.abs(v)),
                                   err_msg=k)
    # the interpolants are lazy and built from these arrays
    s = r.s_A[1:-1]
    np.testing.assert_allclose(r.interp("curvature_A")(s), r.curvature_A[1:-1], rtol=1e-15)


def test_linspace_is_numpys_bit_for_bit():
    for t0, t1, n in ((0.1, 0.7, 101), (1.3, 0.2, 3), (-2.0, 5e-17, 2), (0.25, 0.25 + 1e-15, 7)):
        out = np.empty(n - 1)
        _linspace(t0, t1, n, out, first=1)
        assert np.array_equal(out, np.linspace(t0, t1, n)[1:])


def test_non_finite_views_of_one_buffer_are_found():
    buf = np.arange(12.0)
    arrays = {"a": buf[:6], "b": buf[6:].reshape(3, 2), "c": np.ones(3), "i": np.arange(3)}
    assert _non_finite_arrays(arrays) == []
    buf[7] = np.nan
    assert _non_finite_arrays(arrays) == ["b"]  # the finite view of the buffer is not named
    buf[7], buf[0] = 1e308, 1e308  # a sum that overflows is no non-finite entry
    assert _non_finite_arrays(arrays) == []
    buf[1] = -np.inf
    arrays["d"] = np.array([np.inf])
    assert _non_finite_arrays(arrays) == ["a", "d"]


@pytest.mark.parametrize("angles", CASES)
def test_single_point_profile_maxima_are_the_batch_ones(angles):
    """The single solve's maxima (profile_maxima_one) equal the batch's profile_maxima of
    the same point bit for bit, also when interior maxima are refined: with series that
    peak inside (1 - x^2 + x/10) and the end values lowered, every profile of both halves
    is a candidate and is refined at the root of the series' derivative."""
    import dataclasses

    from claspopt.clasp.kinematics import profile_maxima, profile_maxima_one

    h = quadrature(*np.radians(angles), 1e-13, supplements=(G.supplement(angles[0]),
                                                          G.supplement(angles[1])))
    bump = np.zeros_like(h.A.profile_coef)
    bump[0], bump[1], bump[2] = 0.5, 0.1, -0.5  # 1 - x^2 + x/10: a maximum at x = 0.05
    for shift in (0.0, 1e3):
        peaked = {"ends": h.A.ends - shift, "profile_coef": bump} if shift else {}
        hh = dataclasses.replace(h, A=dataclasses.replace(h.A, **peaked),
                                 B=dataclasses.replace(h.B, **{**peaked, "ends": h.B.ends
                                                               - shift}))
        one = profile_maxima_one(hh)
        batch = profile_maxima(np.stack([hh.A.profile_coef, hh.B.profile_coef])[None],
                               np.stack([hh.A.ends, hh.B.ends])[None], hh.degree,
                               np.array([hh.p]), np.array([hh.q]),
                               np.array([[[hh.A.t0, hh.A.t1], [hh.B.t0, hh.B.t1]]]))[0]
        assert np.array_equal(one, batch)
        ends = np.maximum(hh.A.ends.max(1), hh.B.ends.max(1))
        assert np.all(one >= ends)
        if shift:  # refined: above the lowered ends (an interior value of the profile)
            assert np.any(one > ends)


def test_many_points_keep_the_map_and_the_bits(monkeypatch):
    """Above ``EXPAND_MAX`` points the grid function is the map itself (an MX graph built in
    milliseconds, stop 12: n_points = 20001 took 20-60 s to expand); its values are the same
    SX operations point by point, so the arrays are bit-identical to the expanded function's."""
    import claspopt.clasp.shooting_arrays as sa

    sc = {"model": "ideal_clasp", "params": {"theta_A_deg": 100.0, "theta_B_deg": 15.0},
          "options": {"shooting": {"n_points": 301}}}
    expanded = solve(sc)
    assert sa.grid_function(301).is_a("SXFunction")
    monkeypatch.setattr(sa, "EXPAND_MAX", 300)
    sa.grid_function.cache_clear()
    monkeypatch.setattr(G._LOCAL, "buffers", {})
    mapped = solve(sc)
    assert not sa.grid_function(301).is_a("SXFunction")
    sa.grid_function.cache_clear()
    for key, value in expanded.arrays.items():
        assert np.array_equal(np.asarray(value), np.asarray(mapped.arrays[key])), key
