"""What a student's GLSL file may contain (grading/submission_rules.py), on the one reading of
it (framework/glsl): no preprocessor lines but the stub's includes, and policy on the rest."""
import ast
import io
import re
import tempfile
import time
import tokenize
import tomllib
from pathlib import Path

import pytest

from framework.glsl.declarations import declarations, functions_reaching
from framework.glsl.reader import Decoded, lex
from framework.glsl_interface import interface_view
from framework.grading import worker
from framework.grading.course import Course
from framework.grading.glsl_builtins import BUILTIN_FUNCTIONS, NEIGHBOUR_FUNCTIONS
from framework.grading.runner import grade_submission
from framework.grading.spec import interface_views, load_spec, load_specs
from framework.grading.submission_rules import (MAX_BYTES, MAX_LINE_CHARS, MAX_LINES, MAX_NESTING, MAX_STATEMENT,
                                                QUOTE_CHARS, SEE, SubmissionRuleError, check_names,
                                                check_student_source, rules_markdown, shorten)
from framework.grading.worker import compile_message
from framework.layout import ASSIGNMENTS_DIR, PROJECT_DIR, SOLUTIONS_DIR
from framework.programs import source_roots
from framework.shader_program import ShaderCompileError
from framework import shader_source
from framework.shader_source import ShaderLoader
from framework.stubs import HEADER_NOTE, expected_stubs

CORPUS = Path(__file__).parent / "corpus"
HOSTILE = CORPUS / "hostile"
STUBS = expected_stubs()
LUT_STUB = STUBS["scattering_lut.glsl"]
DISPLAY = "assignments/scattering_lut.glsl"
INCLUDES = '#include "scattering_slow.glsl"\n#include "optical_depth_table.glsl"\n'
LOADER = ShaderLoader(source_roots())      # the staff's roots, as a course of this copy has them


def check(text: str | bytes, stub: str = LUT_STUB) -> Decoded:
    data = text if isinstance(text, bytes) else text.encode("utf-8")
    return check_student_source(data, DISPLAY, stub, LOADER)


def refusal(text: str | bytes, stub: str = LUT_STUB) -> str:
    with pytest.raises(SubmissionRuleError) as caught:
        check(text, stub)
    message = str(caught.value)
    assert "\n" not in message and message.endswith(f"({SEE})") and len(message) < 2 * QUOTE_CHARS + 200, message
    return message.removesuffix(f" ({SEE})")


# -- the reference files pass, far inside the bounds, and are compiled as they are ---------------
@pytest.mark.parametrize("file", sorted(STUBS))
def test_solutions_and_stubs_pass_unchanged_far_inside_the_bounds(file):
    for text in ((SOLUTIONS_DIR / file).read_text(encoding="utf-8"), STUBS[file]):
        checked = check_student_source(text.encode("utf-8"), file, STUBS[file], LOADER)
        assert checked == Decoded(text, ())
        lines = text.splitlines()
        assert len(text.encode()) * 20 < MAX_BYTES and len(lines) * 20 < MAX_LINES
        assert max(len(line) for line in lines) * 5 < MAX_LINE_CHARS


def test_every_stub_says_up_front_that_it_holds_no_preprocessor_lines():
    for text in STUBS.values():
        assert text.split("\n")[1:3] == HEADER_NOTE and "What a submission may contain" in HEADER_NOTE[1]


