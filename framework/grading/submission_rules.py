"""What a student's GLSL file must be before the grader compiles it.

A student's file is compiled inside programs the framework assembles (render.frag, the probes,
the scene tests' stand-ins, the table builder), so the preprocessor would let it reach code
that is not the student's: undefine the scene's method and draw another, move compiler
messages to another file with `#line`, leave a comment or an `#if` open into the framework's
code that follows, or test a macro the framework defines in some of those programs only
(METHOD_*, STANDIN_*, RECORD, HAS_*) to behave one way under the probes and another in the
scene. The rules here keep a file's preprocessor effects inside the file, make it compile
the same way in every program, bound the work it can ask of the compiler, and read its text
the same way on every system:

1. bounds first: at most MAX_BYTES, MAX_LINES lines, MAX_LINE_CHARS characters a line;
2. UTF-8 without NUL bytes or control characters (a byte-order mark is removed, CRLF and lone
   CR line ends are read as LF, each with a note); outside comments only ASCII;
3. directives: only #define, #undef, #if, #ifdef, #ifndef, #elif, #else, #endif, #error and the
   stub's own `#include "..."` lines (at the top level, before the file's first #define);
   no macro named like one of the framework's macros; conditionals and comments closed
   inside the file; a `\\` line end only inside a directive, or in a // comment before a
   blank or // comment line; no `"` or `'` outside comments but in those #include lines and
   #error (the compiler's preprocessor reads no comment inside quotes); every macro the file
   defines is undefined at its end; macro bodies close the parentheses and braces they open;
   the condition of an #if, #elif, #ifdef or #ifndef holds only numbers, operators, `defined`
   and names the file itself defines (anywhere: an include guard tests its name before it is
   defined, and such a name is undefined there in every program alike), and the bodies of the
   macros it expands (not the operands of `defined`) no other names either, parameters
   aside: never __VERSION__, GL_ES or a macro of the framework's (check_condition);
4. words that tell the programs apart or reach past a function's value, anywhere outside
   comments, on logical lines (a directive's continuations joined): __LINE__, __FILE__, gl_*
   variables, derivatives, `discard`, and no name glued out of a macro's expansion (a macro
   call's `)` or a comment directly before a name) (check_words);
5. macro expansion bounded: a conservative estimate of every macro's expansion, and of the
   whole file's, must stay under MAX_MACRO_TOKENS and MAX_EXPANDED_TOKENS (Expansion); a
   macro call's arguments end before the next directive, so that every call the compiler
   will expand is seen whole;
6. the top level read as written (check_top_level): macros there only in values, no braces
   inside parentheses and no semicolons in a macro call's arguments, read in the groups of
   each #if the compiler keeps (live_lines evaluates the conditions, grading/conditions.py:
   by rule 3 they have the same value in every program), no inputs, outputs or uniforms of
   the file's
   own, no global variable that is not const, and no declaration of a framework uniform, of
   a GLSL built-in function (Mesa lets a shader replace one, in the framework's code too),
   of `main`, or of a name of the framework's files beside it (shaders_beside_submissions)
   or of the other assignments' files;
7. of the framework's uniforms only the atmosphere's and the planet's may be read
   (PHYSICS_UNIFORMS, check_uniform_reads): the others differ between the probes and the
   pictures.

Every message is one line, "<file>:<line>: <the rule, what to do>", quoting at most
QUOTE_CHARS characters of any line (shorten()).
"""
from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from ..layout import SHADER_DIR, SOLUTIONS_DIR
from ..methods import ALL_METHODS
from .conditions import ConditionError, evaluate
from .glsl_builtins import BUILTIN_FUNCTIONS, NEIGHBOUR_FUNCTIONS

MAX_BYTES = 256 * 1024          # the largest reference solution is under 5 KB
MAX_LINES = 5000                # ... and under 100 lines
MAX_LINE_CHARS = 1000           # ... of at most 105 characters
MAX_NESTING = 64                # ( [ { open at once; the solutions need fewer than 10
MAX_MACRO_TOKENS = 10_000       # tokens one macro may expand to
MAX_EXPANDED_TOKENS = MAX_BYTES  # tokens the whole file may expand to: a file without macros is inside
MAX_MACRO_DEPTH = 100           # macros expanding into each other
MAX_CHECK_STEPS = 500_000       # tokens the expansion estimate may visit (about a second)
QUOTE_CHARS = 200

ALLOWED_DIRECTIVES = ("define", "undef", "if", "ifdef", "ifndef", "elif", "else", "endif",
                      "error", "include")
FORBIDDEN_DIRECTIVES = {
    "version": "the framework sets the GLSL version (each program starts with #version 330 core)",
    "line": "#line would make compiler messages name the wrong file and line",
    "extension": "the programs are GLSL 330 core, without extensions",
    "pragma": "a #pragma can change how the framework's code around the file is compiled",
}
RESERVED_PREFIXES = {"METHOD_": "the scene's method", "HAS_": "the scene's features",
                     "GL_": "GLSL", "__": "GLSL", "gl_": "GLSL"}

_IDENTIFIER = re.compile(r"[A-Za-z_]\w*")
# Names, numbers, the operators of two characters (so that `==` is no `=`), any other character.
_TOKEN = re.compile(r"[A-Za-z_]\w*|\d[\w.]*|==|!=|<=|>=|&&|\|\||<<|>>|\+\+|--|[-+*/%&|^]=|\S")
_DIRECTIVE = re.compile(r"^\s*#\s*(\w*)(.*)$")
_DEFINE = re.compile(r"^\s*([A-Za-z_]\w*)(\([^)]*\))?(.*)$")
_INCLUDE_RAW = re.compile(r'^\s*#\s*include\s+"([^"]*)"\s*(//.*)?$')
_INCLUDE_LIKE = re.compile(r"^\s*#\s*include\b")
_STUB_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)
_COMMENT_OR_QUOTE = re.compile(r"//|/\*|[\"']")
# Characters a file may not hold anywhere: controls (GLSL's white space aside: tab, newline,
# vertical tab, form feed), line and paragraph separators (Python would split lines there,
# the compiler would not) and the bidirectional controls that make text read differently
# from how it compiles.
_FORBIDDEN_CHARACTER = re.compile("[\x00-\x08\x0e-\x1f\x7f-\x9f\u2028\u2029\u200e\u200f"
                                  "\u202a-\u202e\u2066-\u2069\ufeff]")


class SubmissionRuleError(Exception):
    """A student's file breaks a rule; the message is one line naming the file and line."""


@dataclass(frozen=True)
class StudentSource:
    text: str                   # what gets compiled
    notes: tuple[str, ...]      # what was changed on reading, e.g. the line ends


@dataclass(frozen=True)
class Directive:
    line: int                   # 1-based line of the `#`
    last: int                   # its last line (after `\` continuations)
    name: str                   # "define", "if", ... ("" for a lone `#`)
    rest: str                   # the text after the name, comments blanked, continuations joined
    raw: str                    # the first physical line as written


@dataclass
class Macro:
    params: tuple[str, ...] | None   # None: object-like
    body: list[str]                  # tokens


