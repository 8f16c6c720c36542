"""The one reading of a GLSL file: bytes to the text every program compiles, and its tokens."""
import re
import unicodedata
from functools import lru_cache
from typing import NamedTuple

MAX_FILE_BYTES = 1_000_000


class ReadError(ValueError):
    """A file that cannot be read or assembled as GLSL; the message is one line naming the file and line."""


class Decoded(NamedTuple):
    text: str                   # what every program compiles: LF line ends
    notes: tuple[str, ...]      # what reading changed (the byte-order mark, the line ends)


_REFUSED = re.compile("[\x00-\x08\x0e-\x1f\x7f-\x9f\u2028\u2029\u200e\u200f\u202a-\u202e\u2066-\u2069"
                      "\ufeff]")


def decode(data: bytes, display: str, max_bytes: int = MAX_FILE_BYTES) -> Decoded:
    """THE text of a GLSL file, or ReadError: LF line ends, no byte-order mark, form feed and vertical tab as
    spaces, and no character by which another reader (str.splitlines, an editor) breaks or orders lines."""
    if len(data) > max_bytes:
        raise ReadError(f"{display}:1: the file is over {max_bytes} bytes; a shader needs a few KB")
    if b"\0" in data:           # UTF-16 text (Notepad's "Unicode") has one in every ASCII character
        line = data.count(b"\n", 0, data.index(b"\0")) + 1
        raise ReadError(f"{display}:{line}: NUL byte: a binary file or UTF-16 text; save it as UTF-8 text")
    notes = []
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
        notes.append(f"{display}: a UTF-8 byte-order mark was removed")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise ReadError(f"{display}:{line}: not UTF-8 text (byte {exc.start}); save it as UTF-8") from None
    for ending, name in (("\r\n", "Windows line ends (CRLF)"), ("\r", "old Mac line ends (CR)")):
        if ending in text:
            text = text.replace(ending, "\n")
            notes.append(f"{display}: {name} read as LF")
    text = text.replace("\f", " ").replace("\v", " ")
    if bad := _REFUSED.search(text):
        char, line = bad.group(0), text.count("\n", 0, bad.start()) + 1
        name = unicodedata.name(char, "a control character")
        raise ReadError(f"{display}:{line}: character U+{ord(char):04X} ({name}); save the file without it")
    return Decoded(text, tuple(notes))


def lines(text: str) -> list[str]:
    """The lines of a decoded text (split on newlines only)."""
    return text.split("\n")[:-1] if text.endswith("\n") else text.split("\n")


class Token(NamedTuple):
    kind: str       # name number punct string directive other, unclosed (a /* comment to the file's end)
    text: str       # a directive's: its comments blanked, continuations joined, spaces collapsed
    line: int       # 1-based line of its first character
    last: int       # ... and of its last (a directive may go on)
    start: int      # offsets in the text
    end: int
    depth: int      # brackets open after it: 1 for a top-level `{` and what it holds, 0 for its `}`


_PIECES = [("newline", r"\n"), ("space", r"[ \t]+"), ("comment", r"//(?:\\\n|[^\n])*|/\*.*?\*/"),
           ("unclosed", r"/\*.*"), ("name", r"[A-Za-z_][A-Za-z0-9_]*"),
           ("number", r"0[xX][0-9a-fA-F]+[uU]?|[0-9]+[uU]?(?![.eE0-9])|(?:[0-9]+\.?[0-9]*|\.[0-9]+)"
                      r"(?:[eE][+-]?[0-9]+)?[fF]?"),
           ("string", r'"[^"\n]*"'), ("continuation", r"\\\n"),
           ("punct", r"<<=|>>=|\+\+|--|<<|>>|<=|>=|==|!=|&&|\|\||\^\^|[-+*/%&|^]="
                     r"|[][{}();,.?:~!<>=+*/%&|^#-]"),
           ("other", r".")]
_TOKEN = re.compile("|".join(f"(?P<{kind}>{pattern})" for kind, pattern in _PIECES), re.S)
_SKIPPED = ("newline", "space", "comment", "continuation")


@lru_cache(maxsize=512)
def lex(text: str) -> tuple[Token, ...]:
    """The tokens of a decoded text as the compiler reads them, in one pass without recursion: comments and
    white space left out, names, numbers (0x1e+a: 0x1e, +, a), punctuation, quoted text, and directives (a
    `#` first on its line, to the line's end, `\\`-newlines joined)."""
    tokens: list[Token] = []
    text = text if text.endswith("\n") else text + "\n"       # every directive ends at a newline
    line, line_start, depth = 1, True, 0      # line_start: only space and comments so far on the line
    directive: list[str] | None = None        # the pieces of the directive being read
    for match in _TOKEN.finditer(text):
        kind, piece, at = match.lastgroup, match.group(), match.start()
        if directive is not None and kind in ("newline", "unclosed"):
            text_of = " ".join("".join(directive).split())
            tokens.append(Token("directive", text_of, first[1], line, first[0], at, depth))
            directive = None
        if directive is not None:
            directive.append(" " if kind in ("comment", "space", "continuation") else piece)
        elif kind == "punct" and piece == "#" and line_start:
            directive, first = ["#"], (at, line)        # where it began: offset, line
        elif kind not in _SKIPPED:
            depth += (piece in "([{") - (piece in ")]}")      # a one-character token opens or closes
            tokens.append(Token(kind, piece, line, line, at, at + len(piece), depth))
        line += piece.count("\n") if kind in _SKIPPED else 0
        line_start = kind == "newline" or line_start and kind in ("space", "comment")
    return tuple(tokens)


def directive_parts(token: Token) -> tuple[str, str]:
    """(name, rest) of a directive token: ("include", '"geometry.glsl"')."""
    return re.fullmatch(r"#\s*(\w*)\s*(.*)", token.text).groups()


def include_target(token: Token) -> tuple[str, str] | None:
    """For an #include directive: ("file", name) for `#include "name"`, ("alias", NAME) for
    `#include NAME`, ("malformed", rest) otherwise; None for any other token."""
    name, rest = directive_parts(token) if token.kind == "directive" else ("", "")
    if name != "include":
        return None
    quoted = re.fullmatch(r'"([^"]*)"', rest)
    kind = "file" if quoted else "alias" if re.fullmatch(r"[A-Za-z_]\w*", rest) else "malformed"
    return kind, quoted.group(1) if quoted else rest


def includes(text: str) -> list[str]:
    """The file names a decoded text includes with `#include "name"`, in order."""
    return [target[1] for t in lex(text) if (target := include_target(t)) and target[0] == "file"]
