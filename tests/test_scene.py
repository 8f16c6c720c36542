"""Scenes: presets load, impossible scenes are refused naming the field, TOML round-trips."""
import math

import numpy as np
import pytest

from framework.scene import (Method, SceneError, load_scene, preset, preset_names, scene_from_dict,
                             scene_to_toml, sun_direction)

REQUIRED_PRESETS = {"noon_horizon", "sunset", "twilight", "into_the_sun", "from_space", "terminator",
                    "top_of_atmosphere", "grazing", "far_away", "real_earth"}


def test_required_presets_exist_and_load():
    assert REQUIRED_PRESETS <= set(preset_names())
    for name in preset_names():
        scene = preset(name)
        assert scene.name == name and scene.description
        assert math.isclose(np.linalg.norm(scene.sun.direction), 1.0, rel_tol=1e-12)
        assert math.isclose(np.linalg.norm(scene.camera.forward), 1.0, rel_tol=1e-12)


def test_seed_constants_are_the_defaults():
    a = preset("sunset").atmosphere
    assert (a.radius, a.scale_height, a.rayleigh, a.mie, a.mie_g, a.sun_intensity) == \
        (10.25, 0.25, 0.0025, 0.0010, -0.99, 20.0)
    assert a.wavelengths == (0.650, 0.570, 0.475)
    assert preset("sunset").planet.radius == 10.0


def test_extreme_presets_are_where_they_claim():
    assert preset("top_of_atmosphere").camera_altitude == pytest.approx(1.0, abs=1e-12)
    assert preset("grazing").camera_altitude == 0.0
    assert preset("grazing").camera.forward[1] == 0.0
    far = preset("far_away")
    assert np.linalg.norm(far.camera.position) == pytest.approx(100 * far.planet.radius)
    earth = preset("real_earth")
    assert (earth.planet.radius, earth.atmosphere.radius) == (6360.0, 6420.0)
    assert preset("twilight").sun.direction[1] < 0


@pytest.mark.parametrize("data, field", [
    ({"atmosphere": {"radius": 9.0}}, "atmosphere.radius"),
    ({"atmosphere": {"radius": 10.0}}, "atmosphere.radius"),
    ({"atmosphere": {"scale_height": -0.25}}, "atmosphere.scale_height"),
    ({"atmosphere": {"mie_g": 1.0}}, "atmosphere.mie_g"),
    ({"atmosphere": {"mie_g": -1.5}}, "atmosphere.mie_g"),
    ({"atmosphere": {"mie": -0.001}}, "atmosphere.mie"),
    ({"sun": {"direction": [0, 0, 0]}}, "sun.direction"),
    ({"camera": {"forward": [0.0, 0.0, 0.0]}}, "camera.forward"),
    ({"camera": {"up": [0.0, 0.0, -2.0]}}, "camera.up"),
    ({"camera": {"position": [0.0, 5.0, 0.0]}}, "camera.position"),
    ({"camera": {"fov_y": 180.0}}, "camera.fov_y"),
    ({"camera": {"zoom": 2.0}}, "camera.zoom"),
    ({"planet": {"radius": "ten"}}, "planet.radius"),
    ({"planet": {"terrain": 1}}, "planet.terrain"),
    ({"weather": {}}, "weather"),
])
def test_impossible_scene_is_refused_naming_the_field(data, field):
    with pytest.raises(SceneError, match=field.replace(".", r"\.")):
        scene_from_dict(data, "test.toml")


def test_errors_name_the_file(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("[atmosphere]\nscale_height = -1\n")
    with pytest.raises(SceneError, match=r"broken\.toml: atmosphere\.scale_height"):
        load_scene(path)
    path.write_text("[camera\n")
    with pytest.raises(SceneError, match=r"broken\.toml: not valid TOML"):
        load_scene(path)


def test_unknown_preset_lists_the_presets():
    with pytest.raises(SceneError, match="sunset"):
        preset("no_such_scene")


def test_sun_direction_angles():
    assert np.allclose(sun_direction(90, 0), (0, 1, 0))
    assert np.allclose(sun_direction(0, 0), (0, 0, -1))
    assert np.allclose(sun_direction(0, 90), (1, 0, 0))
    assert np.allclose(sun_direction(-30, 0), (0, -0.5, -math.sqrt(3) / 2))


def test_look_at_points_the_camera(tmp_path):
    scene = scene_from_dict({"camera": {"position": [0, 0, 30], "look_at": [0, 0, 0]}})
    assert scene.camera.forward == (0.0, 0.0, -1.0)


def test_toml_round_trip(tmp_path):
    for name in preset_names():
        scene = preset(name)
        path = tmp_path / f"{name}.toml"
        path.write_text(scene_to_toml(scene))
        assert load_scene(path) == scene


def test_method_validation():
    assert Method("lut", 8).label.startswith("lut N=8")
    with pytest.raises(SceneError, match="unknown method"):
        Method("fast")
    with pytest.raises(SceneError, match="view samples"):
        Method("slow", 0)
