"""The demo window: its control logic without a window, its drawing with a headless context, and
the real window under Xvfb driven by a script (tests/demo_scripts/tour.toml), whose screenshots
must equal `atmos render` of the scenes the window saves."""
from __future__ import annotations

import itertools
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from pyrr import Matrix33, Matrix44, Quaternion, Vector3

from framework.demo import controls, keymap
from framework.demo import rig as rigs
from framework.demo.input import Input
from framework.demo.script import ScriptError, parse_script
from framework.image import TONE_MAPS, display_levels
from framework.scene import Method, load_scene, preset, preset_names, validated

PROJECT = Path(__file__).resolve().parent.parent
SCRIPTS = Path(__file__).resolve().parent / "demo_scripts"
XVFB_SCREEN = "-screen 0 640x480x24"
SAMPLES = 4         # N = M = 4: llvmpipe is slow, and small counts show the methods differ


# --- pyrr conventions the rig relies on ------------------------------------------------

def _close(a, b, **tolerances) -> bool:
    # np.allclose on pyrr objects fails inside pyrr's operator overloads: compare plain arrays.
    return np.allclose(np.asarray(a, dtype=float), np.asarray(b, dtype=float), **tolerances)


def test_pyrr_default_dtype_is_float64_and_integer_vectors_truncate():
    assert Vector3([1.0, 2.0, 3.0]).dtype == np.float64
    assert Quaternion.from_y_rotation(0.3).dtype == np.float64
    v = Vector3([1, 2, 3])                  # integers in, integers kept
    v *= 0.5
    assert list(v) == [0, 1, 1]
    assert not np.any(np.asarray(Quaternion.from_axis_rotation(Vector3([0, 2, 0]), 0.5)))   # all zero


def test_pyrr_quaternions_are_right_handed_and_compose_right_first():
    quarter = math.pi / 2
    x, y, z = (Vector3(v) for v in np.eye(3))
    assert _close(Quaternion.from_y_rotation(quarter) * x, [0.0, 0.0, -1.0])
    assert _close(Quaternion.from_axis_rotation(Vector3([0.0, 0.0, 1.0]), quarter) * x, y)
    qy, qx = Quaternion.from_y_rotation(quarter), Quaternion.from_x_rotation(quarter)
    assert _close((qy * qx) * z, qy * (qx * z))        # qx first
    assert not _close((qy * qx) * z, qx * (qy * z))
    with pytest.raises(NotImplementedError):
        Quaternion.from_y_rotation(quarter) * np.array([1.0, 0.0, 0.0])   # needs a Vector3


def test_pyrr_matrix_operators_use_the_row_vector_convention():
    # Matrix44 a * b applies b first; a Matrix's `*` turns the other way from its own numpy
    # array (and from the quaternion), so the rig does not use matrices.
    translate, scale = Matrix44.from_translation([1.0, 0.0, 0.0]), Matrix44.from_scale([2.0, 2.0, 2.0])
    assert _close((translate * scale) * Vector3([1.0, 0.0, 0.0]), [3.0, 0.0, 0.0])
    m = Matrix33.from_y_rotation(math.pi / 2)
    assert _close(m * Vector3([1.0, 0.0, 0.0]), [0.0, 0.0, 1.0])
    assert _close(np.asarray(m) @ [1.0, 0.0, 0.0], [0.0, 0.0, -1.0])


def test_pyrr_quaternion_from_matrix_takes_the_images_of_the_axes_as_columns():
    rng = np.random.default_rng(7)
    for _ in range(200):
        q = Quaternion(rng.normal(size=4)).normalized
        columns = np.column_stack([q * Vector3(e) for e in np.eye(3)])
        back = Quaternion.from_matrix(columns)
        v = Vector3(rng.normal(size=3))
        assert _close(back * v, q * v, atol=1e-9)


# --- the rig ---------------------------------------------------------------------------

def _right(forward, up):
    r = np.cross(forward, up)
    return r / np.linalg.norm(r)


@pytest.mark.parametrize("name", preset_names())
def test_rig_reproduces_every_presets_camera(name):
    scene = preset(name)
    rig = rigs.rig_from_camera(scene.camera, scene.planet.radius)
    position, forward, up = rigs.camera_vectors(rig, scene.planet.radius)
    assert all(type(v) is float for v in (*position, *forward, *up))
    assert np.allclose(position, scene.camera.position, rtol=1e-12, atol=1e-9)
    assert np.allclose(forward, scene.camera.forward, atol=1e-9)
    # The same image plane: the camera's right vector (and so its true up) is unchanged.
    assert np.allclose(_right(forward, up), _right(scene.camera.forward, scene.camera.up), atol=1e-9)
    assert abs(np.dot(forward, up)) < 1e-12


def test_climb_is_one_geometric_law_from_sea_level_to_far_space():
    scene = preset("grazing")
    t, r = scene.thickness, scene.planet.radius
    rig = rigs.rig_from_camera(scene.camera, r)
    assert rig.altitude == 0.0
    altitudes = [rig.altitude]
    while altitudes[-1] < rigs.MAX_ALTITUDE * r:
        rig = rigs.climb(rig, 1.0, t, r)
        altitudes.append(rig.altitude)
    a = np.array(altitudes[:-1]) + rigs.ALTITUDE_OFFSET * t
    ratios = a[1:] / a[:-1]
    assert np.allclose(ratios, rigs.CLIMB_FACTOR, rtol=1e-9)      # no jump at the top (a = T)
    crossing = int(np.argmax(np.array(altitudes) > t))
    assert 15 <= crossing <= 25                                     # sea level to space: ~21 notches
    assert len(altitudes) < 90 and altitudes[-1] == rigs.MAX_ALTITUDE * r
    # Fractions of a notch (touchpads) compose; going down stops exactly at sea level.
    half = rigs.climb(rigs.climb(rig, -10.5, t, r), -0.5, t, r)
    assert math.isclose(half.altitude, rigs.climb(rig, -11.0, t, r).altitude, rel_tol=1e-12)
    assert rigs.climb(rig, -1000.0, t, r).altitude == 0.0


