"""A GLSL file seen through its interface: only the functions another file may call.

When the grader assembles a program for one assignment, the other assignments' files it
includes are cut down to what that assignment is allowed to use: `scattering_lut.glsl`
includes `scattering_slow.glsl` for `phase()` and `density()`, and gets those two functions
(and the helpers they call) without the slow integrators beside them. A call to a function
that was cut out is then a compile error, which the grader explains (grading/worker.py).

The cut works on the text: top-level function definitions are found by brace matching on
the source with its comments blanked out; everything that is not a function definition
(declarations, constants, preprocessor lines) is kept. Removed text becomes empty lines, so
every kept line keeps its line number.
"""
from __future__ import annotations

import re

_COMMENT_OR_STRING = re.compile(r"//[^\n]*|/\*.*?\*/", re.S)
_IDENTIFIER = re.compile(r"\b[A-Za-z_]\w*\b")
# The head of a function definition: qualifiers and return type, name, parameter list; the
# whole statement before its `{`.
_FUNCTION_HEAD = re.compile(r"\s*((?:\w+\s+)+?(\w+)\s*\([^;{}]*\))\s*", re.S)


def blank_comments(text: str) -> str:
    """The text with every comment replaced by spaces (newlines kept), so that positions and
    line numbers stay those of the original."""
    return _COMMENT_OR_STRING.sub(lambda m: re.sub(r"[^\n]", " ", m.group(0)), text)


def function_spans(text: str) -> dict[str, list[tuple[int, int]]]:
    """Top-level function definitions: name -> [(start, end)] character spans of the original
    text, from the start of the line of the signature to the closing brace (overloads give
    several spans). Brace depth is counted on the text with comments blanked."""
    code = blank_comments(text)
    spans: dict[str, list[tuple[int, int]]] = {}
    depth, head = 0, None
    statement_start = 0
    for index, char in enumerate(code):
        if char == "{":
            if depth == 0:
                head = _FUNCTION_HEAD.fullmatch(code, statement_start, index)
            depth += 1
        elif char == "}":
            depth -= 1
            if depth == 0:
                if head is not None:
                    start = code.rfind("\n", 0, head.start(1)) + 1     # from its line's start
                    spans.setdefault(head.group(2), []).append((start, index + 1))
                head = None
                statement_start = index + 1
            depth = max(depth, 0)
        elif char == ";" and depth == 0:
            statement_start = index + 1
        elif char == "\n" and depth == 0 and code[statement_start:index].lstrip().startswith("#"):
            statement_start = index + 1          # a preprocessor line ends at its newline
    return spans


def interface_view(text: str, exported: frozenset[str] | set[str]) -> str:
    """`text` with every top-level function removed except `exported` and the functions of
    the same file those call (transitively). Line numbers are kept."""
    spans = function_spans(text)
    code = blank_comments(text)
    calls = {name: {word for start, end in places for word in _IDENTIFIER.findall(code[start:end])}
             for name, places in spans.items()}
    kept, pending = set(), [name for name in exported if name in spans]
    while pending:
        name = pending.pop()
        if name in kept:
            continue
        kept.add(name)
        pending += [other for other in calls[name] if other in spans and other not in kept]
    removed = sorted(span for name, places in spans.items() if name not in kept for span in places)
    parts, at = [], 0
    for start, end in removed:
        parts.append(text[at:start])
        parts.append("\n" * text.count("\n", start, end))
        at = end
    parts.append(text[at:])
    return "".join(parts)


def defined_functions(text: str) -> set[str]:
    """Names of the top-level functions `text` defines."""
    return set(function_spans(text))
