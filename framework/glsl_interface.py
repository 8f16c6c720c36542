"""A GLSL file seen through its interface: only the functions another file may call.

When the grader assembles a program for one assignment, the other assignments' files it
includes are cut down to what that assignment is allowed to use: `scattering_lut.glsl`
includes `scattering_slow.glsl` for `phase()` and `density()`, and gets those two functions
(and the helpers they call) without the slow integrators beside them. A call to a function
that was cut out is then a compile error, which the grader explains (grading/worker.py).

The cut works on the text as the one reader reads it (framework/glsl): a top-level function
definition runs from the start of its signature's line to its closing brace; everything that
is not a function definition (declarations, constants, preprocessor lines) is kept. Removed
text becomes empty lines, so every kept line keeps its line number. A helper kept because an
exported function calls it is renamed with the prefix `__`, which no submission may write
(grading/submission_rules.py): a student's own earlier file, included in a release where
Gradescope includes the solution's, cannot hand a later file more to call than the exports.
"""
from __future__ import annotations

from .glsl.declarations import declarations
from .glsl.reader import lex

HELPER_PREFIX = "__"           # a helper of the exports, which only they can call


def function_spans(text: str) -> dict[str, list[tuple[int, int]]]:
    """Top-level function definitions of a decoded text: name -> [(start, end)] character
    spans, from the start of the line of the signature to the closing brace (overloads give
    several spans)."""
    spans: dict[str, list[tuple[int, int]]] = {}
    for d in declarations(text):
        if d.kind == "function":
            spans.setdefault(d.name, []).append((d.start, d.end))
    return spans


def interface_view(text: str, exported: frozenset[str] | set[str]) -> str:
    """`text` with every top-level function removed except `exported` and the functions of
    the same file those call (transitively), those renamed HELPER_PREFIX + name. Line numbers
    are kept."""
    calls: dict[str, set[str]] = {}
    for d in declarations(text):
        if d.kind == "function":
            calls.setdefault(d.name, set()).update(d.calls)
    kept, pending = set(), [name for name in exported if name in calls]
    while pending:
        name = pending.pop()
        if name not in kept:
            kept.add(name)
            pending += [other for other in calls[name] if other in calls and other not in kept]
    helpers = kept - set(exported)
    if helpers:
        text = renamed(text, helpers)
        kept = (kept - helpers) | {HELPER_PREFIX + name for name in helpers}
    functions = [d for d in declarations(text) if d.kind == "function"]
    parts, at = [], 0
    for d in functions:
        if d.name not in kept:
            parts += [text[at:d.start], "\n" * text.count("\n", d.start, d.end)]
            at = d.end
    parts.append(text[at:])
    return "".join(parts)


def renamed(text: str, names: set[str]) -> str:
    """`text` with every word of `names` outside comments given HELPER_PREFIX."""
    parts, at = [], 0
    for token in lex(text):
        if token.kind == "name" and token.text in names:
            parts += [text[at:token.start], HELPER_PREFIX]
            at = token.start
    return "".join(parts) + text[at:]


def defined_functions(text: str) -> set[str]:
    """Names of the top-level functions `text` defines."""
    return set(function_spans(text))
