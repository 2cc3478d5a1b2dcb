"""Every SceneError path of the rod_on_cylinder spec, and the geometric lock."""

import pytest

from claspopt import SceneError, load_scene, solve


def scene(**kw):
    base = {"model": "rod_on_cylinder", "effects": ["bending"],
            "params": {"length": 20.0, "width": 2.0, "f_z": 0.05}}
    for k, v in kw.items():
        if k == "params":
            base["params"] = v
        else:
            base[k] = v
    return base


def test_valid_scene_and_describe():
    sc = load_scene(scene())
    assert sc.method == "collocation"
    text = sc.describe()
    assert "c_z" in text and "[default]" in text and "n_intervals" in text


@pytest.mark.parametrize("params, match", [
    ({"length": 20.0, "width": 2.0}, "exactly one load"),
    ({"length": 20.0, "width": 2.0, "f_z": 0.1, "c_z": 8.0}, "exactly one load"),
    ({"length": 20.0, "width": 2.0, "f_z": 0.0}, "f_z = 0.0"),
    ({"length": 20.0, "width": 2.0, "f_z": -0.1}, "f_z = -0.1"),
    ({"width": 2.0, "f_z": 0.1}, "missing required key 'length'"),
    ({"length": 20.0, "f_z": 0.1}, "missing required key 'width'"),
    ({"length": 0.0, "width": 2.0, "f_z": 0.1}, "length = 0.0"),
    ({"length": 20.0, "width": 0.5, "f_z": 0.1}, "width = 0.5"),
    ({"length": 20.0, "width": 2.0, "f_z": 0.1, "clamp_angle_deg": 120.0}, "clamp_angle_deg"),
    ({"length": 20.0, "width": 2.0, "f_z": "big"}, "f_z = 'big'"),
    ({"length": 20.0, "width": 2.0, "fz": 0.1}, "did you mean 'f_z'"),
    ({"length": 20.0, "width": 2.0, "f_z": 0.1, "n_points": 3}, "n_points"),
])
def test_param_errors(params, match):
    with pytest.raises(SceneError, match=match):
        load_scene(scene(params=params))


@pytest.mark.parametrize("width", [7.5, 8.0])
def test_geometric_lock_without_extensible(width):
    with pytest.raises(SceneError, match="geometric lock") as exc:
        load_scene(scene(params={"length": 7.5, "width": width, "f_z": 0.05}))
    assert "extensible" in str(exc.value)
    with pytest.raises(SceneError, match="geometric lock"):  # also through the public API
        solve(scene(params={"length": 7.5, "width": width, "f_z": 0.05}))


def test_lock_lifted_by_extensible():
    sc = load_scene(scene(effects=["bending", "extensible"],
                          params={"length": 7.5, "width": 7.5, "f_z": 0.05,
                                  "clamp_angle_deg": 0.0}))
    assert sc.effects == ("bending", "extensible")


@pytest.mark.parametrize("kw, match", [
    ({"effects": []}, "requires the effect 'bending'"),
    ({"effects": ["bending", "friction"]}, "unknown effect 'friction'"),
    ({"effects": ["bending", "bending"]}, "twice"),
    ({"method": "nlp"}, "expected one of collocation, complementarity, shooting"),
    ({"options": {"collocation": {"degre": 3}}}, "did you mean 'degree'"),
    ({"options": {"collocation": {"degree": 0}}}, "degree = 0"),
    ({"options": {"collocation": {"scheme": "lobatto"}}}, "scheme = 'lobatto'"),
    ({"options": {"complementarity": {"gap_tol": -1.0}}}, "gap_tol"),
    ({"options": {"shooting": {"tol": 1e-20}}}, "tol"),
    ({"options": {"ocp": {}}}, "method: got 'ocp'"),
])
def test_effect_method_option_errors(kw, match):
    with pytest.raises(SceneError, match=match):
        load_scene(scene(**kw))
