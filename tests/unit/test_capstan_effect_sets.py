"""Each effect set builds only its own variables and constraints (DESIGN.md, issue 4 item 4)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from claspopt.capstan.ocp import _PARAMS, _build
from claspopt.capstan.terms import build_terms

N, d = 8, 3


def built(effects: tuple[str, ...]):
    return _build(float(np.radians(46.5)), float(np.radians(27.0)), tuple(sorted(effects)),
                  N, d, "radau", 1.0, 1.0, 1, 1e-10)


def expected(effects: set[str]) -> tuple[dict[str, int], dict[str, int]]:
    """Counts by hand from the transcription: N intervals, degree d, N+1 nodes."""
    var = {"T": N * (d + 1)}
    con = {"continuity_T": N - 1, "collocation_T": N * d, "touchdown_T": 1}
    if "friction" in effects:
        var["S"] = N * (d + 1) if "finite_radius" in effects else N * d
        var["sigma"] = N * d
        con.update(cone_forward=N * d, cone_backward=N * d, complementarity=N * d)
    if "finite_radius" in effects:
        var.update(P=N * d, w=N + 1)
        con.update(jump_S=N + 1, collocation_S=N * d)
    return var, con


@pytest.mark.parametrize("effects", [(), ("friction",), ("friction", "groove"),
                                     ("friction", "finite_radius"),
                                     ("friction", "groove", "finite_radius")])
def test_counts_per_effect_set(effects: tuple[str, ...]) -> None:
    ocp = built(effects)
    var, con = expected(set(effects))
    assert ocp.variable_counts == var
    assert ocp.constraint_counts == con
    assert ocp.n_variables == sum(var.values())
    assert ocp.n_constraints == sum(con.values())


@pytest.mark.parametrize("effects,uses", [
    ((), set()),
    (("friction",), {"mu", "D", "delta", "rho", "eps"}),
    (("friction", "finite_radius"), {"mu", "D", "alpha", "delta", "rho", "eps"}),
])
def test_parameters_enter_only_with_their_effect(effects, uses) -> None:
    """alpha appears only with finite_radius, mu only with friction (T0 always: the BC)."""
    ocp = built(effects)
    nlp = ocp._nlp
    jac = ca.jacobian(ca.vertcat(nlp["f"], nlp["g"]), nlp["p"])
    used = {name for i, name in enumerate(_PARAMS) if jac[:, i].nnz() > 0}
    assert used == uses | {"T0"}


def test_groove_only_changes_the_friction_coefficient() -> None:
    c = {"s_tau": np.array([2.0]), "psi_tau": np.array([0.5]),
         "sec_half_beta": np.array([1.5])}
    v = {"S": 1.0, "T": 0.0}
    prm = {"alpha": 0.25, "D": 1.0, "mu": 0.3}
    assert build_terms(["friction"]).tension_rate(c, v, prm) == pytest.approx(2.0)
    assert build_terms(["friction", "groove"]).tension_rate(c, v, prm) == pytest.approx(3.0)
    assert build_terms(["friction", "groove", "finite_radius"]).tension_rate(
        c, v, prm) == pytest.approx(3.0 - 0.25 * 0.5)
    assert build_terms([]).tension_rate(c, v, prm) == 0.0
    assert build_terms(["friction", "groove"]).variables == build_terms(["friction"]).variables


def test_mesh_has_nodes_at_apex_and_quarters_and_no_grading_at_liftoff() -> None:
    from claspopt.capstan.ocp import mesh

    for g, ga in ((1.0, 1.0), (3.0, 2.0)):
        m = mesh(16, g, ga)
        assert len(m) == 17
        np.testing.assert_allclose(m[4:13] + m[4:13][::-1], 4.0, atol=1e-15)  # apex: mirror
        np.testing.assert_allclose(np.diff(m[12:]), 0.25, atol=1e-15)  # lift-off: uniform
        for node in (0.0, 1.0, 2.0, 3.0, 4.0):
            assert np.min(np.abs(m - node)) == 0.0
        assert np.all(np.diff(m) > 0)
        np.testing.assert_allclose(mesh(16, g, ga, 0.0, -1), (4.0 - m)[::-1], atol=1e-15)
    graded = mesh(16, 3.0)
    assert graded[1] == pytest.approx(0.25**3)  # clustered at touch-down


def test_layer_mesh_is_geometric_at_both_ends() -> None:
    from claspopt.capstan.ocp import mesh

    m = mesh(16, 1.0, 1.0, 1e-3)
    head = m[m < 0.25]
    np.testing.assert_allclose(head[2:] / head[1:-1], 2.0, rtol=1e-12)  # ratio 2 from 1e-3
    assert head[1] == pytest.approx(1e-3)
    tail = 4.0 - m[m > 3.75][::-1]
    assert tail[1] == pytest.approx(4e-3)  # lift-off: 4x, never below (no smeared delta)
    assert np.all(np.diff(m) > 0) and np.min(np.diff(m)) == pytest.approx(1e-3)