def shorten(line: str, limit: int = QUOTE_CHARS) -> str:
    """`line` cut to about `limit` characters, saying how long it was."""
    if len(line) <= limit:
        return line
    return f"{line[:limit]}... ({len(line)} characters)"


def check_student_source(data: bytes, display: str, stub_text: str) -> StudentSource:
    """The text to compile from the bytes of a student's file `display` whose pristine stub is
    `stub_text`, or SubmissionRuleError naming the first rule the file breaks."""
    text, notes = decode(data, display)
    lines = text.split("\n")
    if lines[-1] == "":
        lines.pop()
    check_bounds(lines, display)
    check_characters(lines, display)
    code, open_after = blank_comments(lines, display)
    directives = find_directives(lines, code, open_after, display)
    reserved = reserved_names(stub_text, display.rsplit("/", 1)[-1])
    defined = check_directives(directives, display, stub_includes(stub_text), reserved)
    logical = logical_lines(code, directives)
    check_words(logical, display, set(defined))
    check_nesting(code, display)
    check_expansion(code, directives, display)
    own_file = display.rsplit("/", 1)[-1]
    check_top_level(code, directives, display, framework_uniforms(own_file),
                    declared_elsewhere(stub_text, own_file))
    check_uniform_reads(logical, display, framework_uniforms(own_file))
    undefines = "".join(f"#undef {name}\n" for name in defined)
    return StudentSource("\n".join(lines) + "\n" + undefines, tuple(notes))


# -- 1, 2: bounds and encoding ------------------------------------------------------------------
def decode(data: bytes, display: str) -> tuple[str, list[str]]:
    """The file's text with LF line ends, and notes on what was changed."""
    if len(data) > MAX_BYTES:
        raise SubmissionRuleError(f"{display}:1: the file is over {MAX_BYTES} bytes (256 KiB), the limit; "
                                  f"an assignment needs a few KB")
    if b"\0" in data:
        line = data.count(b"\n", 0, data.index(b"\0")) + 1
        raise SubmissionRuleError(f"{display}:{line}: NUL byte: this is a binary file, not GLSL source; "
                                  f"save the file as plain text")
    notes = []
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
        notes.append(f"{display}: a UTF-8 byte-order mark was removed")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise SubmissionRuleError(f"{display}:{line}: not UTF-8 text (byte {exc.start}); save the file "
                                  f"as UTF-8") from None
    if "\r\n" in text:
        text = text.replace("\r\n", "\n")
        notes.append(f"{display}: Windows line ends (CRLF) read as LF")
    if "\r" in text:
        text = text.replace("\r", "\n")
        notes.append(f"{display}: old Mac line ends (CR) read as LF")
    return text, notes


def check_bounds(lines: list[str], display: str) -> None:
    if len(lines) > MAX_LINES:
        raise SubmissionRuleError(f"{display}:{MAX_LINES + 1}: the file has {len(lines)} lines; the "
                                  f"limit is {MAX_LINES}")
    for number, line in enumerate(lines, start=1):
        if len(line) > MAX_LINE_CHARS:
            raise SubmissionRuleError(f"{display}:{number}: the line has {len(line)} characters; the "
                                      f"limit is {MAX_LINE_CHARS}: split it")


def check_characters(lines: list[str], display: str) -> None:
    for number, line in enumerate(lines, start=1):
        bad = _FORBIDDEN_CHARACTER.search(line)
        if bad:
            char = bad.group(0)
            name = unicodedata.name(char, "a control character")
            raise SubmissionRuleError(f"{display}:{number}: character U+{ord(char):04X} ({name}) is not "
                                      f"allowed in a source file; delete it")


# -- 3: comments and directives -----------------------------------------------------------------
def blank_comments(lines: list[str], display: str) -> tuple[list[str], set[int]]:
    """Each line with its comments replaced by spaces, and the lines that end inside a block
    comment; refuses a comment left open at the end of the file (it would swallow the
    framework's code that follows) and non-ASCII code."""
    code = []
    open_after = set()
    in_block = 0        # line where the open block comment began, 0 when none
    for number, line in enumerate(lines, start=1):
        out = []
        i = 0
        while i < len(line):
            if in_block:
                end = line.find("*/", i)
                if end < 0:
                    out.append(" " * (len(line) - i))
                    break
                out.append(" " * (end + 2 - i))
                i, in_block = end + 2, 0
                continue
            special = _COMMENT_OR_QUOTE.search(line, i)
            if not special:
                out.append(line[i:])
                break
            start = special.start()
            out.append(line[i:start])
            if special.group(0) == "//":
                out.append(" " * (len(line) - start))
                break
            if special.group(0) == "/*":
                end = line.find("*/", start + 2)
                if start and (line[start - 1].isalnum() or line[start - 1] in "_)") and end >= 0 \
                        and line[end + 2:end + 3].replace("_", "a").isalnum():
                    raise SubmissionRuleError(f"{display}:{number}: a comment between two names; the compiler "
                                              f"may join what a macro makes of them into one: put spaces "
                                              f"around the comment")
                in_block = number
                out.append("  ")
                i = start + 2
                continue
            if "".join(out).lstrip().startswith("#"):
                # A directive's quoted text (the line's first token outside comments is its
                # #), kept as it is: the compiler reads no comment in it
                # either. Only #include and #error lines may have one (check_directives).
                close = line.find(special.group(0), start + 1)
                end = len(line) if close < 0 else close + 1
                out.append(line[start:end])
                i = end
                continue
            raise SubmissionRuleError(f"{display}:{number}: {special.group(0)} outside a comment: GLSL has no "
                                      f"strings or character constants, and the compiler's preprocessor reads "
                                      f"a comment mark inside one differently; delete it (only the stub's "
                                      f"#include lines quote a file name)")
        blanked = "".join(out)
        if not blanked.isascii():
            char = next(c for c in blanked if not c.isascii())
            raise SubmissionRuleError(f"{display}:{number}: character {char!r} (U+{ord(char):04X}) outside "
                                      f"a comment; GLSL source is ASCII")
        code.append(blanked)
        if in_block:
            open_after.add(number)
    if in_block:
        raise SubmissionRuleError(f"{display}:{in_block}: this /* comment is not closed in the file; "
                                  f"close it with */")
    return code, open_after


POSITION_MACROS = ("__LINE__", "__FILE__")
TELLS_POSITION = ("is not allowed: it tells where the file sits in the program it is compiled into, which "
                  "differs between the render, the probes and the scene tests; delete it")
# Words that would let a function tell the programs it is compiled into apart, or reach past
# the value it returns: the fragment's built-in variables (gl_FragCoord: a probe's cases lie in
# one row), other fragments' values, and dropping the fragment.
FORBIDDEN_WORDS = {
    **{name: TELLS_POSITION for name in POSITION_MACROS},
    **{name: ("reads neighbouring fragments, which are unrelated cases in a probe and neighbouring "
              "pixels in a picture; compute from the function's arguments") for name in NEIGHBOUR_FUNCTIONS},
    "discard": "drops the fragment the framework computes; return a value instead",
}
GL_PREFIX_PROBLEM = ("the fragment's built-in variables (gl_*) differ between the programs a file is "
                     "compiled into (a probe's cases lie in one row of pixels); compute from the "
                     "function's arguments")


