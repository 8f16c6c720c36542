"""Every test of every spec says, when it fails, where to look."""
from framework.grading.spec import load_specs

SHORTEST_HINT = 30     # characters: a cause and where it is, not a word


def test_every_test_of_every_spec_has_a_hint():
    missing = [f"{assignment}: {test.name}" for assignment, spec in load_specs().items()
               for test in spec.tests if len(test.hint.strip()) < SHORTEST_HINT]
    assert missing == []