def test_orbit_keeps_altitude_and_view_and_moves_by_the_arc():
    scene = preset("from_space")
    r = scene.planet.radius
    rig = rigs.rig_from_camera(scene.camera, r)
    p0, f0, _ = rigs.camera_vectors(rig, r)
    moved = rigs.orbit(rig, 0.3, 0.0)
    p1, f1, _ = rigs.camera_vectors(moved, r)
    assert math.isclose(np.linalg.norm(p1), np.linalg.norm(p0), rel_tol=1e-12)
    angle = math.acos(np.dot(p0, p1) / np.dot(p0, p0))
    assert math.isclose(angle, 0.3, rel_tol=1e-9)
    n0, n1 = np.array(p0) / np.linalg.norm(p0), np.array(p1) / np.linalg.norm(p1)
    assert math.isclose(np.dot(f0, n0), np.dot(f1, n1), abs_tol=1e-12)     # same pitch
    # To the right: the new position lies along the camera's right vector.
    _, right = rigs.heading_vectors(rig)
    assert np.dot(np.array(p1) - p0, right) > 0.0
    back = rigs.camera_vectors(rigs.orbit(moved, -0.3, 0.0), r)[0]
    assert np.allclose(back, p0, atol=1e-9)
    assert math.isclose(np.linalg.norm(moved.frame), 1.0, rel_tol=1e-12)


def test_look_stops_at_straight_down_with_a_valid_camera():
    scene = preset("noon_horizon")
    rig = rigs.look(rigs.rig_from_camera(scene.camera, scene.planet.radius), 30.0, -500.0)
    assert rig.pitch == -90.0
    position, forward, up = rigs.camera_vectors(rig, scene.planet.radius)
    assert np.allclose(forward, -np.array(position) / np.linalg.norm(position))
    validated(scene.with_camera(position=position, forward=forward, up=up))   # no SceneError


# --- the controls ----------------------------------------------------------------------

def _state(name="noon_horizon", source_is_solutions=True):
    return controls.initial_state(name, Method("slow", 16, 16), source_is_solutions)


def test_state_starts_at_the_presets_view():
    state = _state()
    scene = state.current_scene()
    original = preset("noon_horizon")
    assert np.allclose(scene.camera.position, original.camera.position)
    assert np.allclose(scene.camera.forward, original.camera.forward, atol=1e-9)
    elevation, azimuth = state.sun_angles()
    assert math.isclose(elevation, 65.0, abs_tol=1e-9) and math.isclose(azimuth, 150.0, abs_tol=1e-9)
    # The right half: another course method of the same speed class, not a slow reference.
    assert state.right == Method("closed", 16, 16) and not state.right_solutions
    assert controls.initial_state("noon_horizon", Method("closed", 8), True).right == Method("lut", 8)
    student = _state(source_is_solutions=False)
    assert student.right == student.left and student.right_solutions


def test_sun_moves_in_the_local_sky_and_stays_put_when_the_camera_orbits():
    state = controls.move_sun(_state(), -20.0, 30.0)
    elevation, azimuth = state.sun_angles()
    assert math.isclose(elevation, 45.0, abs_tol=1e-9) and math.isclose(azimuth, 180.0, abs_tol=1e-9)
    assert controls.move_sun(state, -500.0, 0.0).sun_angles()[0] == pytest.approx(-90.0)
    orbited = controls.orbit(state, 100.0, 0.0, 120)
    assert orbited.scene.sun == state.scene.sun
    assert orbited.sun_angles() != pytest.approx(state.sun_angles())


def test_altitude_stays_above_sea_level_and_camera_valid_everywhere():
    state = _state("grazing")
    for notches in (-3, 5, 30, 80, -200):
        state = controls.climb(state, notches)
        assert state.altitude >= 0.0
        scene = state.current_scene()          # validated: never inside the planet
        assert np.linalg.norm(scene.camera.position) >= scene.planet.radius
    assert state.altitude == 0.0


def test_method_samples_and_sides():
    state = _state()
    state = controls.apply(state, keymap.command_for(keymap.key_code("2"), 0, False), 120)
    assert state.left.name == "lut" and state.right.name == "closed"
    state = controls.apply(state, ("next_method",), 120)
    assert state.left.name == "closed"
    for _ in range(10):
        state = controls.scale_samples(state, 0.5, 1.0)
    assert state.left.view_samples == 1 and state.left.light_samples == 16
    for _ in range(12):
        state = controls.scale_samples(state, 1.0, 2.0)
    assert state.left.light_samples == controls.MAX_SAMPLES
    # Tab only matters in the split views: there it sends the keys to the right half.
    assert controls.set_method(controls.toggle_active(state), "lut").left.name == "lut"
    split = controls.toggle_active(controls.cycle_view(state))
    assert split.view == "split" and split.active == "right"
    split = controls.set_method(split, "lut")
    assert split.right.name == "lut" and split.left.name == "closed"
    assert controls.cycle_view(controls.cycle_view(split)).view == "single"