_GLUED = re.compile(r"\)\w")


def directive_lines(directives: list[Directive]) -> set[int]:
    """The line numbers the directives take, continuation lines included."""
    return {n for d in directives for n in range(d.line, d.last + 1)}


def logical_lines(code: list[str], directives: list[Directive]) -> list[tuple[int, str]]:
    """(line, text) as the compiler reads the file: each directive with its continuation lines
    joined (a word split by a `\\` line end is one word to it), and the other code lines."""
    in_directive = directive_lines(directives)
    lines = [(d.line, f"#{d.name} {d.rest}") for d in directives]
    lines += [(number, line) for number, line in enumerate(code, start=1) if number not in in_directive]
    return sorted(lines)


def check_words(logical: list[tuple[int, str]], display: str, macros: set[str]) -> None:
    """Refuses FORBIDDEN_WORDS and gl_ names anywhere outside comments, and a macro call's `)`
    followed directly by a letter, digit or `_`: the compiler's preprocessor writes the call's
    expansion flush against what follows, so `GLUE(gl)_FragCoord` would reach it as one name
    (a call: the `(` follows one of the file's `macros`, or a `)`, as in PASS(GLUE)(gl))."""
    for number, line in logical:
        glued = _GLUED.search(line) if line.startswith("#define") else None
        if glued:
            raise SubmissionRuleError(f"{display}:{number}: `{glued.group(0)}` in a macro's body: a ) directly "
                                      f"followed by a name or number, which an expansion would run into (a "
                                      f"parameter may be called there): put a space or an operator between them")
    text = "\n".join(line for _, line in logical)
    starts = [0]
    for _, line in logical[:-1]:
        starts.append(starts[-1] + len(line) + 1)
    for glued in _GLUED.finditer(text):
        opening = matching_open(text, glued.start())
        if opening < 0:
            continue                    # a ) of no (: refused with the parentheses (check_macro_arguments)
        before = text[:opening].rstrip()
        caller = _TRAILING_NAME.search(before)
        if before.endswith(")") or (caller and caller.group(0) in macros):
            number = logical[max(i for i, start in enumerate(starts) if start <= glued.start())][0]
            raise SubmissionRuleError(f"{display}:{number}: `{glued.group(0)}`: a macro call's ) directly "
                                      f"followed by a name or number; the expansion would run into it "
                                      f"and make another name: put a space or an operator between them")
    for number, line in logical:
        for name in _IDENTIFIER.findall(line):
            if name in FORBIDDEN_WORDS:
                raise SubmissionRuleError(f"{display}:{number}: {name} {FORBIDDEN_WORDS[name]}")
            if name.startswith("gl_"):
                raise SubmissionRuleError(f"{display}:{number}: {shorten(name, 60)} is not allowed: "
                                          f"{GL_PREFIX_PROBLEM}")


_TRAILING_NAME = re.compile(r"[A-Za-z_]\w*$")


def matching_open(text: str, closing: int) -> int:
    """The index of the `(` that the `)` at `closing` closes (-1 if none)."""
    depth = 0
    for i in range(closing, -1, -1):
        depth += {")": 1, "(": -1}.get(text[i], 0)
        if depth == 0:
            return i
    return -1


def find_directives(lines: list[str], code: list[str], open_after: set[int],
                    display: str) -> list[Directive]:
    """The directives, continuation lines joined. A `\\` line end is allowed only inside a
    directive, not on a line with a comment, and not before a line that starts with `#`
    (compilers that do not join lines would read a directive there); a block comment that
    starts on a directive's line ends on it (else the directive would go on after it)."""
    directives = []
    number = 0
    while number < len(lines):
        first = number
        match = _DIRECTIVE.match(code[number])
        if _INCLUDE_LIKE.match(lines[number]) and not (match and match.group(1) == "include"):
            raise SubmissionRuleError(f"{display}:{number + 1}: an #include inside a comment is still read; "
                                      f"delete the line")
        parts = [code[number]]
        while lines[number].rstrip().endswith("\\"):
            where = f"{display}:{number + 1}"
            if not match and comment_continues(lines, code, open_after, number):
                break
            if not match:
                raise SubmissionRuleError(f"{where}: a line may end in \\ only to continue a # directive, or "
                                          f"a // comment before a blank or // comment line")
            if code[number] != lines[number] or lines[number].rstrip().endswith("/\\"):
                raise SubmissionRuleError(f"{where}: a line that ends in \\ may not hold a comment")
            if not lines[number].endswith("\\"):
                raise SubmissionRuleError(f"{where}: spaces after the \\ that ends the line; remove them")
            if number + 1 >= len(lines) or code[number + 1].lstrip().startswith("#"):
                raise SubmissionRuleError(f"{where}: the \\ at the end of the line must be followed by "
                                          f"the rest of the directive")
            parts[-1] = parts[-1][:-1]
            number += 1
            parts.append(code[number])
        if match:
            if number + 1 in open_after:
                raise SubmissionRuleError(f"{display}:{number + 1}: a /* comment that starts on a # line "
                                          f"must end on that line")
            directive = _DIRECTIVE.match("".join(parts))      # `\` and newline removed, as C does
            directives.append(Directive(first + 1, number + 1, directive.group(1),
                                        directive.group(2).strip(), lines[first]))
        number += 1
    return directives


def comment_continues(lines: list[str], code: list[str], open_after: set[int], number: int) -> bool:
    """Whether line `number` (0-based) ends in a `\\` inside a comment that the compiler's
    preprocessor, which joins the next line to it first, reads as the rules do: in a block
    comment that goes on, unless the join could make a `*/` (a `*` before the `\\`, or a
    next line that starts with `/`); in a // comment, before a blank or // comment line."""
    if code[number].rstrip().endswith("\\") or number + 1 >= len(lines):
        return False
    if number + 1 in open_after:
        return not lines[number].endswith("*\\") and not lines[number + 1].startswith("/")
    following = lines[number + 1].strip()
    return following == "" or (following.startswith("//") and code[number + 1].strip() == "")


