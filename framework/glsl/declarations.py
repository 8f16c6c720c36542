"""What a GLSL text declares at its top level, in one loop, and which of its functions reach a word."""
from functools import lru_cache
from itertools import groupby, takewhile
from typing import NamedTuple

from .reader import Token, lex


class Declaration(NamedTuple):
    kind: str                   # function (a definition), prototype, struct, variable, unfinished
    name: str                   # "" for an anonymous struct and where the file ends inside a statement
    line: int
    words: tuple[str, ...]      # what stands before the name: a function's tokens, a variable's names
    head: str = ""              # a function's signature as written, white space collapsed
    calls: frozenset[str] = frozenset()     # the names a function's body mentions
    start: int = 0              # offsets: the statement's first character (a function's: its line's)
    end: int = 0                # ... and after its last


@lru_cache(maxsize=512)
def declarations(text: str) -> tuple[Declaration, ...]:
    """The top-level declarations of a decoded text, in order (directives are left out)."""
    found: list[Declaration] = []
    statement: list[Token] = []
    body: list[Token] | None = None         # the tokens of the function body being read
    for token in (t for t in lex(text) if t.kind != "directive"):
        if body is not None and token.depth > 0:
            body.append(token)
        elif body is not None:              # the } that closes it
            found.append(function(text, statement, body, token.end))
            statement, body = [], None
        elif token.text == "{" and token.depth == 1 and parameters(statement) \
                and "struct" not in (t.text for t in statement):
            body = []
        elif token.text == ";" and token.depth == 0:
            found += statement_declarations(statement, token.end)
            statement = []
        else:
            statement.append(token)
    if statement:                           # the file ends inside a statement or a function
        found.append(Declaration("unfinished", "", statement[0].line, (), start=statement[0].start))
    return tuple(found)


def function(text: str, head: list[Token], body: list[Token], end: int) -> Declaration:
    paren, first = parameters(head), head[0]
    return Declaration("function", head[paren - 1].text, first.line, tuple(t.text for t in head[:paren - 1]),
                       " ".join(text[first.start:head[-1].end].split()),
                       frozenset(t.text for t in body if t.kind == "name"),
                       text.rfind("\n", 0, first.start) + 1, end)


def statement_declarations(statement: list[Token], end: int) -> list[Declaration]:
    """A `;`-ended statement's: a prototype, a struct, or each declarator (its last name before `=`);
    none for a precision statement or a statement of one name."""
    if not statement or statement[0].text == "precision":
        return []
    first, words = statement[0], [t.text for t in statement]
    paren = parameters(statement)
    if paren and "=" not in words[:paren] and statement[paren - 1].kind == "name":
        return [Declaration("prototype", words[paren - 1], first.line, tuple(words[:paren - 1]),
                            start=first.start, end=end)]
    found: list[Declaration] = []
    outside = [t for t in statement if t.depth == 0]        # names, `=`, `,` and closing brackets
    if "struct" in words:       # a struct, and its instances after its body (`const struct S {...} s`)
        at = words.index("struct") + 1
        named = statement[at:at + 1]
        found.append(Declaration("struct", named[0].text if named and named[0].kind == "name" else "",
                                 first.line, tuple(words[:at]), start=first.start, end=end))
        closing = [i for i, t in enumerate(outside) if t.text == "}"]
        outside = outside[closing[-1] + 1:] if closing else []
    for _, declarator in groupby(outside, key=lambda t: t.text == ","):
        names = [t for t in takewhile(lambda t: t.text != "=", declarator) if t.kind == "name"]
        if len(names) > 1 or found and names:       # a type and a name, or a name after a comma
            found.append(Declaration("variable", names[-1].text, names[-1].line,
                                     found[0].words if found else tuple(t.text for t in names[:-1]),
                                     start=first.start, end=end))
    return found


def parameters(statement: list[Token]) -> int:
    """Where the `(` of a statement's last `)` is (`float[(2)] f(vec2 v)`: f's), or 0; read back to it."""
    if not statement or statement[-1].text != ")" or statement[-1].depth != 0:
        return 0
    before = next((i for i in range(len(statement) - 2, -1, -1) if statement[i].depth == 0), -1)
    return before + 1 if statement[before + 1].text == "(" else 0


def functions_reaching(text: str, reaches) -> dict[str, str]:
    """The top-level functions of `text` that mention a word `reaches` accepts or call one that does, each
    with such a word (a name defined twice: by either definition), walked back from the words: linear."""
    callers: dict[str, set[str]] = {}
    for d in declarations(text):
        for called in d.calls:
            callers.setdefault(called, set()).add(d.name)
    found: dict[str, str] = {}
    pending = [(word, word) for word in sorted(callers) if reaches(word)]
    while pending:
        name, word = pending.pop()
        for caller in sorted(c for c in callers.get(name, ()) if c not in found):
            found[caller] = word
            pending.append((caller, word))
    return found
