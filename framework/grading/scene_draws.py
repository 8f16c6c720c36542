"""Scenes drawn from a preset within its meaning, for the scene tests graded under a course
seed (Gradescope) and for the leaderboard's views, so that neither can be told apart from the
other nor answered from the solution's renders of the presets that a release ships.

A draw turns the camera and the sun together about the vertical through the camera (any angle:
the camera's position, its altitude and its pitch stay exactly the preset's, so a camera at sea
level, at the top of the air or in space stays there, and the ground it looks at changes),
then moves the sun against the camera by up to SUN_AZIMUTH_JITTER_DEG in azimuth and by a
share of its elevation (SUN_ELEVATION_SHARE, at least SUN_ELEVATION_FLOOR_DEG, at most
SUN_ELEVATION_JITTER_DEG) in elevation, so that a sunset keeps its sun just above the horizon,
a twilight below it and a noon high. Under the course seed 0 (the staff's repository and a
student release) a scene test renders its preset as it is.

The scene tests of a method that reads the optical-depth table through the assignment's own file
(the lookup table's) draw with the table of the scene's atmosphere times a smooth factor that the
course seed draws (seed 0 too): exp(s (SCENE_TABLE_SHIFT + SCENE_TABLE_WAVES undulations(h, mu))),
with s = +1 or -1 and the phases of the LUT probes' four undulations over altitude and angle
(probes/scattering_lut.py) drawn, so that the depths are 13-32% more, or 11-24% less, than the
exponential atmosphere's everywhere. The solution's pictures, drawn with the same table, are what
a file that reads the table draws; a file that integrates the depths itself draws another sky
(measured: it scores 0 on every LUT scene test at half that shift, under seeds 0, 5, 11 and 23),
and the pictures stay the presets' skies.
"""
from __future__ import annotations

import math
import zlib

import numpy as np

from ..lut import scaled_table, table_grid
from ..methods import method_info
from ..renderer import Renderer
from ..scene import Method, Scene
from .probes.scattering_lut import other_table_field, undulations

SUN_AZIMUTH_JITTER_DEG = 10.0
SUN_ELEVATION_SHARE = 0.25
SUN_ELEVATION_FLOOR_DEG = 0.25
SUN_ELEVATION_JITTER_DEG = 2.0
SCENE_TABLE_SHIFT = 0.2         # |log| of the factor on the scene tests' table depths, at the waves' nodes
SCENE_TABLE_WAVES = 0.02        # ... and each undulation's amplitude in it: |log| within 0.12-0.28


def turned(vector, axis: np.ndarray, angle: float) -> np.ndarray:
    """`vector` turned by `angle` (radians) about the unit `axis` (Rodrigues' formula)."""
    v = np.asarray(vector, dtype=np.float64)
    return (v * math.cos(angle) + np.cross(axis, v) * math.sin(angle)
            + axis * np.dot(axis, v) * (1.0 - math.cos(angle)))


def elevation_jitter_deg(elevation_deg: float) -> float:
    """How far a sun at `elevation_deg` above the camera's horizon may move in elevation."""
    return min(SUN_ELEVATION_JITTER_DEG, max(SUN_ELEVATION_SHARE * abs(elevation_deg), SUN_ELEVATION_FLOOR_DEG))


def drawn_scene(scene: Scene, rng: np.random.Generator) -> Scene:
    """`scene` with its camera and sun moved within the preset's meaning (module docstring)."""
    camera = scene.camera
    vertical = np.asarray(camera.position, dtype=np.float64)
    vertical = vertical / np.linalg.norm(vertical)
    turn = rng.uniform(-math.pi, math.pi)
    forward, up, sun = (turned(v, vertical, turn) for v in (camera.forward, camera.up, scene.sun.direction))
    elevation = math.degrees(math.asin(float(np.clip(np.dot(sun, vertical), -1.0, 1.0))))
    lift = math.radians(rng.uniform(-1.0, 1.0) * elevation_jitter_deg(elevation))
    across = np.cross(vertical, sun)
    if np.linalg.norm(across) > 1e-9:            # a sun straight overhead has no azimuth to move in
        sun = turned(sun, across / np.linalg.norm(across), -lift)
    sun = turned(sun, vertical, math.radians(rng.uniform(-SUN_AZIMUTH_JITTER_DEG, SUN_AZIMUTH_JITTER_DEG)))
    moved = scene.with_camera(forward=tuple(float(x) for x in forward), up=tuple(float(x) for x in up))
    return moved.with_sun(tuple(float(x) for x in sun / np.linalg.norm(sun)))


def scene_of_test(test, seed: int) -> Scene:
    """The scene a scene test (spec.TestSpec) renders under the course seed: its preset under
    seed 0, else a draw of it seeded by the preset, the test's name and the seed."""
    if not seed:
        return test.preset_scene
    rng = np.random.default_rng([zlib.crc32(test.scene.encode()), zlib.crc32(test.name.encode()), seed])
    return drawn_scene(test.preset_scene, rng)


def scene_table_field(test, file: str, seed: int) -> tuple[float, ...]:
    """(s, a_1, b_1, ..., a_4, b_4): the sign and the undulations' phases of the factor on the depths
    of the table a scene test (spec.TestSpec) of the assignment file `file` draws with under the
    course seed (module docstring); () where the test draws with the exact table: its method reads
    none, or reads it through another file than the assignment's."""
    info = method_info(test.method)
    if info.table_builder is None or info.scattering_file != file:
        return ()
    rng = np.random.default_rng([zlib.crc32(b"table"), zlib.crc32(test.name.encode()), seed])
    return (float(rng.choice([-1.0, 1.0])),) + other_table_field(rng)


def scene_table_factors(field: tuple[float, ...], size: tuple[int, int]) -> np.ndarray:
    """The factor on the depth of each texel of a table of `size` that a scene test of `field`
    draws with, (H, W) at lut.table_grid(size)."""
    sign, phases = field[0], field[1:]
    return np.exp(sign * (SCENE_TABLE_SHIFT + SCENE_TABLE_WAVES * undulations(phases, *table_grid(size))))


def render_for_test(renderer: Renderer, scene: Scene, method: Method, width: int, height: int,
                    field: tuple[float, ...]) -> np.ndarray:
    """A scene test's picture, (H, W, 3) HDR radiance: `renderer`'s, with its optical-depth table's
    depths times scene_table_factors(field) where the field is not empty."""
    if not field:
        return renderer.render(scene, method, width, height).hdr
    exact = renderer.tables.get(scene, method.table_size, method_info(method.name).table_builder)
    table = scaled_table(renderer.ctx, exact, scene_table_factors(field, exact.size))
    try:
        return renderer.render(scene, method, width, height, table).hdr
    finally:
        table.release()
