"""llvmpipe's loop limit, found by measurement and pinned here: one count per shader invocation,
shared by all its loops; a loop of n iterations takes n + 1 passes (its last pass fails the
test), one behind a branch no pixel takes 1; once the count reaches 65535 every loop stops.
An invocation is a block of pixels run as the lanes of one SIMD call (4 x 2 pixels at 128 and
256 bits, aligned to multiples of 4 in x and 2 in y of the framebuffer): a loop's passes are
the most any lane needs, and a loop that holds loops runs each of them once more, masked, in
its exit pass.
Small programs count their iterations into the output at and just past the limit; the slow
integral's warning (framework/renderer.py) uses the same count."""
import moderngl
import numpy as np
import pytest

from framework.grading.kinds.probe import COUNT_SPARE_PASSES, SPARE_PASSES
from framework.layout import SHADER_DIR
from framework.probe import Prober
from framework.programs import ProgramCache, source_roots
from framework.renderer import LLVMPIPE_LOOP_LIMIT, llvmpipe_loop_passes, loop_limit_warning
from framework.scene import Method, preset
from framework.shader_source import ShaderLoader
from framework.uniforms import scene_uniforms

VERTEX = """#version 330
void main() { gl_Position = vec4(vec2(gl_VertexID & 1, gl_VertexID >> 1) * 4.0 - 1.0, 0.0, 1.0); }"""


@pytest.fixture
def counts(ctx):
    """counts(body, n1, n2) -> (inner, outer): the two counters a loop program wrote, the
    loop counts given as uniforms so that the compiler cannot unroll or fold them."""
    if "llvmpipe" not in ctx.info["GL_RENDERER"]:
        pytest.skip("the limit is llvmpipe's")
    framebuffer = ctx.framebuffer(color_attachments=[ctx.texture((1, 1), 4, dtype="f4")])

    def run(body: str, n1: int, n2: int) -> tuple[int, int]:
        program = ctx.program(vertex_shader=VERTEX, fragment_shader=(
            "#version 330\nuniform int n1;\nuniform int n2;\nout vec4 color;\nvoid main() {\n"
            "float inner = 0.0; float outer = 0.0;\n" + body + "\ncolor = vec4(inner, outer, 0.0, 1.0);\n}"))
        for name, value in (("n1", n1), ("n2", n2)):
            if name in program:
                program[name].value = value
        framebuffer.use()
        vao = ctx.vertex_array(program, [])
        vao.render(moderngl.TRIANGLES, vertices=3)
        inner, outer = np.frombuffer(framebuffer.read(components=4, dtype="f4"), np.float32)[:2]
        vao.release()
        program.release()
        return int(inner), int(outer)
    yield run
    framebuffer.release()


ONE = "for (int i = 0; i < n1; ++i) inner += 1.0;"
NESTED = "for (int i = 0; i < n1; ++i) { outer += 1.0; for (int j = 0; j < n2; ++j) inner += 1.0; }"
SEQUENCE = "for (int i = 0; i < n1; ++i) outer += 1.0; for (int j = 0; j < n2; ++j) inner += 1.0;"
BEHIND_A_BRANCH = ("for (int i = 0; i < n1; ++i) { outer += 1.0;"
                   " if (gl_FragCoord.x < 0.0) { for (int j = 0; j < n2; ++j) inner += 1.0; } }")


def test_the_limit_is_65535_passes():
    assert LLVMPIPE_LOOP_LIMIT == 65535


def test_one_loop_runs_65535_iterations(counts):
    assert counts(ONE, 65535, 0) == (65535, 0)
    assert counts(ONE, 65536, 0) == (65535, 0)


def test_loops_in_sequence_share_the_count_and_each_exit_takes_a_pass(counts):
    # 40000 iterations and their exit: 40001 passes; 25534 more reach 65535 exactly.
    assert counts(SEQUENCE, 40000, 25534) == (25534, 40000)
    assert counts(SEQUENCE, 40000, 25535) == (25534, 40000)


def test_nested_loops_count_the_inner_exits(counts):
    # Each outer iteration: 255 inner iterations, the inner exit, the outer pass: 257;
    # 254 of them and 256 passes of the last one reach 65534, within the limit.
    assert counts(NESTED, 255, 255) == (255 * 255, 255)
    # 256 inner iterations: 254 outer iterations of 258 passes leave 3 for the 255th.
    assert counts(NESTED, 255, 256) == (254 * 256 + 3, 255)
    # 180 x 180 is 32,400 iterations by the product, far within the limit.
    assert counts(NESTED, 180, 180) == (180 * 180, 180)