def check_directives(directives: list[Directive], display: str, includes: set[str],
                     reserved: dict[str, str]) -> list[str]:
    """Checks every directive; returns the names of the macros the file defines, in order."""
    defined: dict[str, None] = {}      # in order of definition
    open_conditions: list[tuple[int, bool]] = []     # (line of the #if, whether #else was seen)
    macros: dict[str, Macro] = {}       # the file's macros defined at this line
    # Every name the file defines somewhere: where one is not defined (yet, or any more) a
    # condition finds it undefined in every program alike (an include guard, say).
    own = {m.group(0) for d in directives if d.name == "define" for m in [_IDENTIFIER.match(d.rest)] if m}
    steps = [MAX_CHECK_STEPS]           # tokens the condition checks may still visit
    for d in directives:
        where = f"{display}:{d.line}"
        quoted = shorten(d.raw.strip())
        if d.name in FORBIDDEN_DIRECTIVES:
            raise SubmissionRuleError(f"{where}: #{d.name} is not allowed: {FORBIDDEN_DIRECTIVES[d.name]}; "
                                      f"delete the line")
        if d.name not in ALLOWED_DIRECTIVES:
            raise SubmissionRuleError(f"{where}: `{quoted}` is not a directive a submission may use "
                                      f"(allowed: #{', #'.join(ALLOWED_DIRECTIVES[:-1])} and the "
                                      f"stub's #include lines)")
        if d.name == "include":
            check_include(d, where, quoted, includes, bool(open_conditions), bool(defined))
        elif ('"' in d.rest or "'" in d.rest) and d.name != "error":
            raise SubmissionRuleError(f"{where}: `{quoted}`: a quoted text in #{d.name}; GLSL has no strings "
                                      f"(only the stub's #include lines quote a file name, and #error a message)")
        elif d.name in ("define", "undef"):
            name = _IDENTIFIER.match(d.rest)
            if not name:
                raise SubmissionRuleError(f"{where}: `{quoted}`: #{d.name} needs a macro name")
            name = name.group(0)
            problem = reserved_problem(name, reserved)
            if problem:
                raise SubmissionRuleError(f"{where}: #{d.name} {name}: {problem}; a submission may not "
                                          f"define or undefine it: use a name of your own")
            if d.name == "undef":
                if name not in defined:
                    raise SubmissionRuleError(f"{where}: #undef {name}: a file may undefine only the "
                                              f"macros it defines itself")
                macros.pop(name, None)
            else:
                macros[name] = parse_define(d, where)
                defined[name] = None
        elif d.name in ("if", "ifdef", "ifndef"):
            check_condition(d, where, macros, own, steps, reserved)
            open_conditions.append((d.line, False))
        elif d.name in ("elif", "else"):
            if not open_conditions or open_conditions[-1][1]:
                after = "without an #if in the same file" if not open_conditions else "after the #else"
                raise SubmissionRuleError(f"{where}: #{d.name} {after}")
            if d.name == "else":
                open_conditions[-1] = (open_conditions[-1][0], True)
            else:
                check_condition(d, where, macros, own, steps, reserved)
        elif d.name == "endif":
            if not open_conditions:
                raise SubmissionRuleError(f"{where}: #endif without an #if in the same file")
            open_conditions.pop()
    if open_conditions:
        raise SubmissionRuleError(f"{display}:{open_conditions[-1][0]}: this #if is not closed with #endif "
                                  f"in the same file")
    return list(defined)


FRAMEWORK_SWITCHES = ("the framework's macros differ between the programs a file is compiled into (the "
                      "render, the probes, the scene tests), so a submission may not test them; define "
                      "your own switch, e.g. #define USE_SIMPSON 1, and test that")


def check_condition(d: Directive, where: str, macros: dict[str, Macro], own: set[str],
                    steps: list[int], reserved: dict[str, str]) -> None:
    """Refuses a condition that names anything but `defined`, numbers, operators and the
    file's own macros (`own`: those it defines anywhere), in it or in the expansion of the
    macros defined at this line (with their present bodies): then it takes the same branch in
    every program."""
    tokens = _TOKEN.findall(d.rest)
    if d.name in ("ifdef", "ifndef"):
        tokens = ["defined"] + tokens           # the name is tested, not expanded
    try:
        found = foreign_name(tokens, macros, own, frozenset(), set(), steps)
    except MacroTooIntricate as exc:
        raise SubmissionRuleError(f"{where}: {exc}; write functions instead") from None
    if found is None:
        return
    name, through = found
    via = f" (in the expansion of {shorten(' -> '.join(through), 80)})" if through else ""
    if reserved_problem(name, reserved) or name in POSITION_MACROS + ("true", "false") or name.startswith("GL_"):
        raise SubmissionRuleError(f"{where}: #{d.name} names {shorten(name, 60)}{via}, which this file does not "
                                  f"define: {FRAMEWORK_SWITCHES}")
    raise SubmissionRuleError(f"{where}: #{d.name} names {shorten(name, 60)}{via}, which this file does not "
                              f"define: a condition may test only the file's own macros (the framework's differ "
                              f"between the programs a file is compiled into); to switch code on and off, "
                              f"#define {shorten(name, 60)} 1 (or 0) in the file and test #if {shorten(name, 60)}")


def foreign_name(tokens: list[str], macros: dict[str, Macro], own: set[str], params: frozenset[str],
                 clean: set[str], steps: list[int],
                 through: tuple[str, ...] = ()) -> tuple[str, tuple[str, ...]] | None:
    """The first name in `tokens` (or in the bodies of the macros they name, recursively) that
    is neither `defined`, a parameter in `params`, one of `macros` nor one of the file's `own`
    names, with the macros whose expansion it is in; None if there is none. The operand of
    `defined` is not expanded. `clean`: macros already found to have none. Counts the tokens
    visited down from steps[0]."""
    steps[0] -= len(tokens) + 1
    if steps[0] < 0:
        raise MacroTooIntricate("the file's macros take too long to check")
    if len(through) > MAX_MACRO_DEPTH:
        raise MacroTooIntricate(f"macro {through[0]} expands through more than {MAX_MACRO_DEPTH} other macros")
    operand = False                     # whether the next name is the operand of `defined`
    for token in tokens:
        if not _IDENTIFIER.fullmatch(token):
            operand = operand and token == "("
            continue
        if token == "defined" or token in params:
            operand = token == "defined"
            continue
        if token not in macros:
            if token not in own:
                return token, through
            operand = False
            continue                    # the file's own name, undefined here in every program
        if operand or token in through or token in clean:
            operand = False
            continue                    # not expanded, or not again inside its own expansion
        macro = macros[token]
        found = foreign_name(macro.body, macros, own, frozenset(macro.params or ()), clean, steps,
                             through + (token,))
        if found is not None:
            return found
        clean.add(token)
    return None


def check_include(d: Directive, where: str, quoted: str, includes: set[str],
                  conditional: bool, after_define: bool) -> None:
    match = _INCLUDE_RAW.match(d.raw)
    if not match:
        raise SubmissionRuleError(f'{where}: `{quoted}`: write #include "file.glsl" alone on its line')
    name = match.group(1)
    if name not in includes:
        allowed = ", ".join(f'"{n}"' for n in sorted(includes)) or "none"
        raise SubmissionRuleError(f'{where}: #include "{shorten(name, 60)}": a submission may include only '
                                  f'the files its stub includes ({allowed})')
    if conditional:
        raise SubmissionRuleError(f'{where}: #include "{name}" inside #if: keep the stub\'s includes at the '
                                  f'top level')
    if after_define:
        raise SubmissionRuleError(f'{where}: #include "{name}" after a #define: the includes must come '
                                  f'first, so that no macro of the file changes the included code')


