"""Capstan contact geometry (closed forms of SI Sec. 4.D) and scene validation."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from claspopt import SceneError, load_scene, solve
from claspopt.capstan.geometry import capstan_geometry

PROBLEMS = Path(__file__).resolve().parents[2] / "problems"


def scene(method: str = "shooting", effects=("friction", "groove", "finite_radius"),
          options=None, **params) -> dict:
    prm = {"theta_A_deg": 46.5, "theta_B_deg": 27.0, "mu": 0.32, "alpha": 0.5, **params}
    return {"model": "capstan", "method": method, "effects": list(effects), "params": prm,
            "options": {method: options or {}}}


@pytest.mark.parametrize("thA,thB", [(46.5, 27.0), (90.0, 90.0), (10.0, 170.0), (120.0, 3.0)])
def test_corner_closed_forms_and_symmetry(thA: float, thB: float) -> None:
    g = capstan_geometry(np.radians(thA), np.radians(thB))
    c = g.at(np.array([0.0, 2.0, 4.0]))
    assert c["kappa"][0] == pytest.approx(1.0, rel=1e-12)
    assert c["beta"][0] == pytest.approx(0.0, abs=1e-7)
    assert c["kappa"][1] == pytest.approx(1 / np.sin(np.radians(thB) / 2), rel=1e-10)
    assert c["beta"][1] == pytest.approx(np.pi - np.radians(thB), rel=1e-10)
    assert c["s"][1] == pytest.approx(g.contact_length / 2, rel=1e-14)
    assert c["s"][2] == pytest.approx(g.contact_length, rel=1e-14)
    tau = np.linspace(0.013, 1.987, 36)  # avoid tau = 1, where s_tau is one-sided
    a, b = g.at(tau), g.at(4.0 - tau)
    for key in ("kappa", "beta", "s_tau", "psi_tau"):
        np.testing.assert_allclose(a[key], b[key], rtol=1e-12)
    np.testing.assert_allclose(a["s"] + b["s"], g.contact_length, rtol=1e-13)


def test_contact_length_matches_ideal_clasp() -> None:
    g = capstan_geometry(np.radians(46.5), np.radians(27.0))
    clasp = solve({"model": "ideal_clasp", "params": {"theta_A_deg": 46.5, "theta_B_deg": 27.0}})
    assert g.contact_length == pytest.approx(clasp.contact_length_A, rel=1e-12)
    assert g.contact_length == pytest.approx(2.362, abs=5e-4)  # the paper's L


def test_turning_angle_and_arclength_quadratures() -> None:
    """int kappa ds (Gauss on the tau-parametrisation) equals pi - theta_A; int s_tau = L."""
    g = capstan_geometry(np.radians(46.5), np.radians(27.0))
    x, w = np.polynomial.legendre.leggauss(64)
    xi = (x + 1) / 2
    phi = sum(0.5 * w @ g.at_segment(k, xi)["psi_tau"] for k in range(4))
    length = sum(0.5 * w @ g.at_segment(k, xi)["s_tau"] for k in range(4))
    assert phi == pytest.approx(g.turning_angle(), rel=1e-13)
    assert length == pytest.approx(g.contact_length, rel=1e-13)


@pytest.mark.parametrize("thA,thB", [(46.5, 27.0), (10.0, 10.0), (170.0, 5.0), (5.0, 170.0),
                                     (46.5, 2.0), (178.0, 178.0)])
def test_capstan_coefficient_nonnegative_for_all_alpha(thA: float, thB: float) -> None:
    """sec(beta/2) >= kappa D along the contact (equality at touch-down and apex), so the
    coefficient sec(beta/2) - alpha kappa D of eq:tangential_force_balance is >= (1-alpha)kappa D
    > 0 for every alpha < 1, not only alpha < 1/2 as the SI argues."""
    g = capstan_geometry(np.radians(thA), np.radians(thB))
    c = g.at(np.linspace(0.0, 4.0, 4001))
    ratio = c["sec_half_beta"] / c["kappa"]
    assert ratio.min() >= 1.0 - 1e-12


def test_bundled_capstan_scenes_load() -> None:
    files = sorted(PROBLEMS.glob("capstan_*.toml"))
    assert len(files) >= 8
    for f in files:
        s = load_scene(f)
        assert s.model == "capstan"


@pytest.mark.parametrize("bad,match", [
    (scene(effects=["groove"]), "requires 'friction'"),
    (scene(effects=["finite_radius"]), "requires 'friction'"),
    (scene(effects=["friction", "grove"]), "did you mean 'groove'"),
    (scene(alpha=1.0), "alpha"),
    (scene(alpha=0.0), "alpha"),
    (scene(mu=0.0), "mu"),
    (scene("ocp", options={"intervals": 30}), "multiple of 4"),
    (scene("ocp", options={"mpcc": "smooth"}), "mpcc"),
    (scene("ocp", options={"degre": 3}), "did you mean 'degree'"),
    (scene("nlp"), "expected one of shooting, ocp"),
])
def test_scene_errors(bad: dict, match: str) -> None:
    with pytest.raises(SceneError, match=match):
        load_scene(bad)


def test_missing_mu_is_an_error() -> None:
    s = scene()
    del s["params"]["mu"]
    with pytest.raises(SceneError, match="missing required key 'mu'"):
        load_scene(s)
