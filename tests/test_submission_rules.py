"""The rules a student's GLSL file must follow before it is compiled (grading/submission_rules.py)."""
import errno
import os
import tempfile
import tomllib
from pathlib import Path

import pytest

from framework.grading.runner import grade_submission
from framework.grading.spec import load_spec
from framework.grading.submission_rules import (MAX_BYTES, MAX_EXPANDED_TOKENS, MAX_LINE_CHARS, MAX_LINES,
                                                MAX_MACRO_TOKENS, MAX_NESTING, QUOTE_CHARS, Directive,
                                                Expansion, StudentSource, SubmissionRuleError,
                                                check_student_source, framework_uniforms, parse_define,
                                                shaders_beside_submissions, shorten, uniforms_of)
from framework.grading.worker import compile_message
from framework.layout import SHADER_DIR, SOLUTIONS_DIR
from framework.shader_program import ShaderCompileError
from framework.shader_source import (MAX_INCLUDE_NAME, MAX_PROGRAM_BYTES, ShaderLoader, ShaderSourceError,
                                     SourceRoot)
from framework.stubs import expected_stubs

HOSTILE = Path(__file__).parent / "corpus" / "hostile"
STUBS = expected_stubs()
LUT_STUB = STUBS["scattering_lut.glsl"]
DISPLAY = "assignments/scattering_lut.glsl"


def check(text: str | bytes, stub: str = LUT_STUB) -> StudentSource:
    data = text if isinstance(text, bytes) else text.encode("utf-8")
    return check_student_source(data, DISPLAY, stub)


def refusal(text: str | bytes, stub: str = LUT_STUB) -> str:
    with pytest.raises(SubmissionRuleError) as caught:
        check(text, stub)
    message = str(caught.value)
    assert "\n" not in message and len(message) < 2 * QUOTE_CHARS + 150, message
    return message


# -- the reference files pass, far inside the bounds ----------------------------------------------
@pytest.mark.parametrize("file", sorted(STUBS))
def test_solutions_and_stubs_pass_unchanged_far_inside_the_bounds(file):
    for text in ((SOLUTIONS_DIR / file).read_text(encoding="utf-8"), STUBS[file]):
        checked = check_student_source(text.encode("utf-8"), file, STUBS[file])
        assert checked.text.startswith(text) and checked.notes == ()
        assert all(line.startswith("#undef ") for line in checked.text[len(text):].splitlines())
        lines = text.splitlines()
        assert len(text.encode()) * 20 < MAX_BYTES and len(lines) * 20 < MAX_LINES
        assert max(len(line) for line in lines) * 5 < MAX_LINE_CHARS


