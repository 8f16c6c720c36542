"""What a student's GLSL file may contain, checked on the one reading of it (framework/glsl): no preprocessor
lines but the stub's own includes, so the compiler reads exactly the tokens checked here, and policy on the
rest. RULES, its one description, is the handout's (rules_markdown()); a refusal is one line, "<file>:<line>:
<what>: <the rule>; <the rewrite>"."""
import re
from functools import lru_cache
from pathlib import Path
from typing import NamedTuple

from ..glsl.declarations import declarations, functions_reaching
from ..glsl.reader import Decoded, ReadError, Token, decode, include_target, includes, lex, lines
from ..layout import SHADER_DIR
from .directive_rewrites import directive_rewrite
from .glsl_builtins import BUILTIN_FUNCTIONS, NEIGHBOUR_FUNCTIONS

MAX_BYTES = 256 * 1024          # the largest reference solution has under 7 KB
MAX_LINES = 5000                # ... and under 120 lines
MAX_LINE_CHARS = 1000           # ... of at most 113 characters
MAX_NESTING = 64                # brackets open at once; the solutions need under 10
MAX_STATEMENT = 2000            # tokens a statement (Mesa 22.3's compiler recurses: 20,000 `+ a` crashed it)
QUOTE_CHARS = 200
SEE = "see 'What a submission may contain' in assignments/README.md"
# What a student's function may read: the atmosphere's and the planet's constants (scattered_sunlight.glsl's
# among them), the table. The others differ between the probes and the pictures (u_resolution is 1 x 1).
PHYSICS_UNIFORMS = frozenset("""u_sun_intensity u_planet_radius u_atmosphere_radius u_scale_height
    u_wavelength u_rayleigh u_mie u_mie_g u_scale_fit u_optical_depth_table
    u_sunlight_rayleigh u_sunlight_mie u_mie_denominator""".split())
RESERVED_PREFIXES = ("gl_", "__", "GL_", "METHOD_", "HAS_", "STANDIN_")
PARAMETER = re.compile(r"\w+(?=\s*[,)])")     # a parameter's name: `h` of `float density(float h)`


class Rule(NamedTuple):
    short: str          # the rule, as a refusal states it
    detail: str         # what it allows, for the handout
    rewrite: str        # what to write instead


RULES = {
    "size": Rule("the file is too large", f"At most {MAX_BYTES // 1024} KiB, {MAX_LINES} lines and "
                 f"{MAX_LINE_CHARS} characters a line", "split long lines; an assignment needs a few KB"),
    "text": Rule("not plain GLSL text", "UTF-8 without control characters but tab and newline (a byte-"
                 "order mark is removed, CRLF and CR line ends are read as LF, form feed and vertical tab "
                 "as spaces); outside comments only ASCII, and no quotes or backslashes",
                 "delete it, or keep it in a comment"),
    "backslash": Rule("a backslash at the end of a line", "No `\\` at the end of a line (the compiler would "
                      "join the next line to it)", "remove the backslash"),
    "directive": Rule("no preprocessor lines in a submission", "No preprocessor lines but the stub's own "
                      "`#include \"...\"` lines, at the top before any code, each naming a file the stub "
                      "includes", "`#define STEPS 16` -> `const int STEPS = 16;`, a `#ifdef DEBUG_X` "
                      "switch -> `const bool DEBUG_X = false;` and `if (DEBUG_X)`, a `#ifdef GL_ES` "
                      "precision guard or an include guard -> delete it (every program is GLSL 330 core and "
                      "includes each file once)"),
    "words": Rule("a word that tells the programs a file is compiled into apart", "No `gl_*`, `discard`, "
                  "derivatives (`dFdx`, `dFdy`, `fwidth`...), `interpolateAt*`, names beginning `__` or "
                  "`GL_`, and none of the framework's macros (`METHOD_*`, `HAS_*`, `STANDIN_*`...)",
                  "compute from the function's arguments, and return a value instead of discarding"),
    "uniforms": Rule("only the atmosphere's and the planet's uniforms may be read", "Of the framework's "
                     "uniforms (names beginning `u_`: yours may not) only "
                     + ", ".join(f"`{u}`" for u in sorted(PHYSICS_UNIFORMS)) + ", and no function of an "
                     "included file that reads another (`skyview_table_of_this_frame()`)",
                     "take what the view or the test sets as a function argument; name yours without u_"),
    "top level": Rule("outside functions only functions, const globals and structs", "Outside functions "
                      "only function definitions, `const` globals and structs: no uniforms, inputs, outputs "
                      "or buffers, no global that is not const", "make it const, or declare it inside the "
                      "function"),
    "names": Rule("the name is taken", "No `main`, no function, struct or global named like a GLSL built-in "
                  "function or like one of a file that the assignment's programs include, and no "
                  "overload of the stub's functions", "give yours another name"),
    "nesting": Rule(f"brackets close in the file, at most {MAX_NESTING} deep, {MAX_STATEMENT} tokens a "
                    f"statement", f"Every bracket closed in the file, nested at most {MAX_NESTING} deep, "
                    f"and at most {MAX_STATEMENT} tokens (names, numbers, operators) in a statement",
                    "split the expression, or a long array into several"),
}


