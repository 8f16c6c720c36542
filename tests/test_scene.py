"""Scenes: presets load, impossible scenes are refused naming the field, TOML round-trips."""
import json
import math
import re
import warnings

import numpy as np
import pytest

from framework.scene import (MAX_SCENE_FILE_BYTES, Atmosphere, Camera, Method, Planet, Scene, SceneError, Sun,
                             load_scene, preset, preset_names, scene_from_dict, scene_to_toml, sun_direction,
                             validated)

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


# --- What float32 cannot hold, strict types, the Python API, huge values ---------------------

def _toml(data: dict) -> str:
    """A scene dict as TOML (numbers, strings and lists of numbers; one level of tables)."""
    top = [f"{key} = {json.dumps(value)}" for key, value in data.items() if not isinstance(value, dict)]
    tables = [f"[{key}]\n" + "\n".join(f"{k} = {json.dumps(v)}" for k, v in value.items())
              for key, value in data.items() if isinstance(value, dict)]
    return "\n".join(top + tables) + "\n"


@pytest.mark.parametrize("data, field, accepted", [
    ({"atmosphere": {"radius": 10.000001}}, "atmosphere.radius", "by at least 0.0001 of it"),
    ({"atmosphere": {"wavelengths": [1e-10, 0.57, 0.475]}}, "atmosphere.wavelengths[0]", "[0.1, 10] um"),
    ({"planet": {"radius": 1e-30}, "atmosphere": {"radius": 1.025e-30}}, "planet.radius", "[1e-06, 1e+12]"),
    ({"planet": {"radius": 1e39}}, "planet.radius", "[1e-06, 1e+12]"),
    ({"atmosphere": {"radius": 1e13}}, "atmosphere.radius", "[1e-06, 1e+12]"),
    ({"atmosphere": {"mie_g": -0.9999999999}}, "atmosphere.mie_g", "[-0.999, 0.999]"),
    ({"atmosphere": {"mie_g": -0.9999}}, "atmosphere.mie_g", "[-0.999, 0.999]"),
    ({"atmosphere": {"scale_height": 1e-6}}, "atmosphere.scale_height", "[0.002, 1e+09]"),
    ({"atmosphere": {"scale_height": 0.00041}}, "atmosphere.scale_height", "[0.002, 1e+09]"),
    ({"atmosphere": {"scale_height": 1e39}}, "atmosphere.scale_height", "[0.002, 1e+09]"),
    # A thin atmosphere where H0 = 0.04 is 8e-5 world units, under 1e-5 of the planet's radius.
    ({"atmosphere": {"radius": 10.002, "scale_height": 0.04}}, "atmosphere.scale_height",
     "at least 1e-05 planet.radius"),
    ({"atmosphere": {"sun_intensity": 1e-50}}, "atmosphere.sun_intensity", "[1e-06, 1e+06]"),
    ({"sun": {"elevation": 1e300}}, "sun.elevation", "[-90, 90] degrees"),
    ({"sun": {"elevation": 30.0, "azimuth": -1e20}}, "sun.azimuth", "[-360, 360] degrees"),
    ({"atmosphere": {"rayleigh": 1e20}}, "atmosphere.rayleigh", "[0, 1000]"),
    ({"atmosphere": {"sun_intensity": 1e30}}, "atmosphere.sun_intensity", "[1e-06, 1e+06]"),
    ({"camera": {"position": [0.0, 2e6, 0.0]}}, "camera.position", "100000 atmosphere radii"),
    ({"camera": {"fov_y": 1e-5}}, "camera.fov_y", "[0.01, 180) degrees"),
    ({"exposure": 0}, "exposure", "[1e-06, 1e+06]"),
    ({"exposure": 1e300}, "exposure", "[1e-06, 1e+06]"),
])
def test_what_float32_cannot_hold_is_refused_with_the_accepted_range(tmp_path, data, field, accepted):
    path = tmp_path / "extreme.toml"
    path.write_text(_toml(data))
    with pytest.raises(SceneError) as error:
        load_scene(path)
    message = str(error.value)
    assert message.startswith(f"{path}: {field}") and accepted in message and "\n" not in message, message


@pytest.mark.parametrize("text, field", [
    ("[planet]\nradius = nan\n", "planet.radius"),
    ("[atmosphere]\nmie = inf\n", "atmosphere.mie"),
    ("[camera]\nposition = [0.0, -inf, 0.0]\n", "camera.position[1]"),
    ("[sun]\nelevation = nan\n", "sun.elevation"),
])
def test_non_finite_numbers_are_refused(tmp_path, text, field):
    path = tmp_path / "nan.toml"
    path.write_text(text)
    with pytest.raises(SceneError, match=rf"nan\.toml: {re.escape(field)}: expected a finite number"):
        load_scene(path)