def test_the_method_key_cycles_through_the_methods_of_this_copy():
    """In a student release (no staff-only methods' shaders) the key never reaches one."""
    import dataclasses
    from framework.methods import ALL_METHODS, names
    staff = {info.name for info in ALL_METHODS if info.staff_only}
    assert staff and staff <= set(names())
    for release, expected in ((False, set(names())), (True, set(names()) - staff)):
        state = dataclasses.replace(_state(), methods=names(release))
        seen = set()
        for _ in range(len(ALL_METHODS)):
            state = controls.apply(state, ("next_method",), 120)
            seen.add(state.left.name)
        assert seen == expected


def test_mie_terrain_exposure_and_presets():
    state = _state("real_earth")
    off = controls.toggle_mie(state)
    assert off.scene.atmosphere.mie == 0.0
    assert controls.toggle_mie(off).scene.atmosphere.mie == state.scene.atmosphere.mie
    assert controls.toggle_terrain(state).scene.planet.terrain is (not state.scene.planet.terrain)
    brighter = controls.scale_exposure(state, 4)
    assert math.isclose(brighter.scene.exposure, 2.0 * state.scene.exposure)
    names = preset_names()
    nxt = controls.cycle_preset(state, 1)
    assert nxt.preset == names[(names.index("real_earth") + 1) % len(names)]
    assert nxt.scene.planet.radius == preset(nxt.preset).planet.radius
    assert nxt.left == state.left
    loop = state
    for _ in names:
        loop = controls.cycle_preset(loop, -1)
    assert loop.preset == "real_earth" and loop.rig == state.rig


def test_every_key_is_known_unambiguous_and_in_the_help():
    seen = {}
    for binding in keymap.BINDINGS:
        for name in binding.keys:
            chord = (keymap.key_code(name), binding.shift)
            assert chord not in seen, f"{name} bound twice: {seen[chord]} and {binding.command}"
            seen[chord] = binding.command
            assert keymap.command_for(chord[0], keymap.MODIFIERS["shift"] if binding.shift else 0,
                                      False) == binding.command
    help_text = "\n".join(keymap.help_lines())
    assert all(b.help in help_text for b in keymap.BINDINGS)
    assert keymap.parse_chord("shift+[") == (keymap.key_code("["), keymap.MODIFIERS["shift"])
    assert keymap.parse_chord("-") == (keymap.key_code("-"), 0)
    with pytest.raises(keymap.KeyNameError):
        keymap.key_code("nosuchkey")


def test_input_turns_drags_and_the_wheel_into_commands():
    import glfw
    events = Input()
    assert events.cursor(10, 10) == []                           # no button: no drag
    events.mouse_button(glfw.MOUSE_BUTTON_LEFT, glfw.PRESS, 0, 10, 10)
    moves = events.cursor(14, 7) + events.cursor(20, 7)
    assert moves == [("look", 4, -3), ("look", 6, 0)]
    events.mouse_button(glfw.MOUSE_BUTTON_LEFT, glfw.RELEASE, 0, 20, 7)
    assert events.cursor(30, 30) == []
    events.mouse_button(glfw.MOUSE_BUTTON_LEFT, glfw.PRESS, glfw.MOD_SHIFT, 30, 30)
    assert events.cursor(31, 30) == [("orbit", 1, 0)]
    assert events.scroll(0.0, -1.5) == [("climb", -1.5)]
    # Toggles act once per press, not on key repeat; altitude keys repeat.
    assert events.key(keymap.key_code("i"), glfw.REPEAT, 0) == []
    assert events.key(keymap.key_code("w"), glfw.REPEAT, 0) == [("climb", 1.0)]


def test_script_errors_name_the_step():
    ok = parse_script({"size": [160, 120], "step": [{"key": "shift+p"}, {"drag": [3, 4], "button": "right"},
                                                    {"wait": 2}, {"screenshot": "a.png"}]})
    assert [s.action for s in ok.steps] == ["key", "drag", "wait", "screenshot"] and ok.size == (160, 120)
    bad = [({"step": [{"key": "m", "wait": 1}]}, "step 1: give exactly one"),
           ({"step": [{"wait": 1}, {"key": "nosuch"}]}, "step 2 (key): unknown key"),
           ({"step": [{"drag": [1, 2], "button": "middle"}]}, "button must be"),
           ({"step": [{"scroll": 1, "repeat": 2}]}, "repeat: not an option of scroll"),
           ({"step": [{"resize": [0, 10]}]}, "whole numbers of pixels"),
           ({"steps": []}, "steps: unknown key")]
    for data, message in bad:
        with pytest.raises(ScriptError, match=message.replace("(", r"\(").replace(")", r"\)")):
            parse_script(data, "t.toml")


def test_heat_map_scale():
    from framework.demo.display import heat_map
    reference = np.full((1, 5, 3), 0.5, np.float32)
    image = reference * np.array([1.0, 1.00001, 1.01, 3.0, np.nan], np.float32)[None, :, None]
    colors = heat_map(image, reference)[0]
    assert list(colors[0]) == [0, 0, 0] and list(colors[1]) == [0, 0, 0]
    assert list(colors[2]) == [0, 204, 51]             # 1 %: green
    assert list(colors[3]) == [255, 0, 0]              # 200 %: red
    assert list(colors[4]) == [255, 255, 255]          # NaN: white


# --- drawing, with a headless context ------------------------------------------------

@pytest.fixture(scope="module")
def gl():
    from framework.gl_context import ContextUnavailable, create_context
    try:
        return create_context()
    except ContextUnavailable as exc:
        pytest.skip(str(exc))