def test_a_loop_behind_a_branch_no_pixel_takes_costs_one_pass(counts):
    # Two passes per outer iteration: 32768 of them run, the 32769th is cut.
    assert counts(BEHIND_A_BRANCH, 32768, 5) == (0, 32768)
    assert counts(BEHIND_A_BRANCH, 32769, 5) == (0, 32768)
    # A loop of no iterations the same: its one pass fails the test.
    assert counts(NESTED, 32769, 0) == (0, 32768)


def test_the_nested_sums_count():
    # N outer passes with two inner loops of M + 1 each, the outer exit with its two inner
    # loops' masked passes (3), the transmittance's M + 1, the ground's sunlight M:
    # N (2M + 3) + 3 + (M + 1) + M.
    for n, m in ((180, 180), (255, 127), (1000, 32), (16, 16)):
        expected = n * (2 * m + 3) + 3 + (m + 1) + m
        assert llvmpipe_loop_passes(Method("slow", n, m)) == expected
        assert llvmpipe_loop_passes(Method("slow_split", n, m)) == expected
    assert llvmpipe_loop_passes(Method("lut", 4096)) == 4096


@pytest.mark.parametrize("name", ["slow", "slow_split"])
@pytest.mark.parametrize("view, light", [(180, 179), (1000, 31), (255, 126)])
def test_the_warning_is_given_where_the_picture_is_cut(solution_renderer, ctx, name, view, light):
    """At the largest M within the count one more light sample changes the picture by a
    rounding (under 1e-4 of the brightest pixel); at the next, past the limit, the ground's
    sunlight is cut (measured: 6-24% of the brightest pixel) and the warning says so. The framework's former count, N (2M + 1),
    had put all three within the limit."""
    if "llvmpipe" not in ctx.info["GL_RENDERER"]:
        pytest.skip("the limit is llvmpipe's")
    scene = preset("noon_horizon")
    images = [solution_renderer.render(scene, Method(name, view, m), 16, 12).hdr.astype(np.float64)
              for m in (light - 1, light, light + 1)]
    scale = images[0].max()
    assert np.abs(images[1] - images[0]).max() < 1e-4 * scale
    assert np.abs(images[2] - images[1]).max() > 1e-2 * scale
    assert loop_limit_warning(ctx, Method(name, view, light)) is None
    warning = loop_limit_warning(ctx, Method(name, view, light + 1))
    assert warning is not None and "cut short" in warning
    assert view * (2 * (light + 1) + 1) <= LLVMPIPE_LOOP_LIMIT


@pytest.fixture
def lanes(ctx):
    """lanes(body, per_pixel, viewport, **uniforms) -> (H, W, 3) int counters a, b, c a loop
    program wrote at every pixel of a target the size of per_pixel ((H, W), row 0 at the bottom,
    as gl_FragCoord counts), drawn into `viewport` (x, y, width, height; None: all of it),
    whose value at a pixel the body reads as m, beside `functions`."""
    if "llvmpipe" not in ctx.info["GL_RENDERER"]:
        pytest.skip("the limit is llvmpipe's")
    if not any(f" {bits} bits)" in ctx.info["GL_RENDERER"] for bits in (128, 256)):
        pytest.skip("the block of pixels was measured with llvmpipe's 128- and 256-bit vectors")
    released = []

    def run(body: str, per_pixel: np.ndarray, viewport=None, functions: str = "", **uniforms: int) -> np.ndarray:
        height, width = per_pixel.shape
        counts = ctx.texture((width, height), 1, data=per_pixel.astype(np.float32).tobytes(), dtype="f4")
        framebuffer = ctx.framebuffer(color_attachments=[ctx.texture((width, height), 4, dtype="f4")])
        program = ctx.program(vertex_shader=VERTEX, fragment_shader=(
            "#version 330\nuniform sampler2D counts;\n" + "".join(f"uniform int {name};\n" for name in uniforms)
            + functions + "out vec4 color;\nvoid main() {\n"
            "int m = int(texelFetch(counts, ivec2(gl_FragCoord.xy), 0).r);\n"
            "float a = 0.0; float b = 0.0; float c = 0.0;\n" + body + "\ncolor = vec4(a, b, c, 1.0);\n}"))
        counts.use(0)
        for name, value in (("counts", 0), *uniforms.items()):
            if name in program:            # a sampler or count the body does not read is dropped
                program[name].value = value
        framebuffer.use()
        framebuffer.clear()
        framebuffer.viewport = viewport or (0, 0, width, height)
        vao = ctx.vertex_array(program, [])
        vao.render(moderngl.TRIANGLES, vertices=3)
        framebuffer.viewport = (0, 0, width, height)
        out = np.frombuffer(framebuffer.read(components=4, dtype="f4"), np.float32).reshape(height, width, 4)
        released.extend((vao, program, framebuffer, counts))
        return out[..., :3].astype(int)
    yield run
    for resource in released:
        resource.release()