def parse_define(d: Directive, where: str) -> Macro:
    """The macro of a #define: `NAME body` or `NAME(params) body` (no space before the `(`)."""
    match = _DEFINE.match(d.rest)
    name, params, body = match.group(1), match.group(2), match.group(3)
    if "#" in body:
        raise SubmissionRuleError(f"{where}: #define {name}: # and ## (token pasting) are not allowed in a "
                                  f"macro body")
    for opening, closing, what in (("(", ")", "parenthesis"), ("[", "]", "bracket"), ("{", "}", "brace")):
        depth = 0
        for char in body:
            depth += {opening: 1, closing: -1}.get(char, 0)
            if depth < 0:
                break
        if depth != 0:      # (a brace would let a macro end a function and declare what it likes)
            raise SubmissionRuleError(f"{where}: #define {name}: the body must close every {what} it opens, "
                                      f"and only those")
    if params is not None:
        names = [p.strip() for p in params[1:-1].split(",")] if params[1:-1].strip() else []
        if not all(_IDENTIFIER.fullmatch(p) for p in names):
            raise SubmissionRuleError(f"{where}: #define {name}: the parameters must be names separated by "
                                      f"commas")
        return Macro(tuple(names), _TOKEN.findall(body))
    return Macro(None, _TOKEN.findall(body))


def stub_includes(stub_text: str) -> set[str]:
    return set(_STUB_INCLUDE.findall(stub_text))


def reserved_problem(name: str, reserved: dict[str, str]) -> str:
    """Why `name` may not be a student's macro, or "" if it may."""
    if name == "defined":
        return "`defined` is the preprocessor's operator"
    for prefix, owner in RESERVED_PREFIXES.items():
        if name.startswith(prefix):
            return f"names that begin with {prefix} are reserved for {owner}"
    if name in reserved:
        return f"{name} is {reserved[name]}"
    return ""


# -- the framework's names ----------------------------------------------------------------------
_DEFINED = re.compile(r"^\s*#\s*(?:define|undef|ifdef|ifndef)\s+([A-Za-z_]\w*)", re.M)
_TESTED = re.compile(r"\bdefined\s*\(?\s*([A-Za-z_]\w*)")
_ALIAS = re.compile(r"^\s*#\s*include\s+([A-Za-z_]\w*)", re.M)
# A declaration at the top level (column 0): qualifiers, a type, the name, then ( [ = ; or ,.
_DECLARED = re.compile(r"^(?:(?:uniform|const|in|out|flat|smooth|noperspective|highp|mediump|lowp|"
                       r"layout\s*\([^)]*\))\s+)*[A-Za-z_]\w*\s+([A-Za-z_]\w*)\s*([(\[=;,])", re.M)
_STRUCT = re.compile(r"^struct\s+([A-Za-z_]\w*)", re.M)
_COMMENT = re.compile(r"//[^\n]*|/\*.*?\*/", re.S)


def names_of(text: str) -> dict[str, str]:
    """The macros a GLSL text defines or tests, and the functions, uniforms and constants it
    declares at the top level: {name: what it is}."""
    code = _COMMENT.sub(lambda m: "\n" * m.group(0).count("\n"), text)
    names = {}
    for name, after in _DECLARED.findall(code):
        names.setdefault(name, "a function" if after == "(" else "a global variable or constant")
    for pattern, kind in ((_STRUCT, "a struct"), (_DEFINED, "a macro"), (_TESTED, "a macro"),
                          (_ALIAS, "an include alias")):
        for name in pattern.findall(code):
            names.setdefault(name, kind)
    return names


# The window's display pass: tone mapping and the heat map, never compiled with a student's file.
DISPLAY_SHADERS = ("display.frag", "fullscreen.vert")


def shaders_beside_submissions(shader_dir: Path = SHADER_DIR) -> list[Path]:
    """The framework's shaders that can share a program with an assignment's file: all but
    the display pass and the staff's own methods' files, which a release has not (so that a
    name is refused alike in a release and on Gradescope)."""
    from ..course.release import staff_only_shaders
    left_out = set(DISPLAY_SHADERS) | staff_only_shaders(shader_dir)
    return sorted(p for p in shader_dir.glob("*.*") if p.name not in left_out)


@lru_cache(maxsize=8)
def framework_names(own_file: str = "") -> dict[str, str]:
    """The names of the framework's shaders beside a submission (shaders_beside_submissions),
    the reference solutions (where the project has them) and the stubs a release ships, but
    for the solution and stub of `own_file` (the file being checked may define what its own
    solution defines): {name: what it is}."""
    from .expected import EXPECTED_DIR
    files = shaders_beside_submissions()
    for folder in (SOLUTIONS_DIR, EXPECTED_DIR / "stubs"):
        if folder.is_dir():
            files += sorted(p for p in folder.glob("*.glsl") if p.name != own_file)
    reserved = {info.define: f"the define that selects the method {info.name} (framework/methods.py)"
                for info in ALL_METHODS}
    for path in files:
        where = f"framework/shaders/{path.name}" if path.parent == SHADER_DIR else f"assignment file {path.name}"
        for name, kind in names_of(path.read_text(encoding="utf-8")).items():
            reserved.setdefault(name, f"{kind} of the framework ({where})")
    return reserved


_UNIFORM = re.compile(r"\buniform\s+(?:(?:highp|mediump|lowp)\s+)?[A-Za-z_]\w*\s*(?:\[[^\]]*\]\s*)?([^;{}]*);")


def uniforms_of(text: str) -> list[str]:
    """The names a GLSL text declares as uniforms (arrays, layout qualifiers and several names
    to a declaration included; not the members of uniform blocks)."""
    code = _COMMENT.sub(lambda m: "\n" * m.group(0).count("\n"), text)
    names = []
    for declarators in _UNIFORM.findall(code):
        names += [m.group(0) for m in map(_IDENTIFIER.match, (d.strip() for d in declarators.split(","))) if m]
    return names


@lru_cache(maxsize=8)
def framework_uniforms(own_file: str = "") -> dict[str, str]:
    """The uniforms of the programs a file is compiled into, but those of the solution and stub
    of `own_file`: {name: the file that declares it}."""
    from ..probe import MAX_INPUTS, probe_source
    from .expected import EXPECTED_DIR
    sources = [(f"framework/shaders/{p.name}", p) for p in shaders_beside_submissions()]
    for folder in (SOLUTIONS_DIR, EXPECTED_DIR / "stubs"):
        if folder.is_dir():
            sources += [(f"assignment file {p.name}", p) for p in sorted(folder.glob("*.glsl")) if p.name != own_file]
    uniforms = {name: "framework/probe.py" for name in uniforms_of(probe_source([], "", MAX_INPUTS))}
    for where, path in sources:
        for name in uniforms_of(path.read_text(encoding="utf-8")):
            uniforms.setdefault(name, where)
    return uniforms


INTERFACE_QUALIFIERS = ("in", "out", "inout", "buffer", "shared", "attribute", "varying", "patch")
TOP_LEVEL_MACRO = ("outside functions a macro may stand only in a value (after =, or inside ( ) or [ ]), so "
                   "that what the file declares is read as written")


def declared_elsewhere(stub_text: str, own_file: str) -> dict[str, str]:
    """The names a file may not declare at its top level, with why: GLSL's built-in functions
    (its own version would replace the built-in in the framework's code compiled after it),
    `main`, and the functions, constants, structs and macros of the framework and of the other
    assignments' files; not the names its own stub declares."""
    reserved = {name: "a built-in function of GLSL: a file's own would replace it in the framework's code "
                      "too" for name in BUILTIN_FUNCTIONS}
    reserved["main"] = "the program's entry point, which the framework writes"
    for name, kind in framework_names(own_file).items():
        reserved.setdefault(name, kind)
    for name in names_of(stub_text):
        reserved.pop(name, None)
    return reserved


