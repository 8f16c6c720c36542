"""Every test of every spec says, when it fails, where to look, and only where the failure shows
it: each hint names its evidence (hint_evidence) and is shown by a mistake that makes its test
fail with that evidence, and withheld from a mistake elsewhere that fails the test without it
(tests/hint_mutants.toml); a constant factor is told instead of a hint it explains, a failure
that an earlier failing probe of the same file explains sends the student back to that probe,
and a withheld hint leaves what was measured in its place. A scene test whose every known
mistake also fails an earlier probe has no hint of its own (no mistake could show it): the
probe it sends the student back to holds its words. Each mutant is graded under a seed of its
own (MUTANT_SEEDS), as Gradescope grades each file."""
import dataclasses
import tomllib
from pathlib import Path

import pytest

from framework.grading.spec import SpecError, load_spec, load_specs
from framework.grading.worker import Status, run_assignment
from framework.layout import SOLUTIONS_DIR

SHORTEST_HINT = 30     # characters: a cause and where it is, not a word
# llvmpipe's loop budget is blamed only where a probe measured it used up (kinds/probe.COUNT_SPARE_PASSES)
# or a picture of the nested sums fails beside probes that pass (kinds/scene.loop_budget_may_be_the_cause).
LOOP_NOTE = "Note: this grader's renderer (llvmpipe) stops a pixel's loops"
# What a failing test says where no hint fits: the pattern of a probe's wrong answers, the
# worst pixels of a picture, or a diagnosis (a constant factor, swapped roots, a turned image).
MEASURED = ("The wrong answers are", "The largest differences:", "A constant factor",
            "Your two distances come in the wrong order", "upside down", "mirrored left-right",
            "turned half a turn", "Fix '", "one of your two distances is right", "these rays hit",
            "your wrong answers are what it gives with the course's",
            "Your wrong answers are what the closed form gives", "Your rays come out", "Your rays are half a pixel off",
            "Your wrong answers are the coordinates of", "Your wrong answers are the expected directions",
            "and your loops used all of them in")
MUTANTS = tomllib.loads((Path(__file__).parent / "hint_mutants.toml").read_text())["mutant"]
# Gradescope draws each file's cases from a seed of its own, so a hint must hold under any: each
# mutant is graded under the course seed plus one of these, in turn (the seeds the other probe
# tests draw, conftest.probe_sets), so that one run meets five seeds' cases. The corpus holds
# under each of 0-13 and 21 for every mutant (ATMOS_PROBE_SEED=N runs it under N + these).
MUTANT_SEEDS = (0, 3, 7, 8, 21)


def every_test():
    return {(a, t.name) for a, spec in load_specs().items() for t in spec.tests}


def hinted():
    return {(a, t.name) for a, spec in load_specs().items() for t in spec.tests if t.hint}


def test_every_test_has_a_hint_and_its_evidence_or_is_a_scene_that_sends_the_student_to_a_probe():
    tests = [(assignment, test) for assignment, spec in load_specs().items() for test in spec.tests]
    short = [f"{a}: {t.name}" for a, t in tests if t.hint and (len(t.hint.strip()) < SHORTEST_HINT or not t.hint_evidence)]
    assert short == []
    assert [f"{a}: {t.name}" for a, t in tests if not t.hint and t.kind != "scene"] == []
    hintless = {(a, t.name) for a, t in tests if not t.hint}
    sent_back = {(m["assignment"], name) for m in MUTANTS for name in m.get("fix_first", {})}
    assert hintless - sent_back == set()


def shown_by_some_mutant() -> set[tuple[str, str]]:
    return {(m["assignment"], name) for m in MUTANTS for name in m["shows"] + list(m.get("shown_or_sent_to", {}))}


def test_every_hint_has_a_mutant_that_shows_it():
    shown = shown_by_some_mutant()
    withheld = {(m["assignment"], name) for m in MUTANTS for name in m.get("withholds", [])}
    named = shown | {(m["assignment"], name) for m in MUTANTS
                     for name in m.get("factor", []) + m.get("withholds", []) + list(m.get("fix_first", {}))}
    assert named - every_test() == set()           # no test named that the specs no longer have
    assert (shown | withheld) - hinted() == set()  # a test without a hint has none to show or withhold
    assert hinted() - shown == set()