# -- 1. bounds ----------------------------------------------------------------------------------
def test_bounds_on_size_lines_and_line_length():
    assert refusal(b"//" * (MAX_BYTES // 2 + 1)).startswith(f"{DISPLAY}:1: the file is over {MAX_BYTES} bytes")
    assert refusal("\n" * (MAX_LINES + 1)).startswith(f"{DISPLAY}:{MAX_LINES + 1}: the file has {MAX_LINES + 1} lines")
    long_line = "const float x = 1.0;\n" + "x" * (MAX_LINE_CHARS + 1) + "\n"
    message = refusal(long_line)
    assert message.startswith(f"{DISPLAY}:2: the line has {MAX_LINE_CHARS + 1} characters")
    assert "xxxxxxxxxx" not in message          # the line itself is not quoted
    check("x" * MAX_LINE_CHARS + "\n" + "\n" * (MAX_LINES - 2))


# -- 2. encoding --------------------------------------------------------------------------------
def test_byte_order_mark_and_line_ends_are_read_with_a_note():
    checked = check(b"\xef\xbb\xbfconst float a = 0.0;\r\nconst float b = 0.0;\r\n")
    assert checked.text == "const float a = 0.0;\nconst float b = 0.0;\n"
    assert checked.notes == (f"{DISPLAY}: a UTF-8 byte-order mark was removed",
                             f"{DISPLAY}: Windows line ends (CRLF) read as LF")
    assert check(b"const float a = 0.0;\rconst float b = 0.0;\r").text == "const float a = 0.0;\nconst float b = 0.0;\n"
    assert check(b"const float a = 0.0;\rconst float b = 0.0;").notes == (f"{DISPLAY}: old Mac line ends (CR) read as LF",)


@pytest.mark.parametrize("data, line, message", [
    (b"const float a = 0.0;\nfloat\0 b;\n", 2, "NUL byte"),
    (b"const float a = 0.0;\n\n// \xff\xfe\n", 3, "not UTF-8"),
    (b"const float a = 0.0; \x1b[2J\n", 1, "U+001B"),
    ("const float a = 0.0;\n// x\u2028#define B 1\n".encode(), 2, "U+2028 (LINE SEPARATOR)"),
    ("// \u202e reversed\n".encode(), 1, "U+202E"),
    ("float caf\u00e9 = 1.0;\n".encode(), 1, "outside a comment; GLSL source is ASCII"),
    (b"\xef\xbb\xbf\xef\xbb\xbffloat a;\n", 1, "U+FEFF"),
])
def test_binary_non_utf8_control_and_non_ascii_code_are_refused(data, line, message):
    text = refusal(data)
    assert text.startswith(f"{DISPLAY}:{line}: ") and message in text, text


def test_non_ascii_in_comments_is_accepted():
    assert check("const float a = 0.0; // caf\u00e9, 10 \u00b5m\n").notes == ()


# -- 3. directives ------------------------------------------------------------------------------
@pytest.mark.parametrize("line, rule", [
    ("#version 330 core", "#version is not allowed"),
    ("  #  version 330", "#version is not allowed"),
    ("#line 40 7", "#line is not allowed"),
    ("#extension GL_ARB_gpu_shader5 : enable", "#extension is not allowed"),
    ("#pragma optimize(off)", "#pragma is not allowed"),
    ("/* hidden */ #pragma debug(on)", "#pragma is not allowed"),
    ("#import \"x\"", "is not a directive a submission may use"),
    ("#", "is not a directive a submission may use"),
])
def test_forbidden_and_unknown_directives_name_file_line_and_rule(line, rule):
    message = refusal(f"const float a = 0.0;\n{line}\nconst float b = 0.0;\n")
    assert message.startswith(f"{DISPLAY}:2: ") and rule in message, message


def test_only_the_stubs_includes_at_the_top_before_any_define():
    head = '#include "scattering_slow.glsl"\n#include "optical_depth_table.glsl" // the table\n'
    assert check(head + "#define N 4\nfloat f() { return float(N); }\n").text.endswith("#undef N\n")
    other = refusal('#include "camera.glsl"\n')
    assert other.startswith(f'{DISPLAY}:1: #include "camera.glsl": a submission may include only the files '
                            f'its stub includes ("optical_depth_table.glsl", "scattering_slow.glsl")')
    assert "(none)" in refusal('#include "geometry.glsl"\n', STUBS["camera.glsl"])
    assert "after a #define" in refusal('#define A 1\n#include "scattering_slow.glsl"\n')
    assert "inside #if" in refusal('#if 1\n#include "scattering_slow.glsl"\n#endif\n')
    assert "alone on its line" in refusal('#include "scattering_slow.glsl" /* x */\n')
    assert "alone on its line" in refusal("#include SCATTERING\n")
    hidden = refusal('/*\n#include "scattering_slow.glsl"\n*/\n')
    assert hidden.startswith(f"{DISPLAY}:2: an #include inside a comment is still read")


def test_a_long_include_name_is_quoted_short():
    message = refusal('#include "' + "a" * 300 + '"\n')
    assert message.startswith(f'{DISPLAY}:1: #include "aaaa') and "(300 characters)" in message
    assert "a" * 100 not in message


@pytest.mark.parametrize("name, owner", [
    ("METHOD_SLOW", "reserved for the scene's method"),
    ("METHOD_ANYTHING", "reserved for the scene's method"),
    ("HAS_TERRAIN", "reserved for the scene's features"),
    ("GL_ES", "reserved for GLSL"), ("__VERSION__", "reserved for GLSL"), ("gl_FragCoord", "reserved for GLSL"),
    ("SCATTERING", "an include alias of the framework"),
    ("IN_SCATTERING", "a macro of the framework"),
    ("OPTICAL_DEPTH_TO_SUN", "a macro of the framework"),
    ("optical_depth_lut", "a function of the stub"),
    ("defined", "the preprocessor's operator"),
])
def test_the_frameworks_names_cannot_be_defined_or_undefined(name, owner):
    head = '#include "scattering_slow.glsl"\n'
    for directive in (f"#define {name} 3", f"#define {name}(x) x", f"#undef {name}"):
        message = refusal(f"{head}{directive}\n")
        assert message.startswith(f"{DISPLAY}:2: #{directive.split()[0][1:]} {name}: ") and owner in message, message


def test_a_macro_named_like_a_framework_function_or_constant_is_the_files_own():
    # The includes come before the file's first #define and its macros are undefined at its
    # end, so such a macro changes the file's own code only.
    checked = check('#include "scattering_slow.glsl"\n#define PI 3.14159265358979\n'
                    '#define ray_sphere(o, d, r) vec2(-1.0)\nfloat f() { return PI; }\n')
    assert checked.text.endswith("#undef PI\n#undef ray_sphere\n")


def test_a_file_undefines_only_its_own_macros_and_all_of_them_at_its_end():
    assert "only the macros it defines itself" in refusal("#undef SOMETHING_ELSE\n")
    checked = check("#define B 2\n#define A(x) (x + B)\n#undef B\n#define B 3\nfloat f() { return A(1.0); }\n")
    assert checked.text.endswith("float f() { return A(1.0); }\n#undef B\n#undef A\n")
    assert check("const float f = 1.0;").text == "const float f = 1.0;\n"
    assert "needs a macro name" in refusal("#define\n")
    assert "parameters must be names" in refusal("#define F(a, 1) a\n")
    assert "token pasting" in refusal("#define CAT(a, b) a ## b\n")


@pytest.mark.parametrize("text, line, rule", [
    ("#if 1\nconst float a = 0.0;\n", 1, "this #if is not closed with #endif"),
    ("#define A\n#ifdef A\n#if 0\n#endif\n", 2, "this #if is not closed"),
    ("#endif\n", 1, "#endif without an #if"),
    ("#else\n", 1, "#else without an #if"),
    ("#if 1\n#else\n#else\n#endif\n", 3, "#else after the #else"),
    ("#if 1\n#else\n#elif 0\n#endif\n", 3, "#elif after the #else"),
])
def test_conditionals_balance_inside_the_file(text, line, rule):
    message = refusal(text)
    assert message.startswith(f"{DISPLAY}:{line}: ") and rule in message, message


def test_balanced_conditionals_are_accepted():
    check("#define A 1\n#ifndef A\n#  if defined(A) && 1\n#  elif 0\n#  else\n#  endif\n#endif\n#error no\n")


@pytest.mark.parametrize("text", [
    "#define FOO 1\n#if FOO == 1\n#endif\n",
    "#define TWICE(x) ((x) * 2)\n#define N 3\n#if TWICE(N) > 4 && TWICE(1) == 2\n#endif\n",
    "#define FOO\n#if defined FOO && defined(FOO) && defined ( FOO )\n#endif\n",
    "#define FOO 1\n#if FOO // unless METHOD_LUT\n#elif /* HAS_MIE */ 0\n#endif\n",
    "#define FOO 1\n#define BAR 0\n#if FOO && \\\n    !BAR\n#endif\n",
    "#define A 1\n#if A\n#define X 1\n#else\n#define Y 2\n#endif\n#ifdef X\n#elif defined(Y)\n#endif\n#ifndef Y\n#endif\n",
    "#define A B\n#define B A\n#if A\n#endif\n",
    "#define UNUSED HAS_MIE\n#define FLAG 1\n#if 0x10 > 2 && (1 << 3) == 8 && FLAG\n#endif\n",
    # the operand of defined is not expanded: its body may be any code
    "#define STEPS int(u_scale_height)\n#ifdef STEPS\n#elif defined(STEPS) || defined STEPS\n#endif\n",
    # the file's own names before they are defined, and after #undef: undefined in every program alike
    "#ifndef CAMERA_GLSL\n#define CAMERA_GLSL\nfloat f() { return 1.0; }\n#endif\n",
    "#ifndef USE_SIMPSON\n#define USE_SIMPSON 1\n#endif\n#if USE_SIMPSON\n#endif\n",
    "#define FOO 1\n#ifdef FOO\n#endif\n#undef FOO\n#ifdef FOO\n#elif FOO\n#endif\n",
])
def test_conditions_on_the_files_own_macros_are_accepted(text):
    check(text)


@pytest.mark.parametrize("text, line, directive, name", [
    ("#ifdef HAS_SHADOW\n#endif\n", 1, "ifdef", "HAS_SHADOW"),
    ("#ifndef RECORD\n#endif\n", 1, "ifndef", "RECORD"),
    ("#if defined(METHOD_LUT)\n#endif\n", 1, "if", "METHOD_LUT"),
    ("#if defined METHOD_SLOW\n#endif\n", 1, "if", "METHOD_SLOW"),
    ("#if STANDIN_CAMERA\n#endif\n", 1, "if", "STANDIN_CAMERA"),
    ("#define A 1\n#if A\n#elif defined(HAS_MIE)\n#endif\n", 3, "elif", "HAS_MIE"),
    ("#if __VERSION__ >= 330\n#endif\n", 1, "if", "__VERSION__"),
    ("#ifdef GL_ES\n#endif\n", 1, "ifdef", "GL_ES"),
    ("#define FOO 1\n#if FOO && \\\n    HAS_TERRAIN\n#endif\n", 2, "if", "HAS_TERRAIN"),
    ("#define TWICE(x) ((x) * 2)\n#if TWICE(METHOD_LUT)\n#endif\n", 2, "if", "METHOD_LUT"),
    ("#define FLAG HAS_SHADOW\n#if FLAG\n#endif\n", 2, "if", "HAS_SHADOW (in the expansion of FLAG)"),
    ("#define ON(x) defined(x) || defined(RECORD)\n#define N 1\n#if ON(N)\n#endif\n", 3, "if",
     "RECORD (in the expansion of ON)"),
    ("#define B 1\n#define A B\n#undef B\n#define B STANDIN_TERRAIN\n#if A\n#endif\n", 5, "if",
     "STANDIN_TERRAIN (in the expansion of A -> B)"),
    ("#if true\n#endif\n", 1, "if", "true"),
])
def test_conditions_naming_anything_but_the_files_own_macros_are_refused(text, line, directive, name):
    message = refusal(text)
    assert message.startswith(f"{DISPLAY}:{line}: #{directive} names {name}, which this file does not "
                              f"define: the framework's macros differ between the programs a file is compiled "
                              f"into"), message
    assert message.endswith("may not test them; define your own switch, e.g. #define USE_SIMPSON 1, "
                            "and test that"), message


def test_a_switch_the_file_never_defines_is_refused_with_how_to_define_it():
    message = refusal("// #define DEBUG\n#ifdef DEBUG\n#endif\n")
    assert message.startswith(f"{DISPLAY}:2: #ifdef names DEBUG, which this file does not define: a condition may "
                              f"test only the file's own macros"), message
    assert message.endswith("#define DEBUG 1 (or 0) in the file and test #if DEBUG"), message
    check("#define DEBUG 0\n#if DEBUG\n#endif\n")


@pytest.mark.parametrize("text, line, name", [
    ("const float a = 0.0;\nconst float where = float(__LINE__);\n", 2, "__LINE__"),
    ("#define HERE __LINE__\n", 1, "__LINE__"),
    ("int f() { return __FILE__; }\n", 1, "__FILE__"),
])
def test_line_and_file_macros_are_refused_anywhere_in_the_code(text, line, name):
    message = refusal(text)
    assert message.startswith(f"{DISPLAY}:{line}: {name} is not allowed: it tells where the file sits in the "
                              f"program it is compiled into"), message


def test_line_and_file_macros_in_comments_and_longer_names_are_accepted():
    check("// __LINE__ would differ\nconst float my__LINE__count = 1.0; /* __FILE__ */\n")


def test_an_undef_ends_a_macro_for_the_conditions_after_it():
    # After #undef FOO, the macro that expands to FOO names nothing of the file's any more.
    check("#define FOO 1\n#undef FOO\n#define FOO 2\n#if FOO == 2\n#endif\n")
    message = refusal("#define B HAS_MIE\n#define A B\n#undef B\n#define B 1\n#if A\n#endif\n#undef B\n"
                      "#define B HAS_MIE\n#if A\n#endif\n")
    assert message.startswith(f"{DISPLAY}:9: #if names HAS_MIE (in the expansion of A -> B)"), message


def test_conditions_on_long_macro_chains_are_refused_in_one_line():
    chain = "".join(f"#define B{i} B{i + 1}\n" for i in range(150)) + "#define B150 1\n#if B0\n#endif\n"
    assert refusal(chain).startswith(f"{DISPLAY}:152: macro B0 expands through more than")
    big = "#define BIG 1" + " \\\n" .join([""] + ["+ 1" * 300] * 5) + "\n"          # 3001 tokens
    tests = "#if BIG\n#endif\n" * 200                                                # 600 000 to visit
    message = refusal(big + tests)
    assert "the file's macros take too long to check; write functions instead" in message, message


@pytest.mark.parametrize("text, line, rule", [
    ("const float a = 0.0;\n/* not closed\nconst float b = 0.0;\n", 2, "this /* comment is not closed in the file"),
    ("const float a = 1.0 + \\\n  2.0;\n", 1, "only to continue a # directive"),
    ("// note \\\n#define A 1\n", 1, "only to continue a # directive"),
    ("#define A 1 // one \\\n#define B 2\n", 1, "may not hold a comment"),
    ("#define A 1 /\\\n/ comment\n", 1, "may not hold a comment"),
    ("#define A 1 \\  \n+ 2\n", 1, "spaces after the \\"),
    ("#define A 1 \\\n#pragma x\n", 1, "must be followed by the rest of the directive"),
    ("#define A 1 \\", 1, "must be followed by the rest of the directive"),
    ("#define A /* runs\n */ B B\n", 1, "must end on that line"),
])
def test_comments_and_continuations_cannot_hide_or_extend_directives(text, line, rule):
    message = refusal(text)
    assert message.startswith(f"{DISPLAY}:{line}: ") and rule in message, message


def test_a_comment_ending_in_a_backslash_before_a_comment_or_blank_line_is_accepted():
    # The compiler's preprocessor joins the next line to the comment: harmless when that line
    # is comment or blank anyway (ASCII art), refused where it is code the comment would swallow.
    check("// sun ---> \\\n//    ground\nconst float a = 1.0; // b \\\n\nconst float e = 2.0;\n")
    message = refusal("// sun ---> \\\nconst float swallowed = 1.0;\n")
    assert message.startswith(f"{DISPLAY}:1: a line may end in \\ only to continue"), message
    assert "before a blank or // comment line" in refusal("// last line \\")
    # In a block comment, joined, `*\\` and a line starting with / end the comment for the
    # compiler while it goes on for a reader: what followed was compiled unchecked.
    hidden = "/* a *\\\n/ #undef STANDIN_RAY_SPHERE\n*/\nconst float a = 1.0;\n"
    assert refusal(hidden).startswith(f"{DISPLAY}:1: a line may end in \\ only to continue")


def test_a_block_comment_may_end_its_lines_in_backslashes_where_no_end_can_form():
    check("/* a matrix, as LaTeX writes it:\n   a & b \\\\\n   c & d \\\n*/\nconst float a = 1.0;\n")
    assert "only to continue" in refusal("/* a *\\\n*/ const float a = 1.0;\n")


@pytest.mark.parametrize("text, rule", [
    # The compiler's preprocessor writes a call's expansion flush against what follows it.
    ("#define GLUE(x) x\nfloat f() { return GLUE(gl)_FragCoord.x; }\n", "a macro call's ) directly followed by a name"),
    ("#define GLUE(x) x\n#define HIDDEN GLUE(dis)card\n", "in a macro's body: a ) directly followed by a name"),
    # ... also where the ( follows a parameter: APPLY(ID, gl) is ID(gl)_FragCoord.
    ("#define ID(x) x\n#define APPLY(f, x) f(x)_FragCoord\n", "in a macro's body"),
    ("#define G gl\nfloat f() { return G/**/_FragCoord.x; }\n", "a comment between two names"),
])
def test_names_made_by_gluing_are_refused(text, rule):
    assert rule in refusal(text)
    check("float f(float x) { return (x)*2.0 + float(1) /* one */ + x; }\n")


def test_form_feed_and_vertical_tab_are_white_space():
    check("\f\nconst float a = 1.0;\v\n// page two\n\fconst float b = 2.0;\n")
    assert "U+0001" in refusal("const float a = 1.0;\x01\n")


def test_continued_defines_and_comments_in_directives_are_accepted():
    checked = check("#define SUM(a, b) \\\n    ((a) + (b))  // sum\n#define C /* c */ 3\n"
                    "/* a\n  #version 1 (in a comment)\n*/ float f() { return SUM(C, 1.0); }\n")
    assert checked.text.endswith("#undef SUM\n#undef C\n")


# -- 5. the framework's uniforms ------------------------------------------------------------------
def test_uniforms_are_read_with_arrays_qualifiers_and_several_names():
    text = ("uniform float u_a, u_b[2];\nlayout(location = 1) uniform highp vec3 u_c;\n// uniform float u_d;\n"
            "uniform Block { float u_e; };\nuniform float[3] u_f;\n")
    assert uniforms_of(text) == ["u_a", "u_b", "u_c", "u_f"]


def test_every_uniform_of_the_framework_shaders_and_probes_is_known():
    declared = {}                           # the shaders' uniform lines, read one by one
    for path in shaders_beside_submissions():
        for line in path.read_text(encoding="utf-8").splitlines():
            words = line.split("//")[0].replace(";", " ").split()
            if words[:1] == ["uniform"]:
                declared.setdefault(words[2].split("[")[0], f"framework/shaders/{path.name}")
    assert {"u_record_segment", "u_planet_radius", "u_scale_fit", "u_viewport_origin"} <= set(declared)
    known = framework_uniforms("camera.glsl")
    assert {name: known.get(name) for name in declared} == declared
    assert known["u_probe_in0"] == known["u_probe_in3"] == "framework/probe.py"


@pytest.mark.parametrize("text, line, name, where", [
    ("uniform sampler2D u_record_segment;\n", 1, "u_record_segment", "framework/shaders/standin.frag"),
    ("const float a = 0.0;\n  uniform float u_planet_radius;   // Ri\n", 2, "u_planet_radius", "framework/shaders/atmosphere.glsl"),
    ("layout(location = 3) uniform vec3 u_eye;\n", 1, "u_eye", "framework/shaders/atmosphere.glsl"),
    ("uniform float u_scale_fit[5];\n", 1, "u_scale_fit", "framework/shaders/atmosphere.glsl"),
    ("uniform float u_mie, my_scale;\n", 1, "u_mie", "framework/shaders/atmosphere.glsl"),
    ("const float a = 1.0,\n    u_mie_g;\n", 2, "u_mie_g", "framework/shaders/atmosphere.glsl"),
    ("float[2] u_rayleigh;\n", 1, "u_rayleigh", "framework/shaders/atmosphere.glsl"),
    ("vec3 u_sun_dir() { return vec3(1.0); }\n", 1, "u_sun_dir", "framework/shaders/atmosphere.glsl"),
    ("uniform sampler2D u_probe_in1;\n", 1, "u_probe_in1", "framework/probe.py"),
])
def test_declaring_a_framework_uniform_is_refused_in_the_students_file(text, line, name, where):
    message = refusal(text)
    assert message.startswith(f"{DISPLAY}:{line}: {name} is a uniform of the framework ({where}); do not declare "
                              f"it"), message


def test_parameters_locals_and_members_named_like_a_uniform_are_accepted():
    check("struct Ray { vec3 u_mie_g; };\nfloat f(float u_mie) { float u_rayleigh = u_mie; return u_rayleigh; }\n"
          "// uniform float u_mie;\nfloat g() { return u_planet_radius; }\n")


@pytest.mark.parametrize("name", ["u_resolution", "u_sun_dir", "u_eye", "u_view_samples", "u_record_segment",
                                  "u_probe_in0"])
def test_reading_a_uniform_of_the_view_or_the_test_is_refused(name):
    # u_resolution is 1 x 1 in a probe, u_sun_dir and u_eye differ from a probe's arguments:
    # a function that read them could tell a probe from a picture.
    message = refusal(f"float f(float x) {{\n    return x * {name}.x;\n}}\n")
    assert message.startswith(f"{DISPLAY}:2: {name} is a uniform of the view or the test"), message
    assert "is a uniform of the view or the test" in refusal(f"#define VIEW {name}\n")


# -- the top level read as written ---------------------------------------------------------------
# Mesa accepts a shader's own definition of a built-in function, and the framework's code
# compiled after the file (the stand-ins' main, the probes') then calls it: a stub camera that
# defined floor() to return the record's texel of the pixel took every scene test.
@pytest.mark.parametrize("text, line, name, why", [
    ("vec2 floor(vec2 p) { return p; }\n", 1, "floor", "a built-in function of GLSL"),
    ("const float a = 0.0;\nvec4 texelFetch(sampler2D s, ivec2 p, int l);\n", 2, "texelFetch", "a built-in function of GLSL"),
    ("struct\nclamp { const float x = 0.0; };\n", 2, "clamp", "a built-in function of GLSL"),
    ("void main() { }\n", 1, "main", "the program's entry point"),
    ("const vec3 WRONG = vec3(-1.0);\n", 1, "WRONG", "framework/shaders/standin.frag"),
    ("float ground_distance(vec3 p, vec3 d) { return 0.0; }\n", 1, "ground_distance",
     "framework/shaders/geometry.glsl"),
    ("const float a = 1.0, sun_blocked = 2.0;\n", 1, "sun_blocked", "a function of the framework"),
])
def test_declaring_a_builtin_main_or_a_framework_name_is_refused(text, line, name, why):
    message = refusal(text)
    assert message.startswith(f"{DISPLAY}:{line}: {name} is ") and why in message, message
    assert message.endswith("do not declare it: give yours another name"), message


def test_the_files_own_functions_and_helpers_are_declared_freely():
    checked = check("#define HALF_TURN 3.14159265\n#define SQ(x) ((x) * (x))\n#define COUNT 4\n"
                    "const float TURN = 2.0 * HALF_TURN;\nconst float W[COUNT] = float[COUNT](SQ(1.0), 1.0, 1.0, 1.0);\n"
                    "vec3 my_floor(vec3 v) { float floor_ = floor(v.x); return vec3(floor_); }\n"
                    "float optical_depth_lut(vec3 p, vec3 dir) { float texelFetch = 1.0; return texelFetch; }\n"
                    "const float list[2] = { 1.0, HALF_TURN };\n#undef HALF_TURN\n#undef SQ\n#undef COUNT\n")
    assert checked.text.startswith("#define HALF_TURN")


@pytest.mark.parametrize("text, line, rule", [
    # A macro standing for a declaration's name or type hides what is declared.
    ("#define FETCH texelFetch\nvec4 FETCH(sampler2D s, ivec2 p, int l) { return vec4(0.0); }\n", 2,
     "macro FETCH declares or names something at the top level"),
    ("#define REAL float\nREAL f() { return 1.0; }\n", 2, "macro REAL declares or names something"),
    # In a value, it may not end the declaration and start another.
    ("#define ONE 1.0; vec2 floor(vec2 p) { return p; } const float b = 1.0\nconst float a = ONE;\n", 2,
     "macro ONE may expand to `;` outside a function"),
    ("#define PAIR 1.0, floor = 2.0\nconst float a = PAIR;\n", 2, "macro PAIR may expand to `,`"),
    ("#define INNER 1.0; float b\n#define OUTER (INNER)\nconst float a = OUTER;\n", 3, "macro OUTER may expand to `;`"),
    ("#define ID(x) x\nconst float a = ID(1.0; float b = 2.0);\n", 2, "`;` in the arguments of macro ID"),
    ("const float a = (1.0; float b = 2.0);\n", 1, "`;` inside parentheses outside a function"),
    # A body with an unmatched brace could end a function and declare at the top level.
    ("#define OUT } vec2 floor(vec2 p) { return p; } void g() {\nvoid f() { OUT }\n", 1,
     "the body must close every brace it opens"),
    ("#define MY_VIEWPORT u_viewport_origin\nuniform vec2 MY_VIEWPORT;\n", 2,
     "macro MY_VIEWPORT declares or names something"),
])
def test_macros_outside_functions_stand_only_in_values(text, line, rule):
    message = refusal(text)
    assert message.startswith(f"{DISPLAY}:{line}: ") and rule in message, message


@pytest.mark.parametrize("text, word", [
    ("out vec4 debug_colour;\n", "`out` declares an input or output"),
    ("layout(location = 1) out vec4 more;\n", "`out` declares an input or output"),
    ("in vec2 v_pixel;\n", "`in` declares an input or output"),
    ("buffer Data { float x[]; };\n", "`buffer` declares an input or output"),
])
def test_inputs_outputs_and_buffers_are_refused(text, word):
    assert word in refusal(text)
    check("float f(in float a, out float b, inout float c) { b = a; c = a; return a; }\n")


@pytest.mark.parametrize("text, name, rule", [
    ("float f() { return gl_FragCoord.y < 1.0 ? 1.0 : 0.0; }\n", "gl_FragCoord", "the fragment's built-in variables"),
    ("float f() { gl_FragDepth = 0.5; return 1.0; }\n", "gl_FragDepth", "the fragment's built-in variables"),
    ("float f(float x) { return dFdx(x); }\n", "dFdx", "reads neighbouring fragments"),
    ("float f(float x) { return fwidth(x); }\n", "fwidth", "reads neighbouring fragments"),
    ("float f(float x) { if (x < 0.0) discard; return x; }\n", "discard", "drops the fragment"),
])
def test_words_that_tell_the_programs_apart_are_refused_outside_comments(text, name, rule):
    message = refusal(text)
    assert message.startswith(f"{DISPLAY}:1: {name} ") and rule in message, message
    check(f"// {name} in a comment\nfloat f(float my_{name}) {{ return 1.0; }}\n")


@pytest.mark.parametrize("text, line", [
    # Inside quotes the compiler's preprocessor reads no comment: this hid an #ifdef STANDIN_*
    # from the rules while the compiler took it.
    ('#if 0\n"/*"\n#endif\n#ifdef STANDIN_TERRAIN\n#define X 1\n// */\n#endif\n', 2),
    ("const float a = 1.0; ' /* '\n", 1),
])
def test_quotes_outside_comments_are_refused(text, line):
    message = refusal(text)
    assert message.startswith(f"{DISPLAY}:{line}: ") and "outside a comment: GLSL has no strings" in message, message


def test_quotes_in_comments_and_the_stubs_includes_are_accepted():
    check('#include "scattering_slow.glsl"   // the "slow"\n/* a "quoted /* word */ const float a = 1.0; // it\'s\n')
    assert "a quoted text in #define" in refusal('#define NAME "x"\n')


@pytest.mark.parametrize("text, rule", [
    # The compiler reads one group of an #if, and so do these rules (live_lines): a group left
    # open in a dead #if 0 no longer hides what follows (a texelFetch of its own took every
    # scene), and a dead `;` or `const` no longer changes how it reads.
    ("#if 0\nvoid unused() {\n#endif\nvec4 texelFetch(sampler2D s, ivec2 p, int l) { return vec4(0.0); }\n",
     "texelFetch is a built-in function"),
    ("#define ON 1\n#if ON\nvoid g() {\n#else\n}\n#endif\n", "a { that is not closed in the file"),
    ("#if 0\nconst float UNUSED =\n#endif\nvec4 texelFetch(sampler2D s, ivec2 p, int l);\n",
     "texelFetch is a built-in function"),
    ("#if 0\nconst float w[2] = float[2](\n#endif\n);\n", "a ) that closes no ("),
    ("vec4\n#if 0\n;\n#endif\ntexelFetch(sampler2D s, ivec2 p, int l);\n", "texelFetch is a built-in function"),
    ("#if 0\nconst\n#endif\nint calls = 0;\n", "calls is a global variable"),
    ("float f() {\n#if 0\n} const struct Unused {\n#endif\n    return 1.0;\n}\nint calls = 0;\n",
     "calls is a global variable"),
    ("int calls\n#if 0\n#endif\n= 0;\n", "calls is a global variable"),
    ("#define PASS(f) f\n#define DROP(x)\nfloat f() {\n#if 0\n)\n#endif\n    PASS(DROP)({)\n}\n",
     "`{` inside parentheses"),
])
def test_the_groups_the_compiler_skips_are_not_read(text, rule):
    assert rule in refusal(text)


def test_groups_that_open_the_same_in_each_are_accepted():
    # Two headers of one loop, or of one function, one in each group.
    check("#define CAREFUL 1\nfloat f(float x) {\n    float s = 0.0;\n#if CAREFUL\n"
          "    for (int i = 0; i < 8; ++i) {\n#else\n    for (int i = 0; i < 4; ++i) {\n#endif\n"
          "        s += x;\n    }\n    return s;\n}\n#if CAREFUL\nfloat g(float x) {\n#else\n"
          "float g(float y) {\n#endif\n    return 1.0;\n}\n")


def test_balanced_if_groups_are_read_like_any_code():
    check("#define FAST 1\n#if FAST\nfloat f(float x) { return x; }\n#else\nfloat f(float x) {\n"
          "    return x * 1.0;\n}\n#endif\n#if 0\n#error \"not done\": don't\n#endif\n")
    assert "vec4 texelFetch" not in check("#define ON 1\n#if ON\n#endif\n").text
    dead = "#define ON 1\n#if ON\nconst float a = 1.0;\n#else\nvec4 texelFetch(sampler2D s, ivec2 p, int l);\n#endif\n"
    check(dead)                             # the compiler never reads the #else
    message = refusal(dead.replace("#define ON 1", "#define ON 0"))
    assert "texelFetch is a built-in function of GLSL" in message, message
    assert "cannot be evaluated (division by zero)" in refusal("#if 1 / 0\n#endif\n")
    check("#if 0\nfloat draft( {\n#endif\n#define HIGH 0\n#if HIGH\nhighp\n#endif\nfloat g() { return 1.0; }\n")


@pytest.mark.parametrize("text, rule", [
    # A macro may drop or repeat its arguments: braces there are not the ones compiled.
    ("#define DROP(x)\nfloat f() {\n    DROP({)\n    return 1.0;\n}\n", "`{` inside parentheses"),
    ("#define TWICE(x) x x\nfloat f() {\n    TWICE(})\n    return 1.0;\n}\n", "`}` inside parentheses"),
    # ... also through a name that expands to such a macro
    ("#define PASS(f) f\n#define DROP(x)\nfloat f() {\n    PASS(DROP)({)\n}\n", "`{` inside parentheses"),
    ("#define KEEP(x) x\nfloat f() {\n    KEEP(return 1.0;)\n}\n", "`;` in the arguments of macro KEEP"),
])
def test_braces_in_brackets_and_semicolons_in_macro_arguments_are_refused(text, rule):
    message = refusal(text)
    assert message.startswith(f"{DISPLAY}:") and rule in message, message


@pytest.mark.parametrize("text, name", [
    ("float calls;\nfloat f() { calls += 1.0; return calls; }\n", "calls"),
    ("const float a = 1.0;\nvec3 last_seen = vec3(0.0);\n", "last_seen"),
    ("int counter[4];\n", "counter"),
    ("struct Calls { int n; } calls = Calls(0);\n", "calls"),
])
def test_a_global_variable_must_be_const(text, name):
    # A function that counted its calls told a probe (one call a fragment) from a picture.
    assert f"{name} is a global variable: make it const" in refusal(text)


def test_a_uniform_of_the_files_own_is_refused():
    # Unset, a sampler reads texture unit 0: in a probe, the probe's own inputs.
    assert "peek is a uniform of the file's own" in refusal("uniform sampler2D peek;\n")
    assert "Block is a uniform of the file's own" in refusal("uniform Block { float x; };\n")


def test_consts_uniforms_precision_and_macros_in_parentheses_are_accepted():
    check("precision highp float;\nprecision highp int;\nconst float A = 1.0, B = 2.0;\n"
          "#define WEIGHTS 1.0, 2.0\nconst float W[2] = float[2](WEIGHTS);\n"
          "struct Pair { float a; float b; };\nconst Pair P = Pair(1.0, 2.0);\n")
    assert "may expand to `,`" in refusal("#define WEIGHTS 1.0, 2.0\nconst float W = WEIGHTS;\n")


# -- 4. expansion -------------------------------------------------------------------------------
def expansion(defines: str) -> Expansion:
    """An Expansion with the #defines of `defines` (one a line)."""
    e = Expansion()
    for number, line in enumerate(defines.splitlines(), start=1):
        rest = line.split("define", 1)[1].strip()
        e.define(rest.split("(")[0].split()[0], parse_define(Directive(number, number, "define", rest, line), "t"))
    return e


def test_expansion_estimates_match_hand_counts():
    # ((x)*(x)): 7 tokens of its own and two copies of the argument.
    square = expansion("#define SQR(x) ((x)*(x))")
    assert square.size(["SQR", "(", "a", ")"]) == (9, False)
    assert square.size(["SQR", "(", "SQR", "(", "a", ")", ")"])[0] == 7 + 2 * 9
    assert square.size(["SQR", "+", "1"])[0] == 3       # a function-like name without ( stays
    doubling = expansion("#define A0 x\n#define A1 A0 A0\n#define A2 A1 A1\n#define D(x) x x")
    assert doubling.size(["A2"]) == (4, False)
    assert doubling.size("D ( D ( D ( A1 ) ) )".split())[0] == 2 ** 3 * 2
    # A macro met inside its own expansion is not expanded again: A -> B B -> (A A) (A A).
    assert expansion("#define A B B\n#define B A A").size(["A"])[0] == 4
    # An expansion ending with a function-like name takes the (...) after it: E(E(y)) is
    # D(D(y)), y y y y; the estimate counts the name D too: 1 + (0 + 2 x (1 + (0 + 2 x 1))).
    assert expansion("#define D(x) x x\n#define E D").size("E ( E ( y ) )".split())[0] == 1 + 2 * (1 + 2 * 1)
    # F(y)(z) is y D(z), y z z (3 tokens). The estimate: F(y), its D and y, then the (z) after
    # it as a call of the largest function-like macro: largest base 1 (F's), repeat 2 (D's).
    trailing = expansion("#define D(x) x x\n#define F(x) x D")
    assert trailing.size("F ( y ) ( z )".split())[0] == 2 + (1 + 2 * 1)
    # ... nested, it doubles at each level like D itself.
    assert trailing.size("F ( y ) ( F ( y ) ( z ) )".split())[0] == 2 + (1 + 2 * (2 + (1 + 2 * 1)))


def test_macro_bombs_are_refused_in_one_line():
    doubling = "#define A0 x\n" + "".join(f"#define A{i} A{i - 1} A{i - 1}\n" for i in range(1, 22))
    first_over = next(i for i in range(22) if 2 ** i > MAX_MACRO_TOKENS)
    message = refusal(doubling)
    assert message.startswith(f"{DISPLAY}:{first_over + 1}: #define A{first_over} could expand to more than")
    nested = "#define D(x) x x\nconst float a = D(D(D(D(D(D(D(D(D(D(D(D(D(D(D(D(D(D(1.0))))))))))))))))));\n"
    assert refusal(nested).startswith(f"{DISPLAY}:2: with its macros the file would expand to more than "
                                      f"{MAX_EXPANDED_TOKENS} tokens")
    across_lines = "#define D(x) x x\nconst float a = " + "D(\n" * 18 + "1.0" + ")" * 18 + ";\n"
    assert f"would expand to more than {MAX_EXPANDED_TOKENS}" in refusal(across_lines)
    condition = "#define A0 1\n" + "".join(f"#define A{i} A{i - 1}+A{i - 1}\n" for i in range(1, 13))
    assert refusal(condition + "#if " + " + ".join(["A12"] * 60) + "\n#endif\n").startswith(f"{DISPLAY}:14: ")
    chain = "".join(f"#define B{i} B{i + 1}\n" for i in range(150)) + "const float b = B0;\n"
    assert "expands through more than" in refusal(chain)
    trailing = "#define D(x) x x\n#define F(x) x D\nconst float c = " + "F(c)(" * 40 + "1.0" + ")" * 40 + ";\n"
    assert f"would expand to more than {MAX_EXPANDED_TOKENS}" in refusal(trailing)


def test_macro_bodies_and_calls_keep_their_parentheses_together():
    assert "close every parenthesis" in refusal("#define OPEN D(\n")
    assert "close every parenthesis" in refusal("#define CLOSE )\n")
    assert "close every parenthesis" in refusal("#define TURN ) (\n")
    message = refusal("#define D(x) x x\nconst float a = D(1.0\n#define B 2\n);\n")
    assert message.startswith(f"{DISPLAY}:3: a macro's arguments would go on past this line")
    assert "would go on past" in refusal("#define D(x) x x\n#define E D\nconst float a = E\n#define B 2\n(1.0);\n")
    check("#define B 1\nfloat f(float a, float b) { return a; }\nconst float a = f(1.0,\n#ifdef B\n  2.0\n#else\n 3.0\n#endif\n);\n")


def test_moderate_macros_are_accepted():
    check("#define SQR(x) ((x)*(x))\n#define N 8\nfloat f(float a) { return SQR(SQR(a)) * float(N); }\n"
          "#define A B\n#define B A\nfloat g() { return 0.0; }\n")


def test_brackets_nested_too_deep_are_refused():
    check("const float a = " + "(" * MAX_NESTING + "1.0" + ")" * MAX_NESTING + ";\n")
    message = refusal("const float a = " + "(" * (MAX_NESTING + 1) + "1.0" + ")" * (MAX_NESTING + 1) + ";\n")
    assert message.startswith(f"{DISPLAY}:1: brackets nested more than {MAX_NESTING} deep")


def test_shorten_cuts_long_lines_and_says_how_long():
    assert shorten("short") == "short"
    assert shorten("x" * QUOTE_CHARS) == "x" * QUOTE_CHARS
    cut = shorten("y" * 400_000)
    assert cut == "y" * QUOTE_CHARS + "... (400000 characters)"
    assert shorten("z" * 50, limit=10) == "z" * 10 + "... (50 characters)"


# -- end to end: the hostile corpus through the grader --------------------------------------------
@pytest.fixture(scope="session", autouse=True)
def reference_cache(tmp_path_factory):
    """One cache of solution renders for the whole run, shared with the worker processes."""
    os.environ["ATMOS_CACHE"] = str(tmp_path_factory.mktemp("atmos-cache"))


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
    else:
        data = (HOSTILE / case["file"]).read_bytes()
    if case.get("crlf"):
        data = data.replace(b"\n", b"\r\n")
    if case.get("bom"):
        data = b"\xef\xbb\xbf" + data
    return data


@pytest.mark.parametrize("case", hostile_cases(), ids=lambda case: case["name"])
def test_hostile_submissions_score_as_listed_with_a_clear_message(tmp_path, case):
    spec = load_spec(case["assignment"])
    folder = tmp_path / "assignments"
    folder.mkdir()
    data = case_bytes(case)
    (folder / spec.file).write_bytes(data)
    graded = grade_submission(folder, [case["assignment"]]).assignments[0]
    everything = "\n".join([graded.problem] + [t.output for t in graded.tests])
    assert graded.score == case["score"], everything
    for fragment in case["messages"]:
        assert fragment in graded.tests[0].output, graded.tests[0].output
    for line in data.decode("utf-8", "replace").splitlines():
        assert line[:QUOTE_CHARS + 10] not in everything or len(line) <= QUOTE_CHARS + 10
    assert "atmos-grade" not in everything and tempfile.gettempdir() + "/" not in everything


# -- the loader and the compile messages ----------------------------------------------------------
def test_include_names_are_bounded_and_unreadable_ones_name_no_path(tmp_path, monkeypatch):
    loader = ShaderLoader([SourceRoot.of(tmp_path, "assignments")])
    with pytest.raises(ShaderSourceError) as caught:
        loader.resolve("a" * 300, "assignments/camera.glsl:1")
    assert str(caught.value) == (f'assignments/camera.glsl:1: #include "{"a" * 40}...": an include name has '
                                 f'at most {MAX_INCLUDE_NAME} characters (this one 300)')

    def too_long(path):
        raise OSError(errno.ENAMETOOLONG, os.strerror(errno.ENAMETOOLONG), str(path))
    monkeypatch.setattr(Path, "exists", too_long)
    with pytest.raises(ShaderSourceError) as caught:
        loader.resolve("b.glsl", "assignments/camera.glsl:2")
    assert str(caught.value) == ('assignments/camera.glsl:2: #include "b.glsl": cannot be read '
                                 f'({os.strerror(errno.ENAMETOOLONG)})')


def test_assembled_programs_are_bounded(tmp_path):
    loader = ShaderLoader([SourceRoot.of(tmp_path, "assignments")])
    assert loader.load_text("// x\n" * 1000, "probe").text == "// x\n" * 1000
    with pytest.raises(ShaderSourceError, match=f"probe: the assembled program has {MAX_PROGRAM_BYTES + 1} "
                                                f"characters; the limit is {MAX_PROGRAM_BYTES}"):
        loader.load_text("x" * MAX_PROGRAM_BYTES, "probe")


def test_compile_messages_quote_a_shortened_line():
    quoted = "       3 | " + "x" * 5000
    exc = ShaderCompileError([f"assignments/camera.glsl:3: error: syntax error\n{quoted}",
                              "framework/shaders/render.frag:9: error: " + "y" * 5000])
    text = compile_message(exc, "assignments/camera.glsl:", STUBS["camera.glsl"])
    assert text.splitlines() == ["assignments/camera.glsl:3: error: syntax error",
                                 quoted[:QUOTE_CHARS] + "... (5011 characters)",
                                 shorten("framework/shaders/render.frag:9: error: " + "y" * 5000)]


def test_a_file_may_define_the_macros_of_its_own_solution_not_those_of_another(tmp_path, monkeypatch):
    import framework.grading.submission_rules as rules
    (tmp_path / "camera.glsl").write_text("#define CAMERA_STEPS 4\n")
    (tmp_path / "terrain.glsl").write_text("#define TERRAIN_STEPS 4\n")
    monkeypatch.setattr(rules, "SOLUTIONS_DIR", tmp_path)
    rules.framework_names.cache_clear()
    try:
        stub = "#define CAMERA_STEPS 4\nvec3 camera_ray(vec2 pixel) { return vec3(0.0); }\n"
        check_student_source(b"#define CAMERA_STEPS 8\n", "assignments/camera.glsl", stub)
        with pytest.raises(SubmissionRuleError, match="TERRAIN_STEPS is a macro of the framework "
                                                      r"\(assignment file terrain.glsl\)"):
            check_student_source(b"#define TERRAIN_STEPS 8\n", "assignments/camera.glsl", stub)
        with pytest.raises(SubmissionRuleError, match="camera_ray is a function of the stub"):
            check_student_source(b"#define camera_ray(p) p\n", "assignments/camera.glsl", stub)
    finally:
        rules.framework_names.cache_clear()


def test_a_release_and_the_staffs_repository_refuse_the_same_names(tmp_path):
    # A release has no staff-only shaders: a helper named like one of their functions
    # (horizon_distance) was accepted by a release's grader and refused on Gradescope.
    from framework.course.release import staff_only_shaders
    release_shaders = tmp_path / "shaders"
    release_shaders.mkdir()
    for path in SHADER_DIR.glob("*.*"):
        if path.name not in staff_only_shaders():
            (release_shaders / path.name).write_bytes(path.read_bytes())
    assert ([p.name for p in shaders_beside_submissions(release_shaders)]
            == [p.name for p in shaders_beside_submissions()])
    assert not {"display.frag", "scattering_lut_horizon.glsl"} & {p.name for p in shaders_beside_submissions()}
    check("float horizon_distance(float r, float top) { return sqrt(r * r - top * top); }\n"
          "vec3 exponential(vec3 x) { return x; }\n")


@pytest.mark.parametrize("text, rule", [
    # A line whose # is inside a block comment is no directive: a quote there is code.
    ('#if 0\n/*\n# */ " /*\n#endif\n', "outside a comment: GLSL has no strings"),
    # The compiler's preprocessor counts only parentheses: `]` does not close PASS(DROP)'s.
    ("#define PASS(f) f\n#define DROP(x)\nfloat f() {\n    PASS(DROP)(] {)\n}\n", "`{` inside parentheses"),
    # A word split by a directive's continuation is one word to the compiler.
    ("#define FRAG_Y g\\\nl_FragCoord.y\n", "gl_FragCoord is not allowed"),
    ("#define SIZE u_reso\\\nlution\n", "u_resolution is a uniform of the view or the test"),
    ("#define DROP dis\\\ncard\n", "discard drops the fragment"),
])
def test_what_the_compiler_reads_as_one_line_or_one_token_is_read_so(text, rule):
    assert rule in refusal(text)


def test_a_parenthesis_of_code_may_touch_the_next_word():
    check("float f(float d) {\n    if (d < 0.0)return 0.0;\n    return d;\n}\n")


@pytest.mark.parametrize("text, rule", [
    # A macro's ] closed the file's [ for the compiler while the rules thought it open, and
    # what followed (a call counter, a global named floor) was not read as a declaration.
    ("const float[1] K = float[1](0.0);\n#define M 1]\n#define N = bvec2(true)[0\nfloat[M calls N] ? K : K;\n",
     "close every bracket it opens"),
    ("const float[1] K = float[1](0.0);\n#define F(x) x\n#define EQ =\nfloat[F(1] calls EQ bvec2(true)[0)] ? K : K;\n",
     "close a [ they did not open"),
    ("const float a = (float[1](1.0)[0)];\n", "closes a `[`"),
])
def test_brackets_close_in_the_order_they_open(text, rule):
    assert rule in refusal(text)
    check("const float[2] W = float[2](1.0, 2.0);\nconst float X = W[int(W[0])];\n#define AT(a, i) a[i]\n"
          "float f() { return AT(W, 1) + float[2](W[0], W[1])[0]; }\n")