# The uniforms a student's function may read: the atmosphere's and the planet's constants and
# the optical-depth table. The others describe the view, the program or the test (u_resolution
# is 1 x 1 in a probe, u_sun_dir and u_eye differ from a probe's arguments), so reading them
# would tell the programs a file is compiled into apart.
PHYSICS_UNIFORMS = frozenset({"u_sun_intensity", "u_planet_radius", "u_atmosphere_radius", "u_scale_height",
                              "u_wavelength", "u_rayleigh", "u_mie", "u_mie_g", "u_scale_fit",
                              "u_optical_depth_table"})


def live_lines(code: list[str], directives: list[Directive], display: str) -> set[int]:
    """The lines the compiler reads, directives included: each #if, #ifdef, #ifndef and #elif
    evaluated with the file's macros as its live #define and #undef lines leave them (the
    conditions name only the file's own macros, so this is their value in every program)."""
    starts = {d.line: d for d in directives}
    in_directive = directive_lines(directives)
    macros: dict[str, Macro] = {}
    groups: list[tuple[bool, bool]] = []        # each open #if: whether it is read, a group taken
    live = True
    read = set()
    for number in range(1, len(code) + 1):
        d = starts.get(number)
        if d is None:
            if live and number not in in_directive:
                read.add(number)
            continue
        try:
            if d.name in ("if", "ifdef", "ifndef"):
                value = live and holds(d, macros)
                groups.append((live, value))
                live = value
            elif d.name in ("elif", "else"):
                outer, taken = groups[-1]
                live = outer and not taken and (d.name == "else" or holds(d, macros))
                groups[-1] = (outer, taken or live)
            elif d.name == "endif":
                live = groups.pop()[0]
            elif live and d.name == "define":
                macros[_IDENTIFIER.match(d.rest).group(0)] = parse_define(d, display)
            elif live and d.name == "undef":
                macros.pop(_IDENTIFIER.match(d.rest).group(0), None)
        except ConditionError as exc:
            raise SubmissionRuleError(f"{display}:{d.line}: #{d.name}: the condition cannot be evaluated ({exc}); "
                                      f"write it with integers, operators and the file's own macros") from None
        if live or d.name in ("elif", "else", "endif"):
            read.update(range(d.line, d.last + 1))
    return read


def holds(d: Directive, macros: dict[str, Macro]) -> bool:
    """The value of a conditional directive's condition."""
    if d.name in ("ifdef", "ifndef"):
        return (_IDENTIFIER.match(d.rest).group(0) in macros) == (d.name == "ifdef")
    return evaluate(_TOKEN.findall(d.rest), macros)


def code_tokens(code: list[str], directives: list[Directive], read: set[int]) -> list[tuple[int, str]]:
    """(line, token) of the code outside directives that the compiler reads (`read`)."""
    in_directive = directive_lines(directives)
    return [(number, token) for number, line in enumerate(code, start=1)
            if number in read and number not in in_directive for token in _TOKEN.findall(line)]


def check_top_level(code: list[str], directives: list[Directive], display: str,
                    uniforms: dict[str, str], reserved: dict[str, str]) -> None:
    """Refuses, outside function bodies, in the lines the compiler reads (live_lines: the
    groups of each #if it keeps):
    - a macro anywhere but in a value (after `=`, inside parentheses or brackets), and one
      there whose expansion could end the declaration (`;`, `{`, `}`, or a `,` outside
      parentheses): then every name the file declares is in its text;
    - `;`, `{`, `}` or an assignment inside parentheses or brackets, and braces inside any
      parentheses (check_macro_arguments: a macro may drop or repeat its arguments);
    - an input, output or buffer declaration (the framework's programs declare their own), a
      uniform of the file's own, and a global variable that is not const (a function's answer
      may depend on its arguments and the scene only, not on how often it was called);
    - a declaration of a framework uniform (the compiler would report it at the framework's
      declaration, in a file the student does not edit) or of a name in `reserved`.
    A declared name follows a type, a `]`, a `,` or a struct's body outside any brackets and
    before any `=`; parameters and locals of the same name are allowed (they hide the
    framework's); a variable is one followed by `=`, `;`, `,` or `[`."""
    read = live_lines(code, directives, display)
    bodies: dict[str, list[Macro]] = {}
    for d in directives:
        if d.name == "define" and d.line in read:
            bodies.setdefault(_IDENTIFIER.match(d.rest).group(0), []).append(parse_define(d, display))
    tokens = code_tokens(code, directives, read)
    check_macro_arguments(tokens, bodies, display)
    braces = brackets = 0               # { open; ( and [ open outside function bodies
    open_brackets: list[str] = []       # which, innermost last
    in_value = False                    # after a top-level `=`, until its `,` or `;`
    struct_body = False                 # the open braces are a struct's
    statement: list[str] = []           # the top-level statement's tokens so far
    previous = ";"
    for index, (number, token) in enumerate(tokens):
        where = f"{display}:{number}"
        if token == "{" and not brackets:
            struct_body = struct_body or (not braces and "struct" in statement)
            braces += 1
        elif token == "}" and braces:
            braces -= 1
            if not braces:
                # After a struct's body its instances are declared, as after a type.
                statement = statement + ["}"] if struct_body else []
                token = "struct-type" if struct_body else token
                struct_body = False
        elif braces:
            pass
        elif brackets and (token in (";", "{", "}") or (token in ("=",) + ASSIGNMENTS_BY_OPERATOR
                                                        and statement[:1] != ["layout"])):
            raise SubmissionRuleError(f"{where}: `{token}` inside parentheses outside a function; close "
                                      f"the parentheses first")
        elif token in ("(", "["):
            brackets += 1
            open_brackets.append(token)
        elif token in (")", "]"):
            if open_brackets and open_brackets[-1] != {")": "(", "]": "["}[token]:
                raise SubmissionRuleError(f"{where}: `{token}` closes a `{open_brackets[-1]}`: close brackets in the "
                                          f"order they were opened")
            brackets = max(brackets - 1, 0)
            open_brackets = open_brackets[:-1]
        elif not brackets and token in (";", ","):
            in_value = False
            statement = [] if token == ";" else statement
        elif not brackets and token == "=":
            in_value = True
        elif token in bodies:
            if not (brackets or in_value):
                raise SubmissionRuleError(f"{where}: macro {token} declares or names something at the top "
                                          f"level: {TOP_LEVEL_MACRO}")
            ending = declaration_end(token, bodies, set(), commas=not brackets)
            if ending:
                raise SubmissionRuleError(f"{where}: macro {token} may expand to `{ending}` outside a "
                                          f"function: {TOP_LEVEL_MACRO}, and expand to a value")
        elif not brackets and token in INTERFACE_QUALIFIERS:
            raise SubmissionRuleError(f"{where}: `{token}` declares an input or output of the program; a "
                                      f"submission declares none (the framework's programs declare "
                                      f"their own): pass values as function arguments")
        elif not brackets and not in_value and _IDENTIFIER.fullmatch(token) and name_like(previous):
            if token in uniforms:
                raise SubmissionRuleError(f"{where}: {token} is a uniform of the framework "
                                          f"({uniforms[token]}); do not declare it: use the framework's, "
                                          f"or give yours another name")
            if token in reserved:
                raise SubmissionRuleError(f"{where}: {token} is {reserved[token]}; do not declare it: give "
                                          f"yours another name")
            following = tokens[index + 1][1] if index + 1 < len(tokens) else ";"
            if following in ("=", ";", ",", "[", "{") and "uniform" in statement:
                raise SubmissionRuleError(f"{where}: {token} is a uniform of the file's own; a submission declares "
                                          f"none (the framework sets only its own, and an unset sampler reads "
                                          f"another's texture): use the framework's, or a const")
            if (following in ("=", ";", ",", "[") and statement[:1] != ["precision"]
                    and "const" not in statement):
                raise SubmissionRuleError(f"{where}: {token} is a global variable: make it const (a function's "
                                          f"answer may depend only on its arguments and the scene), or "
                                          f"declare it inside the function")
        if not braces and token not in ("}", ";"):
            statement.append(token)
        previous = token
    if braces or brackets:
        opened = "{" if braces else "( or ["
        raise SubmissionRuleError(f"{display}:{tokens[-1][0]}: a {opened} that is not closed in the file (as the "
                                  f"compiler reads it); close it before the file ends")


