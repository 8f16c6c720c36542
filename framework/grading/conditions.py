"""Which lines of a student's file the compiler reads: its #if, #ifdef, #ifndef and #elif
evaluated as the C preprocessor (and Mesa's glcpp) does.

The submission rules allow a condition only numbers, operators, `defined` and the file's own
macros (submission_rules.check_condition), so every condition has the same value in every
program the file is compiled into, and it can be evaluated here from the file alone. The
rules that read declarations then read only the groups the compiler keeps.

A condition whose value preprocessors may disagree on is refused rather than guessed: one
that overflows 32 bits, has an unsigned literal or shifts a negative value, or one in which
`defined` comes out of a macro's expansion (undefined behaviour in C).
"""
from __future__ import annotations

import re

MAX_EXPANSION = 10_000          # tokens a condition may expand to (the rules bound macros anyway)
INT_RANGE = (-2 ** 31, 2 ** 31)   # where every preprocessor's arithmetic agrees
_INTEGER = re.compile(r"0[xX][0-9a-fA-F]+|0[0-7]*|[1-9][0-9]*")
_IDENTIFIER = re.compile(r"[A-Za-z_]\w*")
# Operators by precedence, loosest first (unary operators apart; Mesa's glcpp has no ?:).
BINARY = (("||",), ("&&",), ("|",), ("^",), ("&",), ("==", "!="), ("<", ">", "<=", ">="), ("<<", ">>"),
          ("+", "-"), ("*", "/", "%"))


class ConditionError(Exception):
    """A condition the preprocessor could not evaluate; the message says why."""


def expand(tokens: list[str], macros: dict, hidden: frozenset[str] = frozenset()) -> list[str]:
    """`tokens` with the macros expanded (`macros`: name -> submission_rules.Macro, its
    `params`, None for an object-like macro, and its `body` tokens); a macro is not expanded
    inside its own expansion, nor the operand of `defined`."""
    out: list[str] = []
    i = 0
    while i < len(tokens):
        token = tokens[i]
        operand = out[-1:] == ["defined"] or out[-2:] == ["defined", "("]
        macro = macros.get(token)
        if macro is None or token in hidden or operand:
            out.append(token)
            i += 1
            continue
        if "defined" in macro.body:
            raise ConditionError(f"`defined` in the expansion of {token}: write it in the condition itself")
        if macro.params is None:
            out += expand(list(macro.body), macros, hidden | {token})
            i += 1
        elif i + 1 < len(tokens) and tokens[i + 1] == "(":
            arguments, i = call_arguments(tokens, i + 1)
            if len(arguments) != max(len(macro.params), 1) and not (not macro.params and arguments == [[]]):
                raise ConditionError(f"macro {token} takes {len(macro.params)} arguments, given {len(arguments)}")
            values = dict(zip(macro.params, (expand(a, macros, hidden) for a in arguments)))
            body = [t for name in macro.body for t in values.get(name, [name])]
            out += expand(body, macros, hidden | {token})
        else:
            out.append(token)
            i += 1
        if len(out) > MAX_EXPANSION:
            raise ConditionError("the condition expands to too many tokens")
    return out


def call_arguments(tokens: list[str], opening: int) -> tuple[list[list[str]], int]:
    """The comma-separated arguments of the call whose `(` is tokens[opening], and the index
    after its `)`."""
    arguments: list[list[str]] = [[]]
    depth = 0
    for i in range(opening, len(tokens)):
        token = tokens[i]
        if token == "(":
            depth += 1
            if depth == 1:
                continue
        elif token == ")":
            depth -= 1
            if depth == 0:
                return arguments, i + 1
        elif token == "," and depth == 1:
            arguments.append([])
            continue
        arguments[-1].append(token)
    raise ConditionError("a macro call's ( is not closed")


def evaluate(tokens: list[str], macros: dict) -> bool:
    """The value of an #if or #elif condition (its tokens, operators of two characters as one)."""
    expanded = expand(tokens, macros)
    values: list[str] = []
    i = 0
    while i < len(expanded):                    # defined X, defined(X): 1 or 0
        if expanded[i] == "defined":
            if expanded[i + 1:i + 2] == ["("] and expanded[i + 3:i + 4] == [")"]:
                name, i = expanded[i + 2], i + 4
            elif i + 1 < len(expanded):
                name, i = expanded[i + 1], i + 2
            else:
                raise ConditionError("`defined` without a name")
            values.append("1" if name in macros else "0")
        else:
            values.append("0" if _IDENTIFIER.fullmatch(expanded[i]) else expanded[i])   # C: other names are 0
            i += 1
    parser = _Parser(values)
    value = parser.ternary()
    if parser.position != len(values):
        raise ConditionError(f"unexpected `{values[parser.position]}`")
    return value != 0


class _Parser:
    """Integer expressions of the C preprocessor, by precedence climbing."""

    def __init__(self, tokens: list[str]):
        self.tokens, self.position = tokens, 0

    def peek(self) -> str:
        return self.tokens[self.position] if self.position < len(self.tokens) else ""

    def take(self, expected: str | None = None) -> str:
        token = self.peek()
        if not token or (expected and token != expected):
            raise ConditionError(f"expected `{expected}`" if expected else "the condition ends too soon")
        self.position += 1
        return token

    def ternary(self) -> int:
        value = self.binary(0)
        if self.peek() == "?":
            raise ConditionError("Mesa's preprocessor has no ?: operator")
        return value

    def binary(self, level: int) -> int:
        if level == len(BINARY):
            return self.unary()
        left = self.binary(level + 1)
        while self.peek() in BINARY[level]:
            operator = self.take()
            right = self.binary(level + 1)
            left = apply(operator, left, right)
        return left

    def unary(self) -> int:
        token = self.take()
        if token in ("+", "-", "!", "~"):
            value = self.unary()
            return within_range({"+": value, "-": -value, "!": int(not value), "~": ~value}[token])
        if token == "(":
            value = self.ternary()
            self.take(")")
            return value
        if not _INTEGER.fullmatch(token):
            raise ConditionError(f"`{token}` is not a (signed) integer")
        base = 16 if token[:2] in ("0x", "0X") else 8 if len(token) > 1 and token[0] == "0" else 10
        return within_range(int(token, base))


def within_range(value: int) -> int:
    if not INT_RANGE[0] <= value < INT_RANGE[1]:
        raise ConditionError(f"{value} is outside the 32-bit range")
    return value


def apply(operator: str, left: int, right: int) -> int:
    return within_range(arithmetic(operator, left, right))


def arithmetic(operator: str, left: int, right: int) -> int:
    if operator in ("/", "%") and right == 0:
        raise ConditionError("division by zero")
    if operator in ("<<", ">>") and (left < 0 or not 0 <= right < 31):
        raise ConditionError("a shift of a negative value, or by a negative amount or 31 or more")
    if operator == "/":
        return int(left / right)                # C truncates towards zero
    if operator == "%":
        return left - int(left / right) * right
    return {"||": lambda: int(bool(left) or bool(right)), "&&": lambda: int(bool(left) and bool(right)),
            "|": lambda: left | right, "^": lambda: left ^ right, "&": lambda: left & right,
            "==": lambda: int(left == right), "!=": lambda: int(left != right), "<": lambda: int(left < right),
            ">": lambda: int(left > right), "<=": lambda: int(left <= right), ">=": lambda: int(left >= right),
            "<<": lambda: left << right, ">>": lambda: left >> right, "+": lambda: left + right,
            "-": lambda: left - right, "*": lambda: left * right}[operator]()