def test_the_range_ends_are_accepted():
    scenes = [
        Scene(planet=Planet(1e-6), atmosphere=Atmosphere(1.025e-6), camera=Camera(position=(0.0, 1.0001e-6, 0.0))),
        Scene(planet=Planet(0.99e12), atmosphere=Atmosphere(1e12), camera=Camera(position=(0.0, 1e17, 0.0))),
        Scene(atmosphere=Atmosphere(radius=10.0011)),
        Scene(atmosphere=Atmosphere(scale_height=2e-3)),
        Scene(atmosphere=Atmosphere(radius=10.004, scale_height=0.25)),     # H0 T = 1e-5 Ri
        Scene(atmosphere=Atmosphere(scale_height=1e9, sun_intensity=1e-6), exposure=1e-6),
        Scene(atmosphere=Atmosphere(mie_g=-0.999, wavelengths=(0.1, 10.0, 0.5), rayleigh=1e3, mie=1e3,
                                    sun_intensity=1e6)),
        Scene(atmosphere=Atmosphere(mie_g=0.999), camera=Camera(fov_y=0.01), exposure=1e6),
    ]
    assert [s.atmosphere.mie_g for s in scenes[6:]] == [-0.999, 0.999]   # kept as given


@pytest.mark.parametrize("scale", [1e-300, 1e-155, 1e155, 1e200, 1e307])
def test_directions_of_any_finite_length_are_normalised(scale):
    """The norm is taken after dividing by the largest component: its square neither
    overflows (1e155 and more had made the sun (0, 0, 0)) nor underflows."""
    sun = Sun((0.0, 3.0 * scale, 4.0 * scale))
    camera = Camera(forward=(0.0, 0.0, -scale), up=(0.0, scale, 0.0))
    assert sun.direction == pytest.approx((0.0, 0.6, 0.8), rel=1e-15)
    assert camera.forward == (0.0, 0.0, -1.0) and camera.up == (0.0, 1.0, 0.0)


@pytest.mark.parametrize("field, value", [("forward", (0.0, 0.0, 1e200)), ("up", (0.0, -1e200, 0.0))])
def test_huge_camera_vectors_in_a_file_are_normalised(tmp_path, field, value):
    path = tmp_path / "huge.toml"
    path.write_text(_toml({"camera": {field: list(value)}}))
    camera = load_scene(path).camera
    assert getattr(camera, field) == tuple(v / 1e200 for v in value)


def test_a_zero_direction_is_refused_in_one_line():
    with pytest.raises(SceneError, match=r"^sun\.direction: zero-length direction$"):
        Sun((0.0, 0.0, 0.0))


NUMBERS = [("planet", "radius"), ("atmosphere", "radius"), ("atmosphere", "scale_height"),
           ("atmosphere", "rayleigh"), ("atmosphere", "mie"), ("atmosphere", "mie_g"),
           ("atmosphere", "sun_intensity"), ("camera", "fov_y"), ("sun", "elevation"), ("sun", "azimuth"),
           (None, "exposure")]
VECTORS = [("atmosphere", "wavelengths"), ("sun", "direction"), ("camera", "position"),
           ("camera", "forward"), ("camera", "up"), ("camera", "look_at")]


def _set_field(section, key, value) -> dict:
    return {key: value} if section is None else {section: {key: value}}


@pytest.mark.parametrize("section, key", NUMBERS + VECTORS)
@pytest.mark.parametrize("bad", ["2", True, False], ids=["string", "true", "false"])
def test_no_string_or_boolean_is_a_number(tmp_path, section, key, bad):
    """One rule for every number in a scene file, plain or in a list."""
    field = key if section is None else f"{section}.{key}"
    value = [bad, 1.0, 0.0] if (section, key) in VECTORS else bad
    if (section, key) in VECTORS:
        field += "[0]"
    path = tmp_path / "types.toml"
    path.write_text(_toml(_set_field(section, key, value)))
    with pytest.raises(SceneError, match=rf"types\.toml: {re.escape(field)}: expected a number, got"):
        load_scene(path)


def test_ints_are_accepted_as_floats():
    scene = scene_from_dict({"exposure": 2, "planet": {"radius": 10}, "atmosphere": {"radius": 11, "mie_g": 0},
                             "sun": {"elevation": 90, "azimuth": 0}, "camera": {"position": [0, 10, 0], "fov_y": 60}})
    expected = Scene(planet=Planet(10.0), atmosphere=Atmosphere(radius=11.0, mie_g=0.0),
                     sun=Sun(sun_direction(90.0, 0.0)), camera=Camera(position=(0.0, 10.0, 0.0), fov_y=60.0))
    assert scene == expected
    assert all(type(v) is float for v in (scene.exposure, scene.planet.radius, scene.atmosphere.mie_g,
                                          scene.camera.fov_y, *scene.camera.position, *scene.sun.direction))