def test_display_pass_matches_image_py(gl):
    from framework.demo.display import DisplayPass
    rng = np.random.default_rng(3)
    hdr = np.exp(rng.uniform(np.log(1e-6), np.log(50.0), size=(48, 64, 3))).astype(np.float32)
    hdr[0, :8] = 0.0
    hdr[1, :8] = -1.0                                  # negative radiance shows black
    for exposure, mapping in itertools.product((2.0, 0.37), TONE_MAPS):
        texture = gl.texture((64, 48), 4, np.dstack([hdr, np.ones((48, 64), np.float32)]).tobytes(), dtype="f4")
        out = gl.framebuffer([gl.texture((64, 48), 4)])
        display = DisplayPass(gl)
        display.draw(texture, texture, "single", exposure, out, mapping)
        shown = np.frombuffer(out.read(components=3, alignment=1), np.uint8).reshape(48, 64, 3)
        expected = display_levels(hdr, exposure, mapping)
        difference = np.abs(shown.astype(int) - expected.astype(int))
        assert difference.max() <= 1 and (difference == 0).mean() > 0.99
        display.release()


def test_hot_reload_keeps_the_last_good_program_and_reports_file_and_line(gl, tmp_path):
    from framework.demo.hot_reload import LiveRenderer, SourceWatcher
    source = tmp_path / "student"
    source.mkdir()
    good = (PROJECT / "solutions" / "camera.glsl").read_text()
    (source / "camera.glsl").write_text(good)
    messages = []
    live = LiveRenderer(gl, source, messages.append)
    watcher = SourceWatcher(live.roots)
    assert not watcher.changed(now=0.0)
    target = gl.framebuffer([gl.texture((32, 24), 4, dtype="f4")])
    scene, method = preset("noon_horizon"), Method("closed", 4, 4)

    def image():
        assert live.draw(scene, method, target) is not None
        return np.frombuffer(target.read(components=4, dtype="f4"), np.float32).reshape(24, 32, 4)

    before = image()
    lines = good.splitlines()
    broken_line = next(i for i, text in enumerate(lines, 1) if "float aspect" in text)
    lines[broken_line - 1] = "    float aspect = resolution.x / ;"
    (source / "camera.glsl").write_text("\n".join(lines) + "\n")
    assert watcher.changed(now=1.0)
    assert np.array_equal(image(), before)                         # the last good program ran
    assert len(messages) == 1
    assert f"student/camera.glsl:{broken_line}: error" in messages[0]
    assert "keeps running" in messages[0] and live.errors
    image()
    assert len(messages) == 1                                     # reported once, not per frame
    mirrored = good.replace("forward + ndc.x * aspect", "forward - ndc.x * aspect")
    assert mirrored != good
    (source / "camera.glsl").write_text(mirrored)
    after = image()
    assert "compiles again" in messages[-1] and not live.errors
    assert live.programs.recompiles >= 1
    assert np.allclose(after, before[:, ::-1], rtol=1e-4, atol=1e-6)   # the edit took effect
    assert not watcher.changed(now=1.1)                           # polled at most every 0.25 s


# --- the real window, under Xvfb ------------------------------------------------------

@pytest.fixture(scope="session")
def xvfb_run():
    """xvfb-run, which the window tests need; a test never installs it (.ci/run does)."""
    path = shutil.which("xvfb-run")
    if path is None or shutil.which("xauth") is None:
        pytest.skip("the window tests need an X server: apt-get install xvfb xauth (.ci/run installs them)")
    return path


def _demo(xvfb_run, args, cwd, timeout=120):
    command = [xvfb_run, "-a", "-s", XVFB_SCREEN, sys.executable, "-m", "framework.cli", "demo", *args]
    env = {**os.environ, "PYTHONPATH": str(PROJECT)}
    return subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def tour(xvfb_run, tmp_path_factory):
    folder = tmp_path_factory.mktemp("tour")
    result = _demo(xvfb_run, ["--samples", str(SAMPLES), "--script", str(SCRIPTS / "tour.toml"),
                              "--out", "saved", "--no-hud", "--no-antialias"], folder)
    assert result.returncode == 0, result.stderr
    return folder, result


@pytest.fixture(scope="module")
def library(gl):
    """The window's renderer: `atmos render`'s, with the ground's detail the window draws."""
    from framework.demo.hot_reload import LiveRenderer
    return LiveRenderer(gl, None, print).renderer


def _shot(folder: Path, name: str) -> np.ndarray:
    return np.asarray(Image.open(folder / f"{name}.png").convert("RGB")).astype(int)


def _status(folder: Path, name: str) -> dict:
    return json.loads((folder / f"{name}.json").read_text())


def _method(side: dict) -> Method:
    return Method(side["method"], side["view_samples"], side["light_samples"])


def _render(library, scene_file: Path, method: Method, size) -> tuple[np.ndarray, np.ndarray]:
    scene = load_scene(scene_file)
    frame = library.render(scene, method, *size)
    return frame.hdr, display_levels(frame.hdr, scene.exposure).astype(int)


@pytest.mark.parametrize("name", ["00_start", "01_closed", "02_sun", "05_space", "08_resized"])
def test_window_screenshots_equal_atmos_render_of_the_saved_scene(tour, library, name):
    folder, _ = tour
    status = _status(folder, name)
    shot = _shot(folder, name)
    width, height = status["size"]
    assert shot.shape == (height, width, 3)
    _, rendered = _render(library, folder / f"{name}.toml", _method(status["left"]), (width, height))
    assert np.abs(shot - rendered).max() <= 1
    assert status["left"]["label"] in status["title"] and " ms" in status["title"]
    assert status["shader_errors"] == []


