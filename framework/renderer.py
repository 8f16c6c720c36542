"""Rendering a scene with one method: the HDR image as float32 and the GPU time it took."""
from __future__ import annotations

import math
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import moderngl
import numpy as np

from .gl_context import make_current
from .layout import SOLUTIONS_DIR
from .lut import OpticalDepthTables
from .methods import method_info, scale_height_problem
from .precomputed import ScatteringTables
from .programs import ProgramCache, source_roots
from .scene import Method, Scene, SceneError, offered_problem
from .shader_source import ShaderLoader
from .skyview import SkyView
from .uniforms import scene_uniforms, set_uniforms

TABLE_UNIT = 0
READ_BYTES = 16 * 2 ** 20       # framebuffer read-back strip size
# Mesa's llvmpipe stops a shader invocation's loops after LLVMPIPE_LOOP_LIMIT loop passes,
# counted as it counts them (measured on Mesa 22.3, pinned by tests/test_loop_limit.py). An
# invocation is a block of pixels, the lanes of one SIMD call (4 x 2 pixels at 128 and 256
# bits, at multiples of 4 in x and 2 in y of the framebuffer, whatever the viewport), with
# one count shared by every loop of the program, nested or in sequence. A loop takes as many
# passes as its lanes' most iterations, plus one (the last one fails the loop's test for every
# lane); a loop no lane enters, or one behind a branch no lane takes, 1 pass; a loop holding
# loops runs each of them once more, masked, in its exit pass. Once the count reaches the
# limit, each loop stops at the end of the pass it is in: later iterations and the following
# loops' second and further passes are skipped, silently (a GPU has no such limit).
LLVMPIPE_LOOP_LIMIT = 65535
# The sphere whose picture atmosphere_outline holds is the atmosphere's, grown by this
# fraction of its radius, and the outline by this many pixels: float32 rays that graze the
# top of the air must stay inside (tests/test_air_rectangle.py: images bit-identical).
RECTANGLE_RADIUS_MARGIN = 1e-3
RECTANGLE_PIXEL_MARGIN = 2
# For a camera at the top of the atmosphere, the rays shaded point at most this far (radians)
# above its horizontal: float32 may put a camera at |eye| = Ro a rounding inside the air, where
# a ray 1e-2 up crosses 1e-4 world units of it (an in-scattering of 6e-5, a fiftieth of an
# 8-bit level; tests/test_air_rectangle.py: images bit-identical on top_of_atmosphere).
HORIZON_MARGIN = 1e-2
SILHOUETTE_POINTS = 256


def loop_iterations(method: Method) -> int:
    """Loop iterations per pixel: N (2M + 1) with nested sums (the slow integrals), else N."""
    return method_info(method.name).loop_iterations(method.view_samples, method.light_samples)


def llvmpipe_loop_passes(method: Method) -> int:
    """llvmpipe's count of loop passes a block of pixels needs for its last loop iteration to run.

    The count is the block's (renderer note above), the most of its lanes'. Every method's
    loops run N and M samples, uniforms (a literal count would let the compiler unroll a short
    loop), so every lane runs the same iterations and the count is the one a single pixel
    needs: a bound, reached wherever one lane of the block takes every branch (a block whose
    lanes all skip a view sample, the sun blocked, pays less).
    The nested sums (slow, slow_split) run N outer passes, each with two inner loops of M
    iterations (towards the sun, back to the camera: M + 1 passes each), the outer exit with
    one masked pass of each inner loop (3), then the view transmittance's loop (M + 1) and the
    sunlight at the ground's (its M iterations: the last loop's final test is not needed):
    N (2M + 3) + 3 + (M + 1) + M = (N + 1)(2M + 3) + 1.
    The other methods' one loop of N samples needs N passes (a loop of at most one iteration
    beside it in some: a few more). The window's land texture (TERRAIN_DETAIL, never in these
    programs) adds a loop of up to 14 passes after the ground's sunlight."""
    n, m = method.view_samples, method.light_samples
    if method_info(method.name).light_samples:
        return (n + 1) * (2 * m + 3) + 1
    return n


def loop_limit_warning(ctx: moderngl.Context, method: Method) -> str | None:
    """A warning where this driver would cut the method's loops short, else None."""
    passes = llvmpipe_loop_passes(method)
    if "llvmpipe" in ctx.info["GL_RENDERER"] and passes > LLVMPIPE_LOOP_LIMIT:
        return (f"warning: {method.label} needs {passes} loop passes per block of pixels as llvmpipe "
                f"counts them (each loop's iterations and one more for its exit, all loops together, "
                f"shared by the pixels of one SIMD call); llvmpipe stops at {LLVMPIPE_LOOP_LIMIT}, "
                f"so the result is cut short")
    return None


