"""Scene tests of the camera, ray-sphere and terrain assignments without the later ones.

A scene test of assignment k may run only k's code, the earlier assignments' and the
framework's. The first three assignments come before any scattering code, so their pictures
are completed from a record of the reference instead (framework/shaders/standin.frag): for
a fixed eye every quantity of the picture is a function of the ray direction, so the
reference's radiance, view segment, in-scattered light, view transmittance and sunlight
are rendered along the rays of a camera with the same eye and orientation that sees a
margin more than the test's image (`record_view`), and looked up along the graded code's
rays. The record's pixel centres are the test image's pixel centres extended by the margin,
so a correct camera reads its texels exactly: the record adds no interpolation error at all
(tests/test_standins.py checks the stand-in with the reference against the reference render).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import moderngl
import numpy as np

from ..gl_context import make_current
from ..methods import method_info
from ..programs import scene_defines
from ..renderer import Renderer
from ..scene import Method, Scene
from ..uniforms import scene_uniforms, set_uniforms
from .spec import Standin

# Which assignments' scene tests run on a record, the define that says what is looked up and
# the files each one's program includes besides the camera, are in their specs' [standin]
# (spec.Standin; the loader includes whatever a file names, so the choice is made there, not
# by #ifdef).
RECORDS = ("radiance", "segment", "in_scattered", "view_transmittance", "sunlight")
# Largest difference between a view segment's ends found by a graded ray_sphere and the
# recorded ones, in units of the atmosphere's radius: far above float32 rounding along a
# ray (1e-7 of the distance) and below any mistake a picture would show.
SEGMENT_TOLERANCE = 1e-4
FIRST_UNIT = 1


@dataclass(frozen=True)
class RecordView:
    """The record's camera: the test's, widened by `margin` pixels on each side."""
    scene: Scene
    size: tuple[int, int]
    margin: tuple[int, int]
    basis: tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]   # right, up, forward
    half_extent: tuple[float, float]      # of the image plane one unit in front of the eye


def record_view(scene: Scene, width: int, height: int) -> RecordView:
    margin = (max(2, width // 4), max(2, height // 4))
    size = (width + 2 * margin[0], height + 2 * margin[1])
    camera = scene.camera
    tan_half = math.tan(math.radians(camera.fov_y) / 2.0)
    half_extent = (tan_half * width / height * size[0] / width, tan_half * size[1] / height)
    fov_y = math.degrees(2.0 * math.atan(half_extent[1]))
    forward = np.asarray(camera.forward, dtype=np.float64)
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, np.asarray(camera.up, dtype=np.float64))
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    wide = dataclasses.replace(scene, camera=dataclasses.replace(camera, fov_y=fov_y))
    return RecordView(wide, size, margin, (tuple(right), tuple(up), tuple(forward)), half_extent)


def render_record(reference: Renderer, scene: Scene, method: Method, width: int,
                  height: int) -> dict[str, np.ndarray]:
    """The reference's records for a test image of `width` x `height`: name -> (H', W', 4)
    float32, rows bottom-up as OpenGL stores them."""
    ctx = reference.ctx
    make_current(ctx)
    view = record_view(scene, width, height)
    w, h = view.size
    defines = dict(scene_defines(view.scene, method, w / h), RECORD=1)
    program = reference.programs.get("render.frag", defines,
                                     {"SCATTERING": method_info(method.name).scattering_file})
    set_uniforms(program, scene_uniforms(view.scene, method, w, h))
    set_uniforms(program, {"u_viewport_origin": (0.0, 0.0)})
    reference.bind_table(program, view.scene, method)
    targets = [ctx.texture((w, h), 4, dtype="f4") for _ in RECORDS]
    framebuffer = ctx.framebuffer(color_attachments=targets)
    framebuffer.use()
    vao = ctx.vertex_array(program, [])
    vao.render(moderngl.TRIANGLES, vertices=3)
    records = {name: np.frombuffer(target.read(), dtype=np.float32).reshape(h, w, 4).copy()
               for name, target in zip(RECORDS, targets)}
    for thing in (vao, framebuffer, *targets):
        thing.release()
    return records


def render_standin(renderer: Renderer, standin: Standin, records: dict[str, np.ndarray], scene: Scene,
                   method: Method, width: int, height: int) -> np.ndarray:
    """The test image drawn with `renderer`'s files for the assignment of `standin` (its
    spec's, and the earlier ones) and the records for everything after: (H, W, 3) float32
    HDR, row 0 at the top."""
    ctx = renderer.ctx
    make_current(ctx)
    view = record_view(scene, width, height)
    program = renderer.programs.get("standin.frag", {standin.define: 1}, dict(standin.files))
    set_uniforms(program, scene_uniforms(scene, method, width, height))
    right, up, forward = view.basis
    set_uniforms(program, {"u_viewport_origin": (0.0, 0.0), "u_record_right": right, "u_record_up": up,
                           "u_record_forward": forward, "u_record_half_extent": view.half_extent,
                           "u_segment_tolerance": SEGMENT_TOLERANCE * scene.atmosphere.radius})
    textures = []
    for unit, name in enumerate(RECORDS, start=FIRST_UNIT):
        data = np.ascontiguousarray(records[name], dtype=np.float32)
        texture = ctx.texture((data.shape[1], data.shape[0]), 4, data.tobytes(), dtype="f4")
        texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
        texture.use(unit)
        textures.append(texture)
        set_uniforms(program, {f"u_record_{name}": unit})
    color = ctx.texture((width, height), 4, dtype="f4")
    framebuffer = ctx.framebuffer(color_attachments=[color])
    framebuffer.use()
    vao = ctx.vertex_array(program, [])
    vao.render(moderngl.TRIANGLES, vertices=3)
    hdr = np.frombuffer(color.read(), dtype=np.float32).reshape(height, width, 4)[::-1, :, :3]
    for thing in (vao, framebuffer, color, *textures):
        thing.release()
    return np.ascontiguousarray(hdr)