def test_every_hint_is_withheld_from_a_mistake_elsewhere():
    withheld = {(m["assignment"], name) for m in MUTANTS
                for name in m.get("withholds", []) + m.get("factor", []) + list(m.get("fix_first", {}))}
    assert hinted() - withheld == set()


def mutant_named(assignment: str, name: str) -> dict:
    return next(m for m in MUTANTS if (m["assignment"], m["name"]) == (assignment, name))


def graded_mutant(tmp_path, course, seed: int, mutant: dict, names: list[str]) -> list:
    """A mutant of the corpus (each edit once in the solution) graded under the course seed `seed`
    on these tests and every probe of its file (a failing probe explains the later failures of
    what calls it: their messages depend on the probes before them)."""
    spec = load_specs()[mutant["assignment"]]
    text = (SOLUTIONS_DIR / spec.file).read_text()
    for edit in mutant["replace"]:
        assert text.count(edit["old"]) == 1, f"{mutant['name']}: {edit['old']!r} is not once in the solution"
        text = text.replace(edit["old"], edit["new"])
    (folder := tmp_path / "assignments").mkdir()
    (folder / spec.file).write_text(text)
    only = frozenset(names + [t.name for t in spec.tests if t.probe])
    tests, _ = run_assignment(spec.assignment, folder, only=only, course=dataclasses.replace(course, seed=seed))
    return tests


@pytest.mark.parametrize("mutant, seed", [(m, MUTANT_SEEDS[i % len(MUTANT_SEEDS)]) for i, m in enumerate(MUTANTS)],
                         ids=lambda v: f"{v['assignment']}-{v['name']}" if isinstance(v, dict) else f"seed+{v}")
def test_a_mistake_shows_the_hint_of_each_test_it_fails(tmp_path, mutant, seed, course):
    spec = load_specs()[mutant["assignment"]]
    withholds, factor = mutant.get("withholds", []), mutant.get("factor", [])
    fix_first, either = mutant.get("fix_first", {}), mutant.get("shown_or_sent_to", {})
    named = mutant["shows"] + factor + withholds + list(fix_first) + list(either)
    tests = graded_mutant(tmp_path, course, course.seed + seed, mutant, named)
    by_name = {t.name: t for t in tests}
    hints = {t.name: t.hint for t in spec.tests}
    blamed = [t.name for t in tests if LOOP_NOTE in t.output]
    assert bool(blamed) == mutant.get("loop_budget", False), f"{mutant['name']}: the loop budget blamed in {blamed}"
    for name in named:
        assert by_name[name].status == Status.FAILED, f"{name} passed"
    for name in mutant["shows"]:
        assert "Hint: " + hints[name] in by_name[name].output, f"{name}:\n{by_name[name].output}"
    for name in factor:
        output = by_name[name].output
        assert "A constant factor" in output and f"The factor is {mutant['constant']}:" in output, f"{name}:\n{output}"
        assert "Hint: " not in output
    for name in withholds:
        output = by_name[name].output
        assert "Hint: " not in output and any(words in output for words in MEASURED), f"{name}:\n{output}"
    for name, earlier in fix_first.items():
        output = by_name[name].output
        sent_to = [earlier] if isinstance(earlier, str) else earlier
        assert any(f"Fix '{probe}' first" in output for probe in sent_to), f"{name}:\n{output}"
        assert "Hint: " not in output, f"{name}:\n{output}"
    for name, earlier in either.items():
        output = by_name[name].output
        sent = any(f"Fix '{probe}' first" in output for probe in ([earlier] if isinstance(earlier, str) else earlier))
        assert ("Hint: " + hints[name] in output) != sent, f"{name}:\n{output}"
    for words in mutant.get("says", []):
        assert any(words in t.output for t in tests), f"{words!r} not said of {mutant['name']}"
    for words in mutant.get("never_says", []):
        assert not any(words in t.output for t in tests), f"{words!r} said of {mutant['name']}"