@pytest.mark.parametrize("make, field", [
    (lambda: Planet(radius="10"), "planet.radius: expected a number"),
    (lambda: Planet(terrain=1), "planet.terrain: expected true or false"),
    (lambda: Atmosphere(mie_g=True), "atmosphere.mie_g: expected a number"),
    (lambda: Atmosphere(mie_g=-0.9999999999), "atmosphere.mie_g: must lie in"),
    (lambda: Atmosphere(wavelengths=(0.65, 0.57)), "atmosphere.wavelengths: expected three numbers"),
    (lambda: Atmosphere(wavelengths="0.65"), "atmosphere.wavelengths: expected three numbers"),
    (lambda: Sun(direction=(0.0, float("nan"), 0.0)), "sun.direction[1]: expected a finite number"),
    (lambda: Camera(fov_y="60"), "camera.fov_y: expected a number"),
    (lambda: Camera(forward=(0.0, 1.0, 0.0)), "camera.up: parallel to camera.forward"),
    (lambda: Scene(exposure="2"), "exposure: expected a number"),
    (lambda: Scene(name=None), "name: expected a string"),
    (lambda: Scene(planet=10.0), "planet: expected a Planet"),
    (lambda: Scene(camera=Camera(position=(0, 0, 0))), "camera.position: the camera is at the planet's centre"),
    (lambda: Scene(camera=Camera(position=(0.0, 9.0, 0.0))), "camera.position: the camera is inside the planet"),
    (lambda: Scene(planet=Planet(radius=6360.0), atmosphere=Atmosphere(radius=6420.0)),
     "camera.position: the camera is inside the planet"),
    (lambda: Scene().with_camera(position=(0.0, 0.0, 0.0)), "camera.position: the camera is at the planet's centre"),
    (lambda: Scene().with_atmosphere(radius=10.0000001), "atmosphere.radius (10.0000001) must exceed"),
    (lambda: Method("slow", True), "view samples must be an integer"),
    (lambda: Method("lut", table_size=(64, 256.0)), "table size must be two integers"),
])
def test_the_python_api_is_validated_as_toml_is(make, field):
    with pytest.raises(SceneError, match=re.escape(field)):
        make()


def test_validated_names_the_source():
    with pytest.raises(SceneError, match=r"^lecture\.py: camera\.position: the camera is inside the planet"):
        scene = Scene()
        object.__setattr__(scene, "camera", Camera(position=(0.0, 1.0, 0.0)))
        validated(scene, "lecture.py")


@pytest.mark.parametrize("data", [
    {"planet": {"radius": "x" * 1_000_000}},
    {"camera": {"position": list(range(100_000))}},
    {"camera": {"look_at": ["y" * 1_000_000, 0, 0]}},
    {"atmosphere": {"radius": 10 ** 4000}},
    {"q" * 1_000_000: 1.0},
])
def test_a_huge_value_makes_a_short_message(data):
    with pytest.raises(SceneError) as error:
        scene_from_dict(data, "huge.toml")
    message = str(error.value)
    assert len(message) < 100 + 150 and "\n" not in message, message[:300]


def test_a_huge_scene_file_is_refused_before_it_is_parsed(tmp_path):
    path = tmp_path / "huge.toml"
    path.write_text(f'description = "{"x" * (MAX_SCENE_FILE_BYTES + 1)}"\n')
    with pytest.raises(SceneError, match=r"huge\.toml: larger than 64 KiB") as error:
        load_scene(path)
    assert len(str(error.value)) < 200
    path.write_text(f'description = "{"x" * (MAX_SCENE_FILE_BYTES - 100)}"\n')   # just under the bound
    assert len(load_scene(path).description) == MAX_SCENE_FILE_BYTES - 100


@pytest.mark.parametrize("text", ["a = " + "1" * 5000, "a = " + "[" * 5000 + "]" * 5000, "\xff"])
def test_files_tomllib_cannot_read_are_one_line_messages(tmp_path, text):
    path = tmp_path / "odd.toml"
    path.write_bytes(text.encode("latin-1"))
    with pytest.raises(SceneError, match=r"odd\.toml: not valid TOML") as error:
        load_scene(path)
    assert "\n" not in str(error.value) and len(str(error.value)) < 300


def test_a_position_whose_square_overflows_is_refused_in_one_line_without_a_warning(tmp_path):
    path = tmp_path / "far.toml"
    path.write_text("[camera]\nposition = [1e155, 1e155, 1e155]\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(SceneError) as error:
            load_scene(path)
    # |position| = sqrt(3) 1e155, computed without squaring 1e155.
    assert str(error.value) == (f"{path}: camera.position: |position| = 1.73205e+155 is more than "
                                f"100000 atmosphere radii away; float32 cannot place the planet there")


def test_a_look_at_point_whose_direction_overflows_is_refused(tmp_path):
    path = tmp_path / "look.toml"
    path.write_text("[camera]\nposition = [1.7e308, 0.0, 0.0]\nlook_at = [-1.7e308, 0.0, 0.0]\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(SceneError, match=r"look\.toml: camera\.look_at: too far from camera\.position"):
            load_scene(path)


def test_a_look_at_point_at_the_camera_is_refused_naming_look_at(tmp_path):
    path = tmp_path / "look.toml"
    path.write_text("[camera]\nposition = [0.0, 10.5, 0.0]\nlook_at = [0.0, 10.5, 0.0]\n")
    with pytest.raises(SceneError, match=r"^\S*look\.toml: camera\.look_at: the same point as camera\.position"):
        load_scene(path)
