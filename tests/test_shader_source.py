"""The shader loader: includes inside the roots only, and errors mapped to file and line."""
import os

import moderngl
import pytest

from framework.glsl.declarations import declarations
from framework.layout import SHADER_DIR
from framework.programs import ProgramCache, source_roots
from framework.shader_program import ShaderCompileError, map_driver_log
from framework.shader_source import MAX_FILE_BYTES, ShaderLoader, ShaderSourceError, SourceRoot

MAIN = '#version 330 core\n#include "lib.glsl"\nout vec4 c;\nvoid main() { c = vec4(f()); }\n'


@pytest.fixture
def roots(tmp_path):
    student, fallback = tmp_path / "student", tmp_path / "fallback"
    student.mkdir()
    fallback.mkdir()
    (fallback / "lib.glsl").write_text("float f() { return 1.0; }\n")
    (student / "main.frag").write_text(MAIN)
    return ShaderLoader([SourceRoot.of(student), SourceRoot.of(fallback)]), student, fallback


def test_includes_resolve_in_root_order_and_map_lines(roots):
    loader, student, fallback = roots
    source = loader.load("main.frag")
    assert "float f() { return 1.0; }" in source.text
    assert source.origin(2).file == "fallback/lib.glsl" and source.origin(2).line == 1
    assert source.origin(4).file == "student/main.frag" and source.origin(4).line == 4
    (student / "lib.glsl").write_text("float f() { return 2.0; }\n")
    assert "return 2.0" in loader.load("main.frag").text      # the student's file shadows


def test_defines_follow_version_and_keep_the_mapping(roots):
    loader, _, _ = roots
    source = loader.load("main.frag", {"HAS_MIE": 1, "METHOD_LUT": 1})
    lines = source.text.splitlines()
    assert lines[0] == "#version 330 core" and lines[1] == "#define HAS_MIE 1"
    assert source.origin(5).file == "student/main.frag" and source.origin(5).line == 3


@pytest.mark.parametrize("name", ["/etc/passwd", "../fallback/lib.glsl", "sub/../../x.glsl",
                                  "C:/Windows/x.glsl", "..\\x.glsl", ""])
def test_includes_leaving_the_roots_are_refused(roots, name):
    loader, student, _ = roots
    (student / "main.frag").write_text(f'#version 330 core\n#include "{name}"\n')
    with pytest.raises(ShaderSourceError, match=r"student/main\.frag:2: #include"):
        loader.load("main.frag")


def test_symbolic_link_out_of_the_root_is_refused_without_reading_it(roots, tmp_path):
    loader, student, _ = roots
    secret = tmp_path / "secret.glsl"
    secret.write_text("TOP SECRET CONTENT\n")
    os.symlink(secret, student / "lib.glsl")
    with pytest.raises(ShaderSourceError, match="leads outside") as error:
        loader.load("main.frag")
    assert "TOP SECRET" not in str(error.value)
    os.symlink("/etc/passwd", student / "passwd.glsl")
    (student / "main.frag").write_text('#version 330 core\n#include "passwd.glsl"\n')
    with pytest.raises(ShaderSourceError, match="leads outside") as error:
        loader.load("main.frag")
    assert "root:" not in str(error.value)


