"""Scene values into a program's uniforms: one dictionary lookup a name, moderngl's own."""
import pytest

from framework.uniforms import set_uniforms

VERTEX = "#version 330 core\nvoid main() { gl_Position = vec4(0.0); }"
# u_dropped is declared and never read: the compiler drops it, and the program has no such member.
FRAGMENT = """#version 330 core
uniform vec3 u_colour;
uniform float u_gain;
uniform float u_dropped;
out vec4 o;
void main() { o = vec4(u_gain * u_colour, 1.0); }
"""


@pytest.fixture(scope="module")
def program(ctx):
    program = ctx.program(vertex_shader=VERTEX, fragment_shader=FRAGMENT)
    yield program
    program.release()


class MembersNotWalked:
    """A program whose members can be looked up by name but not walked."""

    def __init__(self, program):
        self.get = program.get

    def __iter__(self):
        raise AssertionError("the program's members were walked")

    def __getitem__(self, name):
        raise AssertionError("the program was indexed after its lookup")


def test_moderngl_gives_the_default_for_a_name_the_program_does_not_hold(program):
    # set_uniforms relies on it: a dropped uniform and a name never declared read the same.
    assert program.get("u_dropped", None) is None
    assert program.get("u_never_declared", None) is None
    assert program.get("u_gain", None) is program["u_gain"]


def test_values_reach_the_uniforms_the_program_holds_and_skip_the_others(program):
    set_uniforms(program, {"u_colour": (0.25, 0.5, 2.0), "u_gain": 3.0, "u_dropped": 7.0, "u_never_declared": 1.0})
    assert program["u_colour"].value == pytest.approx((0.25, 0.5, 2.0))
    assert program["u_gain"].value == pytest.approx(3.0)


def test_a_name_is_looked_up_once_without_walking_the_members(program):
    set_uniforms(MembersNotWalked(program), {"u_gain": 5.0, "u_dropped": 1.0})
    assert program["u_gain"].value == pytest.approx(5.0)


def test_a_value_of_the_wrong_shape_fails_as_moderngl_fails_it(program):
    with pytest.raises(Exception) as direct:
        program["u_colour"].value = 1.0
    with pytest.raises(direct.type):
        set_uniforms(program, {"u_colour": 1.0})
