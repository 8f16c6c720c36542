"""The camera rig: where the camera hangs over the planet and where it looks.

The rig is a local frame carried over the planet, an altitude above sea level, and a heading and
pitch inside that frame. The frame is a unit quaternion (pyrr's order x, y, z, w) that maps
local directions to world ones: local +y is the vertical at the point under the camera, local -z
is heading 0 and local +x heading 90 degrees, as in `framework.scene.sun_direction`.

Every altitude, from sea level to far space, goes through the same formulas: nothing changes when
the camera crosses the top of the atmosphere. All vectors handed out are tuples of Python floats
(pyrr computes in float64; the scene and the uniforms take plain floats).

pyrr conventions relied on here (pinned in tests/test_demo.py): `Quaternion * Vector3` rotates
the vector (a plain ndarray is refused); `q1 * q2` applies q2 first; `from_axis_rotation` and
`from_y_rotation` turn counter-clockwise about the axis (right-handed); `Quaternion.from_matrix`
takes a matrix whose columns are the images of the x, y and z axes. pyrr's Matrix33 and Matrix44
operators use the opposite (row-vector) convention, so matrices are not used here.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from pyrr import Quaternion, Vector3

from ..scene import Camera

# One wheel notch multiplies (altitude + ALTITUDE_OFFSET * T) by CLIMB_FACTOR: the steps grow
# with the altitude, so sea level to the top of the atmosphere (about 21 notches) and on to a
# thousand planet radii (about 50 more) are both a comfortable number of notches.
CLIMB_FACTOR = 1.25
ALTITUDE_OFFSET = 0.01          # fraction of the atmosphere's thickness T
MAX_ALTITUDE = 1000.0           # planet radii above sea level
MAX_PITCH = 90.0                # degrees; the camera's up stays orthogonal to forward there


@dataclass(frozen=True)
class Rig:
    frame: tuple[float, float, float, float]    # unit quaternion, local to world (x, y, z, w)
    altitude: float                             # world units above sea level, >= 0
    heading: float = 0.0                        # degrees about the local vertical, 0 along local -z
    pitch: float = 0.0                          # degrees above the local horizon, -90..90


def _vector(values) -> Vector3:
    return Vector3(np.asarray(values, dtype=np.float64))


def _rotate(frame, local) -> np.ndarray:
    return np.asarray(Quaternion(np.asarray(frame, dtype=np.float64)) * _vector(local))


def _floats(v) -> tuple[float, float, float]:
    return tuple(float(x) for x in v)


def local_view(heading: float, pitch: float) -> tuple[np.ndarray, np.ndarray]:
    """Forward and up of a camera with this heading and pitch, in the local frame."""
    h, p = math.radians(heading), math.radians(pitch)
    forward = np.array([math.cos(p) * math.sin(h), math.sin(p), -math.cos(p) * math.cos(h)])
    up = np.array([-math.sin(p) * math.sin(h), math.cos(p), math.sin(p) * math.cos(h)])
    return forward, up


def vertical(rig: Rig) -> np.ndarray:
    """The unit world direction from the planet's centre to the camera."""
    return _rotate(rig.frame, (0.0, 1.0, 0.0))


def camera_vectors(rig: Rig, planet_radius: float):
    """World position, unit forward and unit up (orthogonal to forward) of the rig's camera."""
    forward, up = local_view(rig.heading, rig.pitch)
    position = vertical(rig) * (planet_radius + rig.altitude)
    return _floats(position), _floats(_rotate(rig.frame, forward)), _floats(_rotate(rig.frame, up))


def _tangent(v: np.ndarray, n: np.ndarray) -> np.ndarray:
    return v - float(np.dot(v, n)) * n


def _any_perpendicular(n: np.ndarray) -> np.ndarray:
    axis = np.eye(3)[int(np.argmin(np.abs(n)))]
    return np.cross(n, axis)


