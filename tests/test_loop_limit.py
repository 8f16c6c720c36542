"""llvmpipe's loop limit, found by measurement and pinned here: one count per shader invocation,
shared by all its loops; a loop of n iterations takes n + 1 passes (its last pass fails the
test), one behind a branch no pixel takes 1; once the count reaches 65535 every loop stops.
Small programs count their iterations into the output at and just past the limit; the slow
integral's warning (framework/renderer.py) uses the same count."""
import moderngl
import numpy as np
import pytest

from framework.renderer import LLVMPIPE_LOOP_LIMIT, llvmpipe_loop_passes, loop_limit_warning
from framework.scene import Method, preset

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
    # N outer passes with two inner loops of M + 1 each, the outer exit, the transmittance's
    # M + 1, the ground's sunlight M: N (2M + 3) + 1 + (M + 1) + M.
    for n, m in ((180, 180), (255, 127), (1000, 32), (16, 16)):
        expected = n * (2 * m + 3) + 1 + (m + 1) + m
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