def test_window_controls_changed_what_they_should(tour):
    folder, _ = tour
    s = {n: _status(folder, n) for n in ("00_start", "01_closed", "02_sun", "03_below_top",
                                         "04_above_top", "05_space", "08_resized")}
    assert (s["00_start"]["left"]["method"], s["01_closed"]["left"]["method"],
            s["05_space"]["left"]["method"]) == ("slow", "closed", "lut")
    assert s["00_start"]["left"]["view_samples"] == SAMPLES == s["00_start"]["left"]["light_samples"]
    start, closed, sun = _shot(folder, "00_start"), _shot(folder, "01_closed"), _shot(folder, "02_sun")
    assert np.abs(start - closed).max() >= 3                     # the methods differ at N = 4
    assert s["02_sun"]["sun"]["elevation"] == pytest.approx(45.0)
    assert s["02_sun"]["sun"]["azimuth"] == pytest.approx(180.0)
    assert np.abs(sun - closed).mean() > 2.0
    # The wheel carried the camera through the top of the atmosphere (altitude 1 T).
    assert s["03_below_top"]["altitude_fraction"] < 1.0 < s["04_above_top"]["altitude_fraction"]
    before = load_scene(folder / "02_sun.toml")
    space = load_scene(folder / "05_space.toml")
    assert space.camera_altitude > 50.0 and before.camera_altitude < 0.01
    # Space: the planet's disc in the middle of the frame, black sky at the corners.
    shot = _shot(folder, "05_space")
    assert shot[:4, :4].max() == 0 and shot[60, 80].sum() > 100          # sunlit land or sea
    # Resizing: a 200x100 window renders at 200x100 (the aspect came from the viewport).
    assert s["08_resized"]["size"] == [200, 100]


def test_window_split_view_halves_are_the_two_methods(tour, library):
    folder, _ = tour
    status = _status(folder, "06_split")
    assert status["view"] == "split" and status["active"] == "right"
    assert (status["left"]["method"], status["right"]["method"]) == ("lut", "closed")
    assert status["right"]["view_samples"] == status["right"]["light_samples"] == SAMPLES
    shot = _shot(folder, "06_split")
    width, height = status["size"]
    split = width // 2
    _, left = _render(library, folder / "06_split.toml", _method(status["left"]), (width, height))
    _, right = _render(library, folder / "06_split.toml", _method(status["right"]), (width, height))
    assert np.abs(shot[:, :split] - left[:, :split]).max() <= 1
    assert np.abs(shot[:, split + 1:] - right[:, split + 1:]).max() <= 1
    assert np.isin(shot[:, split], (127, 128)).all()              # the divider
    assert np.abs(left - right).max() >= 2                        # two different images


def test_window_difference_view_is_the_relative_difference_heat_map(tour, library):
    from framework.demo.display import heat_map
    from framework.metrics import relative_error
    folder, _ = tour
    status = _status(folder, "07_difference")
    assert status["view"] == "difference"
    width, height = status["size"]
    left_hdr, _ = _render(library, folder / "06_split.toml", _method(status["left"]), (width, height))
    right_hdr, _ = _render(library, folder / "06_split.toml", _method(status["right"]), (width, height))
    shot = _shot(folder, "07_difference")
    assert np.abs(shot - heat_map(left_hdr, right_hdr).astype(int)).max() <= 2
    error = relative_error(left_hdr, right_hdr).max(axis=-1)
    mean, largest = status["difference"]
    assert mean == pytest.approx(error.mean(), rel=1e-3) and largest == pytest.approx(error.max(), rel=1e-3)
    assert (shot.sum(axis=-1) > 0).mean() > 0.05                  # the methods do differ somewhere


def test_window_save_key_writes_a_scene_atmos_render_accepts(tour, tmp_path):
    folder, result = tour
    png, toml = folder / "saved" / "atmos_demo_001.png", folder / "saved" / "atmos_demo_001.toml"
    assert png.exists() and toml.exists()
    assert f"atmos render --scene {Path('saved') / 'atmos_demo_001.toml'}" in result.stderr
    out = tmp_path / "cli.png"
    cli = subprocess.run([sys.executable, "-m", "framework.cli", "render", "--scene", str(toml),
                          "--method", "lut", "--samples", f"{SAMPLES},{SAMPLES}", "--size", "200x100",
                          "--no-antialias", "--out", str(out)], capture_output=True, text=True, cwd=PROJECT, timeout=120)
    assert cli.returncode == 0, cli.stderr
    shown = np.asarray(Image.open(png).convert("RGB")).astype(int)
    assert np.abs(shown - np.asarray(Image.open(out).convert("RGB")).astype(int)).max() <= 1


def test_window_with_a_broken_submission_reports_the_line_and_keeps_running(xvfb_run, tmp_path):
    student = tmp_path / "student"
    student.mkdir()
    (student / "camera.glsl").write_text("vec3 camera_ray(vec2 pixel, vec2 resolution, vec3 forward,\n"
                                         "                vec3 up, float fov_y) {\n"
                                         "    return forward\n}\n")
    script = tmp_path / "broken.json"
    script.write_text(json.dumps({"size": [64, 48], "step": [
        {"wait": 2}, {"key": "v"}, {"screenshot": "split.png"}, {"status": "broken.json"},
        {"key": "escape"}, {"screenshot": "after_quit.png"}]}))
    result = _demo(xvfb_run, ["--source", str(student), "--samples", "2", "--script", str(script),
                              "--no-hud"], tmp_path)
    assert result.returncode == 0, result.stderr
    assert "student/camera.glsl:4: error" in result.stderr
    assert result.stderr.count("student/camera.glsl:4: error") == 1          # once, not per frame
    status = _status(tmp_path, "broken")
    assert status["shader_errors"] and "SHADER ERROR" in status["title"]
    assert status["left"]["gpu_ms"] is None and status["right"]["solutions"]
    shot = _shot(tmp_path, "split")
    assert shot[:, :32].max() == 0 and shot[:, 33:].max() > 50    # the solutions still draw
    assert not (tmp_path / "after_quit.png").exists()              # Esc closed the window