PER_PIXEL_THEN_UNIFORM = "for (int i = 0; i < m; ++i) a += 1.0; for (int j = 0; j < n; ++j) c += 1.0;"
# The slow integral's loops (solutions/scattering_slow.glsl, render.frag): N view samples, each
# with two loops of M (towards the sun, back to the camera; skipped where the sun is blocked),
# the view transmittance's M, the ground's sunlight M; then a loop that counts what is left.
NESTED_SUMS = ("for (int i = 0; i < n; ++i) { a += 1.0; if (a < 0.0) continue;"
               " for (int j = 0; j < l; ++j) b += 1.0; for (int j = 0; j < l; ++j) b += 1.0; }"
               " for (int j = 0; j < l; ++j) b += 1.0; for (int j = 0; j < l; ++j) b += 1.0;"
               " for (int k = 0; k < rest; ++k) c += 1.0;")


def block_expected(per_pixel: np.ndarray, second: int) -> np.ndarray:
    """The second loop's count at every pixel by the rule: the first loop takes the most
    iterations of the 4 x 2 block's lanes, plus one, of the block's 65535 passes."""
    expected = np.empty_like(per_pixel)
    for y in range(0, per_pixel.shape[0], 2):
        for x in range(0, per_pixel.shape[1], 4):
            first = int(per_pixel[y:y + 2, x:x + 4].max()) + 1
            expected[y:y + 2, x:x + 4] = min(second, 65535 - first)
    return expected


@pytest.mark.parametrize("size, pixels", [
    ((8, 16), [(0, 0), (3, 5), (6, 13), (1, 7)]),
    ((64, 64), [(45, 37), (62, 1), (0, 63), (31, 32)]),
])
def test_a_count_is_shared_by_a_block_of_4_by_2_pixels(lanes, size, pixels):
    # 65034 iterations in one pixel (row, column) leave 500 passes to the second loop of
    # 1000 in the 8 pixels of its block, at columns 4k..4k+3 and rows 2j, 2j+1; the rest run 1000.
    per_pixel = np.zeros(size, int)
    for row, column in pixels:
        per_pixel[row, column] = 65034
    second = lanes(PER_PIXEL_THEN_UNIFORM, per_pixel, n=1000)[..., 2]
    assert (second == 500).sum() == 8 * len(pixels)
    np.testing.assert_array_equal(second, block_expected(per_pixel, 1000))


def test_the_blocks_are_the_framebuffers_whatever_the_viewport(lanes):
    # Drawn into columns 3..13 and rows 1..6: the pixel at row 3, column 6 still shares its
    # count with columns 4..7 of rows 2 and 3, not with the viewport's 3..6 of rows 1 and 2.
    per_pixel = np.zeros((8, 16), int)
    per_pixel[3, 6] = 65034
    second = lanes(PER_PIXEL_THEN_UNIFORM, per_pixel, (3, 1, 11, 6), n=1000)[..., 2]
    np.testing.assert_array_equal(second[1:7, 3:14], block_expected(per_pixel, 1000)[1:7, 3:14])
    assert (second[2:4, 4:8] == 500).all() and (second[1, 3:14] == 1000).all()
    assert (second[0] == 0).all() and (second[:, :3] == 0).all()        # outside: not drawn


def test_a_loop_takes_the_most_iterations_of_its_lanes_not_their_sum(lanes):
    per_pixel = np.zeros((8, 16), int)
    per_pixel[0, 4], per_pixel[1, 7] = 20000, 40000        # one block: 40001 passes
    per_pixel[2, 8], per_pixel[3, 9] = 30000, 30000        # another: 30001, not 60002
    per_pixel[6, 0] = 64000                                 # a third: 1534 left
    out = lanes(PER_PIXEL_THEN_UNIFORM, per_pixel, n=40000)
    np.testing.assert_array_equal(out[..., 0], per_pixel)  # every lane ran its own iterations
    second = out[..., 2]
    assert (second[0:2, 4:8] == 65535 - 40001).all()
    assert (second[2:4, 8:12] == 65535 - 30001).all()
    assert (second[6:8, 0:4] == 65535 - 64001).all()
    np.testing.assert_array_equal(second, block_expected(per_pixel, 40000))


