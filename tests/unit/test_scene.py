"""Scene validation: every SceneError path names the key, the value and what is allowed."""

from __future__ import annotations

import pytest

from claspopt import SceneError, load_scene
from claspopt.scene import parse_value

BASE = {"model": "ideal_clasp", "params": {"theta_A_deg": 46.5, "theta_B_deg": 27.0}}


def scene(**top):
    d = {**BASE, **top}
    return d


def test_valid_scene_fills_defaults_and_records_them():
    sc = load_scene(BASE)
    assert sc.method == "shooting"
    assert sc.params["diameter"] == 1.0
    assert "diameter" in sc.defaulted and "theta_A_deg" not in sc.defaulted
    text = sc.describe()
    assert "diameter" in text and "[default]" in text and "[given]" in text


@pytest.mark.parametrize(
    "data, fragments",
    [
        (scene(modle="x"), ["unknown top-level key 'modle'", "did you mean 'model'"]),
        ({"params": {}}, ["missing top-level key 'model'"]),
        (scene(model="ideal_claps"), ["model: got 'ideal_claps'", "did you mean 'ideal_clasp'"]),
        (scene(method="shootin"), ["method: got 'shootin'", "expected one of", "'shooting'"]),
        (scene(effects=["frction"]), ["unknown effect 'frction' for model 'ideal_clasp'"]),
        (scene(effects="friction"), ["effects: got 'friction'", "list of strings"]),
        ({**BASE, "params": {"theta_A_deg": 46.5}}, ["missing required key 'theta_B_deg'"]),
        ({**BASE, "params": {**BASE["params"], "theta_A_dg": 3}},
         ["unknown key 'theta_A_dg'", "did you mean 'theta_A_deg'"]),
        ({**BASE, "params": {**BASE["params"], "theta_A_deg": 180}},
         ["theta_A_deg = 180", "0.0 < theta_A_deg < 180.0"]),
        ({**BASE, "params": {**BASE["params"], "theta_B_deg": 0.0}},
         ["theta_B_deg = 0.0", "0.0 < theta_B_deg < 180.0"]),
        ({**BASE, "params": {**BASE["params"], "diameter": -1.0}}, ["diameter = -1.0"]),
        ({**BASE, "params": {**BASE["params"], "diameter": "1"}}, ["diameter = '1'", "a number"]),
        ({**BASE, "params": {**BASE["params"], "tension_A": True}}, ["tension_A = True"]),
        ({**BASE, "params": {**BASE["params"], "radius_ratio_A": 1.0}},
         ["radius_ratio_A = 1.0", "< 1.0"]),
        ({**BASE, "params": {**BASE["params"], "theta_A_deg": float("nan")}}, ["nan"]),
        (scene(options={"shooting": {"rtoll": 1e-9}}), ["options.shooting", "did you mean 'rtol'"]),
        (scene(options={"shooting": {"parametrisation": "angel"}}),
         ["parametrisation = 'angel'", "'angle'", "did you mean 'angle'"]),
        (scene(options={"shooting": {"n_points": 2.5}}), ["n_points = 2.5", "an integer"]),
        (scene(options={"shootin": {}}), ["method: got 'shootin'"]),
        (scene(description=3), ["description: got 3"]),
    ],
)
def test_scene_errors(data, fragments):
    with pytest.raises(SceneError) as exc:
        load_scene(data)
    for f in fragments:
        assert f in str(exc.value)


def test_file_errors(tmp_path):
    with pytest.raises(SceneError, match="does not exist"):
        load_scene(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("model = \n")
    with pytest.raises(SceneError, match="not valid TOML"):
        load_scene(bad)


def test_overrides_and_parse_value(problems):
    sc = load_scene(problems / "clasp_schematic.toml",
                    overrides=["theta_A_deg=50", "shooting.parametrisation='arclength'"])
    assert sc.params["theta_A_deg"] == 50.0
    assert sc.method_options()["parametrisation"] == "arclength"
    assert parse_value("1e-3") == 1e-3 and parse_value("true") is True
    assert parse_value("angle") == "angle"
    with pytest.raises(SceneError, match="KEY=VALUE"):
        load_scene(problems / "clasp_schematic.toml", overrides=["theta_A_deg"])


def test_with_params_revalidates():
    sc = load_scene(BASE)
    assert sc.with_params(theta_A_deg=30.0).params["theta_A_deg"] == 30.0
    with pytest.raises(SceneError, match="theta_A_deg = 200"):
        sc.with_params(theta_A_deg=200)
    with pytest.raises(SceneError, match="method: got 'nope'"):
        sc.with_method("nope")


def test_every_bundled_scene_validates(problems):
    files = sorted(problems.glob("*.toml"))
    assert files
    for f in files:
        load_scene(f)