def rules_markdown() -> str:
    """The rules as the handout shows them (assignments/README.md, 'What a submission may contain')."""
    return "\n".join(f"- {rule.detail}. Instead: {rule.rewrite}." for rule in RULES.values()) + "\n"


class SubmissionRuleError(ReadError):
    """A student's file breaks a rule; the message is one line naming the file and line."""


def shorten(line: str, limit: int = QUOTE_CHARS) -> str:
    """`line` cut to about `limit` characters, saying how long it was."""
    return line if len(line) <= limit else f"{line[:limit]}... ({len(line)} characters)"


def refuse(where: str, subject: str, rule: str, rewrite: str = "") -> SubmissionRuleError:
    rewrite = rewrite or RULES[rule].rewrite
    return SubmissionRuleError(f"{where}: {subject}: {RULES[rule].short}; {rewrite} ({SEE})")


def check_student_source(data: bytes, display: str, stub_text: str, loader) -> Decoded:
    """The text to compile of a student's file, or SubmissionRuleError; `loader`: the roots and views the
    course compiles it with (in a release the submission's earlier files, not the solutions)."""
    try:
        decoded = decode(data, display, MAX_BYTES)
    except ReadError as exc:
        raise SubmissionRuleError(f"{exc} ({SEE})") from None
    for number, line in enumerate(lines(decoded.text), start=1):
        if number > MAX_LINES or len(line) > MAX_LINE_CHARS:
            raise refuse(f"{display}:{number}", f"over {MAX_LINES} lines" if number > MAX_LINES
                         else f"a line of {len(line)} characters", "size")
        if line.endswith("\\"):
            raise refuse(f"{display}:{number}", shorten(line.strip(), 60), "backslash")
    stub_files = {loader.resolve(name, "stub")[0]: name for name in includes(stub_text)}
    try:                        # the stub's includes' functions that read a uniform of the view or the test
        readers = functions_reaching(loader.load_text(stub_text, "stub").text, view_uniform)
    except ReadError as exc:    # a student's earlier file that does not assemble: its readers are unknown
        raise SubmissionRuleError(f"{display}:1: fix what it includes first: {exc}") from None
    check_tokens(lex(decoded.text), display, stub_files, loader.resolve, readers)
    check_declarations(decoded.text, display, stub_text)
    return decoded


def check_tokens(tokens: tuple[Token, ...], display: str, allowed: dict[Path, str], resolve,
                 readers: dict[str, str]) -> None:
    """Directives (only the stub's includes, at the top), characters, words, brackets, statement length."""
    length, code = 0, False       # code: whether code came before
    for index, token in enumerate(tokens):
        where, text = f"{display}:{token.line}", token.text
        if token.kind == "directive":
            target = include_target(token)
            if target is None or target[0] != "file" or code:
                rewrite = directive_rewrite(token, tokens[index + 1:])
                raise refuse(where, shorten(text, 60), "directive", rewrite)
            try:
                path = resolve(target[1], where)[0] if allowed else None
            except ReadError:
                path = None
            if path not in allowed:
                names = ", ".join(f'"{n}"' for n in sorted(allowed.values())) or "none"
                raise SubmissionRuleError(f"{where}: {shorten(text, 60)}: a submission may include only "
                                          f"the files its stub includes ({names}) ({SEE})")
            continue
        code = True
        if token.kind == "unclosed":
            raise refuse(where, "this /* comment is not closed in the file", "text", "close it with */")
        if token.kind in ("other", "string") or text == "#":
            shown = text if text.isascii() else ascii(text)[1:-1]       # \xa0, not an invisible space
            raise refuse(where, f"`{shorten(shown, 20)}` outside a comment", "text",
                         "type a plain space" if text.isspace() else "")
        if token.kind == "name":
            check_word(text, where, readers)
        length = 0 if text in (";", "{", "}") else length + 1
        if length > MAX_STATEMENT or not 0 <= token.depth <= MAX_NESTING:
            what = f"a statement of over {MAX_STATEMENT} tokens" if length > MAX_STATEMENT else \
                "a bracket that closes none" if token.depth < 0 else "brackets nested too deep"
            raise refuse(where, what, "nesting")
    if tokens and tokens[-1].depth:     # where: the last token's
        raise refuse(where, "a bracket open at the file's end", "nesting", "close it")


