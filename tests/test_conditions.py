"""The C preprocessor's #if arithmetic (grading/conditions.py), on hand-made conditions whose
values follow from the C standard's rules."""
import moderngl
import pytest

from framework.grading.conditions import ConditionError, evaluate
from framework.grading.submission_rules import _TOKEN, Macro

MACROS = {"ONE": Macro(None, ["1"]), "TWO": Macro(None, ["ONE", "+", "ONE"]),
          "INC": Macro(("x",), ["(", "x", "+", "1", ")"]), "SELF": Macro(None, ["SELF"]),
          "HAS_ONE": Macro(None, ["defined", "(", "ONE", ")"]), "EMPTY": Macro(None, [])}


@pytest.mark.parametrize("condition, value", [
    ("ONE", True), ("TWO == 2", True), ("INC(TWO) == 3", True), ("INC(INC(0)) - 2", False),
    ("defined ONE && defined(TWO)", True), ("defined NOTHING", False), ("!defined(NOTHING)", True),
    ("NOTHING", False), ("NOTHING + 1", True),  # a name no macro defines is 0
    ("SELF", False),                            # not expanded inside its own expansion: a name, 0
    ("(0 || 2) && 3", True),
    ("-7 / 2 == -3 && -7 % 2 == -1", True),     # C divides towards zero
    ("1 << 4 == 16 && 0x10 == 16 && 020 == 16", True),
    ("3 > 2 > 1", False), ("~0 == -1", True), ("2 + 3 * 4 == 14", True), ("(2 + 3) * 4 == 20", True),
])
def test_a_condition_has_its_c_value(condition, value):
    assert evaluate(_TOKEN.findall(condition), MACROS) is value


@pytest.mark.parametrize("condition, reason", [
    ("1 / 0", "division by zero"), ("1 % 0", "division by zero"), ("1 <<", "ends too soon"),
    ("1.5 > 1", "not a (signed) integer"), ("EMPTY", "ends too soon"), ("INC(1, 2)", "takes 1 arguments"),
    ("(1", "expected `)`"), ("1 2", "unexpected `2`"),
    # Where preprocessors may disagree, the condition is refused, not guessed.
    ("HAS_ONE", "`defined` in the expansion of HAS_ONE"), ("16u == 16", "not a (signed) integer"),
    ("2147483647 + 1 > 0", "outside the 32-bit range"), ("-1 >> 1", "a shift of a negative value"),
    ("1 ? 2 : 0", "has no \\?: operator"),
])
def test_a_condition_the_preprocessor_cannot_evaluate_says_why(condition, reason):
    with pytest.raises(ConditionError, match=reason.replace("(", r"\(").replace(")", r"\)")):
        evaluate(_TOKEN.findall(condition), MACROS)


def random_condition(rng, depth: int = 3) -> str:
    """A random integer expression of small literals and the preprocessor's operators."""
    if depth == 0 or rng.random() < 0.25:
        return str(int(rng.integers(-9, 40)))
    kind = rng.integers(3)
    if kind == 0:
        return f"{rng.choice(['-', '!', '~', '+'])}({random_condition(rng, depth - 1)})"
    operator = rng.choice(["+", "-", "*", "/", "%", "<<", ">>", "<", ">", "<=", ">=", "==", "!=", "&", "|", "^",
                           "&&", "||"])
    return f"({random_condition(rng, depth - 1)} {operator} {random_condition(rng, depth - 1)})"


def test_the_values_are_those_of_the_compilers_preprocessor(ctx):
    """Differential: a fragment shader writes, at pixel i, whether Mesa's preprocessor kept the
    #if of condition i; each must be what evaluate() gives (conditions it refuses are left out)."""
    import numpy as np
    rng = np.random.default_rng(7)
    conditions = ["-7 / 2 == -3", "-7 % 2 == -1", "3 > 2 > 1", "~0 == -1", "1 << 30 > 0"]
    conditions += [random_condition(rng) for _ in range(300)]
    kept = []
    for condition in conditions:
        try:
            kept.append((condition, evaluate(_TOKEN.findall(condition), {})))
        except ConditionError:
            pass
    assert len(kept) > 150
    branches = "".join(f"    if (pixel == {i}) {{\n#if {c}\n        value = 1.0;\n#endif\n    }}\n"
                       for i, (c, _) in enumerate(kept))
    program = ctx.program(
        vertex_shader="#version 330 core\nin vec2 position;\nvoid main() { gl_Position = vec4(position, 0.0, 1.0); }",
        fragment_shader=(f"#version 330 core\nout vec4 result;\nvoid main() {{\n    int pixel = int(gl_FragCoord.x);\n"
                         f"    float value = 0.0;\n{branches}    result = vec4(value);\n}}\n"))
    quad = ctx.buffer(np.array([-1, -1, 1, -1, -1, 1, 1, 1], dtype="f4"))
    target = ctx.framebuffer(color_attachments=[ctx.texture((len(kept), 1), 4, dtype="f4")])
    target.use()
    ctx.vertex_array(program, [(quad, "2f", "position")]).render(mode=moderngl.TRIANGLE_STRIP)
    shown = np.frombuffer(target.read(components=4, dtype="f4"), dtype="f4").reshape(-1, 4)[:, 0]
    disagree = [(c, v) for (c, v), got in zip(kept, shown) if (got > 0.5) != v]
    assert disagree == []