ASSIGNMENTS_BY_OPERATOR = ("+=", "-=", "*=", "/=", "%=", "&=", "|=", "^=")


def name_like(token: str) -> bool:
    """Whether the next name after `token` is declared (after a type, `]`, `,` or a struct)."""
    return token in ("]", ",", "struct-type") or bool(_IDENTIFIER.fullmatch(token))


def check_macro_arguments(tokens: list[tuple[int, str]], bodies: dict[str, list[Macro]], display: str) -> None:
    """Refuses `{` or `}` inside any parentheses (GLSL 3.30 has none there), and
    `;` in the parentheses that follow one of the file's macros: a function-like macro (or a
    name that expands to one, PASS(DROP)({)) may drop or repeat its arguments, so the compiler
    would see other braces than the file's text."""
    depth = 0                           # ( open: the compiler's preprocessor counts only these
    for number, token in tokens:
        depth += {"(": 1, ")": -1}.get(token, 0)
        if depth < 0:
            raise SubmissionRuleError(f"{display}:{number}: a ) that closes no ( the compiler reads")
        if depth > 0 and token in ("{", "}"):
            raise SubmissionRuleError(f"{display}:{number}: `{token}` inside parentheses: a macro may "
                                      f"drop or repeat what it is given; keep braces outside them")
    for index, (number, token) in enumerate(tokens):
        # A call: a macro's name, or a ) (PASS(KEEP)(...) calls what PASS expands to), then (.
        if (token not in bodies and token != ")") or index + 1 >= len(tokens) or tokens[index + 1][1] != "(":
            continue
        depth = 0
        square: list[int] = []          # the depths at which a [ of the arguments is open
        for _, inner in tokens[index + 1:]:
            depth += {"(": 1, ")": -1}.get(inner, 0)
            if inner == "[":
                square.append(depth)
            elif inner == "]" and (not square or square.pop() != depth) or inner == ")" and square \
                    and square[-1] > depth:
                raise SubmissionRuleError(f"{display}:{number}: the arguments of a macro call close a [ they did "
                                          f"not open, or leave one open: keep [ ] together in each argument")
            if inner in ("{", "}", ";"):
                called = f"macro {token}" if token != ")" else "what a macro expands to"
                raise SubmissionRuleError(f"{display}:{number}: `{inner}` in the arguments of {called}: a "
                                          f"macro may drop or repeat its arguments; pass it expressions only")
            if depth == 0:
                break


def check_uniform_reads(logical: list[tuple[int, str]], display: str, uniforms: dict[str, str]) -> None:
    """Refuses any mention of a framework uniform outside PHYSICS_UNIFORMS, in code or in a
    macro body (logical lines: continuations joined)."""
    for number, line in logical:
        for name in _IDENTIFIER.findall(line):
            if name in uniforms and name not in PHYSICS_UNIFORMS:
                raise SubmissionRuleError(f"{display}:{number}: {name} is a uniform of the view or the test "
                                          f"({uniforms[name]}), not of the atmosphere: it differs between the "
                                          f"probes and the pictures; use the function's arguments")


def declaration_end(name: str, bodies: dict[str, list[Macro]], seen: set[str], commas: bool) -> str:
    """A token of macro `name`'s bodies, or of the macros they name, that could end a
    top-level declaration (`;`, `{`, `}`, and where `commas`, a `,` outside parentheses: not
    for a macro inside parentheses); "" if there is none."""
    seen.add(name)
    for macro in bodies[name]:
        depth = 0
        for token in macro.body:
            depth += {"(": 1, ")": -1}.get(token, 0)
            if token in (";", "{", "}") or (commas and token == "," and depth == 0):
                return token
            if token in bodies and token not in seen:
                found = declaration_end(token, bodies, seen, commas and depth == 0)
                if found:
                    return found
    return ""


def reserved_names(stub_text: str, own_file: str) -> dict[str, str]:
    """The names a file `own_file` with the stub `stub_text` may not define as macros: the
    framework's macros (and the defines that select a method), and the functions, uniforms and
    constants its stub declares (not the stub's own macros). A macro named like one of the
    framework's functions or constants is harmless: the includes come before the file's first
    #define, and its macros are undefined at its end."""
    reserved = {name: kind for name, kind in framework_names(own_file).items()
                if kind.startswith(("a macro", "an include alias", "the define"))}
    for name, kind in names_of(stub_text).items():
        if kind != "a macro":
            reserved.setdefault(name, f"{kind} of the stub")
    return reserved


