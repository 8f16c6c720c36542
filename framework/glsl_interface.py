"""A GLSL file seen through its interface: only the functions another file may call, and what they use.

When the grader assembles a program for one assignment, the other assignments' files it
includes are cut down to what that assignment is allowed to use: `scattering_lut.glsl`
includes `scattering_slow.glsl` for `phase()` and `density()`, and gets those two functions
(and the helpers they call) without the slow integrators beside them. A call to a function
that was cut out is then a compile error, which the grader explains (grading/worker.py).

The cut works on the text as the one reader reads it (framework/glsl): a top-level
declaration (a function definition, a prototype, a `const` global, a struct) is kept only where
the exports need it, a preprocessor line only if it is an `#include` (the rules refuse a
student's file with any other), and the rest (uniforms, precision statements) as it is.
Removed text becomes empty lines, so every kept line keeps its line number. A helper kept
because an exported function uses it (a function, a constant, a struct) is renamed with the
prefix `__` and the file's first export, which no submission may write (grading/submission_rules.py): a student's own
earlier file, included in a release where Gradescope includes the solution's, cannot hand a
later file more to use than the exports, and a name of it cannot clash with the later file's.
"""
from __future__ import annotations

from bisect import bisect_left

from .glsl.declarations import Declaration, declarations
from .glsl.reader import include_target, lex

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
    """`text` with every top-level function, prototype, struct and `const` global removed except
    `exported` and what of the same file those use (transitively), that renamed helper_name();
    uniforms, inputs and outputs stay as they are. Line numbers are kept."""
    uses: dict[str, set[str]] = {}      # a declared name: the names its declarations mention
    for d, names in removable(text):
        uses.setdefault(d.name, set()).update(names)
    kept, pending = set(), [name for name in exported if name in uses]
    while pending:
        name = pending.pop()
        if name not in kept:
            kept.add(name)
            pending += [other for other in uses[name] if other in uses and other not in kept]
    helpers = kept - set(exported)
    if helpers:
        text = renamed(text, {name: helper_name(name, exported) for name in helpers})
        kept = (kept - helpers) | {helper_name(name, exported) for name in helpers}
    spans: dict[tuple[int, int], bool] = {}     # a statement of several declarators goes if none is kept
    for d, _ in removable(text):
        spans[d.start, d.end] = spans.get((d.start, d.end), False) or d.name in kept
    for token in lex(text):     # a preprocessor line but an include (in a file the rules refuse)
        if token.kind == "directive" and include_target(token) is None:
            spans[token.start, token.end] = False
    parts, at = [], 0
    for (start, end), keep in sorted(spans.items()):
        if not keep:
            parts += [text[at:start], "\n" * text.count("\n", start, end)]
            at = end
    parts.append(text[at:])
    return "".join(parts)


def removable(text: str) -> list[tuple[Declaration, list[str]]]:
    """The declarations a view may leave out, each from its first token to its last (two on one
    line are apart), with the names it mentions."""
    tokens = lex(text)
    starts = [t.start for t in tokens]
    found, after = [], 0        # after: the end of the declaration before
    for d in declarations(text):
        first, last = bisect_left(starts, max(d.start, after)), bisect_left(starts, d.end)
        if d.kind in ("function", "prototype", "struct") or d.kind == "variable" and "const" in d.words:
            found.append((d._replace(start=tokens[first].start),
                          [t.text for t in tokens[first:last] if t.kind == "name"]))
        after = max(after, d.end)
    return found


def helper_name(name: str, exported) -> str:
    """What a kept helper is called in the view: HELPER_PREFIX, the file's first export, the name
    (`__density_EPSILON`), so that two files' helpers of one name stay apart in a program."""
    return f"{HELPER_PREFIX}{min(exported)}_{name}"


def renamed(text: str, names: dict[str, str]) -> str:
    """`text` with every word of `names` outside comments replaced by its new name, but for the names
    of fields: a member selected after `.` (a swizzle `v.x`, a member of any struct) and a member
    declared in a struct of the file (`struct Hit { float t; }`), which a helper's name may match."""
    tokens = lex(text)
    parts, at, members = [], 0, None       # members: the depth of the struct body being read
    for index, token in enumerate(tokens):
        before = tokens[index - 1].text if index else ""
        after = tokens[index + 1].text if index + 1 < len(tokens) else ""
        if token.text == "{" and "struct" in (before, tokens[index - 2].text if index > 1 else ""):
            members = token.depth
        elif token.text == "}" and members is not None and token.depth < members:
            members = None
        field = before == "." or members == token.depth and after in (";", ",", "[")
        if token.kind == "name" and token.text in names and not field:
            parts += [text[at:token.start], names[token.text]]
            at = token.end
    return "".join(parts) + text[at:]


def defined_functions(text: str) -> set[str]:
    """Names of the top-level functions `text` defines."""
    return set(function_spans(text))