@dataclass(frozen=True)
class Frame:
    hdr: np.ndarray        # (H, W, 3) float32 radiance, row 0 at the top of the image
    gpu_ms: float          # GPU time of the scene pass, from a timer query


def solutions_skyview(source: Path | None, release: bool) -> bool:
    """Whether the skyview.glsl these sources draw with (programs.source_roots) is the
    solution's: none of the source's own where solutions/ is there."""
    if release:
        return False
    return source is None or Path(source).resolve() == SOLUTIONS_DIR or not (Path(source) / "skyview.glsl").exists()


class Renderer:
    """Renders scenes from one set of GLSL sources (a submission, `assignments/`, or None for
    the reference solutions)."""

    def __init__(self, ctx: moderngl.Context, source: Path | None = None,
                 views: dict[str, frozenset[str]] | None = None, release: bool = False):
        """`views`: the files whose interface only is included (shader_source.ShaderLoader).
        `release`: whether the caller's course is a student release (Course.release), where
        the student's own assignments/ stand in for the solutions (programs.source_roots);
        the default is the staff's repository, for the staff's tools."""
        self.ctx = ctx
        self.release = release
        self.programs = ProgramCache(ctx, ShaderLoader(source_roots(source, release), views))
        self.tables = OpticalDepthTables(ctx, self.programs)
        # The passes some methods run before the scene pass (their own tables), by method name.
        self.pre_passes = {"precomputed": ScatteringTables(ctx, self.programs, TABLE_UNIT),
                           "skyview": SkyView(ctx, self.programs, TABLE_UNIT)}
        # Bonus C's table is cut to the texels the solution's mapping reads only for the
        # solution's own file: another (a student's) may read elsewhere.
        self.pre_passes["skyview"].solutions_bonus_mapping = solutions_skyview(source, release)
        self._targets: dict[tuple[int, int], moderngl.Framebuffer] = {}
        self._query = ctx.query(time=True)

    def _target(self, width: int, height: int) -> moderngl.Framebuffer:
        if (width, height) not in self._targets:
            color = self.ctx.texture((width, height), 4, dtype="f4")
            self._targets[(width, height)] = self.ctx.framebuffer(color_attachments=[color])
        return self._targets[(width, height)]

    def draw(self, scene: Scene, method: Method, framebuffer: moderngl.Framebuffer,
             table: moderngl.Texture | None = None, uniforms: dict[str, object] | None = None) -> float:
        """Draw the scene into `framebuffer`'s viewport (which may start anywhere in it, as the
        demo's split view does); return the GPU time in ms. `uniforms`: values set after the
        scene's (a scene test's coefficients of scale(), grading/scene_draws.py).
        An optical-depth table is built, once per atmosphere, only for a method that reads one.
        A scene outside the method's range of scale heights (methods.py) is refused, and so is
        a staff-only method in a student release."""
        problem = (offered_problem(method.name, self.release)
                   or scale_height_problem(method.name, scene.atmosphere.scale_height))
        if problem:
            raise SceneError(problem)
        make_current(self.ctx)
        x, y, width, height = framebuffer.viewport
        program = self.programs.scene_program(scene, method, width / height)
        set_uniforms(program, scene_uniforms(scene, method, width, height))
        set_uniforms(program, {"u_viewport_origin": (float(x), float(y)), **(uniforms or {})})
        self.bind_table(program, scene, method, table)
        region = air_region(scene, framebuffer)
        framebuffer.use()
        vao = self.ctx.vertex_array(program, [])
        with self._query, drawing_within(framebuffer, region):
            draw_shaded(vao, framebuffer, region)
        vao.release()
        elapsed = self._query.elapsed
        if elapsed >= 2 ** 31:
            # moderngl reads the query as 32 bits; llvmpipe answers a program's very first
            # draw with a wrapped value (2^32 - 1 ns): no time is known for that frame.
            return float("nan")
        return elapsed / 1e6

    def bind_table(self, program: moderngl.Program, scene: Scene, method: Method,
                   table: moderngl.Texture | None = None) -> None:
        """Bind the method's optical-depth table (built on first use; `table` instead where given,
        as a scene test's), if it reads one, then run its pre-pass, if it has one (which may draw
        into a framebuffer of its own)."""
        builder = method_info(method.name).table_builder
        if builder is not None:
            table = table if table is not None else self.tables.get(scene, method.table_size, builder)
            table.use(TABLE_UNIT)
            set_uniforms(program, {"u_optical_depth_table": TABLE_UNIT})
        pre_pass = self.pre_passes.get(method.name)
        if pre_pass is not None:
            pre_pass.bind(program, scene, method)

    def repeat_frame_passes(self, method: Method) -> bool:
        """Run again the pass a method makes every frame (the sky-view table), after
        bind_table, for a frame timer that binds outside its clock; True if one drew (into
        its own framebuffer: the caller binds its framebuffer again)."""
        return method.name == "skyview" and self.pre_passes["skyview"].redraw()

    def render(self, scene: Scene, method: Method, width: int, height: int,
               table: moderngl.Texture | None = None, uniforms: dict[str, object] | None = None) -> Frame:
        make_current(self.ctx)
        framebuffer = self._target(width, height)
        gpu_ms = self.draw(scene, method, framebuffer, table, uniforms)
        return Frame(read_radiance(framebuffer, width, height), gpu_ms)


