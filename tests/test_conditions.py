"""The C preprocessor's #if arithmetic (grading/conditions.py), on hand-made conditions whose
values follow from the C standard's rules."""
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
    ("1 ? 2 : 0", True), ("0 ? 1 : 0", False), ("(0 || 2) && 3", True),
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
])
def test_a_condition_the_preprocessor_cannot_evaluate_says_why(condition, reason):
    with pytest.raises(ConditionError, match=reason.replace("(", r"\(").replace(")", r"\)")):
        evaluate(_TOKEN.findall(condition), MACROS)