def check_word(name: str, where: str, readers: dict[str, str]) -> None:
    """Refuses the words that tell programs apart, the uniforms of the view or the test, and `readers`."""
    if name.startswith(RESERVED_PREFIXES) or name in NEIGHBOUR_FUNCTIONS or name == "discard":
        raise refuse(where, shorten(name, 60), "words")
    if name in framework_macros():
        raise refuse(where, f"{name}, a macro of the framework", "words", "give yours another name")
    if view_uniform(name) or name in readers:
        what = f"{name}() reads {readers[name]}" if name in readers else shorten(name, 60)
        raise refuse(where, f"{what}, a uniform of the view or the test", "uniforms")


def view_uniform(name: str) -> bool:
    return name.startswith("u_") and name not in PHYSICS_UNIFORMS


def check_declarations(text: str, display: str, stub: str) -> None:
    for graded in (d for d in declarations(stub) if d.kind == "function"):      # later programs see it alone
        same = [d for d in declarations(text) if d.kind == "function" and d.name == graded.name]
        yours = [d for d in same if PARAMETER.sub("", d.head) != PARAMETER.sub("", graded.head)] or same[1:]
        if len(same) > 1:
            raise refuse(f"{display}:{yours[0].line}", f"{yours[0].head}, an overload of the stub's "
                         f"{graded.head}", "names", "rename yours")
    for d in declarations(text):
        where = f"{display}:{d.line}"
        if d.name == "main" or d.name in BUILTIN_FUNCTIONS:     # a function, a struct or a global
            what = "the program's entry point" if d.name == "main" else "a built-in function of GLSL"
            raise refuse(where, f"{d.name} is {what}", "names")
        if d.kind == "variable" and "const" not in d.words:     # a uniform, an input or output too
            rewrite = "delete it: the framework declares it" if d.name in PHYSICS_UNIFORMS else ""
            raise refuse(where, f"{d.name} is a global variable", "top level", rewrite)
        if d.kind == "unfinished":
            raise refuse(where, "a statement that the file does not end", "top level", "end it with ;")


def check_names(texts: list[tuple[str, Path | None, str]], submission: Path) -> None:
    """Refuses a function, struct or global of a `submission` file that another of the program defines."""
    defined: dict[str, tuple[str, str]] = {}        # name: the file that defines it first, and as what
    found = [(own, shown, d) for shown, path, text in texts
             for own in [path is not None and path.is_relative_to(submission)]      # once a file
             for d in declarations(text) if d.kind in ("function", "struct", "variable")]
    for is_own, display, d in sorted(found, key=lambda entry: entry[0]):     # the others' first
        file, kind = defined.setdefault(d.name, (display, d.kind))
        if is_own and file != display:
            raise SubmissionRuleError(f"{display}:{d.line}: {d.name} is a {kind} of {file}, which this "
                                      f"program includes; give yours another name, or delete yours ({SEE})")


_MACRO = re.compile(r"(?:^#\s*(?:define|undef|ifdef|ifndef)\s+|\bdefined\s*\(?\s*)([A-Za-z_]\w*)")


@lru_cache(maxsize=1)
def framework_macros() -> frozenset[str]:
    """The macros the framework's shaders define or test: they differ between programs."""
    texts = [decode(path.read_bytes(), path.name).text for path in SHADER_DIR.glob("*.*")]
    return frozenset(name for text in texts for token in lex(text) if token.kind == "directive"
                     for name in _MACRO.findall(token.text))
