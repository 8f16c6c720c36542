"""What to write without macros instead of a refused preprocessor line, as submission_rules shows it."""
import re

from ..glsl.declarations import declarations
from ..glsl.reader import Token, directive_parts
from ..layout import SHADER_DIR

# What atmosphere.glsl declares, which every program includes: a `#define PI` is the framework's PI.
IN_EVERY_PROGRAM = frozenset(d.name for d in declarations((SHADER_DIR / "atmosphere.glsl").read_text()))


def directive_rewrite(token: Token, after: tuple[Token, ...]) -> str:
    name, rest = directive_parts(token)
    switch = next(iter(re.findall(r"\b(?!defined\b)[A-Za-z_]\w*", rest)), "")
    if name == "define":
        macro = re.match(r"([A-Za-z_]\w*)(?:\(([^)]*)\))?\s*(.*)", rest)
        if macro is None or macro[2] is not None and not macro[3]:
            return "delete it"
        macro_name, params, value = macro[1], macro[2], macro[3] or "true"
        if macro_name in IN_EVERY_PROGRAM:
            return f"delete it: the framework's atmosphere.glsl has {macro_name}, in every program"
        if params is not None:
            arguments = ", ".join(f"float {p.strip()}" for p in params.split(",") if p.strip())
            return f"write a function: float {macro_name}({arguments}) {{ return {value}; }}"
        if re.fullmatch(r"[A-Za-z_]\w*", value) and value not in ("true", "false"):
            return f"write {value} itself where you wrote {macro_name}"
        constructor = re.match(r"(vec[234]|mat[234]|ivec[234]|bool|int|float)\(", value)
        kind = "int" if re.fullmatch(r"[-+]?\d+", value) else "bool" if value in ("true", "false") else \
            constructor[1] if constructor else "float"
        return f"write const {kind} {macro_name} = {value};"
    if name in ("if", "ifdef", "ifndef", "elif"):
        if switch == "GL_ES":
            return "a precision guard: delete it with its #endif (every program is GLSL 330 core)"
        following = next((directive_parts(t) for t in after if t.kind == "directive"), None)
        if name == "ifndef" and following == ("define", switch):
            return "an include guard: delete it with its #define and #endif (each file is included once)"
        if not switch:
            return "delete it with the code it switches off"
        return f"write const bool {switch} = false; and if ({switch}) {{ ... }}"
    return {"line": "delete it: messages name your file and line",
            "version": "delete it: every program starts with #version 330 core",
            "undef": "delete it: a submission has no macros to undefine",
            "include": "keep the stub's #include lines as they are, at the top"}.get(name, "delete it")
