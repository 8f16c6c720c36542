"""What to write instead of a preprocessor line, for the one-line refusal of a submission that
holds one (submission_rules.check_tokens): the rewrite without macros, for the line as written."""
from __future__ import annotations

import re

from ..glsl.reader import Token, directive_parts


def directive_rewrite(token: Token, after: tuple[Token, ...]) -> str:
    """What to write instead of a directive."""
    name, rest = directive_parts(token)
    switch = next(iter(re.findall(r"\b(?!defined\b)[A-Za-z_]\w*", rest)), "DEBUG_X")
    if name == "define":
        macro = re.match(r"([A-Za-z_]\w*)(\(([^)]*)\))?\s*(.*)", rest)
        if macro is None or (macro.group(2) is not None and not macro.group(4)):
            return "delete it"
        macro_name, params, value = macro.group(1), macro.group(3), macro.group(4) or "true"
        if params is not None:
            arguments = ", ".join(f"float {p.strip()}" for p in params.split(",") if p.strip())
            return f"write a function: float {macro_name}({arguments}) {{ return {value}; }}"
        if re.fullmatch(r"[A-Za-z_]\w*", value) and value not in ("true", "false"):
            return f"write {value} itself where you wrote {macro_name}"
        kind = "int" if re.fullmatch(r"[-+]?\d+", value) else "bool" if value in ("true", "false") else \
            (re.match(r"(vec[234]|mat[234]|ivec[234]|bool|int|float)\(", value) or [None, "float"])[1]
        return f"write const {kind} {macro_name} = {value};"
    if name in ("if", "ifdef", "ifndef", "elif"):
        if switch == "GL_ES":
            return "a precision guard: delete it with its #endif (every program is GLSL 330 core)"
        if name == "ifndef" and ("define", switch) == next((directive_parts(t) for t in after
                                                            if t.kind == "directive"), 0):
            return "an include guard: delete it with its #define and #endif (each file is included once)"
        if switch == "DEBUG_X" and name != "ifdef" and "DEBUG_X" not in rest:
            return "delete it with the code it switches off (a switch: const bool DEBUG_X = false; and if (DEBUG_X))"
        return f"write const bool {switch} = false; and if ({switch}) {{ ... }}"
    return {"else": "delete it with its #if", "endif": "delete it with its #if", "line": "delete it: messages name "
            "your file and line", "version": "delete it: every program starts with #version 330 core", "undef":
            "delete it: a submission has no macros to undefine", "include": 'keep the stub\'s #include "..." '
            'lines as they are, at the top'}.get(name, "delete it")
