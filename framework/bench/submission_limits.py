"""What the submission rules' bounds cost: checking and compiling files at the limits.

    python -m framework.bench.submission_limits

Prints, for the reference solutions and for synthetic files at the bounds of
grading/submission_rules.py (MAX_BYTES, MAX_LINES, MAX_NESTING), the size of each file, the
seconds the rules take to check it and, for the synthetic ones, the seconds the driver takes to
compile it into a small fragment shader (wall clock to the program's creation, Mesa's shader
cache disabled).
"""
from __future__ import annotations

import os
import time

from ..gl_context import create_context, renderer_name
from ..layout import SOLUTIONS_DIR
from ..programs import source_roots
from ..shader_source import ShaderLoader
from ..stubs import expected_stubs
from ..grading.submission_rules import MAX_BYTES, MAX_LINES, MAX_NESTING, SubmissionRuleError, check_student_source

VERTEX = "#version 330 core\nvoid main() { gl_Position = vec4(0.0, 0.0, 0.0, 1.0); }\n"


def fill(line, head: str = "", tail: str = "") -> str:
    """`head`, then lines line(0), line(1), ... as many as the byte and line bounds allow,
    then `tail`."""
    lines = [head]
    size, count = len(head) + len(tail), head.count("\n") + tail.count("\n")
    while True:
        next_line = line(len(lines) - 1)
        if size + len(next_line) > MAX_BYTES or count + 1 > MAX_LINES:
            break
        lines.append(next_line)
        size, count = size + len(next_line), count + 1
    return "".join(lines) + tail


def synthetic() -> dict[str, str]:
    """Files at the bounds; each defines float student(float x)."""
    nested = "(" * (MAX_NESTING - 2) + "x * 1.0001" + ")" * (MAX_NESTING - 2)      # the function's { is one
    return {
        "straight-line body": fill(lambda n: "    x = x * 1.0001 + sin(x) * 0.5 - cos(x * 2.0);\n",
                                   "float student(float x) {\n", "    return x;\n}\n"),
        "many small functions": fill(lambda n: f"float f{n}(float x) {{ return x * 1.5 + 2.0; }}\n",
                                     "", "float student(float x) { return x; }\n"),
        "brackets at the nesting bound": fill(lambda n: f"    x = {nested};\n", "float student(float x) {\n",
                                              "    return x;\n}\n"),
    }


def checked(text: str, name: str, stub: str) -> tuple[str | None, float]:
    start = time.perf_counter()
    try:
        result = check_student_source(text.encode("utf-8"), name, stub, ShaderLoader(source_roots())).text
    except SubmissionRuleError as exc:
        print(f"    refused: {exc}")
        result = None
    return result, time.perf_counter() - start


def main() -> None:
    stubs = expected_stubs()
    print("reference solutions: bytes, lines, seconds to check")
    for name, stub in stubs.items():
        text = (SOLUTIONS_DIR / name).read_text(encoding="utf-8")
        _, seconds = checked(text, name, stub)
        print(f"  {name:30s} {len(text.encode()):8d} {text.count(chr(10)):6d} {seconds:7.3f}")
    os.environ["MESA_SHADER_CACHE_DISABLE"] = "true"     # time the compiler, not Mesa's disk cache
    ctx = create_context()
    print(f"synthetic files at the bounds ({renderer_name(ctx)}): bytes, lines, seconds to check, to compile")
    for label, text in synthetic().items():
        source, check_seconds = checked(text, "synthetic.glsl", "")
        if source is None:
            continue
        fragment = ("#version 330 core\nout vec4 colour;\n" + source
                    + "void main() { colour = vec4(student(gl_FragCoord.x)); }\n")
        start = time.perf_counter()
        ctx.program(vertex_shader=VERTEX, fragment_shader=fragment).release()
        compile_seconds = time.perf_counter() - start
        print(f"  {label:30s} {len(text.encode()):8d} {text.count(chr(10)):6d} {check_seconds:7.3f} "
              f"{compile_seconds:7.2f}")
    ctx.release()


if __name__ == "__main__":
    main()