def atmosphere_outline(scene: Scene, width: int, height: int) -> np.ndarray | None:
    """For a camera at or above the top of the atmosphere: a convex polygon ((n, 2) pixel
    coordinates from the viewport's bottom-left corner, counter-clockwise) holding every pixel
    whose primary ray (reference.primary_ray, as the GLSL camera makes it) can meet the
    atmosphere; None where any pixel may (a camera in the air). The atmosphere's silhouette is
    a cone of half-angle asin(Ro / |eye|) around the direction to the planet's centre, whose
    picture is convex: the polygon through SILHOUETTE_POINTS points around it, each edge moved
    out by RECTANGLE_PIXEL_MARGIN, holds it. Where the cone reaches behind the camera's plane
    (a camera close to the top, or at it), the rays that meet the air all point below the
    local horizontal, and the polygon holds those (below_the_horizontal)."""
    eye = np.asarray(scene.camera.position, dtype=np.float64)
    distance = float(np.linalg.norm(eye))
    if distance < scene.atmosphere.radius:
        return None
    forward = np.asarray(scene.camera.forward, dtype=np.float64)
    right = np.cross(forward, np.asarray(scene.camera.up, dtype=np.float64))
    right /= np.linalg.norm(right)
    true_up = np.cross(right, forward)
    tan_half = np.tan(np.radians(scene.camera.fov_y) / 2.0)
    aspect = width / height
    radius = scene.atmosphere.radius * (1.0 + RECTANGLE_RADIUS_MARGIN)
    if distance <= radius:
        return below_the_horizontal(eye / distance, forward, right, true_up, tan_half, aspect, width, height)
    centre = -eye / distance
    side = np.cross(centre, right if abs(float(centre @ right)) < 0.9 else true_up)
    side /= np.linalg.norm(side)
    other = np.cross(centre, side)
    sin_half = radius / distance
    phi = np.linspace(0.0, 2.0 * np.pi, SILHOUETTE_POINTS, endpoint=False)[:, None]
    rim = np.sqrt(1.0 - sin_half ** 2) * centre + sin_half * (np.cos(phi) * side + np.sin(phi) * other)
    depth = rim @ forward
    if depth.min() <= 1e-3:
        return below_the_horizontal(eye / distance, forward, right, true_up, tan_half, aspect, width, height)
    px = ((rim @ right) / depth / (aspect * tan_half) + 1.0) * width / 2.0
    py = ((rim @ true_up) / depth / tan_half + 1.0) * height / 2.0
    # The polygon through the points lies inside the convex picture; its edges' sag is below
    # a pixel at these counts, and the margin covers it.
    return _grown(np.c_[px, py], RECTANGLE_PIXEL_MARGIN)


def _grown(polygon: np.ndarray, margin: float) -> np.ndarray:
    """The convex polygon with every edge moved out by `margin` (its vertices where the moved
    edges meet), counter-clockwise whichever way it came."""
    points = np.asarray(polygon, dtype=np.float64)
    if len(points) < 3:
        return points
    area = np.sum(points[:, 0] * np.roll(points[:, 1], -1) - np.roll(points[:, 0], -1) * points[:, 1])
    if area < 0.0:
        points = points[::-1]
    edges = np.roll(points, -1, axis=0) - points
    lengths = np.linalg.norm(edges, axis=1)
    points, edges, lengths = points[lengths > 0], edges[lengths > 0], lengths[lengths > 0]
    normals = np.c_[edges[:, 1], -edges[:, 0]] / lengths[:, None]     # outward, counter-clockwise
    before = np.roll(normals, 1, axis=0)                                # the edge ending at each vertex
    bisector = normals + before
    scale = margin / np.maximum(np.sum(bisector * normals, axis=1), 1e-6)
    return points + bisector * scale[:, None]