# -- bounds and encoding --------------------------------------------------------------------------
def test_bounds_on_size_lines_and_line_length():
    too_large = f"{DISPLAY}:1: the file is over {MAX_BYTES} bytes; a shader needs a few KB"
    assert refusal(b"//" * (MAX_BYTES // 2 + 1)) == too_large
    assert refusal("\n" * (MAX_LINES + 1)).startswith(f"{DISPLAY}:{MAX_LINES + 1}: over {MAX_LINES} lines: "
                                                      f"the file is too large")
    message = refusal("const float x = 1.0;\n" + "x" * (MAX_LINE_CHARS + 1) + "\n")
    assert message.startswith(f"{DISPLAY}:2: a line of {MAX_LINE_CHARS + 1} characters") and "xxxxx" not in message
    check("//" + "x" * (MAX_LINE_CHARS - 2) + "\n" + "\n" * (MAX_LINES - 2))


def test_byte_order_mark_line_ends_form_feed_and_vertical_tab_are_read_once_for_every_reader():
    checked = check(b"\xef\xbb\xbfconst float a = 0.0;\r\nconst float b = 0.0;\r\n")
    assert checked.text == "const float a = 0.0;\nconst float b = 0.0;\n"
    assert checked.notes == (f"{DISPLAY}: a UTF-8 byte-order mark was removed",
                             f"{DISPLAY}: Windows line ends (CRLF) read as LF")
    assert check(b"const float a = 0.0;\rconst float b = 0.0;").text == "const float a = 0.0;\nconst float b = 0.0;"
    # A form feed or vertical tab is a space to every reader: in a comment it is harmless, and
    # before a directive it leaves a # in the middle of a line of code.
    assert check("// page\f break\nconst float a\v= 0.0;\n").text == "// page  break\nconst float a = 0.0;\n"
    for separator in ("\f", "\v"):
        assert "`#` outside a comment" in refusal(f"const float a = 0.0;{separator}#define METHOD_SLOW 1\n")


@pytest.mark.parametrize("data, line, message", [
    (b"const float a = 0.0;\nfloat\0 b;\n", 2, "NUL byte"),
    ("const float a = 0.0;\n".encode("utf-16"), 1, "NUL byte: a binary file or UTF-16 text; save it as UTF-8 text"),
    (b"const float a = 0.0;\n\n// \xff\xfe\n", 3, "not UTF-8"),
    (b"const float a = 0.0; \x1b[2J\n", 1, "U+001B"),
    (b"// a\x1cb\n", 1, "U+001C"),
    ("// a\x85b\n".encode(), 1, "U+0085"),
    ("const float a = 0.0;\n// x\u2028#define B 1\n".encode(), 2, "U+2028 (LINE SEPARATOR)"),
    ("// \u202e reversed\n".encode(), 1, "U+202E"),
    (b"\xef\xbb\xbf\xef\xbb\xbffloat a;\n", 1, "U+FEFF"),
    ("const float caf\u00e9 = 1.0;\n".encode(), 1, "`\\xe9` outside a comment: not plain GLSL text; delete it, or keep it in a comment"),
    ("float f() {\n\u00a0\u00a0return 1.0;\n}\n".encode(), 2, "`\\xa0` outside a comment: not plain GLSL text; type a "
                                                           "plain space"),
    (b'const float a = "x";\n', 1, '`"x"` outside a comment'),
    (b"const float a = 'x';\n", 1, "`'` outside a comment"),
    (b"const float a = 1.0; /* open\n", 1, "this /* comment is not closed in the file"),
])
def test_binary_control_separator_non_ascii_and_quoted_text_are_refused(data, line, message):
    text = refusal(data)
    assert text.startswith(f"{DISPLAY}:{line}: ") and message in text, text


def test_non_ascii_form_feed_and_a_trailing_backslash_and_space_in_comments_are_accepted():
    check("const float a = 0.0; // caf\u00e9, 10 \u00b5m\n// C:\\course\\ \nconst float b = 1.0;\n/* \f */\n")
    assert refusal("// C:\\course\\\nconst float b = 1.0;\n").startswith(f"{DISPLAY}:1: // C:\\course\\: a backslash "
                                                                        f"at the end of a line; remove the backslash")


# -- no preprocessor lines: each refused with its rewrite ------------------------------------------
@pytest.mark.parametrize("lines, rewrite", [
    ("#define PI 3.14159", "delete it: the framework's atmosphere.glsl has PI, in every program"),
    ("#define TWO_PI 6.28318", "write const float TWO_PI = 6.28318;"),
    ("#define STEPS 16", "write const int STEPS = 16;"),
    ("#define UP vec3(0.0, 1.0, 0.0)", "write const vec3 UP = vec3(0.0, 1.0, 0.0);"),
    ("#define SQUARE(x) ((x) * (x))", "write a function: float SQUARE(float x) { return ((x) * (x)); }"),
    ("#define DEBUG", "write const bool DEBUG = true;"),
    ("#ifdef DEBUG_X\n#endif", "write const bool DEBUG_X = false; and if (DEBUG_X)"),
    ("#if defined(USE_SIMPSON) && 1\n#endif", "write const bool USE_SIMPSON = false; and if (USE_SIMPSON)"),
    ("#ifdef GL_ES\nprecision highp float;\n#endif", "a precision guard: delete it with its #endif"),
    ("#ifndef LUT_GLSL\n#define LUT_GLSL\n#endif", "an include guard: delete it with its #define and #endif"),
    ("#if 0\n#endif", "delete it with the code it switches off"),
    ("#undef METHOD_LUT", "delete it: a submission has no macros to undefine"),
    ("#version 330 core", "delete it: every program starts with #version 330 core"),
    ("#line 40 7", "delete it: messages name your file and line"),
    ("  #  pragma optimize(off)", "delete it"),
    ("/* x */ #extension GL_ARB_gpu_shader5 : enable", "delete it"),
    ("#include SCATTERING", "keep the stub's #include lines as they are, at the top"),
])
def test_every_directive_is_refused_in_one_line_showing_the_rewrite(lines, rewrite):
    message = refusal(INCLUDES + lines + "\nconst float a = 0.0;\n")
    shown = " ".join(lines.split("\n")[0].replace("/* x */", "").split())
    assert message.startswith(f"{DISPLAY}:3: {shown}: no preprocessor lines in a submission; ") and rewrite in message


def test_a_hash_first_on_its_line_but_for_comments_is_a_directive_as_for_the_compiler():
    # Mesa's preprocessor (checked): `/* a\n */ #define X` at a line's start defines X; after code it does not.
    assert [t.kind for t in lex("/* a\n */ #define X 1.0\n")] == ["directive"]
    assert [t.text for t in lex("const float y = 1.0; /* a\n */ #define X 1.0\n")][6:8] == ["#", "define"]
    message = refusal(INCLUDES + "/* the method,\n   switched */ #undef METHOD_LUT\n")
    assert message.startswith(f"{DISPLAY}:4: #undef METHOD_LUT: no preprocessor lines in a submission; delete it")


def test_the_stubs_includes_are_compared_by_the_file_they_resolve_to():
    check('#include "./scattering_slow.glsl"\n#include ".//optical_depth_table.glsl"\nconst float a = 0.0;\n')
    check('#include "scattering_slow.glsl" // the phase function\n')
    other = refusal('#include "camera.glsl"\n')
    assert other.startswith(f'{DISPLAY}:1: #include "camera.glsl": a submission may include only the files its stub '
                            f'includes ("optical_depth_table.glsl", "scattering_slow.glsl")')
    assert "(none)" in refusal('#include "geometry.glsl"\n', STUBS["camera.glsl"])
    for name in ("sub/../scattering_slow.glsl", "/etc/passwd", "a" * 300):
        assert "a submission may include only the files its stub includes" in refusal(f'#include "{name}"\n')
    assert "at the top" in refusal('const float a = 0.0;\n#include "scattering_slow.glsl"\n')
    check('/*\n#include "camera.glsl"\n*/\n')            # a comment, for the compiler as for the reader


# -- words, uniforms, the top level ------------------------------------------------------------
@pytest.mark.parametrize("name", ["gl_FragCoord", "gl_Anything", "__LINE__", "__FILE__", "__helper", "GL_ES",
                                  "discard", "dFdx", "fwidthFine", "interpolateAtCentroid", "METHOD_LUT",
                                  "HAS_MIE", "STANDIN_CAMERA", "RECORD", "IN_SCATTERING", "OPTICAL_DEPTH_TO_SUN"])
def test_words_that_tell_the_programs_apart_are_refused_outside_comments(name):
    assert refusal(f"float f(float x) {{\n    return x + float({name});\n}}\n").startswith(f"{DISPLAY}:2: {name}")
    check(f"// {name}\nfloat f(float x) {{ return x; }}\n")


def test_only_the_physics_uniforms_may_be_read():
    check("float f() { return u_planet_radius + u_mie_g + texture(u_optical_depth_table, vec2(0.5)).r; }\n")
    for name in ("u_resolution", "u_sun_dir", "u_eye", "u_record_segment", "u_probe_in0"):
        assert f"{name}, a uniform of the view or the test" in refusal(f"float f() {{ return float({name}.x); }}\n")


@pytest.mark.parametrize("number, name", [("0x1e+", "gl_FragCoord"), ("0XE-", "u_resolution"), ("1e+", "gl_FragCoord"),
                                          ("2.5e-", "dFdx"), ("1.", "gl_FragCoord"), ("10u+", "u_eye")])
def test_a_word_after_a_number_is_read_as_the_compiler_reads_it(number, name):
    # 0x1e+gl_FragCoord is one preprocessing number but, to the compiler, 0x1e + gl_FragCoord
    assert refusal(f"float f(float x) {{\n    return x + {number}{name}.x;\n}}\n").startswith(f"{DISPLAY}:2: {name}")


def test_every_kind_of_glsl_number_is_one_token():
    numbers = ["0", "17", "017", "0x1F", "0X1eu", "42u", "1.", ".5", "1.5", "1.5f", "1e5", "1E-5", "1.5e+3F", ".5e2",
               "17.5", "123.0", "10e3", "1000.0f", "25.e-2"]       # an integer's digits are not one of them
    assert [t.text for t in lex(" + ".join(numbers))] == " + ".join(numbers).split()

@pytest.mark.parametrize("text, rule", [
    # Not const: the compiler refuses const beside uniform, in, out, buffer.
    ("uniform sampler2D peek;", "peek is a global variable: outside functions only functions, const globals"),
    ("layout(location = 0) out vec4 colour;", "colour is a global variable"),
    ("in vec2 uv;", "uv is a global variable"), ("out vec4 colour;", "colour is a global variable"),
    ("buffer B { float x; } b;", "b is a global variable"), ("uniform U { float x; };", "U is a global variable"),
    ("float calls;", "calls is a global variable"),
    ("const float a = 1.0, b[2] = float[2](1.0, 2.0);\nfloat c = 2.0;", "c is a global variable"),
    ("struct Calls { int n; } calls = Calls(0);", "calls is a global variable"),
    ("void main() { }", "main is the program's entry point"),
    # A global or a struct named like a built-in hides it from the framework's calls after the file.
    ("const float floor = 1.0;", "floor is a built-in function of GLSL: the name is taken"),
    ("struct mix { float a; };", "mix is a built-in function of GLSL"),
    ("uniform struct Pinhole { float plane; } pinhole;", "pinhole is a global variable"),
    ("uniform float u_planet_radius;", "u_planet_radius is a global variable: outside functions only functions, "
                                       "const globals and structs; delete it: the framework declares it"),
    ("vec2 floor(vec2 x) { return x; }", "floor is a built-in function of GLSL: the name is taken"),
    ("vec4 texelFetch(sampler2D s, ivec2 p, int l);", "texelFetch is a built-in function of GLSL"),
    # An array return type sized in brackets: the name is the one before the parameter list.
    ("float[(2)] floor(vec2 v) { return float[2](v.x, v.y); }", "floor is a built-in function of GLSL"),
    ("float[int(2)] floor(vec2 v);", "floor is a built-in function of GLSL"),
    # What would run on into the framework's code after the file.
    ("const float a = 1.0", "a statement that the file does not end: outside functions only functions"),
    ("float f() { return 1.0;", "a bracket open at the file's end"),
    ("float f() { return 1.0; }}", "a bracket that closes none"),
])
def test_the_top_level_holds_only_functions_const_globals_and_structs(text, rule):
    assert rule in refusal(text + "\n")


def test_an_overload_of_a_stubs_function_is_refused_at_yours_and_of_another_function_accepted():
    # A later assignment's program holds the stub's function of that name (on Gradescope the solution's):
    # an overload of it would be there in a release only. Yours is the one whose head is not the stub's.
    stub = "float optical_depth_lut(vec3 p, vec3 dir)"
    mine = "float optical_depth_lut(vec3 p) { return 0.0; }\n"
    renamed = "float optical_depth_lut(vec3 origin, vec3 d) { return 0.0; }\n"       # the stub's, by its types
    for text, line in ((f"{stub} {{ return 0.0; }}\n\n{mine}", 3), (f"{mine}{stub} {{ return 0.0; }}\n", 1),
                       (f"{renamed}{mine}", 2), (f"{stub} {{ return 0.0; }}\n{stub} {{ return 1.0; }}\n", 2)):
        shown = stub if text.count(stub) == 2 else "float optical_depth_lut(vec3 p)"
        assert refusal(text) == (f"{DISPLAY}:{line}: {shown}, an overload of the stub's {stub}: the name is "
                                 f"taken; rename yours")
    # One definition under other parameter names is no overload; the file's own functions may have them.
    check("float optical_depth_lut(vec3 a, vec3 b) { return 0.0; }\n")
    check(f"float square(float x) {{ return x * x; }}\nvec3 square(vec3 v) {{ return v * v; }}\n{stub} "
          f"{{ return square(1.0) + square(p).x; }}\n")
    assert "no overload of the stub's functions" in rules_markdown()


# GLSL 4.50's built-in functions that a GLSL 3.30 core fragment shader does not have (the
# specification's chapter 8 against 3.30's, and the compatibility profile's ftransform).
NOT_IN_GLSL_330 = """fma frexp ldexp packUnorm2x16 packSnorm2x16 packUnorm4x8 packSnorm4x8 unpackUnorm2x16
    unpackSnorm2x16 unpackUnorm4x8 unpackSnorm4x8 packHalf2x16 unpackHalf2x16 packDouble2x32 unpackDouble2x32
    ftransform uaddCarry usubBorrow umulExtended imulExtended bitfieldExtract bitfieldInsert bitfieldReverse
    bitCount findLSB findMSB textureQueryLod textureQueryLevels textureSamples textureGather textureGatherOffset
    textureGatherOffsets atomicCounterIncrement atomicCounterDecrement atomicCounter atomicAdd imageLoad
    imageStore imageSize EmitVertex EndPrimitive barrier memoryBarrier dFdxFine fwidthCoarse
    interpolateAtCentroid interpolateAtOffset""".split()


def test_the_built_in_names_are_those_the_programs_glsl_has(ctx):
    """A call to each listed name finds a built-in (a wrong call, not an unknown name), and none of
    the later versions' functions is one in the programs' GLSL 3.30 core."""
    vertex = "#version 330 core\nvoid main() { gl_Position = vec4(0.0); }\n"

    def unknown(name: str) -> bool:
        fragment = f"#version 330 core\nout vec4 c;\nvoid main() {{ {name}(); c = vec4(0.0); }}\n"
        with pytest.raises(Exception) as error:
            ctx.program(vertex_shader=vertex, fragment_shader=fragment)
        return "no function with name" in str(error.value)
    assert [name for name in sorted(BUILTIN_FUNCTIONS - NEIGHBOUR_FUNCTIONS) if unknown(name)] == []
    assert [name for name in NOT_IN_GLSL_330 if not unknown(name)] == []
    assert not BUILTIN_FUNCTIONS & set(NOT_IN_GLSL_330) - NEIGHBOUR_FUNCTIONS


def test_consts_structs_prototypes_precision_and_any_helper_name_are_accepted():
    check("precision highp float;\nconst float A = 1.0, B[2] = float[2](1.0, 2.0);\nstruct Ray { vec3 o; };\n"
          "const struct Pinhole { float plane; } PINHOLE = Pinhole(1.0), OTHER = Pinhole(2.0);\n"
          "float helper(float x);\nfloat helper(float x) { float local = x; return local; }\n"
          "float erfcx(float y) { return y; }\nfloat altitude_of(vec3 p) { return length(p); }\n")


@pytest.mark.parametrize("text, name, words", [
    ("float[(2)] pair(vec2 v) { return float[2](v.x, v.y); }", "pair", ("float", "[", "(", "2", ")", "]")),
    ("float[2] pair(vec2 v[(2)]);", "pair", ("float", "[", "2", "]")),
    ("vec3 f(vec3 p, float k[int(3)]) { return p; }", "f", ("vec3",)),
])
def test_a_function_is_named_by_the_word_before_its_parameter_list(text, name, words):
    assert [(d.name, d.words) for d in declarations(text)] == [(name, words)]


def skyview_solution(old: str, new: str) -> str:
    text = (SOLUTIONS_DIR / "skyview.glsl").read_text()
    assert old in text
    return text.replace(old, new)


def test_a_framework_function_that_reads_a_uniform_of_the_view_may_not_be_called():
    # skyview_table_of_this_frame() reads the sky-view table's uniforms, which a probe does not set:
    # a file that calls it could tell a probe from a picture.
    text = skyview_solution("vec2 skyview_coordinates(vec3 dir, bool meets_ground, SkyViewTable table) {\n",
                            "vec2 skyview_coordinates(vec3 dir, bool meets_ground, SkyViewTable table) {\n"
                            "    table = skyview_table_of_this_frame();\n")
    line = text[:text.index("    table = skyview")].count("\n") + 1
    message = refusal(text, STUBS["skyview.glsl"])
    assert message.startswith(f"{DISPLAY}:{line}: skyview_table_of_this_frame() reads u_"), message
    assert "a uniform of the view or the test: only the atmosphere's and the planet's uniforms" in message
    # What the stub's includes declare for the file to call is no uniform's reader, whatever the
    # programs define it with (skyview_table_value reads u_skyview_table in a picture).
    assert "skyview_table_value(" in text and check(text.replace("    table = skyview_table_of_this_frame();\n", ""),
                                                   STUBS["skyview.glsl"])


def test_the_readers_of_the_view_are_found_in_what_the_programs_compile(tmp_path, monkeypatch):
    # In a release the stub's includes are the student's own earlier files as its programs compile them, read through
    # their views as the programs read them: a helper of their LUT named like a function of
    # scattered_sunlight.glsl (which no program of the LUT includes) clashed in the whole file, and the
    # readers went unchecked.
    submission = tmp_path / "assignments"
    submission.mkdir()
    for file in ("ray_sphere.glsl", "scattering_slow.glsl", "scattering_lut.glsl"):
        (submission / file).write_text((SOLUTIONS_DIR / file).read_text())
    with open(submission / "scattering_lut.glsl", "a") as lut:
        lut.write("vec3 integral_of_radiance(vec3 x) { return x; }\n")
    text = skyview_solution("vec2 skyview_coordinates(vec3 dir, bool meets_ground, SkyViewTable table) {\n",
                            "vec2 skyview_coordinates(vec3 dir, bool meets_ground, SkyViewTable table) {\n"
                            "    table = skyview_table_of_this_frame();\n")
    (submission / "skyview.glsl").write_text(text)

    class Stubs:        # a release's stored expected data, as far as the check reads it
        stored = True

        def stub_text(self, file):
            return STUBS[file]
    monkeypatch.setattr(Course, "expected_source", lambda course: Stubs())
    course, skyview = Course(release=True), load_spec("skyview")
    checked, problem = worker.private_copy(skyview, submission, tmp_path / "copy", Stubs(), course)
    assert checked is None and "skyview_table_of_this_frame() reads u_" in problem, problem
    # The earlier files it is checked beside are the ones its programs compile: the submission's, or the
    # stub where the submission's is refused (here an include of nothing), never the refused text.
    (submission / "skyview.glsl").write_text((SOLUTIONS_DIR / "skyview.glsl").read_text())
    (submission / "scattering_slow.glsl").write_text('#include "missing.glsl"\n')
    checked, problem = worker.private_copy(skyview, submission, tmp_path / "again", Stubs(), course)
    assert checked == (SOLUTIONS_DIR / "skyview.glsl").read_text() and problem == "", problem
    assert (tmp_path / "again" / "scattering_slow.glsl").read_text() == STUBS["scattering_slow.glsl"]
    assert (tmp_path / "again" / "scattering_lut.glsl").read_text() == (submission / "scattering_lut.glsl").read_text()


def test_a_file_whose_includes_do_not_assemble_is_refused_naming_the_include(tmp_path):
    # A release's earlier file that cannot be assembled: the readers of the view's uniforms cannot be found
    # (they had been taken for none), and no program of this file could compile it.
    for file in ("ray_sphere.glsl", "scattering_slow.glsl"):
        (tmp_path / file).write_text((SOLUTIONS_DIR / file).read_text())
    slow = tmp_path / "scattering_slow.glsl"
    slow.write_text('#include "missing.glsl"\n' + slow.read_text())
    loader = ShaderLoader(source_roots(tmp_path, release=True), interface_views("scattering_lut", load_specs()))
    with pytest.raises(SubmissionRuleError) as caught:
        check_student_source((SOLUTIONS_DIR / "scattering_lut.glsl").read_bytes(), DISPLAY, LUT_STUB, loader)
    assert str(caught.value).startswith(f'{DISPLAY}:1: fix what it includes first: {tmp_path.name}/scattering_slow.glsl:1: '
                                        f'#include "missing.glsl": no such file'), caught.value


def test_a_function_that_calls_a_reader_of_the_view_reads_it_too():
    text = ("float own(float x) { return x; }\nvec2 size() { return u_resolution; }\n"
            "float aspect() { vec2 s = size(); return s.x / s.y; }\nfloat width() { return own(aspect()); }\n")
    assert functions_reaching(text, lambda word: word == "u_resolution") == {
        "size": "u_resolution", "aspect": "u_resolution", "width": "u_resolution"}
    # A name defined twice (an overload, both sides of an #ifdef in a framework file) reaches what either does.
    twice = "float f(int n) { return u_resolution.x; }\nfloat f(float x) { return x; }\nfloat g() { return f(1.0); }\n"
    assert functions_reaching(twice, lambda word: word == "u_resolution") == {"f": "u_resolution", "g": "u_resolution"}


def test_a_name_that_another_file_of_the_program_defines_is_refused_in_the_submissions_file(tmp_path):
    # The loader's check of each program it assembles: (display, path, text) of every file, the main
    # text without a path; the others' names are seen first, whatever the order of the includes.
    own, other = tmp_path / "assignments", tmp_path / "solutions"
    mine = ("assignments/b.glsl", own / "b.glsl",
            "// b\nfloat f(int n) { return 0.0; }\nfloat f(vec2 v) { return v.x; }\n")
    theirs = ("solutions/a.glsl", other / "a.glsl", "float f() { return 1.0; }\n")
    for texts in ([mine, theirs], [theirs, mine]):
        with pytest.raises(SubmissionRuleError) as caught:
            check_names(texts, own)
        assert str(caught.value) == (f"assignments/b.glsl:2: f is a function of solutions/a.glsl, which this program "
                                     f"includes; give yours another name, or delete yours ({SEE})")
    main = ("probe", None, "struct Ray { vec3 o; };\nvoid main() { }\n")
    assert "Ray is a struct of probe" in str(pytest.raises(SubmissionRuleError, check_names, [
        main, ("assignments/c.glsl", own / "c.glsl", "\nstruct Ray { vec3 d; };\n")], own).value)
    assert "S is a struct of assignments/c.glsl" in str(pytest.raises(SubmissionRuleError, check_names, [
        ("assignments/c.glsl", own / "c.glsl", "struct S { float a; };\n"),
        ("assignments/d.glsl", own / "d.glsl", "struct S { float b; };\n")], own).value)
    # Overloads in one file, prototypes, and a name two other files define are no clash of the submission's.
    check_names([mine, ("solutions/e.glsl", other / "e.glsl", "float f(int n);\nconst float K = 1.0;\n"),
                 ("solutions/g.glsl", other / "g.glsl", "const float K = 2.0;\n")], own)


def test_a_view_keeps_of_another_file_only_what_its_exports_use_under_names_no_file_can_write():
    # A student's own scattering_slow.glsl in a release, where Gradescope includes the solution's: its
    # constants and structs are no more the LUT's to use (or to clash with) than its other functions.
    slow = ('#include "geometry.glsl"\nconst float LN_E = 1.0, UNUSED_TOO = 2.0;\nconst float SHARE = 0.5;\n'
            "struct Sample { float h; };  const float NOT_USED = 3.0; float phase(float c, float g) { return c; }\n"
            "float density(float h) { Sample s = Sample(h); return exp(-s.h / u_scale_height) * LN_E; }\n"
            "float optical_depth_slow(vec3 a) { return SHARE; }\nuniform vec3 u_unread;\nprecision highp float;\n")
    view = interface_view(slow, {"phase", "density"})
    assert view.split("\n") == [
        '#include "geometry.glsl"', "const float __density_LN_E = 1.0, __density_UNUSED_TOO = 2.0;", "",
        "struct __density_Sample { float h; };   float phase(float c, float g) { return c; }",
        "float density(float h) { __density_Sample s = __density_Sample(h); return exp(-s.h / u_scale_height) * __density_LN_E; }",
        "", "uniform vec3 u_unread;", "precision highp float;", ""]
    assert interface_view("float f() { return 1.0; } float g() { return 2.0; }\n", {"g"}) == \
        " float g() { return 2.0; }\n"
    # A helper's overloads (which the rules allow: it is not the stub's) are kept together, both renamed.
    square = "float sq(float x) { return x * x; }\nvec3 sq(vec3 v) { return v * v; }\n"
    uses = "float density(float h) { return sq(h) + sq(vec3(h)).x; }\n"
    assert interface_view(square + uses, {"density"}) == (square + uses).replace("sq(", "__density_sq(")
    # A helper named like a field keeps the field: a swizzle, a member of a struct, one declared in the file.
    fields = ("const float x = 2.0;\nstruct Hit { float x; float t[2]; };\nfloat t(float a) { return a; }\n"
              "float density(float h) { vec2 v = vec2(h); Hit s = Hit(h, float[2](h, h)); return v.x * x + s.x + t(s.t[0]); }\n")
    assert interface_view(fields, {"density"}).split("\n") == [
        "const float __density_x = 2.0;", "struct __density_Hit { float x; float t[2]; };",
        "float __density_t(float a) { return a; }", "float density(float h) { vec2 v = vec2(h); __density_Hit s = "
        "__density_Hit(h, float[2](h, h)); return v.x * __density_x + s.x + __density_t(s.t[0]); }", ""]
    # Two files' helpers of one name (a student's own ray_sphere.glsl and scattering_slow.glsl) stay apart.
    helpers = [interface_view(f"const float EPSILON = 1e-6;\nfloat {f}(float x) {{ return x + EPSILON; }}\n", {f})
               for f in ("ray_sphere", "density")]
    assert [view.split("\n")[0] for view in helpers] == ["const float __ray_sphere_EPSILON = 1e-6;",
                                                         "const float __density_EPSILON = 1e-6;"]
    # In a release, a student's earlier file that the rules refuse is still included: its macros go.
    assert interface_view('#include "a.glsl"\n#define density(h) 1.0\n  #ifdef X\nfloat density(float h);\n', {"density"}) \
        == '#include "a.glsl"\n\n  \nfloat density(float h);\n'


def test_every_assignments_file_is_seen_by_the_others_through_its_interface():
    # A file included whole would hand a later file its helpers in a release and not on Gradescope.
    assert [name for name, spec in load_specs().items() if spec.exports is None] == []


def test_the_roots_that_resolve_a_submissions_includes_are_a_required_argument():
    with pytest.raises(TypeError):
        check_student_source(b"float f() { return 1.0; }\n", DISPLAY, LUT_STUB)      # noqa: the roots left out


# -- walkers without recursion: chains of 100,000 --------------------------------------------------
def chain(op: str, operand: str, count: int = 100_000) -> str:
    """The camera solution with `count` `op` before `operand` in its function (closed again),
    990 characters a line, from line 18."""
    text = (SOLUTIONS_DIR / "camera.glsl").read_text()
    head, at = text[:text.index("{\n") + 2], "    float x = float(\n"
    rows = (op * (990 // len(op)) + "\n") * -(-count // (990 // len(op)))
    tail = (")" * 990 + "\n") * -(-count // 990) if op == "(" else ""
    return head + at + rows + operand + "\n" + tail + ");\n    return forward;\n}\n"


@pytest.mark.parametrize("op, operand, count, line, rule", [
    ("!", "true", 100_000, 20, f"a statement of over {MAX_STATEMENT} tokens"),
    ("1.+", "1.", 50_000, 21, f"a statement of over {MAX_STATEMENT} tokens"),     # 20,000 crashed Mesa 22.3
    ("-", "1.0", 100_000, 22, f"a statement of over {MAX_STATEMENT} tokens"),
    ("(", "1.0", 100_000, 18, "brackets nested too deep"),
])
def test_a_long_chain_is_refused_in_one_line_without_recursion(op, operand, count, line, rule):
    text = chain(op, operand, count)
    message = refusal(text, STUBS["camera.glsl"])
    assert message.startswith(f"{DISPLAY}:{line}: {rule}: brackets close in the file, at most {MAX_NESTING} deep, "
                              f"{MAX_STATEMENT} tokens a statement; split the expression"), message
    assert len(lex(text)) > count / 2 and [d.name for d in declarations(text)] == ["camera_ray"]
    assert interface_view(text, set()).count("\n") == text.count("\n")
    check("float f(float x) { return " + "(" * (MAX_NESTING - 1) + "x" + ")" * (MAX_NESTING - 1) + " - -x; }\n")
    check("float f(float x) {\n    return x" + "\n        + x" * (MAX_STATEMENT // 2 - 2) + ";\n}\n")


# -- the one description of the rules, in a small checker ----------------------------------------
# Every file the submission checks run, and what it holds. The loader (framework/shader_source.py)
# belongs to the programs; it runs two of the checks on every program it assembles, from these files:
# a name that another file of the program defines (check_names) and the size bound (the reader's).
CHECKS = {
    "framework/glsl/__init__.py": "the reader's package",
    "framework/glsl/reader.py": "the one reading: bytes to text, lines, tokens with their bracket depth, includes",
    "framework/glsl/declarations.py": "the top-level declarations, and the functions that reach a word by calls",
    "framework/grading/submission_rules.py": "the policy: the rules and their texts, each rule's check",
    "framework/grading/glsl_builtins.py": "the names of the built-in functions of the programs' GLSL",
    "framework/grading/directive_rewrites.py": "the rewrite shown for each refused preprocessor line",
}
LOADER_FILES = {PROJECT_DIR / "framework/layout.py"}


def framework_files_imported(path: Path) -> set[Path]:
    """The framework's files that a module imports from (the framework imports relatively)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level:
            module = path.parents[node.level - 1].joinpath(*node.module.split("."))
            found.add(module.with_suffix(".py") if module.with_suffix(".py").exists() else module / "__init__.py")
    return found


def test_the_submission_checks_fit_in_500_lines_counted_whole():
    files = {PROJECT_DIR / name for name in CHECKS}
    assert set((PROJECT_DIR / "framework/glsl").glob("*.py")) <= files
    for path in files:          # nothing the checks run lives outside the files counted
        assert framework_files_imported(path) <= files | LOADER_FILES, path
    loader = ast.parse((PROJECT_DIR / "framework/shader_source.py").read_text())
    assert not [node for node in ast.walk(loader) if isinstance(node, ast.Compare)
                and "MAX_FILE_BYTES" in ast.unparse(node)]         # the bound is the reader's
    assert shader_source.check_names is check_names
    texts = [path.read_text() for path in files]
    assert sum(text.count("\n") for text in texts) <= 500
    # Simpler, not denser: short lines, one statement a line.
    assert max(len(line) for text in texts for line in text.splitlines()) < 110
    operators = [token.string for text in texts for token in tokenize.generate_tokens(io.StringIO(text).readline)
                 if token.type == tokenize.OP]
    assert ";" not in operators


def test_the_handout_shows_exactly_the_rules_rendering():
    handout = (ASSIGNMENTS_DIR / "README.md").read_text(encoding="utf-8")
    section = re.search(r"## What a submission may contain\n(?:.*\n)*?<!-- submission-rules:begin -->\n"
                        r"((?:.*\n)*?)<!-- submission-rules:end -->", handout)
    assert section and section.group(1) == rules_markdown()
    assert rules_markdown().count("\n- ") == 8 and "`const int STEPS = 16;`" in rules_markdown()


def test_an_internal_error_of_the_checker_is_a_one_line_message_on_the_assignment(tmp_path, monkeypatch):
    (tmp_path / "camera.glsl").write_text("float f() { return 1.0; }\n")

    def broken(*args):
        raise IndexError("a bug")
    monkeypatch.setattr(worker, "check_student_source", broken)
    text, problem = worker.student_file(load_spec("camera"), tmp_path, Course())
    assert text is None and problem == (f"{tmp_path.name}/camera.glsl:1: the grader could not check this file "
                                        f"(IndexError); report it to the staff")


# -- macro alternatives: refused with the rewrite shown ------------------------------------------
def edited_solution(entry: dict) -> str:
    text = (SOLUTIONS_DIR / f"{entry['assignment']}.glsl").read_text()
    for edit in entry["replace"]:
        assert edit["old"] in text, entry["name"]
        text = text.replace(edit["old"], edit["new"])
    return text


with open(CORPUS / "alternatives.toml", "rb") as _file:
    MACRO_ALTERNATIVES = tomllib.load(_file)["macro_alternative"]


@pytest.mark.parametrize("entry", MACRO_ALTERNATIVES, ids=lambda e: e["name"])
def test_files_written_with_macros_are_refused_with_their_rewrite(entry):
    file = f"{entry['assignment']}.glsl"
    with pytest.raises(SubmissionRuleError, match=re.escape(entry["rewrite"])):
        check_student_source(edited_solution(entry).encode(), f"assignments/{file}", STUBS[file], LOADER)


# -- end to end: the hostile corpus through the grader --------------------------------------------
def hostile_cases() -> list[dict]:
    with open(HOSTILE / "index.toml", "rb") as file:
        return tomllib.load(file)["case"]


def case_bytes(case: dict) -> bytes:
    if case.get("solution"):
        data = (SOLUTIONS_DIR / load_spec(case["assignment"]).file).read_bytes()
    elif case.get("stub"):
        lines = STUBS[load_spec(case["assignment"]).file].splitlines(keepends=True)
        last_include = max(i for i, line in enumerate(lines) if line.startswith("#include"))
        lines[last_include + 1:last_include + 1] = [line + "\n" for line in case["after_includes"]]
        data = "".join(lines).encode("utf-8")
    elif case.get("chain"):
        data = chain(*case["chain"]).encode()         # [op, operand] or [op, operand, count]
    else:
        data = (HOSTILE / case["file"]).read_bytes()
    if case.get("crlf"):
        data = data.replace(b"\n", b"\r\n")
    if case.get("bom"):
        data = b"\xef\xbb\xbf" + data
    return data


@pytest.mark.parametrize("case", [c for c in hostile_cases() if "earlier" not in c], ids=lambda case: case["name"])
def test_hostile_submissions_score_as_listed_with_a_clear_message(tmp_path, case, course):
    spec = load_spec(case["assignment"])
    folder = tmp_path / "assignments"
    folder.mkdir()
    data = case_bytes(case)
    (folder / spec.file).write_bytes(data)
    graded = grade_submission(folder, [case["assignment"]], course=course).assignments[0]
    everything = "\n".join([graded.problem] + [t.output for t in graded.tests])
    assert graded.score == case["score"], everything
    for fragment in case["messages"]:
        assert fragment in graded.tests[0].output, graded.tests[0].output
    for line in data.decode("utf-8", "replace").splitlines():
        assert line[:QUOTE_CHARS + 10] not in everything or len(line) <= QUOTE_CHARS + 10
    assert "atmos-grade" not in everything and tempfile.gettempdir() + "/" not in everything


def test_a_top_level_run_of_brackets_is_read_in_linear_time():
    # `[)` ends at depth 0 as a parameter list does: each `{` after one had its statement searched whole for
    # a `(`, quadratic (32 KB of `[){}` took 11 s of CPU; 64 KB 45 s), now back to the bracket that opens it.
    text = ("[){}" * 200 + "\n") * 80          # 64 KB, a quarter of the largest file allowed
    start = time.process_time()
    message = refusal(text, STUBS["camera.glsl"])
    seconds = time.process_time() - start
    assert message.startswith(f"{DISPLAY}:1: a statement that the file does not end") and seconds < 2.0, seconds
    assert [d.kind for d in declarations("float[(2)] f(vec2 v) { return float[2](v.x, v.y); }\n")] == ["function"]


def chain_of_functions(count: int) -> str:
    """The ray_sphere solution whose function calls link{count - 1}(), which calls the link before it,
    down to link0(), which reads u_resolution."""
    links = ["float link0(float x) { return x * u_resolution.x; }\n"]
    links += [f"float link{i}(float x) {{ return link{i - 1}(x); }}\n" for i in range(1, count)]
    text = (SOLUTIONS_DIR / "ray_sphere.glsl").read_text()
    return text.replace("vec2 ray_sphere(", "".join(links) + "vec2 ray_sphere(").replace(
        "float b = dot(origin, dir);", f"float b = link{count - 1}(dot(origin, dir));")


@pytest.mark.parametrize("case", [c for c in hostile_cases() if "earlier" in c], ids=lambda case: case["name"])
def test_a_long_chain_of_calls_in_an_earlier_file_is_walked_in_bounded_time(tmp_path, case):
    # In a release the check reads the student's own earlier files, which the walker that finds the
    # readers of the view's uniforms goes through: linear in the calls, not a round a call.
    file, count = case["earlier"]
    (tmp_path / file).write_text(chain_of_functions(count))
    assert len([d for d in declarations((tmp_path / file).read_text()) if d.kind == "function"]) == count + 1
    loader = ShaderLoader(source_roots(tmp_path, release=True), interface_views(case["assignment"], load_specs()))
    assert loader.resolve(file, "test")[0] == (tmp_path / file).resolve()
    graded = load_spec(case["assignment"]).file
    start = time.process_time()
    with pytest.raises(SubmissionRuleError) as caught:
        check_student_source(case_bytes(case), f"assignments/{graded}", STUBS[graded], loader)
    seconds = time.process_time() - start
    print(f"{case['name']}: {seconds:.2f} s of CPU")
    assert case["score"] == 0 and seconds < case["cpu_seconds"], seconds
    assert all(fragment in str(caught.value) for fragment in case["messages"]), caught.value


# -- compile messages -----------------------------------------------------------------------------
def test_compile_messages_quote_a_shortened_line_and_give_the_stubs_signature():
    quoted = "       3 | " + "x" * 5000
    exc = ShaderCompileError([f"assignments/camera.glsl:3: error: syntax error\n{quoted}",
                              "framework/shaders/render.frag:9: error: " + "y" * 5000])
    text = compile_message(exc, "assignments/camera.glsl:", STUBS["camera.glsl"])
    assert text.splitlines() == ["assignments/camera.glsl:3: error: syntax error",
                                 quoted[:QUOTE_CHARS] + "... (5011 characters)",
                                 shorten("framework/shaders/render.frag:9: error: " + "y" * 5000)]
    missing = ShaderCompileError(["framework/shaders/render.frag:9: error: no function with name 'camera_ray'"])
    assert compile_message(missing, "assignments/camera.glsl:", STUBS["camera.glsl"]).endswith(
        "assignments/camera.glsl must define camera_ray with exactly this signature: "
        "vec3 camera_ray(vec2 pixel, vec2 resolution, vec3 forward, vec3 up, float fov_y)")
