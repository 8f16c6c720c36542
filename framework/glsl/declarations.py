"""What a GLSL text declares at its top level, read from the reader's tokens in one loop."""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

from .reader import Token, lex


@dataclass(frozen=True)
class Declaration:
    kind: str                   # function (a definition), prototype, struct, variable, other, unfinished
    name: str                   # "" where a statement declares no name (precision, a bare `;`)
    line: int
    words: tuple[str, ...]      # the statement's names outside brackets, before its name or `=`
    head: str = ""              # a function's signature as written, white space collapsed
    calls: frozenset[str] = frozenset()     # the names a function's body mentions
    start: int = 0              # offsets: the statement's first character, after its last
    end: int = 0


@lru_cache(maxsize=512)
def declarations(text: str) -> tuple[Declaration, ...]:
    """The top-level declarations of a decoded text, in order (directives are left out)."""
    tokens = [t for t in lex(text) if t.kind != "directive"]
    found: list[Declaration] = []
    statement: list[Token] = []
    closing, opened, at = {}, [], 0         # the index of the } that closes each {
    for index, token in enumerate(tokens):
        if token.text == "{":
            opened.append(index)
        elif token.text == "}" and opened:
            closing[opened.pop()] = index
    while at < len(tokens):
        token = tokens[at]
        if token.text == "{":
            close = closing.get(at, len(tokens))
            body = tokens[at + 1:close]
            words = [t.text for t in statement]
            end = tokens[min(close, len(tokens) - 1)].end
            if "struct" in words:
                name = words[words.index("struct") + 1] if words[-1] != "struct" else ""
                found.append(Declaration("struct", name, statement[0].line, tuple(words), start=statement[0].start,
                                         end=end))
                statement = statement + [Token("punct", "}", token.line, token.line, end - 1, end)]
            elif statement and (paren := parameters(words)):
                name = statement[paren - 1].text
                head = " ".join(text[statement[0].start:statement[-1].end].split())
                found.append(Declaration("function", name, statement[0].line, tuple(words[:paren - 1]),
                                         head, frozenset(t.text for t in body if t.kind == "name"),
                                         text.rfind("\n", 0, statement[0].start) + 1, end))
                statement = []
            else:
                statement = statement + [token]
            at = close + 1
            continue
        if token.text == ";":
            found += statement_declarations(statement or [token], token.end)
            statement = []
        else:
            statement.append(token)
        at += 1
    if statement:               # the file ends inside a statement
        found.append(Declaration("unfinished", "", statement[0].line, (), start=statement[0].start))
    return tuple(found)


def statement_declarations(statement: list[Token], end: int) -> list[Declaration]:
    """A `;`-ended statement's: a prototype, or each declarator (its last name before `=`)."""
    first, words = statement[0], [t.text for t in statement]
    if words[0] in ("precision", ";"):
        return [Declaration("other", "", first.line, tuple(words), start=first.start, end=end)]
    paren = parameters(words)
    if paren and "=" not in words[:paren] and statement[paren - 1].kind == "name":
        return [Declaration("prototype", words[paren - 1], first.line, tuple(words[:paren - 1]), start=first.start,
                            end=end)]
    qualifiers = ("struct",) if "}" in words else ()
    if qualifiers:              # a struct's instances follow its body
        statement = statement[words.index("}") + 1:]
    found, depth, segment = [], 0, []
    for token in statement + [Token("punct", ",", 0, 0, end, end)]:
        depth += {"(": 1, "[": 1, ")": -1, "]": -1}.get(token.text, 0)
        if token.text == "," and depth == 0:
            names = [t for t in declarator(segment) if t.kind == "name"]
            if names:
                kind = "variable" if len(names) > 1 or found or qualifiers else "other"
                prior = qualifiers + tuple(t.text for t in names[:-1]) if not found else found[0].words
                found.append(Declaration(kind, names[-1].text if kind == "variable" else "", names[-1].line,
                                         prior, start=first.start, end=end))
            segment = []
        else:
            segment.append(token)
    return found or [Declaration("other", "", first.line, tuple(words), start=first.start, end=end)]


def parameters(words: list[str]) -> int:
    """Where a statement's closing parameter list opens: the `(` of its last `)`, so that
    `float[(2)] f(vec2 v)` declares f; 0 where it ends in none, or has no name before it."""
    depth = 0
    for index in range(len(words) - 1, 0, -1) if words and words[-1] == ")" else ():
        depth += {")": 1, "(": -1}.get(words[index], 0)
        if depth == 0:
            return index
    return 0


def declarator(segment: list[Token]) -> list[Token]:
    """A declarator's tokens before its `=`, without what stands in brackets."""
    kept, depth = [], 0
    for token in segment:
        if token.text == "=" and depth == 0:
            break
        depth += {"(": 1, "[": 1, ")": -1, "]": -1}.get(token.text, 0)
        if depth == 0 and token.text not in (")", "]"):
            kept.append(token)
    return kept