def _pixel_box(points: np.ndarray, width: int, height: int) -> tuple[int, int, int, int]:
    """The pixels' (x, y, w, h) bounding the points (pixel units), inside the image."""
    x0 = int(np.clip(np.floor(points[:, 0].min()), 0, width))
    x1 = int(np.clip(np.ceil(points[:, 0].max()), 0, width))
    y0 = int(np.clip(np.floor(points[:, 1].min()), 0, height))
    y1 = int(np.clip(np.ceil(points[:, 1].max()), 0, height))
    return x0, y0, x1 - x0, y1 - y0


def below_the_horizontal(up: np.ndarray, forward: np.ndarray, right: np.ndarray, true_up: np.ndarray,
                         tan_half: float, aspect: float, width: int, height: int) -> np.ndarray:
    """The polygon holding every pixel whose ray points less than HORIZON_MARGIN radians above
    the horizontal plane of a camera whose vertical is `up` (a ray from on or above the top that
    points higher never enters the air). A ray is w = forward + x aspect tan_half right +
    y tan_half true_up over the image's x, y in [-1, 1], and dir . up < sin(margin) wherever
    w . up < sin(margin) |w|; |w| is at most its value at the corners, so the half-plane
    w . up < sin(margin) max|w|, linear in (x, y), holds those rays: the image's square
    clipped by it, grown by RECTANGLE_PIXEL_MARGIN pixels. Empty: no pixel (no vertex)."""
    a, b = aspect * tan_half, tan_half
    along = (float(forward @ up), a * float(right @ up), b * float(true_up @ up))
    limit = math.sin(HORIZON_MARGIN) * math.sqrt(1.0 + a * a + b * b)

    def beyond(corner):                 # > 0 where the corner's ray points higher than allowed
        return along[0] + along[1] * corner[0] + along[2] * corner[1] - limit

    square = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
    kept = []
    for p, q in zip(square, square[1:] + square[:1]):
        fp, fq = beyond(p), beyond(q)
        if fp <= 0.0:
            kept.append(p)
        if (fp < 0.0 < fq) or (fq < 0.0 < fp):
            s = fp / (fp - fq)
            kept.append((p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])))
    if len(kept) < 3:
        return np.zeros((0, 2))
    ndc = np.asarray(kept)
    pixels = np.c_[(ndc[:, 0] + 1.0) * width / 2.0, (ndc[:, 1] + 1.0) * height / 2.0]
    return _grown(pixels, RECTANGLE_PIXEL_MARGIN)


def atmosphere_rectangle(scene: Scene, width: int, height: int) -> tuple[int, int, int, int] | None:
    """The pixels (x, y, w, h from the bottom-left) bounding atmosphere_outline; None where it
    is None, of no size where the outline is empty."""
    outline = atmosphere_outline(scene, width, height)
    if outline is None:
        return None
    return _pixel_box(outline, width, height) if len(outline) else (0, 0, 0, 0)


def _intersection(a: tuple[int, int, int, int], b: tuple[int, int, int, int]) -> tuple[int, int, int, int]:
    """The overlap of two (x, y, w, h) boxes (of zero size where they do not overlap)."""
    x0, y0 = max(a[0], b[0]), max(a[1], b[1])
    x1, y1 = min(a[0] + a[2], b[0] + b[2]), min(a[1] + a[3], b[1] + b[3])
    return x0, y0, max(x1 - x0, 0), max(y1 - y0, 0)


@dataclass(frozen=True)
class AirRegion:
    """Where a frame of a camera in space is shaded in a framebuffer (air_region): the box
    that bounds it, and the bands of BAND_ROWS rows, each the box of the outline's part in
    those rows, that the frame's triangle is drawn in, one draw with its scissor each (a fan
    through the outline measured twice as slow on llvmpipe: its long thin triangles shade the
    blocks along every shared edge once for each side)."""
    box: tuple[int, int, int, int]
    bands: tuple[tuple[int, int, int, int], ...]


BAND_ROWS = 16


