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

The scene tests of a method that evaluates the assignment's own scale() (O'Neil's closed form)
draw, likewise, with the course's coefficients of the fit in u_scale_fit: O'Neil's, moved by
s (SCENE_FIT_SHIFT + SCENE_FIT_C0_JITTER e0, SCENE_FIT_C1_JITTER e1, SCENE_FIT_C2_JITTER e2) with
s = +1 or -1 and e0..e2 drawn in [-1, 1], so that scale() is 13-32% more, or 11-24% less, than
O'Neil's everywhere from 0 to 90 degrees (exp(s (0.2 + a smooth term of at most 0.08))) and the
pictures stay the presets' skies; a file that integrates the depths itself instead of taking
them from scale() draws O'Neil's sky, not the course's.

course_draw says what a scene test draws with besides its scene; render_for_test draws it.
"""
from __future__ import annotations

import math
import zlib
from dataclasses import dataclass

import numpy as np

from ..lut import scaled_table, table_grid
from ..methods import method_info
from ..renderer import Renderer
from ..scene import Method, Scene
from ..uniforms import ONEIL_SCALE_FIT
from .probes.scattering_lut import other_table_field, undulations

SUN_AZIMUTH_JITTER_DEG = 10.0
SUN_ELEVATION_SHARE = 0.25
SUN_ELEVATION_FLOOR_DEG = 0.25
SUN_ELEVATION_JITTER_DEG = 2.0
SCENE_TABLE_SHIFT = 0.2         # |log| of the factor on the scene tests' table depths, at the waves' nodes
SCENE_TABLE_WAVES = 0.02        # ... and each undulation's amplitude in it: |log| within 0.12-0.28
SCENE_FIT_SHIFT = 0.2           # |change| of O'Neil's c0 in the scene tests' scale() fit ...
SCENE_FIT_C0_JITTER = 0.02      # ... give or take this much,
SCENE_FIT_C1_JITTER = 0.04      # c1 changed by up to this much and c2 by up to this: over
SCENE_FIT_C2_JITTER = 0.02      # 0-90 degrees (x = 1 - cos in [0, 1]) |log scale()'s factor| in 0.12-0.28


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


@dataclass(frozen=True)
class CourseDraw:
    """What a scene test draws with besides its scene (module docstring): `table_field`, the
    sign and phases of the factor on its optical-depth table's depths (() for the exact table);
    `scale_fit`, c0..c4 of scale() in u_scale_fit (() for the scene's own)."""
    table_field: tuple[float, ...] = ()
    scale_fit: tuple[float, ...] = ()

    def uniforms(self) -> dict[str, object]:
        """The values set on the program after the scene's."""
        return {"u_scale_fit": self.scale_fit} if self.scale_fit else {}


def course_draw(test, file: str, seed: int) -> CourseDraw:
    """What a scene test (spec.TestSpec) of the assignment file `file` draws with under the course
    seed: the course's table where its method reads one through `file` (the lookup table's),
    the course's fit of scale() where its method evaluates the scale() of `file` (the closed
    form's), else the scene as it is."""
    info = method_info(test.method)
    if info.scattering_file != file:
        return CourseDraw()
    if info.table_builder is not None:
        rng = np.random.default_rng([zlib.crc32(b"table"), zlib.crc32(test.name.encode()), seed])
        return CourseDraw(table_field=(float(rng.choice([-1.0, 1.0])),) + other_table_field(rng))
    if info.scale_fit and not info.fitted_scale:
        rng = np.random.default_rng([zlib.crc32(b"scale fit"), zlib.crc32(test.name.encode()), seed])
        return CourseDraw(scale_fit=course_scale_fit(float(rng.choice([-1.0, 1.0])), rng.uniform(-1.0, 1.0, 3)))
    return CourseDraw()


def course_scale_fit(sign: float, jitter) -> tuple[float, ...]:
    """O'Neil's c0..c4 with c0, c1, c2 moved by sign (SCENE_FIT_SHIFT + SCENE_FIT_C0_JITTER e0,
    SCENE_FIT_C1_JITTER e1, SCENE_FIT_C2_JITTER e2), jitter = (e0, e1, e2) in [-1, 1]."""
    e0, e1, e2 = (float(e) for e in jitter)
    moves = (SCENE_FIT_SHIFT + SCENE_FIT_C0_JITTER * e0, SCENE_FIT_C1_JITTER * e1, SCENE_FIT_C2_JITTER * e2, 0.0, 0.0)
    return tuple(c + sign * move for c, move in zip(ONEIL_SCALE_FIT, moves))


def scene_table_factors(field: tuple[float, ...], size: tuple[int, int]) -> np.ndarray:
    """The factor on the depth of each texel of a table of `size` that a scene test of `field`
    draws with, (H, W) at lut.table_grid(size)."""
    sign, phases = field[0], field[1:]
    return np.exp(sign * (SCENE_TABLE_SHIFT + SCENE_TABLE_WAVES * undulations(phases, *table_grid(size))))


def render_for_test(renderer: Renderer, scene: Scene, method: Method, width: int, height: int,
                    draw: CourseDraw) -> np.ndarray:
    """A scene test's picture, (H, W, 3) HDR radiance: `renderer`'s, drawn with `draw`: its
    optical-depth table's depths times scene_table_factors(draw.table_field) where that is not
    empty, the coefficients draw.scale_fit in u_scale_fit where those are not."""
    if draw == CourseDraw():                # the scene as it is
        return renderer.render(scene, method, width, height).hdr
    table = None
    if draw.table_field:
        exact = renderer.tables.get(scene, method.table_size, method_info(method.name).table_builder)
        table = scaled_table(renderer.ctx, exact, scene_table_factors(draw.table_field, exact.size))
    try:
        return renderer.render(scene, method, width, height, table, draw.uniforms()).hdr
    finally:
        if table is not None:
            table.release()
