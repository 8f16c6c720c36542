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
"""
from __future__ import annotations

import math
import zlib

import numpy as np

from ..scene import Scene

SUN_AZIMUTH_JITTER_DEG = 10.0
SUN_ELEVATION_SHARE = 0.25
SUN_ELEVATION_FLOOR_DEG = 0.25
SUN_ELEVATION_JITTER_DEG = 2.0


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