def rig_from_camera(camera: Camera, planet_radius: float) -> Rig:
    """The rig that reproduces a scene camera's position and view direction (roll is dropped:
    the rig's camera keeps the horizon level)."""
    position = np.asarray(camera.position, dtype=np.float64)
    distance = float(np.linalg.norm(position))
    n = position / distance if distance > 0.0 else np.array([0.0, 1.0, 0.0])
    forward = np.asarray(camera.forward, dtype=np.float64)
    forward = forward / np.linalg.norm(forward)
    heading_dir = _tangent(forward, n)
    if np.linalg.norm(heading_dir) < 1e-6:
        # Looking straight down (or up): the top of the image (or its bottom) is the heading.
        up = np.asarray(camera.up, dtype=np.float64)
        heading_dir = _tangent(up, n) * (1.0 if np.dot(forward, n) < 0.0 else -1.0)
        if np.linalg.norm(heading_dir) < 1e-6:
            heading_dir = _any_perpendicular(n)
    heading_dir = heading_dir / np.linalg.norm(heading_dir)
    z = -heading_dir
    x = np.cross(n, z)
    matrix = np.column_stack([x, n, z])
    frame = Quaternion.from_matrix(matrix).normalized
    pitch = math.degrees(math.asin(max(-1.0, min(1.0, float(np.dot(forward, n))))))
    return Rig(tuple(float(v) for v in frame), max(distance - planet_radius, 0.0), 0.0, pitch)


def climb(rig: Rig, notches: float, thickness: float, planet_radius: float) -> Rig:
    """Change the altitude by `notches` wheel notches (negative: down), geometrically: the same
    formula at every altitude, clamped to sea level and MAX_ALTITUDE planet radii."""
    offset = ALTITUDE_OFFSET * thickness
    altitude = (rig.altitude + offset) * CLIMB_FACTOR ** notches - offset
    return replace(rig, altitude=min(max(altitude, 0.0), MAX_ALTITUDE * planet_radius))


def look(rig: Rig, heading_change: float, pitch_change: float) -> Rig:
    """Turn the camera by degrees: heading wraps, pitch stops at straight up and down."""
    heading = (rig.heading + heading_change) % 360.0
    pitch = min(max(rig.pitch + pitch_change, -MAX_PITCH), MAX_PITCH)
    return replace(rig, heading=heading, pitch=pitch)


def heading_vectors(rig: Rig) -> tuple[np.ndarray, np.ndarray]:
    """World unit vectors along the ground: where the camera heads, and its right."""
    h = math.radians(rig.heading)
    ahead = _rotate(rig.frame, (math.sin(h), 0.0, -math.cos(h)))
    right = _rotate(rig.frame, (math.cos(h), 0.0, math.sin(h)))
    return ahead, right


def orbit(rig: Rig, right_angle: float, ahead_angle: float) -> Rig:
    """Carry the camera over the planet: move it by `right_angle` radians of arc towards its
    right and `ahead_angle` towards its heading. The frame rotates about an axis through the
    planet's centre, so the view relative to the local horizon is kept."""
    ahead, right = heading_vectors(rig)
    step = right_angle * right + ahead_angle * ahead
    angle = float(np.linalg.norm(step))
    if angle == 0.0:
        return rig
    axis = np.cross(vertical(rig), step / angle)
    axis = axis / np.linalg.norm(axis)
    rotation = Quaternion.from_axis_rotation(_vector(axis), angle)
    frame = (rotation * Quaternion(np.asarray(rig.frame, dtype=np.float64))).normalized
    return replace(rig, frame=tuple(float(v) for v in frame))


def to_local(rig: Rig, world) -> np.ndarray:
    """A world direction in the rig's local frame."""
    inverse = Quaternion(np.asarray(rig.frame, dtype=np.float64)).inverse
    return np.asarray(inverse * _vector(world))


def to_world(rig: Rig, local) -> tuple[float, float, float]:
    return _floats(_rotate(rig.frame, local))