def outline_bands(outline: np.ndarray, width: int, height: int,
                  rows: int = BAND_ROWS) -> list[tuple[int, int, int, int]]:
    """The (x, y, w, h) pixel boxes, `rows` rows high from the image's bottom, each bounding
    the convex outline's part in those rows (bands it does not reach left out)."""
    p, q = outline, np.roll(outline, -1, axis=0)
    low = np.arange(0, height, rows, dtype=np.float64)[:, None]          # (bands, 1)
    high = np.minimum(low + rows, height)
    dy = q[:, 1] - p[:, 1]
    flat = np.abs(dy) < 1e-12
    safe = np.where(flat, 1.0, dy)
    t_low, t_high = (low - p[:, 1]) / safe, (high - p[:, 1]) / safe
    start = np.where(flat, 0.0, np.maximum(np.minimum(t_low, t_high), 0.0))
    stop = np.where(flat, 1.0, np.minimum(np.maximum(t_low, t_high), 1.0))
    inside = np.where(flat, (p[:, 1] >= low) & (p[:, 1] <= high), start <= stop)
    x_start = p[:, 0] + start * (q[:, 0] - p[:, 0])
    x_stop = p[:, 0] + stop * (q[:, 0] - p[:, 0])
    x_min = np.where(inside, np.minimum(x_start, x_stop), np.inf).min(axis=1)
    x_max = np.where(inside, np.maximum(x_start, x_stop), -np.inf).max(axis=1)
    bands = []
    for y0, y1, a, b in zip(low[:, 0], high[:, 0], x_min, x_max):
        if a > b:
            continue
        x0, x1 = int(np.clip(np.floor(a), 0, width)), int(np.clip(np.ceil(b), 0, width))
        if x1 > x0:
            bands.append((x0, int(y0), x1 - x0, int(y1 - y0)))
    return bands


def air_region(scene: Scene, framebuffer: moderngl.Framebuffer) -> AirRegion | None:
    """The region a frame of `scene` shades in `framebuffer`: the bands holding the air's
    picture (atmosphere_outline) in the framebuffer's viewport, within the scissor box the
    caller set (the demo's split view draws each side in its own); None where every pixel of
    the viewport may meet the air. Pixels whose rays miss the air are black: cleared, not
    shaded (llvmpipe would pay the straight-line code of every branch for each of them)."""
    x, y, width, height = framebuffer.viewport
    outline = atmosphere_outline(scene, width, height)
    if outline is None:
        return None
    caller = framebuffer.scissor
    if len(outline) < 3:
        return AirRegion((x, y, 0, 0), ())
    box = _pixel_box(outline, width, height)
    bands = (_intersection((x + b[0], y + b[1], b[2], b[3]), caller) for b in outline_bands(outline, width, height))
    return AirRegion(_intersection((x + box[0], y + box[1], box[2], box[3]), caller),
                     tuple(b for b in bands if b[2] and b[3]))


@contextmanager
def drawing_within(framebuffer: moderngl.Framebuffer, region: AirRegion | None):
    """Draws inside the block land in the region's box only (air_region), the rest of the
    framebuffer's viewport within the scissor it had cleared to black first; that scissor is
    set again after. With no region, nothing changes. Renderer.draw, the frame timer and the
    frame profile draw through it and draw_shaded, so that a timed frame is the frame the
    renderer draws."""
    if region is None:
        yield
        return
    before = framebuffer.scissor
    framebuffer.clear(0.0, 0.0, 0.0, 1.0, viewport=_intersection(framebuffer.viewport, before))
    framebuffer.scissor = region.box
    try:
        yield
    finally:
        framebuffer.scissor = before


def draw_shaded(vao: moderngl.VertexArray, framebuffer: moderngl.Framebuffer, region: AirRegion | None) -> None:
    """The frame's draws, inside drawing_within: the triangle over the viewport, once in
    each of the region's bands (its scissor), or once where there is no region."""
    if region is None:
        vao.render(moderngl.TRIANGLES, vertices=3)
        return
    for band in region.bands:
        framebuffer.scissor = band
        vao.render(moderngl.TRIANGLES, vertices=3)


def read_radiance(framebuffer: moderngl.Framebuffer, width: int, height: int) -> np.ndarray:
    """The framebuffer's RGB as float32 (height, width, 3), row 0 at the top. Read in strips
    of READ_BYTES straight into the result, so a large image costs its own size and no more."""
    hdr = np.empty((height, width, 3), dtype=np.float32)
    rows = max(1, READ_BYTES // (width * hdr.itemsize * 3))
    for y in range(0, height, rows):          # y: OpenGL's row, counted from the bottom
        n = min(rows, height - y)
        strip = framebuffer.read(viewport=(0, y, width, n), components=3, dtype="f4")
        hdr[height - y - n:height - y] = np.frombuffer(strip, dtype=np.float32).reshape(n, width, 3)[::-1]
    return hdr
