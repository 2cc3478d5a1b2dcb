"""The bundled NLP scenes solve and agree with shooting at the order of their mesh."""

from pathlib import Path

import pytest

import claspopt
from claspopt.result import Status
from claspopt.scene import load_scene

PROBLEMS = Path(__file__).resolve().parents[2] / "problems"
FILES = sorted(PROBLEMS.glob("clasp_nlp_*.toml"))


@pytest.mark.parametrize("path", FILES, ids=[f.stem for f in FILES])
def test_bundled_nlp_scene(path):
    scene = load_scene(path)
    res = claspopt.solve(scene, throw=False)
    # the bundled meshes resolve the integral outputs checked here; where they do not resolve
    # the apex peaks the method must say so (and only that)
    assert res.method == "nlp"
    assert res.success or res.status is Status.MESH_NOT_CONVERGED, res.message
    ref = claspopt.solve(scene.with_method("shooting")) if not scene.effects else None
    h = res.values["mesh_size"]
    if ref is not None:
        for key in ("contact_halflength_A", "contact_halflength_B"):
            assert abs(res.values[key] - ref.values[key]) <= h**2, key
    if "distance_from_planar" in res.values:
        assert res.values["distance_from_planar"] < 1e-6
        assert res.values["distance_from_symmetric"] < 1e-6
    assert res.to_dict()["contact_halflength_A"] == res.values["contact_halflength_A"]
