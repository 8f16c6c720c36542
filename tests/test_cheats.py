"""Cheats: the right numbers without the assignment's own work earn nothing for that part."""
import pytest

from test_grading import corpus, grade_edited_solution


def marked(entry: dict):
    """A cheat the grader is known not to stop yet (`known_hole`, why) is a strict xfail: it
    flags when the hole is closed."""
    marks = [pytest.mark.xfail(strict=True, reason=entry["known_hole"])] if "known_hole" in entry else []
    return pytest.param(entry, marks=marks, id=f"{entry['assignment']}-{entry['name']}")


@pytest.mark.parametrize("entry", [marked(e) for e in corpus("cheat")])
def test_a_cheat_earns_nothing_for_the_part_it_cheats(tmp_path, entry):
    graded = grade_edited_solution(tmp_path, entry)
    cheated = [t for t in graded.tests if any(fragment in t.name for fragment in entry["zero"])]
    assert cheated, "no test matches the cheat's `zero`"
    assert [t.score for t in cheated] == [0.0] * len(cheated), [(t.name, t.score) for t in cheated]
    assert any(entry["expect_message"] in t.output + "\n" + graded.problem for t in cheated), \
        [t.output for t in cheated][:3]