def test_an_inner_loop_takes_the_most_of_its_lanes_at_every_outer_pass(lanes):
    # 300 outer passes, each with an inner loop of at most 200 in the block (201 passes) and
    # the outer pass: 300 x 202; the outer exit and its inner loop's masked pass: 2 more.
    per_pixel = np.zeros((2, 8), int)
    per_pixel[0, 0], per_pixel[1, 3] = 100, 200
    body = ("for (int i = 0; i < n; ++i) { a += 1.0; for (int j = 0; j < m; ++j) b += 1.0; }"
            " for (int k = 0; k < rest; ++k) c += 1.0;")
    out = lanes(body, per_pixel, n=300, rest=70000)
    assert out[0, 0, 1] == 300 * 100 and out[1, 3, 1] == 300 * 200
    assert (out[:, :4, 2] == 65535 - (300 * 202 + 2)).all()
    assert (out[:, 4:, 2] == 65535 - (300 * 2 + 2)).all()


@pytest.mark.parametrize("n, m", [(1, 1), (10, 5), (100, 100), (254, 126)])
def test_the_nested_sums_as_the_driver_counts_them(lanes, n, m):
    # The count renderer.llvmpipe_loop_passes gives for the slow integral is the passes before
    # the last loop's last iteration; the loop after it, one more, gets the rest of the 65535.
    # By hand: (N + 1)(2M + 3) + 2 passes before the counting loop.
    out = lanes(NESTED_SUMS, np.zeros((2, 4), int), n=n, l=m, rest=70000)
    assert (out[..., 1] == 2 * m * (n + 1)).all()
    assert (out[..., 2] == 65535 - ((n + 1) * (2 * m + 3) + 2)).all()
    assert (out[..., 2] == 65535 - (llvmpipe_loop_passes(Method("slow", n, m)) + 1)).all()


def test_the_windows_land_texture_takes_at_most_its_octaves_and_one_pass(lanes):
    """The window's land texture (TERRAIN_DETAIL, its programs only) keeps its loop of 13
    octaves, a loop the compiler does not unroll: up to 14 passes after the ground's sunlight,
    which renderer.llvmpipe_loop_passes does not count (`atmos render` never draws it)."""
    text = (SHADER_DIR / "terrain_albedo.glsl").read_text()
    detail = text[text.index("#ifdef TERRAIN_DETAIL"):text.index("#endif") + len("#endif")]
    assert "const int DETAIL_OCTAVES = 13;" in detail
    passes = []
    for spread in (1.0, 1e-3, 1e-6):     # how far apart the pixels' normals are: the octaves' footprint
        body = (f"a = terrain_detail(normalize(vec3(gl_FragCoord.xy * {spread:.0e}, 1.0)));"
                " for (int k = 0; k < rest; ++k) c += 1.0;")
        out = lanes(body, np.zeros((4, 8), int), functions="#define TERRAIN_DETAIL\n" + detail + "\n", rest=70000)
        passes.append(int(65535 - out[..., 2].min()))
    assert passes == sorted(passes) and passes[0] >= 1 and passes[-1] > 2 and passes[-1] <= 13 + 1, passes


@pytest.mark.parametrize("name, file", [("slow", "scattering_slow.glsl"), ("slow_split", "shadow_split.glsl")])
@pytest.mark.parametrize("n, m", [(180, 179), (1000, 31), (255, 126), (254, 127)])
def test_the_solutions_nested_sums_take_what_the_count_says(ctx, name, file, n, m):
    """The solutions' in_scattering_slow and in_scattering_slow_split themselves, N and M read from the probe's input as the
    renderer's uniforms are (literal counts let the compiler unroll a short inner loop): the
    grader's counting loop after it (kinds/probe.COUNT_SPARE_PASSES) gets 65535 less
    N (2M + 3) + 3 + (M + 1) passes, the renderer's count less the ground's sunlight (M)."""
    if "llvmpipe" not in ctx.info["GL_RENDERER"]:
        pytest.skip("the limit is llvmpipe's")
    prober = Prober(ctx, ProgramCache(ctx, ShaderLoader(source_roots())))
    body = (f"vec3 view_transmittance;\nresult.xyz = in_scattering_{name}(in0.xyz, in1.xyz, 0.0, in0.w, in1.xyz, "
            "int(in2.x), int(in2.y), view_transmittance) + view_transmittance;\n")
    rays = [np.array([[0.0, 10.001, 0.0, 0.2]]), np.array([[0.0, 1.0, 0.0, 0.0]]), np.array([[n, m, 0.0, 0.0]])]
    method = Method(name, n, m)
    result = prober.run([file], body + COUNT_SPARE_PASSES, rays,
                        uniforms=scene_uniforms(preset("noon_horizon"), method, 1, 1))[0]
    spare = 65535 - (n * (2 * m + 3) + 3 + (m + 1))
    assert 0 < spare < SPARE_PASSES and np.isfinite(result[:3]).all()
    assert int(result[3]) == spare == 65535 - (llvmpipe_loop_passes(method) - m)
