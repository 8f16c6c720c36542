"""Cheats: the right numbers without the assignment's own work earn nothing for that part."""
import pytest

from test_grading import corpus, grade_edited_solution


@pytest.mark.parametrize("entry", corpus("cheat"), ids=lambda e: f"{e['assignment']}-{e['name']}")
def test_a_cheat_earns_nothing_for_the_part_it_cheats(tmp_path, entry):
    graded = grade_edited_solution(tmp_path, entry)
    cheated = [t for t in graded.tests if any(fragment in t.name for fragment in entry["zero"])]
    assert cheated, "no test matches the cheat's `zero`"
    assert [t.score for t in cheated] == [0.0] * len(cheated), [(t.name, t.score) for t in cheated]
    assert any(entry["expect_message"] in t.output + "\n" + graded.problem for t in cheated), \
        [t.output for t in cheated][:3]