def test_no_display_is_one_line_that_suggests_atmos_render(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["PYTHONPATH"] = str(PROJECT)
    result = subprocess.run([sys.executable, "-m", "framework.cli", "demo"], cwd=tmp_path, env=env,
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr and result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("atmos demo: ") and "atmos render" in lines[0]


# --- the heads-up display --------------------------------------------------------------

@pytest.fixture(scope="module")
def hud_tour(xvfb_run, tmp_path_factory):
    folder = tmp_path_factory.mktemp("hud")
    result = _demo(xvfb_run, ["--method", "closed", "--samples", str(SAMPLES), "--script",
                              str(SCRIPTS / "hud.toml")], folder)
    assert result.returncode == 0, result.stderr
    return folder


@pytest.mark.parametrize("name,without", [("single", "single"), ("split", "split"),
                                          ("difference", "difference"), ("help", "single")])
def test_hud_on_the_screen_is_its_image_blended_over_the_picture(hud_tour, name, without):
    from framework.demo.hud import HudContent, blend, draw_hud
    status = _status(hud_tour, f"{name}_on")
    shown, picture = _shot(hud_tour, f"{name}_on"), _shot(hud_tour, f"{without}_off")
    width, height = status["size"]
    hud = draw_hud(HudContent.from_dict(status["hud"]), (width, height))
    assert (hud[..., 3] > 0).mean() > 0.02                          # there is something to read
    expected = blend(picture.astype(np.uint8), hud).astype(int)
    assert np.abs(shown - expected).max() <= 1
    assert np.abs(shown - picture).max() > 100                     # white text on the picture
    assert np.array_equal(shown[hud[..., 3] == 0], picture[hud[..., 3] == 0])


def test_hud_says_what_the_window_shows(hud_tour):
    single, split = _status(hud_tour, "single_on"), _status(hud_tour, "split_on")
    difference, help_on = _status(hud_tour, "difference_on"), _status(hud_tour, "help_on")
    lines = single["hud"]["lines"]
    assert lines[0].endswith(" ms") and " fps " in lines[0]
    assert lines[1] == single["left"]["label"] == "closed N=4"
    elevation = single["sun"]["elevation"]
    assert f"sun {elevation:.1f} up" in " ".join(lines) and "alt 0.002" in " ".join(lines)
    labels = dict(split["hud"]["labels"])
    assert labels[0] == f"*left: {split['left']['label']}"          # * the half the keys change
    assert labels[split["size"][0] // 2 + 1] == f"right: {split['right']['label']}"
    assert split["right"]["label"] != split["left"]["label"]
    mean, largest = difference["difference"]
    assert f"mean {mean:.2%}, max {largest:.2%}" in difference["hud"]["legend"][1]     # both percentages
    assert help_on["hud"]["help"] == keymap.help_lines()


def test_hud_legend_marks_the_heat_scales_decades():
    from framework.demo.hud import legend_ticks
    from framework.heat_scale import heat_colors
    ticks = legend_ticks()
    assert [label for _, label in ticks] == ["0.01%", "0.1%", "1%", "10%", "100%"]
    assert [fraction for fraction, _ in ticks] == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert heat_colors(np.array([0.01])).tolist() == [[0, 204, 51]]     # 1 %: green, mid-bar


def test_hud_boxes_cover_each_run_of_drawn_rows():
    from framework.demo.hud import drawn_boxes
    alpha = np.zeros((10, 8), np.uint8)                 # row 0 at the top
    alpha[1:3, 2:5] = 170                               # a panel at the top
    alpha[2, 6] = 255                                   # a pixel beside it, in the same rows
    alpha[7, 1] = 255                                   # a label low down
    alpha[8, 3] = 1
    # (x, y from the bottom, width, height): rows 1-2 are y 7-8, rows 7-8 are y 1-2
    assert drawn_boxes(alpha) == ((2, 7, 5, 2), (1, 1, 3, 2))
    assert drawn_boxes(np.zeros((4, 4), np.uint8)) == ()


def test_hud_texture_is_written_only_when_its_text_changes(gl):
    from framework.demo.hud import HudContent, HudLayer, draw_hud
    layer = HudLayer(gl)
    first, second = HudContent(("30.0 fps  33.3 ms", "closed N=4")), HudContent(("31.0 fps",))
    for content in (first, first, first, second, second):
        texture = layer.update(content, (64, 48))
    assert layer.uploads == 2
    shown = np.frombuffer(texture.read(), np.uint8).reshape(48, 64, 4)[::-1]
    assert np.array_equal(shown, draw_hud(second, (64, 48)))
    layer.update(second, (80, 48))                      # a new size draws again
    assert layer.uploads == 3
    layer.release()


def test_look_at_planet_key_turns_from_the_horizon_to_the_planet(hud_tour):
    status = _status(hud_tour, "planet")
    assert status["altitude_fraction"] > 20.0                     # 37 notches: far above the top
    shot = _shot(hud_tour, "planet")
    height, width = shot.shape[:2]
    assert shot[height // 2, width // 2].sum() > 200              # the planet in the middle
    assert shot[-4:, -4:].max() == 0                              # space at the corner


# --- the automatic method, progressive levels, frame statistics -------------------------

def test_max_error_key_steps_and_chooses_again():
    state = _state()
    assert not state.auto and state.max_error == 0.01
    up = controls.apply(state, keymap.command_for(keymap.key_code("e"), 0, False), 120)
    assert up.auto and up.max_error == 0.02
    down = controls.apply(up, keymap.command_for(keymap.key_code("e"), keymap.MODIFIERS["shift"], False), 120)
    assert down.max_error == 0.01
    lowest = state
    for _ in range(20):
        lowest = controls.step_max_error(lowest, -1)
    assert lowest.max_error == 0.001
    # Choosing a method or samples by hand ends the automatic choice.
    assert not controls.set_method(up, "lut").auto and not controls.scale_samples(up, 2.0).auto


def test_method_key_cycles_through_the_registry_and_other_keys():
    from framework.methods import names
    state, seen = _state(), []
    for _ in names():
        seen.append(state.left.name)
        state = controls.cycle_method(state)
    assert seen == list(names()) and state.left.name == names()[0]
    assert controls.cycle_tone_map(_state()).tone_map == "filmic"
    assert not controls.apply(_state(), ("hud",), 120).hud
    assert controls.apply(_state(), ("help",), 120).key_help


def test_look_at_planet_points_the_camera_at_the_centre():
    state = controls.climb(_state(), 37)
    assert abs(state.rig.pitch) < 20.0                          # still at the horizon
    scene = controls.look_at_planet(state).current_scene()
    position = np.array(scene.camera.position)
    assert np.allclose(scene.camera.forward, -position / np.linalg.norm(position), atol=1e-12)


def test_progressive_scale_fits_the_frame_budget():
    from framework.demo.frames import coarse_scale
    assert coarse_scale(None) == 1 and coarse_scale(20.0, 0.0, 33.0) == 1
    assert coarse_scale(100.0, 0.0, 33.0) == 2      # 100 / 4 = 25 ms
    assert coarse_scale(100.0, 10.0, 33.0) == 4     # 25 + 10 > 33; 100 / 16 + 10 = 16 ms
    assert coarse_scale(400.0, 0.0, 33.0) == 4      # 400 / 16 = 25 ms
    assert coarse_scale(1e6, 0.0, 33.0) == 8        # the coarsest there is


def test_frame_stats_summary_and_rate():
    from framework.demo.frames import FrameRecord, FrameStats
    stats = FrameStats()
    for i, ms in enumerate((40.0, 20.0, 30.0)):
        stats.add(FrameRecord(ms, ms / 2, 2 if i == 0 else 1, "closed N=4", None, 0.0, 10.0), now=i * 0.6)
    summary = stats.summary()
    assert summary["frames"] == 3 and summary["mean_ms"] == pytest.approx(30.0)
    assert summary["fps"] == pytest.approx(1000.0 / 30.0)
    assert summary["full_resolution_fps"] == pytest.approx(1000.0 / 25.0)
    assert stats.fps() == pytest.approx(1000.0 / 25.0)          # the last second: 20 and 30 ms


def test_automatic_choice_meets_the_target_measured_against_the_reference(gl):
    from framework import reference
    from framework.demo.choice import ERROR_SIZE, measure, ranked
    from framework.metrics import compare
    from framework.renderer import Renderer
    renderer, scene = Renderer(gl), preset("from_space")
    methods = [Method("closed", 1), Method("lut", 8), Method("slow", 8, 8)]
    measured = measure(renderer, scene, methods)
    choices = ranked(measured, 0.01, shadow_in_view=False)
    assert sorted(c.method.label for c in choices) == sorted(m.label for m in methods)
    truth = reference.render(scene, *ERROR_SIZE)
    for c in choices:
        frame = renderer.render(scene, c.method, *ERROR_SIZE)
        assert c.mean_error == pytest.approx(compare(frame.hdr, truth, scene.exposure).mean_relative)
    met = [c for c in choices if c.met]
    assert met and all(c.mean_error <= 0.01 for c in met) and choices[:len(met)] == met
    assert [c.ms for c in met] == sorted(c.ms for c in met)
    nothing = ranked(measured, 1e-12, shadow_in_view=False)
    assert not nothing[0].met and nothing[0].mean_error == min(c.mean_error for c in choices)


def test_stats_and_recording_hold_every_frame_at_a_fixed_rate(xvfb_run, tmp_path):
    script = tmp_path / "record.json"
    script.write_text(json.dumps({"size": [64, 48], "step": [
        {"wait": 2}, {"key": "down", "repeat": 3}, {"drag": [10, 0], "moves": 4}, {"scroll": 2.5}]}))
    result = _demo(xvfb_run, ["--method", "closed", "--samples", "2", "--script", str(script),
                              "--stats", "stats.json", "--record", "tour.mp4", "--record-fps", "10"],
                   tmp_path)
    assert result.returncode == 0, result.stderr
    # One frame per wait, key press, cursor move and wheel notch: 2 + 3 + 4 + 3.
    stats = json.loads((tmp_path / "stats.json").read_text())
    frames = stats["frames"]
    assert len(frames) == stats["summary"]["frames"] == 12
    assert all(f["ms"] > 0.0 and f["scale"] == 1 and f["method"] == "closed N=2" for f in frames)
    assert frames[2]["sun_elevation"] == pytest.approx(frames[0]["sun_elevation"] - 2.0)
    assert frames[-1]["altitude"] > frames[-4]["altitude"]
    video = tmp_path / ("tour.mp4" if shutil.which("ffmpeg") else "tour.webp")
    assert video.exists()
    if video.suffix == ".webp":
        with Image.open(video) as movie:
            # WebP merges identical frames into one that lasts longer: the length is what counts.
            assert movie.size == (64, 48) and 2 <= movie.n_frames <= 12
            movie.seek(movie.n_frames - 1)
            movie.load()
            assert movie.info["timestamp"] + movie.info["duration"] == 12 * 100   # 10 a second


def test_stats_show_progressive_levels_refining_to_full_resolution(xvfb_run, tmp_path):
    script = tmp_path / "fly.json"
    script.write_text(json.dumps({"size": [128, 96], "step": [
        {"wait": 1}, {"scroll": 1}, {"wait": 5}, {"drag": [0, 20], "moves": 1}, {"wait": 5}]}))
    result = _demo(xvfb_run, ["--method", "slow", "--samples", "8", "--script", str(script),
                              "--stats", "stats.json"], tmp_path)
    assert result.returncode == 0, result.stderr
    scales = [f["scale"] for f in json.loads((tmp_path / "stats.json").read_text())["frames"]]
    assert set(scales) <= {1, 2, 4, 8} and scales[0] == 1 and scales[-1] == 1
    for before, after in zip(scales, scales[1:]):       # coarse on a move, then halved a frame
        assert after == 1 or after == before // 2 or before == 1


def test_max_error_is_a_percentage_as_for_render(tmp_path):
    result = subprocess.run([sys.executable, "-m", "framework.cli", "demo", "--max-error", "500"],
                            cwd=tmp_path, env={**os.environ, "PYTHONPATH": str(PROJECT)},
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "--max-error: expected a percentage above 0 and at most 100" in result.stderr


def test_close_race_is_decided_by_the_frame_time_at_the_windows_size():
    from framework.demo.choice import Choice, timed_at
    scene, size = preset("sunset"), (640, 480)
    fast, close, slow, failed = (Method("closed", 8), Method("lut", 4), Method("slow", 8, 8),
                                 Method("closed", 2))
    choices = [Choice(fast, 0.009, 2.0, 0.01, True), Choice(close, 0.006, 2.4, 0.01, True),
               Choice(slow, 0.002, 3.0, 0.01, True), Choice(failed, 0.03, 1.0, 0.01, False)]
    # Times already measured at the window's size: nothing is timed again (no renderer needed).
    times = {(scene, fast, size): 30.0, (scene, close, size): 25.0}
    result = timed_at(None, scene, choices, size, times)
    assert [c.method for c in result] == [close, fast, slow, failed]    # 2.4 <= 1.3 x 2.0 < 3.0
    assert [c.ms for c in result[:2]] == [25.0, 30.0] and result[0].timing_size == size
    assert result[2:] == choices[2:]                                    # outside the race: as ranked
    assert timed_at(None, scene, choices, (160, 120), {}) == choices   # no larger than TIMING_SIZE


def test_a_close_race_at_the_windows_size_is_a_tie_the_timer_does_not_decide():
    from framework.demo.choice import Choice, timed_at
    scene, size = preset("sunset"), (640, 480)
    fast, close = Method("closed", 8), Method("lut", 4)
    choices = [Choice(fast, 0.009, 2.0, 0.01, True), Choice(close, 0.006, 2.4, 0.01, True)]
    # Retimed 10% apart in either order (noise): the more accurate of the tie first both times.
    for times in ({(scene, fast, size): 20.0, (scene, close, size): 22.0},
                  {(scene, fast, size): 22.0, (scene, close, size): 20.0}):
        assert [c.method for c in timed_at(None, scene, choices, size, times)] == [close, fast]
    # Beyond the margin the faster wins, however accurate the other.
    far_apart = {(scene, fast, size): 20.0, (scene, close, size): 30.0}
    assert [c.method for c in timed_at(None, scene, choices, size, far_apart)] == [fast, close]


def test_window_default_method_is_the_fastest_within_the_target(xvfb_run, tmp_path):
    script = tmp_path / "auto.json"
    script.write_text(json.dumps({"size": [64, 48], "step": [{"status": "auto.json"}, {"key": "e"},
                                                             {"status": "looser.json"}]}))
    result = _demo(xvfb_run, ["--scene", "from_space", "--max-error", "2", "--script", str(script)],
                   tmp_path, timeout=300)
    assert result.returncode == 0, result.stderr
    status = _status(tmp_path, "auto")
    assert status["auto"] and status["max_error"] == 0.02
    left, right = status["choice"]["left"], status["choice"]["right"]
    assert left["label"] == status["left"]["label"] and right["label"] == status["right"]["label"]
    assert left["mean_error"] <= 0.02 and status["left"]["method"] != status["right"]["method"]
    assert f"method {left['label']} (mean error" in result.stderr
    looser = _status(tmp_path, "looser")                # E: the next target, the same figures
    assert looser["max_error"] == 0.05 and looser["choice"]["left"]["mean_error"] <= 0.05
    assert looser["choice"]["left"]["ms"] <= left["ms"]
    assert result.stderr.count("atmos demo: method ") == 2


def test_f11_fills_the_screen_and_returns_to_the_window(xvfb_run, tmp_path):
    script = tmp_path / "fullscreen.json"
    script.write_text(json.dumps({"size": [64, 48], "step": [
        {"key": "f11"}, {"wait": 3}, {"status": "on.json"}, {"key": "f11"}, {"wait": 3},
        {"status": "off.json"}]}))
    result = _demo(xvfb_run, ["--method", "closed", "--samples", "2", "--script", str(script)], tmp_path)
    assert result.returncode == 0, result.stderr
    screen = [int(v) for v in XVFB_SCREEN.split()[2].split("x")[:2]]
    assert _status(tmp_path, "on")["size"] == screen
    assert _status(tmp_path, "off")["size"] == [64, 48]