def spec_with(tmp_path, test_lines: str) -> Path:
    (tmp_path / "camera.toml").write_text(
        'title = "Camera"\nfile = "camera.glsl"\n[[test]]\nname = "camera_ray: random cameras"\nkind = "probe"\n'
        'probe = "camera_ray_random"\npoints = 1\n' + test_lines)
    return tmp_path


@pytest.mark.parametrize("lines, message", [
    ('hint = "up need not be orthogonal to forward: build right first"\n',
     "camera.toml: test 1 (camera_ray: random cameras): a hint needs hint_evidence"),
    ('hint = "up need not be orthogonal to forward: build right first"\nhint_evidence = ["sky"]\n',
     "camera.toml: test 1 (camera_ray: random cameras): hint_evidence 'sky' is not one of wrong, too_large"),
    ('hint = "up need not be orthogonal to forward: build right first"\nhint_evidence = "far_off"\n',
     "camera.toml: test 1 (camera_ray: random cameras): hint_evidence must be a list of names"),
])
def test_a_hint_without_evidence_or_with_an_unknown_name_is_refused_naming_the_test(tmp_path, lines, message):
    with pytest.raises(SpecError) as refused:
        load_spec("camera", spec_with(tmp_path, lines))
    assert str(refused.value).startswith(message)
    assert "\n" not in str(refused.value)


def test_a_hint_with_alternative_evidence_loads():
    test = next(t for t in load_spec("ray_sphere").tests if t.name == "ray_sphere: far camera (1e3 to 1e4 radii)")
    assert test.hint_evidence == ("rounding|hits_off",)


def hint_of(assignment: str, name: str) -> str:
    return next(t.hint for t in load_specs()[assignment].tests if t.name == name)


@pytest.mark.parametrize("seed", [3, 7])
def test_a_depth_back_from_the_eye_is_told_the_view_transmittance_hint_under_other_seeds(tmp_path, course, seed):
    """Under seeds 3 and 7 the wrong answers of a view transmittance taken from the eye come out both
    ways (from a camera in space the sum spans the vacuum too, and errs either side), so that
    `too_small` alone withheld the hint; they come out right with the camera moved to Pa (eye_at_pa)."""
    name = "in_scattering_slow: view transmittance"
    tests = graded_mutant(tmp_path, course, seed, mutant_named("scattering_slow", "transmittance_from_the_eye"), [name])
    graded = next(t for t in tests if t.name == name)
    assert graded.status == Status.FAILED and "Hint: " + hint_of("scattering_slow", name) in graded.output, graded.output


@pytest.mark.parametrize("seed", [7, 8, 21])
def test_a_table_read_off_its_texel_centres_is_sent_to_the_paths_probe_under_other_seeds(tmp_path, course, seed):
    """Under seeds 7, 8 and 21 the paths probe passed a texture() read of the table's own (its
    depths 1-3% off, the probe's tolerance), and the noon picture told its hint about rays towards
    the ground instead. The probe ends with paths that tell the texel centres now, and the noon
    hint's evidence is the ground with the sky right (ground_alone): this mistake errs in both."""
    paths, noon = "optical_depth_lut: paths to the top", "scene: noon_horizon (ground and sky)"
    graded = {t.name: t for t in graded_mutant(tmp_path, course, seed,
                                               mutant_named("scattering_lut", "table_read_off_its_texel_centres"),
                                               [noon])}
    assert graded[paths].status == Status.FAILED, graded[paths].output
    assert "Hint: " + hint_of("scattering_lut", paths) in graded[paths].output, graded[paths].output
    assert graded[noon].status == Status.FAILED and f"Fix '{paths}' first" in graded[noon].output, graded[noon].output


def test_the_paths_that_tell_the_texel_centres_are_drawn_for_the_specs_tolerance():
    """The paths probe's last cases are drawn 2 tolerances off for a read off the texel centres
    with the tolerance the probe module holds: the spec's."""
    from framework.grading.probes.scattering_lut import PATHS_TOLERANCE
    test = next(t for t in load_specs()["scattering_lut"].tests if t.name == "optical_depth_lut: paths to the top")
    assert (test.rtol, test.atol) == PATHS_TOLERANCE