# -- 4: expansion -------------------------------------------------------------------------------
class Expansion:
    """A conservative estimate of how many tokens macros expand to (C preprocessor rules).

    A macro M followed by `(args)` costs base(M) + repeat(M) x (the tokens of args, expanded):
    base counts its body with every other macro expanded and each parameter as no token,
    repeat how many times the body copies its parameters (at least 1). A macro met again inside
    its own expansion counts 1 token, as it is not expanded again. An expansion that may end
    with the name of a function-like macro (a parameter may be one) takes the `(...)` that
    follows as that macro's arguments: it costs the largest base plus the largest repeat of
    the file's function-like macros times those arguments. Every branch of an #if counts."""

    def __init__(self, steps: int = MAX_CHECK_STEPS):
        self.macros: dict[str, Macro] = {}
        self.steps_left = steps
        self._weights: dict[str, Weight] = {}
        self._visiting: list[str] = []
        self._mentioned: set[str] = set()       # every token of every macro body so far

    def define(self, name: str, macro: Macro | None) -> None:
        if name in self._mentioned or name in self.macros:
            self._weights.clear()       # the estimates of the macros that use `name` change
        if macro is None:
            self.macros.pop(name, None)
        else:
            self.macros[name] = macro
            self._mentioned.update(macro.body)

    def weight(self, name: str) -> Weight:
        if name in self._weights:
            return self._weights[name]
        if len(self._visiting) >= MAX_MACRO_DEPTH:
            raise MacroTooIntricate(f"macro {name} expands through more than {MAX_MACRO_DEPTH} other macros")
        macro = self.macros[name]
        self._visiting.append(name)
        params = set(macro.params or ())
        base, callable_end = self.size(macro.body, params, 0)
        copies = self.size(macro.body, params, 1)[0] - base
        self._visiting.pop()
        cap = MAX_EXPANDED_TOKENS + 1
        self._weights[name] = Weight(min(base, cap), min(max(copies, 1), cap), callable_end)
        return self._weights[name]

    def largest_call(self) -> Weight:
        """The largest base and repeat of the function-like macros (those not being expanded)."""
        names = [n for n, m in self.macros.items() if m.params is not None and n not in self._visiting]
        self.steps_left -= len(names)
        weights = [self.weight(n) for n in names] or [Weight(0, 1, False)]
        return Weight(max(w.base for w in weights), max(w.repeat for w in weights), True)

    def size(self, tokens: list[str], params: set[str] = frozenset(), param_size: int = 1) -> tuple[int, bool]:
        """How many tokens `tokens` expand to, each parameter counting `param_size`, and whether
        the expansion may end with the name of a function-like macro."""
        self.steps_left -= len(tokens) + 4
        if self.steps_left < 0:
            raise MacroTooIntricate("the file's macros take too long to check")
        total = 0
        callable_end = False
        i = 0
        while i < len(tokens) and total <= MAX_EXPANDED_TOKENS:
            token = tokens[i]
            called = None                   # the macro whose arguments follow, if any
            if token in params:
                total += param_size
                callable_end = True         # the argument may end with a macro's name
            elif token == "(" and callable_end:
                called = self.largest_call()
                i -= 1                      # the arguments begin at this `(`
            elif token in self.macros and token not in self._visiting:
                weight = self.weight(token)
                if self.macros[token].params is None:
                    total += weight.base
                    callable_end = weight.callable_end
                elif i + 1 < len(tokens) and tokens[i + 1] == "(":
                    called = weight
                else:
                    total += 1              # a function-like macro's name without ( is not expanded
                    callable_end = True
            else:
                total += 1
                callable_end = False
            if called is not None:
                close = _matching(tokens, i + 1)
                if close == len(tokens):
                    raise UnclosedArguments()
                total += called.base + called.repeat * self.size(tokens[i + 2:close], params, param_size)[0]
                callable_end = called.callable_end
                i = close
            i += 1
        return total, callable_end


@dataclass(frozen=True)
class Weight:
    base: int                   # tokens of the body, other macros expanded, parameters as none
    repeat: int                 # copies the body makes of its arguments (at least 1)
    callable_end: bool          # whether the expansion may end with a function-like macro's name


class MacroTooIntricate(Exception):
    """Macros nested too deep, or too many to estimate in MAX_CHECK_STEPS."""


class UnclosedArguments(Exception):
    """A macro's `(` whose `)` is not among the tokens estimated."""


def _matching(tokens: list[str], open_at: int) -> int:
    """Index of the `)` that closes tokens[open_at] (len(tokens) if none)."""
    depth = 0
    for i in range(open_at, len(tokens)):
        depth += {"(": 1, ")": -1}.get(tokens[i], 0)
        if depth == 0:
            return i
    return len(tokens)


TOO_MUCH_EXPANSION = (f"with its macros the file would expand to more than {MAX_EXPANDED_TOKENS} tokens; "
                      f"use functions instead of macros that repeat their arguments")


def check_expansion(code: list[str], directives: list[Directive], display: str) -> None:
    """Refuses a macro, or a stretch of code, whose expansion could exceed the bounds, and a
    macro call whose arguments would go on past a directive (each stretch of code between
    directives is estimated with the macros defined at its start)."""
    expansion = Expansion()
    total = 0
    line = 1                        # the first line of the code before the next directive
    for d in directives + [None]:
        stop = d.line if d else len(code) + 1
        starts = []                 # where each line's tokens begin
        tokens: list[str] = []
        for number in range(line, stop):
            starts.append(len(tokens))
            tokens += _TOKEN.findall(code[number - 1])
        try:
            grown, callable_end = expansion.size(tokens)
            if total + grown > MAX_EXPANDED_TOKENS:
                over = line + _first_line_over(expansion, tokens, starts, MAX_EXPANDED_TOKENS - total)
                raise SubmissionRuleError(f"{display}:{over}: {TOO_MUCH_EXPANSION}")
            total += grown
            if d is None:
                break
            if callable_end:
                raise UnclosedArguments()
            line = d.line
            if d.name == "define":
                name = _IDENTIFIER.match(d.rest).group(0)
                expansion.define(name, parse_define(d, f"{display}:{d.line}"))
                weight = expansion.weight(name)
                if max(weight.base, weight.repeat) > MAX_MACRO_TOKENS:
                    raise SubmissionRuleError(
                        f"{display}:{d.line}: #define {name} could expand to more than {MAX_MACRO_TOKENS} "
                        f"tokens (macros that use other macros several times each grow exponentially); "
                        f"write a function instead")
            elif d.name == "undef":
                expansion.define(_IDENTIFIER.match(d.rest).group(0), None)
            elif d.name in ("if", "elif"):
                total += expansion.size(_TOKEN.findall(d.rest))[0]
                if total > MAX_EXPANDED_TOKENS:
                    raise SubmissionRuleError(f"{display}:{d.line}: {TOO_MUCH_EXPANSION}")
        except MacroTooIntricate as exc:
            raise SubmissionRuleError(f"{display}:{line}: {exc}; write functions instead") from None
        except UnclosedArguments:
            raise SubmissionRuleError(f"{display}:{d.line if d else line}: a macro's arguments would go on "
                                      f"past this line; close the macro call before any # line") from None
        line = d.last + 1


def _first_line_over(expansion: Expansion, tokens: list[str], starts: list[int], budget: int) -> int:
    """The offset of the first line at which `tokens` (lines beginning at `starts`) expand to
    more than `budget` tokens, by bisection (a line that ends inside a macro's arguments counts
    as over)."""
    expansion.steps_left = MAX_CHECK_STEPS * 20
    low, high = 0, len(starts) - 1
    while low < high:
        middle = (low + high) // 2
        end = starts[middle + 1] if middle + 1 < len(starts) else len(tokens)
        try:
            over = expansion.size(tokens[:end])[0] > budget
        except UnclosedArguments:
            over = True
        if over:
            high = middle
        else:
            low = middle + 1
    return low


def check_nesting(code: list[str], display: str) -> None:
    """Refuses brackets nested deeper than MAX_NESTING (the compiler's parser recurses)."""
    depth = 0
    for number, line in enumerate(code, start=1):
        for char in line:
            if char in "([{":
                depth += 1
                if depth > MAX_NESTING:
                    raise SubmissionRuleError(f"{display}:{number}: brackets nested more than {MAX_NESTING} "
                                              f"deep; split the expression")
            elif char in ")]}":
                depth = max(depth - 1, 0)