def test_missing_circular_malformed_huge_binary(roots):
    loader, student, fallback = roots
    (student / "main.frag").write_text('#version 330 core\n#include "nope.glsl"\n')
    with pytest.raises(ShaderSourceError, match=r"no such file in student/, fallback/"):
        loader.load("main.frag")
    (student / "main.frag").write_text('#version 330 core\n#include "a.glsl"\n')
    (student / "a.glsl").write_text('#include "b.glsl"\n')
    (student / "b.glsl").write_text('#include "a.glsl"\n')
    with pytest.raises(ShaderSourceError, match="circular"):
        loader.load("main.frag")
    (student / "a.glsl").write_text("#include <b.glsl>\n")
    with pytest.raises(ShaderSourceError, match=r"student/a\.glsl:1: malformed #include"):
        loader.load("main.frag")
    (student / "a.glsl").write_bytes(b"\x7fELF\x00\x01binary")
    with pytest.raises(ShaderSourceError, match=r"student/a\.glsl:1: NUL byte: a binary file"):
        loader.load("main.frag")
    (student / "a.glsl").write_text("// x\n" * (MAX_FILE_BYTES // 5 + 10))
    with pytest.raises(ShaderSourceError, match=r"student/a\.glsl:1: the file is over \d+ bytes"):
        loader.load("main.frag")
    (student / "a.glsl").write_bytes(b"float f() { return 1.0; } // \xff\xfe\n")
    with pytest.raises(ShaderSourceError, match="not UTF-8"):
        loader.load("main.frag")


def test_moderngl_error_format_is_what_the_mapper_parses(ctx):
    """Pins moderngl's compile error text: a stage header, then the driver's log."""
    with pytest.raises(moderngl.Error) as error:
        ctx.program(vertex_shader="#version 330 core\nvoid main() { gl_Position = vec4(0); }\n",
                    fragment_shader="#version 330 core\nout vec4 c;\nvoid main() {\n c = vec4(1) + foo;\n}\n")
    text = str(error.value)
    assert "fragment_shader\n===============\n" in text
    assert ":4(" in text or "(4)" in text or ":4:" in text        # Mesa: "0:4(16): error: ..."


def test_syntax_error_reports_the_right_file_and_line(ctx, roots):
    loader, student, fallback = roots
    (fallback / "lib.glsl").write_text("// the library\n\nfloat f() {\n    return 1.0 +;\n}\n")
    programs = ProgramCache(ctx, ShaderLoader(loader.roots + source_roots(None)[-1:]))
    with pytest.raises(ShaderCompileError) as error:
        programs.get("main.frag")
    first = error.value.messages[0]
    assert first.startswith("fallback/lib.glsl:4: error:")
    assert "return 1.0 +;" in first


def test_undeclared_identifier_in_a_student_file(ctx, tmp_path):
    submission = tmp_path / "assignments"
    submission.mkdir()
    text = (SHADER_DIR.parent.parent / "solutions" / "camera.glsl").read_text()
    lines = text.splitlines()
    target = next(i for i, line in enumerate(lines) if "float aspect" in line)
    lines[target] = "    float aspect = resolution.x / resolution_y;"
    (submission / "camera.glsl").write_text("\n".join(lines) + "\n")
    from framework.renderer import Renderer
    from framework.scene import Method, preset
    renderer = Renderer(ctx, submission)
    with pytest.raises(ShaderCompileError) as error:
        renderer.render(preset("sunset"), Method("closed", 2), 8, 8)
    assert error.value.messages[0].startswith(f"assignments/camera.glsl:{target + 1}: error:")
    assert "resolution_y" in error.value.messages[0]


def test_log_formats_of_other_drivers():
    source = ShaderLoader([SourceRoot.of(SHADER_DIR, "framework/shaders")]).load("atmosphere.glsl")
    origin = source.origin(3)
    for log in ("0:3(7): error: bad", "0(3) : error C1008: bad", "ERROR: 0:3: bad"):
        message = map_driver_log(log, source)[0]
        assert message.startswith(f"framework/shaders/atmosphere.glsl:{origin.line}: error: bad")


# -- one reading: the text compiled is the reader's, views belong to files, names per program ----
def test_the_assembled_text_is_the_readers_lines_split_on_newlines_only(roots):
    loader, student, fallback = roots
    (fallback / "lib.glsl").write_bytes(b"\xef\xbb\xbffloat f() {\r\n    return 1.0;\f}\r\n// \f#define X 1\r\n")
    source = loader.load("main.frag")
    assert "float f() {\n    return 1.0; }\n//  #define X 1\n" in source.text
    assert source.origin(4).file == "fallback/lib.glsl" and source.origin(4).line == 3
    (fallback / "lib.glsl").write_bytes("float f() { return 1.0; }\u2028#define X 1\n".encode())
    with pytest.raises(ShaderSourceError, match=r"fallback/lib\.glsl:1: character U\+2028 \(LINE SEPARATOR\)"):
        loader.load("main.frag")


def test_a_view_belongs_to_the_file_whatever_the_include_calls_it(tmp_path):
    root = tmp_path / "shaders"
    root.mkdir()
    (root / "lib.glsl").write_text("float shown() { return helper(); }\nfloat helper() { return 1.0; }\n"
                                   "float hidden() { return 2.0; }\n")
    loader = ShaderLoader([SourceRoot.of(root)], {"lib.glsl": frozenset({"shown"})})
    for spelling in ("lib.glsl", "./lib.glsl", ".//lib.glsl"):
        text = loader.load_text(f'#include "{spelling}"\n', "main").text
        assert "shown()" in text and "helper()" in text and "hidden" not in text, spelling
    text = loader.load_text("#include LIB\n", "main", aliases={"LIB": "./lib.glsl"}).text
    assert "hidden" not in text


def test_a_helper_a_view_keeps_is_callable_by_its_exports_only(tmp_path, ctx):
    """A student's earlier file in a release: its exported function may call a helper, which the
    view keeps for it, but the later file including it cannot call that helper, as it cannot on
    Gradescope, where the solution's file (without such a helper) is included."""
    root = tmp_path / "shaders"
    root.mkdir()
    (root / "lib.glsl").write_text("float helper(float x) { return 2.0 * x; } // helper() doubles\n"
                                   "float shown(float x) { return x < -1e30 ? helper(x) : x; }\n")
    loader = ShaderLoader([SourceRoot.of(root)], {"lib.glsl": frozenset({"shown"})})
    view = loader.load_text('#include "lib.glsl"\n', "main").text
    # named by the file's first export too, so that two files' helpers of one name stay apart
    assert [d.name for d in declarations(view)] == ["__shown_helper", "shown"]
    assert "? __shown_helper(x)" in view and "float __shown_helper(float x)" in view and "// helper() doubles" in view
    vertex = "#version 330 core\nin vec2 p;\nvoid main() { gl_Position = vec4(p, 0.0, 1.0); }\n"

    def program(call: str):
        return ctx.program(vertex_shader=vertex, fragment_shader="#version 330 core\nout vec4 color;\n" + view
                           + f"void main() {{ color = vec4({call}(gl_FragCoord.x)); }}\n")
    program("shown")
    with pytest.raises(moderngl.Error, match="no function with name 'helper'"):
        program("helper")


def test_a_submission_may_not_define_a_name_of_another_file_of_the_same_program(roots):
    loader, student, fallback = roots
    (fallback / "lib.glsl").write_text("float f() { return 1.0; }\nconst float SCALE = 2.0;\nstruct Ray { vec3 o; };\n")
    (fallback / "other.glsl").write_text("float g(int n) { return 3.0; }\n")
    for line, clash in ((1, "float f(int n) { return 0.0; }"), (2, "const float SCALE = 1.0;"),
                        (1, "struct Ray { vec3 d; };")):
        (student / "mine.glsl").write_text("// mine\n" * (line - 1) + clash + "\n")
        (student / "main.frag").write_text('#version 330 core\n#include "mine.glsl"\n#include "lib.glsl"\n')
        with pytest.raises(ShaderSourceError, match=rf"student/mine\.glsl:{line}: \w+ is a \w+ of fallback/lib\.glsl"
                                                    r", which this program includes; give yours another name"):
            loader.load("main.frag")
    # A name of a file this program does not include is the submission's own.
    (student / "mine.glsl").write_text("float g(float x) { return x; }\nfloat g(vec2 x) { return x.x; }\n")
    assert "float g(float x)" in loader.load("main.frag").text
